#pragma once
// The spectral representations a bake can carry light in, one value per channel:
//
//   rgb          3 channels, linear Rec.709.
//   four_sample  4 point samples at Meyer's wavelengths (G. W. Meyer, "Wavelength selection for
//                synthetic image generation", CVGIP 41, 1988: 456.4, 490.9, 557.7, 631.4 nm, the
//                Gaussian-quadrature nodes of the CIE observer in his opponent space). The
//                spectrum between them is the linear interpolant (held constant beyond the end
//                nodes), so each sample's colour weight is ∫ hat_k(λ) (x̄, ȳ, z̄)(λ) dλ: a
//                constant spectrum comes back exactly, and so does its luminance.
//   bands        N box bands of equal width centred on N wavelengths from `first` to `last`
//                (default 81 over 380–780 nm: 5 nm). A channel is the band's mean; its colour
//                weight is ∫ over the band of (x̄, ȳ, z̄), the end bands reaching out to the
//                observer's 360 and 830 nm.
//
// Light is multiplied channel by channel (reflectance × irradiance), added channel by channel,
// and turned into colour only at the end: XYZ = Σ_k c_k · weight_k, then Rec.709.
#include "engine/core/types.h"
#include "engine/spectral/spectrum.h"

#include <string>
#include <vector>

namespace rad::spectral {

enum class Representation { rgb, four_sample, bands };

// Reflectance projects white-balanced (a constant reflectance 1 is 1 in every channel);
// emission projects absolutely (its colour and its luminance are kept).
enum class Quantity { reflectance, emission };

using Coefficients = std::vector<double>;

class SpectralBasis {
 public:
  static SpectralBasis rgb();
  static SpectralBasis fourSample();
  // Throws std::invalid_argument unless 2 <= count and first < last.
  static SpectralBasis bands(int count, double first_nm = 380.0, double last_nm = 780.0);

  Representation representation() const { return representation_; }
  size_t channels() const { return channel_xyz_.size(); }
  // "rgb", "four_sample", "bands"
  std::string name() const;
  // For reports: "bands (81 over 380-780 nm, 5 nm wide)".
  std::string describe() const;

  Coefficients project(const SampledSpectrum& s, Quantity q) const;
  // A spectrum whose projection is `c` (for rgb: a sum of three box spectra whose Rec.709
  // projection is `c`, negative weights cut to 0).
  SampledSpectrum reconstruct(const Coefficients& c, Quantity q) const;

  // The colour of light with these coefficients: Σ_k c_k · weight_k. Y is its luminous value.
  Vec3 toXyz(const Coefficients& c) const;
  Rgb toRec709(const Coefficients& c) const;
  // The Rec.709 colour of one unit of channel k.
  const Rgb& channelRec709(size_t k) const { return channel_rgb_[k]; }

 private:
  SpectralBasis(Representation r, std::vector<double> centres, double width);
  void computeWeights();
  Coefficients projectRgb(const SampledSpectrum& s, Quantity q) const;

  Representation representation_ = Representation::rgb;
  std::vector<double> centres_nm_;  // four_sample nodes or band centres
  double width_nm_ = 0.0;           // bands
  std::vector<Vec3> channel_xyz_;
  std::vector<Rgb> channel_rgb_;
};

// Channel-wise arithmetic within one basis. Throws std::invalid_argument on a size mismatch.
Coefficients add(const Coefficients& a, const Coefficients& b);
Coefficients multiply(const Coefficients& a, const Coefficients& b);
Coefficients scaled(const Coefficients& a, double factor);

// Projection from one representation to another through the spectrum `from` reconstructs.
Coefficients convert(const SpectralBasis& from, const Coefficients& c, const SpectralBasis& to, Quantity q);

// How well `basis` represents `s`: the largest of |ΔX|, |ΔY|, |ΔZ| between the colour of the
// projection and the true colour, over the true luminance (emission) or over the luminance of
// a white reflector (reflectance, under an equal-energy light). `luminance_error` is the ΔY part,
// signed (negative: the projection loses luminance).
struct ProjectionError {
  double xyz = 0.0;
  double luminance = 0.0;
};
ProjectionError projectionError(const SpectralBasis& basis, const SampledSpectrum& s, Quantity q);

// How well `basis` carries light of spectrum `light` reflected once by `reflectance`: the
// luminance of the channel products against ∫ ρ S ȳ dλ (trapezoid on the observer's 1 nm
// grid), over ∫ S ȳ dλ. Signed: negative when the basis loses luminance.
double reflectionError(const SpectralBasis& basis, const SampledSpectrum& reflectance, const SampledSpectrum& light);

}  // namespace rad::spectral
