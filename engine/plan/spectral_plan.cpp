#include "engine/plan/spectral_plan.h"

#include "engine/spectral/cie_cmf.h"
#include "engine/spectral/spectrum_csv.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rad::spectral {
namespace {

constexpr size_t kMaxListedNames = 20;

std::string percent(double fraction) {
  std::ostringstream out;
  out.precision(fraction < 0.1 ? 2 : 3);
  out << 100.0 * fraction << "%";
  return out.str();
}

std::string nameList(std::vector<std::string> names) {
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  std::string out;
  for (size_t i = 0; i < names.size() && i < kMaxListedNames; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > kMaxListedNames) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return names.empty() ? "none" : out;
}

bool emits(const Material& m) { return luminance(m.luminance) > 0.0; }

void checkName(const Scene& scene, const SpectrumAssignment& a) {
  std::vector<std::string> valid;
  if (a.target == SpectrumAssignment::Target::material) {
    for (const Material& m : scene.materials) valid.push_back(m.name);
  } else {
    for (const PunctualLight& l : scene.lights) valid.push_back(l.name);
    for (const Material& m : scene.materials)
      if (emits(m)) valid.push_back(m.name);
  }
  if (std::find(valid.begin(), valid.end(), a.name) == valid.end())
    throw InputError("spectrum " + a.key() + ": the scene has no " +
                     (a.target == SpectrumAssignment::Target::material ? "material" : "light or emissive material") +
                     " named '" + a.name + "' (there are: " + nameList(valid) + ")");
}

void checkReflectance(const SampledSpectrum& s, const std::vector<size_t>& lines, const SpectrumAssignment& a) {
  for (size_t i = 0; i < s.values().size(); ++i)
    if (s.values()[i] > 1.0) {
      std::ostringstream out;
      out << a.file.string() << ":" << lines[i] << ": reflectance " << s.values()[i] << " at " << s.wavelengths()[i]
          << " nm is above 1 (spectrum " << a.key() << ")";
      throw InputError(out.str());
    }
}

InputSpectrum readInput(const Scene& scene, const SpectrumAssignment& a, const SpectralBasis& bands) {
  checkName(scene, a);
  InputSpectrum in;
  in.assignment = a;
  const bool material = a.target == SpectrumAssignment::Target::material;
  in.quantity = material ? Quantity::reflectance : Quantity::emission;
  const SpectrumTable table = readSpectrumCsv(a.file);
  in.spectrum = table.spectrum(a.column, material ? Outside::hold : Outside::zero);
  if (material) checkReflectance(in.spectrum, table.lines, a);
  if (!material && !(spectrumToXyz(in.spectrum).y > 0.0))
    throw InputError(a.file.string() + ": the spectrum has no luminous power (it is dark where the eye sees)");
  in.four_sample = projectionError(SpectralBasis::fourSample(), in.spectrum, in.quantity);
  in.bands = projectionError(bands, in.spectrum, in.quantity);
  return in;
}

std::string describeInput(const InputSpectrum& in) {
  return in.assignment.file.filename().string() + (in.assignment.column.empty() ? "" : "#" + in.assignment.column) +
         " (" + in.assignment.key() + ")";
}

// Each material's reflection of each light spectrum given, in four samples. A light four
// samples cannot carry is blamed on its own, not on what it lights.
void measureReflections(SpectralPlan& plan) {
  const SpectralBasis four = SpectralBasis::fourSample();
  for (InputSpectrum& m : plan.inputs) {
    if (m.quantity != Quantity::reflectance) continue;
    for (const InputSpectrum& l : plan.inputs) {
      if (l.quantity != Quantity::emission || std::abs(l.four_sample.luminance) > kFourSampleThreshold) continue;
      const double e = reflectionError(four, m.spectrum, l.spectrum);
      if (std::abs(e) > std::abs(m.four_sample_reflected)) {
        m.four_sample_reflected = e;
        m.reflected_light = describeInput(l);
      }
    }
  }
}

// The larger of an input's own error and its reflections' error, in four samples.
double fourSampleScore(const InputSpectrum& in) {
  return std::max(std::abs(in.four_sample.luminance), std::abs(in.four_sample_reflected));
}

std::string fourSampleWhy(const InputSpectrum& in) {
  const bool reflection = std::abs(in.four_sample_reflected) > std::abs(in.four_sample.luminance);
  const double e = reflection ? in.four_sample_reflected : in.four_sample.luminance;
  return describeInput(in) + (reflection ? " reflecting " + in.reflected_light : "") + (e < 0.0 ? " loses " : " gains ") +
         percent(std::abs(e)) + " of its luminance in four_sample";
}

// The automatic choice and its reason.
void choose(SpectralPlan& plan, const SpectralBasis& bands) {
  measureReflections(plan);
  const auto worst = std::max_element(plan.inputs.begin(), plan.inputs.end(),
                                      [](const auto& a, const auto& b) { return fourSampleScore(a) < fourSampleScore(b); });
  if (fourSampleScore(*worst) > kFourSampleThreshold) {
    plan.basis = bands;
    plan.reason = "bands: " + fourSampleWhy(*worst) + " (threshold " + percent(kFourSampleThreshold) + "); in " +
                  bands.describe() + " its own luminance is off by " + percent(std::abs(worst->bands.luminance));
    return;
  }
  plan.basis = SpectralBasis::fourSample();
  plan.reason = "four_sample: every input spectrum, and every reflection of a light spectrum, keeps its luminance within " +
                percent(kFourSampleThreshold) + " in four_sample (worst: " + fourSampleWhy(*worst) + ")";
}

// Scales emission coefficients to a luminous value; the spectrum sets only the colour.
Coefficients withLuminance(const SpectralBasis& basis, Coefficients c, double target, const std::string& what) {
  if (target <= 0.0) return scaled(c, 0.0);
  // Lux and candela are read from Rec.709 by luminance() everywhere downstream (its BT.709
  // weights are rounded to 4 digits, 4e-5 off the exact Y row), so normalise with it.
  const double y = luminance(basis.toRec709(c));
  if (!(y > 0.0))
    throw InputError(what + ": the spectrum has no luminance in the " + basis.name() +
                     " representation (it is dark at every sample); use \"spectral\": \"bands\"");
  return scaled(c, target / y);
}

Coefficients clampedReflectance(Coefficients c) {
  for (double& x : c) x = std::clamp(x, 0.0, kMaxReflectance);
  return c;
}

const InputSpectrum* findInput(const SpectralPlan& plan, SpectrumAssignment::Target target, const std::string& name) {
  // The last one given wins, as with every repeated option.
  for (auto it = plan.inputs.rbegin(); it != plan.inputs.rend(); ++it)
    if (it->assignment.target == target && it->assignment.name == name) return &*it;
  return nullptr;
}

Rgb toRgb(const Coefficients& c) { return {c[0], c[1], c[2]}; }

// The Rec.709 colour of an emission spectrum at a luminous value. Colours outside the Rec.709
// gamut (a sodium line) lose their negative parts; the luminance stays what the scene says.
Rgb emissionRgb(const SampledSpectrum& s, double target, const std::string& what) {
  const SpectralBasis rgb = SpectralBasis::rgb();
  Coefficients c = rgb.project(s, Quantity::emission);
  for (double& x : c) x = std::max(0.0, x);
  return toRgb(withLuminance(rgb, c, target, what));
}

}  // namespace

