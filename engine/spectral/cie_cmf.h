#pragma once
// The CIE 1931 2° standard observer, built into the product (cie_1931_cmf_table.cpp is generated
// from the CIE table as distributed with colour-science; see its header), and the colour
// conversions every output uses: luminous quantities are ȳ-weighted, colours are linear Rec.709.
#include "engine/core/types.h"
#include "engine/spectral/spectrum.h"

#include <span>

namespace rad::spectral {

struct CmfSample {
  double nm, x, y, z;
};

// 360–830 nm at 1 nm.
std::span<const CmfSample> cie1931Cmf();

// x̄, ȳ, z̄ as piecewise-linear spectra, zero outside the table.
const SampledSpectrum& cmfX();
const SampledSpectrum& cmfY();
const SampledSpectrum& cmfZ();

// The interval the observer is defined on: every spectral integral runs over it.
inline constexpr double kCmfMinNm = 360.0;
inline constexpr double kCmfMaxNm = 830.0;

// K_m: lumens per watt at the peak of ȳ (555 nm), for converting radiometric to luminous.
inline constexpr double kLuminousEfficacy = 683.0;

// ∫ S(λ) (x̄, ȳ, z̄)(λ) dλ over the observer's interval, exact for the piecewise-linear S.
Vec3 spectrumToXyz(const SampledSpectrum& s);

// CIE XYZ ↔ linear Rec.709 (ITU-R BT.709 primaries, D65 white), derived from the primaries'
// chromaticities so that Rec.709 (1, 1, 1) is exactly the D65 white of luminance 1.
Rgb xyzToRec709(const Vec3& xyz);
Vec3 rec709ToXyz(const Rgb& rgb);

}  // namespace rad::spectral
