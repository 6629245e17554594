#pragma once
// Which spectral representation a bake runs in, and the scene's colours in it.
//
// Without input spectra a bake runs RGB. With spectra, each one is projected onto the cheap
// four-sample basis and its luminance error measured; if any exceeds kFourSampleThreshold the
// bake runs bands, otherwise four samples (BakeOptions::spectral can force one).
#include "engine/options.h"
#include "engine/scene/scene.h"
#include "engine/spectral/spectral_basis.h"

#include <string>
#include <vector>

namespace rad::spectral {

// Largest luminance error (fraction) an input spectrum may have in four_sample.
inline constexpr double kFourSampleThreshold = 0.02;
// Reflectances are kept below 1, as the importer does: a surface must absorb something.
inline constexpr double kMaxReflectance = 0.999;

struct InputSpectrum {
  SpectrumAssignment assignment;
  SampledSpectrum spectrum;
  Quantity quantity = Quantity::reflectance;  // material: reflectance; light: relative power
  ProjectionError four_sample;
  ProjectionError bands;
  // A material's: the worst luminance error of its reflection of each input light spectrum in
  // four_sample (signed), and the light it was worst under; 0 and none without light spectra.
  double four_sample_reflected = 0.0;
  std::string reflected_light;
};

struct SpectralPlan {
  SpectralBasis basis = SpectralBasis::rgb();
  std::string reason;
  std::vector<InputSpectrum> inputs;
};

// Reads the spectra the options name, checks the names against the scene, measures how well
// four samples and bands represent each, and chooses. Throws InputError naming the file and
// line, or the unknown name and the valid ones.
SpectralPlan planSpectra(const Scene& scene, const BakeOptions& options);

// Sets the scene's RGB colours to the input spectra's Rec.709 projections: reflectance
// white-balanced, light colour at the luminous amount the scene gives (candela, lux, cd/m²).
// The rgb plan solves with these; every plan exports and previews them.
void applyRgbProjections(Scene& scene, const SpectralPlan& plan);

// Every material and light in the plan's basis. Colours without a spectrum are rebuilt from
// their RGB (SpectralBasis::reconstruct).
struct SpectralScene {
  SpectralBasis basis = SpectralBasis::rgb();
  std::vector<Coefficients> reflectance;  // per material, each channel in [0, kMaxReflectance]
  std::vector<Coefficients> emission;     // per material; luminous value = luminance(m.luminance)
  std::vector<Coefficients> lights;       // per light; luminous value = luminance(intensity)
};
SpectralScene spectralScene(const Scene& scene, const SpectralPlan& plan);

}  // namespace rad::spectral
