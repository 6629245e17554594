#pragma once
// A luminaire's luminous intensity distribution, as IES LM-63 and EULUMDAT files give it, and
// the questions the solver and the `photometry` command ask of it.
//
// The luminaire frame is the frame of the glTF node that carries the luminaire:
//   * nadir, type C γ = 0 and the photometric axis of types A and B (H = V = 0), is −Z;
//   * type C: plane C0 is the half-plane towards +X and C90 the one towards +Y (C angles turn
//     counter-clockwise seen from above the luminaire, the LM-63 and EULUMDAT convention);
//     direction(C, γ) = sin γ cos C · X + sin γ sin C · Y − cos γ · Z;
//   * type A (polar axis +Y): direction(H, V) = cos V cos H · (−Z) + cos V sin H · X + sin V · Y;
//   * type B (polar axis +X): direction(H, V) = cos H cos V · (−Z) + sin H · X + cos H sin V · Y.
// So the zero plane of every type contains −Z and +X, and a node rotated about its Z axis
// turns the pattern with it.
#include "engine/core/types.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rad::photometry {

enum class PhotometricType { a, b, c };
enum class FileFormat { lm63_1986, lm63_1991, lm63_1995, lm63_2002, lm63_2019, eulumdat };
// What a file leaves out and the distribution mirrors back. Type C: `rotational` is one plane
// for every C; `bilateral_c0_c180` mirrors C → 360° − C (data C0–C180); `bilateral_c90_c270`
// mirrors C → 180° − C (data C90–C270 in IES, C270–C90 in EULUMDAT); `quadrant` does both
// (data C0–C90). Types A and B: `lateral` mirrors H → −H (data H 0–90).
enum class Symmetry { none, rotational, bilateral_c0_c180, bilateral_c90_c270, quadrant, lateral };

std::string formatName(FileFormat f);
std::string typeName(PhotometricType t);
std::string symmetryName(Symmetry s);

// Lamp output against the lamp's tilt (LM-63 TILT data).
struct TiltTable {
  int lamp_geometry = 1;  // 1 vertical base up/down, 2 horizontal along C0, 3 along C90
  std::vector<double> angles_deg;
  std::vector<double> factors;
  std::string source;  // "INCLUDE" or the file name
  // Factor at a tilt angle, linear between the table's angles and held beyond them.
  double factorAt(double angle_deg) const;
};

// The table as the file gives it, with its multipliers applied: candela[h][v] is the intensity
// in cd at horizontal_deg[h], vertical_deg[v] (type C: C and γ; types A/B: H and V).
struct PhotometricData {
  FileFormat format = FileFormat::lm63_2002;
  PhotometricType type = PhotometricType::c;
  Symmetry symmetry = Symmetry::none;
  std::vector<std::pair<std::string, std::string>> header;  // keywords / EULUMDAT fields, in order
  std::vector<double> vertical_deg;
  std::vector<double> horizontal_deg;
  std::vector<std::vector<double>> candela;
  bool absolute = false;           // intensities are the luminaire's own, not per lamp flux
  double lamp_lumens = 0.0;        // total rated lamp flux the file states (0 when absolute)
  double multiplier = 1.0;         // every factor applied to the file's numbers to get cd
  // The luminaire flux the header implies, which the integral should reproduce: IES relative
  // photometry lamp lumens × multiplier; EULUMDAT lamp flux × LORL × CFLI. nullopt: not stated.
  std::optional<double> stated_lumens;
  std::optional<TiltTable> tilt;
  Vec3 size_m{0.0};                // width, length, height of the luminous opening (metres)
  double input_watts = 0.0;
};

struct BeamAngles {
  double plane_0_180 = 0.0;   // type C: plane C0–C180; types A/B: the horizontal plane V = 0
  double plane_90_270 = 0.0;  // type C: plane C90–C270; types A/B: the vertical plane H = 0
};

class PhotometricDistribution {
 public:
  // Expands the file's symmetry to the full sphere. The data must be valid (the parsers check).
  explicit PhotometricDistribution(PhotometricData data);

  // Intensity (cd) towards a unit direction in the luminaire frame: bilinear in the file's two
  // angles on the expanded grid, 0 outside the measured range; never negative.
  double intensity(const Vec3& direction) const;
  // The same at the file's own angles (type C: horizontal = C, vertical = γ).
  double intensityAt(double horizontal_deg, double vertical_deg) const;
  // Unit direction in the luminaire frame for the file's angles.
  Vec3 direction(double horizontal_deg, double vertical_deg) const;

  // ∫ I dω over the sphere: the exact integral of the bilinear interpolant (each grid cell's
  // hat functions against sin γ, or cos of the latitude for types A/B, in closed form).
  double integratedLumens() const { return lumens_; }
  double maxIntensity() const { return max_cd_; }
  // Full angles (degrees) between the two directions either side of each plane's maximum
  // where the intensity falls to half that maximum.
  BeamAngles beamAngles() const { return beam_; }
  // Every direction with nonzero intensity lies within this angle (degrees) of the axis −Z,
  // and (type C) beyond `minAngleFromAxisDeg`.
  double maxAngleFromAxisDeg() const { return max_axis_deg_; }
  double minAngleFromAxisDeg() const { return min_axis_deg_; }

  const PhotometricData& data() const { return data_; }

 private:
  void expand();
  double gridValue(double u, double w) const;
  void integrate();
  void findSupport();
  void findBeam();

  PhotometricData data_;
  // The expanded grid: u along the file's vertical angles, w along the horizontal ones (type C:
  // 0–360° inclusive), values_[w][u] in cd.
  std::vector<double> u_deg_, w_deg_;
  std::vector<std::vector<double>> values_;
  double lumens_ = 0.0, max_cd_ = 0.0, max_axis_deg_ = 180.0, min_axis_deg_ = 0.0;
  BeamAngles beam_;
};

}  // namespace rad::photometry
