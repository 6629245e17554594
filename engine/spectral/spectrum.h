#pragma once
// A spectrum sampled at wavelengths, piecewise linear between its samples.
#include <string>
#include <vector>

namespace rad::spectral {

// What a spectrum is outside its samples: a measured emission is dark outside what was
// measured; a reflectance keeps its end values (a surface does not turn black at 781 nm).
enum class Outside { zero, hold };

class SampledSpectrum {
 public:
  SampledSpectrum() = default;
  // Wavelengths in nm, non-decreasing (a repeated wavelength is a step), values finite.
  // Throws std::invalid_argument otherwise.
  SampledSpectrum(std::vector<double> wavelengths_nm, std::vector<double> values, Outside outside);

  static SampledSpectrum constant(double value);

  double operator()(double nm) const;
  const std::vector<double>& wavelengths() const { return nm_; }
  const std::vector<double>& values() const { return values_; }
  Outside outside() const { return outside_; }
  bool empty() const { return nm_.empty(); }

  SampledSpectrum scaled(double factor) const;

 private:
  std::vector<double> nm_;
  std::vector<double> values_;
  Outside outside_ = Outside::zero;
};

// ∫_lo^hi a(λ) b(λ) dλ, exact for the two piecewise-linear functions (Simpson's rule on every
// interval between their merged sample points, where the product is quadratic).
double integrateProduct(const SampledSpectrum& a, const SampledSpectrum& b, double lo, double hi);
// ∫_lo^hi a(λ) dλ.
double integrate(const SampledSpectrum& a, double lo, double hi);

}  // namespace rad::spectral
