#include "engine/spectral/spectral_basis.h"

#include "engine/spectral/cie_cmf.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rad::spectral {
namespace {

// Meyer (1988), table of the four-sample quadrature nodes.
constexpr double kMeyerNodes[] = {456.4, 490.9, 557.7, 631.4};

// The box spectra an RGB colour is rebuilt from: blue, green and red thirds of the observer.
constexpr double kBoxEdges[] = {kCmfMinNm, 490.0, 580.0, kCmfMaxNm};

Vec3 xyzOver(const SampledSpectrum& weight, double lo, double hi) {
  return {integrateProduct(weight, cmfX(), lo, hi), integrateProduct(weight, cmfY(), lo, hi),
          integrateProduct(weight, cmfZ(), lo, hi)};
}

// The k-th interpolation hat through the nodes; the end hats stay 1 beyond their node.
SampledSpectrum hat(const std::vector<double>& nodes, size_t k) {
  std::vector<double> nm, v;
  if (k > 0) {
    nm.push_back(nodes[k - 1]);
    v.push_back(0.0);
  }
  nm.push_back(nodes[k]);
  v.push_back(1.0);
  if (k + 1 < nodes.size()) {
    nm.push_back(nodes[k + 1]);
    v.push_back(0.0);
  }
  const bool end = k == 0 || k + 1 == nodes.size();
  return SampledSpectrum(std::move(nm), std::move(v), end ? Outside::hold : Outside::zero);
}

// A step function: value[i] on [edges[i], edges[i+1]], held beyond the ends.
SampledSpectrum steps(const std::vector<double>& edges, const std::vector<double>& values) {
  std::vector<double> nm, v;
  for (size_t i = 0; i < values.size(); ++i) {
    nm.push_back(edges[i]);
    v.push_back(values[i]);
    nm.push_back(edges[i + 1]);
    v.push_back(values[i]);
  }
  return SampledSpectrum(std::move(nm), std::move(v), Outside::hold);
}

SampledSpectrum box(size_t i) {
  return SampledSpectrum({kBoxEdges[i], kBoxEdges[i + 1]}, {1.0, 1.0}, Outside::zero);
}

// Per-channel Rec.709 of the equal-energy white: what white-balances a reflectance.
const Rgb& equalEnergyRec709() {
  static const Rgb white = xyzToRec709(spectrumToXyz(SampledSpectrum::constant(1.0)));
  return white;
}

void requireSameSize(const Coefficients& a, const Coefficients& b) {
  if (a.size() != b.size()) throw std::invalid_argument("spectral coefficients of different bases");
}

}  // namespace

SpectralBasis::SpectralBasis(Representation r, std::vector<double> centres, double width)
    : representation_(r), centres_nm_(std::move(centres)), width_nm_(width) {
  computeWeights();
}

SpectralBasis SpectralBasis::rgb() { return SpectralBasis(Representation::rgb, {}, 0.0); }

SpectralBasis SpectralBasis::fourSample() {
  return SpectralBasis(Representation::four_sample, {std::begin(kMeyerNodes), std::end(kMeyerNodes)}, 0.0);
}

SpectralBasis SpectralBasis::bands(int count, double first_nm, double last_nm) {
  if (count < 2 || !(first_nm < last_nm) || !std::isfinite(first_nm) || !std::isfinite(last_nm))
    throw std::invalid_argument("bands: need at least 2 bands over an interval");
  const double width = (last_nm - first_nm) / (count - 1);
  std::vector<double> centres;
  for (int k = 0; k < count; ++k) centres.push_back(first_nm + k * width);
  return SpectralBasis(Representation::bands, std::move(centres), width);
}

void SpectralBasis::computeWeights() {
  channel_xyz_.clear();
  switch (representation_) {
    case Representation::rgb:
      for (int k = 0; k < 3; ++k) {
        Rgb unit(0.0);
        unit[k] = 1.0;
        channel_xyz_.push_back(rec709ToXyz(unit));
      }
      break;
    case Representation::four_sample:
      for (size_t k = 0; k < centres_nm_.size(); ++k)
        channel_xyz_.push_back(xyzOver(hat(centres_nm_, k), kCmfMinNm, kCmfMaxNm));
      break;
    case Representation::bands:
      for (size_t k = 0; k < centres_nm_.size(); ++k) {
        // The end bands reach to the ends of the observer, so a constant spectrum keeps its colour.
        const double lo = k == 0 ? kCmfMinNm : centres_nm_[k] - 0.5 * width_nm_;
        const double hi = k + 1 == centres_nm_.size() ? kCmfMaxNm : centres_nm_[k] + 0.5 * width_nm_;
        channel_xyz_.push_back(xyzOver(SampledSpectrum::constant(1.0), lo, hi));
      }
      break;
  }
  channel_rgb_.clear();
  for (const Vec3& xyz : channel_xyz_) channel_rgb_.push_back(xyzToRec709(xyz));
}

std::string SpectralBasis::name() const {
  switch (representation_) {
    case Representation::rgb: return "rgb";
    case Representation::four_sample: return "four_sample";
    case Representation::bands: return "bands";
  }
  return "rgb";
}

std::string SpectralBasis::describe() const {
  std::ostringstream out;
  switch (representation_) {
    case Representation::rgb: out << "rgb (linear Rec.709)"; break;
    case Representation::four_sample: out << "four_sample (Meyer 1988: 456.4, 490.9, 557.7, 631.4 nm)"; break;
    case Representation::bands:
      out << "bands (" << centres_nm_.size() << " over " << centres_nm_.front() << "-" << centres_nm_.back()
          << " nm, " << width_nm_ << " nm wide)";
      break;
  }
  return out.str();
}

