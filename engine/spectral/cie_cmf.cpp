#include "engine/spectral/cie_cmf.h"

namespace rad::spectral {
namespace {

SampledSpectrum cmfComponent(double CmfSample::*component) {
  std::vector<double> nm, v;
  for (const CmfSample& s : cie1931Cmf()) {
    nm.push_back(s.nm);
    v.push_back(s.*component);
  }
  return SampledSpectrum(std::move(nm), std::move(v), Outside::zero);
}

Vec3 xyzOfChromaticity(double x, double y) { return {x / y, 1.0, (1.0 - x - y) / y}; }

// The Rec.709 → XYZ matrix from the BT.709 primaries and the D65 white point: each primary's
// column is scaled so that the three sum to the white of Y = 1 (the standard derivation, e.g.
// SMPTE RP 177).
glm::dmat3 rec709ToXyzMatrix() {
  const glm::dmat3 primaries(xyzOfChromaticity(0.64, 0.33), xyzOfChromaticity(0.30, 0.60),
                             xyzOfChromaticity(0.15, 0.06));
  const Vec3 white = xyzOfChromaticity(0.3127, 0.3290);
  const Vec3 scale = glm::inverse(primaries) * white;
  return glm::dmat3(primaries[0] * scale.x, primaries[1] * scale.y, primaries[2] * scale.z);
}

}  // namespace

const SampledSpectrum& cmfX() {
  static const SampledSpectrum s = cmfComponent(&CmfSample::x);
  return s;
}
const SampledSpectrum& cmfY() {
  static const SampledSpectrum s = cmfComponent(&CmfSample::y);
  return s;
}
const SampledSpectrum& cmfZ() {
  static const SampledSpectrum s = cmfComponent(&CmfSample::z);
  return s;
}

Vec3 spectrumToXyz(const SampledSpectrum& s) {
  return {integrateProduct(s, cmfX(), kCmfMinNm, kCmfMaxNm), integrateProduct(s, cmfY(), kCmfMinNm, kCmfMaxNm),
          integrateProduct(s, cmfZ(), kCmfMinNm, kCmfMaxNm)};
}

Vec3 rec709ToXyz(const Rgb& rgb) {
  static const glm::dmat3 m = rec709ToXyzMatrix();
  return m * rgb;
}

Rgb xyzToRec709(const Vec3& xyz) {
  static const glm::dmat3 m = glm::inverse(rec709ToXyzMatrix());
  return m * xyz;
}

}  // namespace rad::spectral