SpectralPlan planSpectra(const Scene& scene, const BakeOptions& options) {
  SpectralPlan plan;
  const SpectralBasis bands = SpectralBasis::bands(options.bands);
  for (const SpectrumAssignment& a : options.spectra) plan.inputs.push_back(readInput(scene, a, bands));
  switch (options.spectral) {
    case SpectralChoice::rgb:
      plan.basis = SpectralBasis::rgb();
      plan.reason = "rgb: asked for by the job (spectral = rgb)";
      return plan;
    case SpectralChoice::four_sample:
      plan.basis = SpectralBasis::fourSample();
      plan.reason = "four_sample: asked for by the job (spectral = four_sample)";
      return plan;
    case SpectralChoice::bands:
      plan.basis = bands;
      plan.reason = "bands: asked for by the job (spectral = bands)";
      return plan;
    case SpectralChoice::automatic: break;
  }
  if (plan.inputs.empty()) {
    plan.reason = "rgb: no input spectrum, RGB carries the scene's colours";
    return plan;
  }
  choose(plan, bands);
  return plan;
}

void applyRgbProjections(Scene& scene, const SpectralPlan& plan) {
  const SpectralBasis rgb = SpectralBasis::rgb();
  for (Material& m : scene.materials) {
    if (const auto* in = findInput(plan, SpectrumAssignment::Target::material, m.name))
      m.reflectance = toRgb(clampedReflectance(rgb.project(in->spectrum, Quantity::reflectance)));
    if (const auto* in = findInput(plan, SpectrumAssignment::Target::light, m.name))
      m.luminance = emissionRgb(in->spectrum, luminance(m.luminance), in->assignment.key());
  }
  for (PunctualLight& l : scene.lights)
    if (const auto* in = findInput(plan, SpectrumAssignment::Target::light, l.name))
      l.intensity = emissionRgb(in->spectrum, luminance(l.intensity), in->assignment.key());
}

SpectralScene spectralScene(const Scene& scene, const SpectralPlan& plan) {
  SpectralScene out;
  out.basis = plan.basis;
  const SpectralBasis rgb = SpectralBasis::rgb();
  const SpectralBasis& basis = plan.basis;
  auto fromRgb = [&](const Rgb& c, Quantity q) { return convert(rgb, {c.r, c.g, c.b}, basis, q); };
  for (const Material& m : scene.materials) {
    const auto* refl = findInput(plan, SpectrumAssignment::Target::material, m.name);
    out.reflectance.push_back(clampedReflectance(refl ? basis.project(refl->spectrum, Quantity::reflectance)
                                                      : fromRgb(m.reflectance, Quantity::reflectance)));
    const auto* emit = findInput(plan, SpectrumAssignment::Target::light, m.name);
    const std::string what = emit ? emit->assignment.key() : "material " + m.name;
    out.emission.push_back(withLuminance(basis, emit ? basis.project(emit->spectrum, Quantity::emission)
                                                     : fromRgb(m.luminance, Quantity::emission),
                                         luminance(m.luminance), what));
  }
  for (const PunctualLight& l : scene.lights) {
    const auto* emit = findInput(plan, SpectrumAssignment::Target::light, l.name);
    const std::string what = emit ? emit->assignment.key() : "light " + l.name;
    out.lights.push_back(withLuminance(basis, emit ? basis.project(emit->spectrum, Quantity::emission)
                                                   : fromRgb(l.intensity, Quantity::emission),
                                       luminance(l.intensity), what));
  }
  return out;
}

}  // namespace rad::spectral
