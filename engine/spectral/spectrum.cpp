#include "engine/spectral/spectrum.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rad::spectral {
namespace {

double lerp(double x0, double v0, double x1, double v1, double x) {
  return v0 + (v1 - v0) * (x - x0) / (x1 - x0);
}

// The one-sided limit of the piecewise-linear function at x: a repeated wavelength is a
// step, and integrating between steps needs the value on the side of the interval.
double limitAt(const SampledSpectrum& s, double x, bool from_right) {
  const auto& nm = s.wavelengths();
  const auto& v = s.values();
  if (nm.empty()) return 0.0;
  const bool before = from_right ? x < nm.front() : x <= nm.front();
  const bool after = from_right ? x >= nm.back() : x > nm.back();
  if (before) return s.outside() == Outside::hold ? v.front() : 0.0;
  if (after) return s.outside() == Outside::hold ? v.back() : 0.0;
  if (from_right) {
    const size_t i = static_cast<size_t>(std::upper_bound(nm.begin(), nm.end(), x) - nm.begin()) - 1;
    return lerp(nm[i], v[i], nm[i + 1], v[i + 1], x);
  }
  const size_t j = static_cast<size_t>(std::lower_bound(nm.begin(), nm.end(), x) - nm.begin());
  return lerp(nm[j - 1], v[j - 1], nm[j], v[j], x);
}

void appendInside(std::vector<double>& points, const std::vector<double>& nm, double lo, double hi) {
  for (double x : nm)
    if (x > lo && x < hi) points.push_back(x);
}

}  // namespace

SampledSpectrum::SampledSpectrum(std::vector<double> wavelengths_nm, std::vector<double> values, Outside outside)
    : nm_(std::move(wavelengths_nm)), values_(std::move(values)), outside_(outside) {
  if (nm_.size() != values_.size()) throw std::invalid_argument("spectrum: wavelengths and values differ in count");
  for (size_t i = 0; i < nm_.size(); ++i) {
    if (!std::isfinite(nm_[i]) || !std::isfinite(values_[i])) throw std::invalid_argument("spectrum: not finite");
    if (i > 0 && nm_[i] < nm_[i - 1]) throw std::invalid_argument("spectrum: wavelengths decrease");
  }
}

SampledSpectrum SampledSpectrum::constant(double value) {
  return SampledSpectrum({0.0, 1.0}, {value, value}, Outside::hold);
}

double SampledSpectrum::operator()(double nm) const {
  if (!nm_.empty() && nm == nm_.back()) return values_.back();
  return limitAt(*this, nm, true);
}

SampledSpectrum SampledSpectrum::scaled(double factor) const {
  std::vector<double> v = values_;
  for (double& x : v) x *= factor;
  return SampledSpectrum(nm_, std::move(v), outside_);
}

double integrateProduct(const SampledSpectrum& a, const SampledSpectrum& b, double lo, double hi) {
  if (!(hi > lo)) return 0.0;
  std::vector<double> points{lo, hi};
  appendInside(points, a.wavelengths(), lo, hi);
  appendInside(points, b.wavelengths(), lo, hi);
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  double sum = 0.0;
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const double x0 = points[i], x1 = points[i + 1], xm = 0.5 * (x0 + x1);
    const double f0 = limitAt(a, x0, true) * limitAt(b, x0, true);
    const double fm = limitAt(a, xm, true) * limitAt(b, xm, true);
    const double f1 = limitAt(a, x1, false) * limitAt(b, x1, false);
    sum += (x1 - x0) / 6.0 * (f0 + 4.0 * fm + f1);
  }
  return sum;
}

double integrate(const SampledSpectrum& a, double lo, double hi) {
  return integrateProduct(a, SampledSpectrum::constant(1.0), lo, hi);
}

}  // namespace rad::spectral