Coefficients SpectralBasis::projectRgb(const SampledSpectrum& s, Quantity q) const {
  const Rgb c = xyzToRec709(spectrumToXyz(s));
  if (q == Quantity::emission) return {c.r, c.g, c.b};
  const Rgb& white = equalEnergyRec709();
  return {c.r / white.r, c.g / white.g, c.b / white.b};
}

Coefficients SpectralBasis::project(const SampledSpectrum& s, Quantity q) const {
  Coefficients c;
  switch (representation_) {
    case Representation::rgb: return projectRgb(s, q);
    case Representation::four_sample:
      for (double nm : centres_nm_) c.push_back(s(nm));
      return c;
    case Representation::bands:
      for (double nm : centres_nm_)
        c.push_back(integrate(s, nm - 0.5 * width_nm_, nm + 0.5 * width_nm_) / width_nm_);
      return c;
  }
  return c;
}

SampledSpectrum SpectralBasis::reconstruct(const Coefficients& c, Quantity q) const {
  if (c.size() != channels()) throw std::invalid_argument("spectral coefficients of a different basis");
  switch (representation_) {
    case Representation::rgb: {
      // The three boxes' projections are the columns of A; the weights are A⁻¹ c.
      glm::dmat3 a(0.0);
      for (int i = 0; i < 3; ++i) {
        const Coefficients column = projectRgb(box(static_cast<size_t>(i)), q);
        a[i] = Vec3(column[0], column[1], column[2]);
      }
      const Vec3 w = glm::inverse(a) * Vec3(c[0], c[1], c[2]);
      return steps({std::begin(kBoxEdges), std::end(kBoxEdges)},
                   {std::max(0.0, w.x), std::max(0.0, w.y), std::max(0.0, w.z)});
    }
    case Representation::four_sample: return SampledSpectrum(centres_nm_, c, Outside::hold);
    case Representation::bands: {
      std::vector<double> edges;
      for (double nm : centres_nm_) edges.push_back(nm - 0.5 * width_nm_);
      edges.push_back(centres_nm_.back() + 0.5 * width_nm_);
      return steps(edges, c);
    }
  }
  return {};
}

Vec3 SpectralBasis::toXyz(const Coefficients& c) const {
  if (c.size() != channels()) throw std::invalid_argument("spectral coefficients of a different basis");
  Vec3 xyz(0.0);
  for (size_t k = 0; k < c.size(); ++k) xyz += c[k] * channel_xyz_[k];
  return xyz;
}

Rgb SpectralBasis::toRec709(const Coefficients& c) const { return xyzToRec709(toXyz(c)); }

Coefficients add(const Coefficients& a, const Coefficients& b) {
  requireSameSize(a, b);
  Coefficients out(a.size());
  for (size_t k = 0; k < a.size(); ++k) out[k] = a[k] + b[k];
  return out;
}

Coefficients multiply(const Coefficients& a, const Coefficients& b) {
  requireSameSize(a, b);
  Coefficients out(a.size());
  for (size_t k = 0; k < a.size(); ++k) out[k] = a[k] * b[k];
  return out;
}

Coefficients scaled(const Coefficients& a, double factor) {
  Coefficients out(a);
  for (double& x : out) x *= factor;
  return out;
}

Coefficients convert(const SpectralBasis& from, const Coefficients& c, const SpectralBasis& to, Quantity q) {
  return to.project(from.reconstruct(c, q), q);
}

ProjectionError projectionError(const SpectralBasis& basis, const SampledSpectrum& s, Quantity q) {
  const Vec3 truth = spectrumToXyz(s);
  const Coefficients c = basis.project(s, q);
  Vec3 projected = basis.toXyz(c);
  double scale = truth.y;
  if (q == Quantity::reflectance) {
    // Against the light a white reflector returns under an equal-energy source.
    const double white_y = integrate(cmfY(), kCmfMinNm, kCmfMaxNm);
    scale = white_y;
    if (basis.representation() == Representation::rgb) {
      const Rgb& white = equalEnergyRec709();
      projected = rec709ToXyz(Rgb(c[0] * white.r, c[1] * white.g, c[2] * white.b));
    }
  }
  if (!(scale > 0.0)) return {};
  const Vec3 d = projected - truth;
  return {std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) / scale, d.y / scale};
}

}  // namespace rad::spectral

namespace rad::spectral {

double reflectionError(const SpectralBasis& basis, const SampledSpectrum& reflectance, const SampledSpectrum& light) {
  // ρ·S is not piecewise linear: integrate it on the observer's own grid.
  double truth = 0.0, total = 0.0;
  const auto cmf = cie1931Cmf();
  for (size_t i = 0; i + 1 < cmf.size(); ++i) {
    const double h = cmf[i + 1].nm - cmf[i].nm;
    const double a = light(cmf[i].nm) * cmf[i].y, b = light(cmf[i + 1].nm) * cmf[i + 1].y;
    truth += 0.5 * h * (reflectance(cmf[i].nm) * a + reflectance(cmf[i + 1].nm) * b);
    total += 0.5 * h * (a + b);
  }
  if (!(total > 0.0)) return 0.0;
  const Coefficients light_c = basis.project(light, Quantity::emission);
  const double light_y = basis.toXyz(light_c).y;
  if (!(light_y > 0.0)) return -1.0;  // the basis sees none of the light
  // A bake scales each light to its photometric amount, so the light's own luminance error
  // drops out: what is left is the error of the product. For rgb the product of a
  // white-balanced reflectance and a light's colour is the reflected colour; for the spectral
  // bases it is the reflected spectrum's channels.
  const Coefficients reflected = multiply(basis.project(reflectance, Quantity::reflectance), light_c);
  const double carried = basis.toXyz(reflected).y * total / light_y;
  return (carried - truth) / total;
}

}  // namespace rad::spectral
