#include "engine/spectral/channel_solve.h"

#include "engine/mesh/hierarchy.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

namespace rad::spectral {
namespace {

constexpr size_t kSlots = 3;
// luminance()'s weights: how much each of the solver's three slots counts when it ranks
// shooters, refines and stops.
constexpr double kSlotWeight[kSlots] = {0.2126, 0.7152, 0.0722};

// How much light each channel carries, relative to the sources' luminous values.
std::vector<double> channelContent(const SpectralScene& sp) {
  std::vector<double> content(sp.basis.channels(), 0.0);
  auto add = [&](const Coefficients& c) {
    const double y = sp.basis.toXyz(c).y;
    if (!(y > 0.0)) return;
    for (size_t k = 0; k < c.size(); ++k) content[k] += std::max(0.0, c[k]) / y;
  };
  for (const auto& c : sp.emission) add(c);
  for (const auto& c : sp.lights) add(c);
  return content;
}

// The factor each channel's emission is multiplied by inside the solver. Dividing by the
// slot's weight and the channel's content gives the three channels of a group an equal say in
// the solver's luminance-driven decisions, so each converges to the residual on its own
// terms; the answer is divided by it again (every channel is linear in its emission).
std::vector<double> channelScale(const SpectralScene& sp) {
  const std::vector<double> content = channelContent(sp);
  std::vector<double> scale(content.size(), 0.0);
  for (size_t k = 0; k < content.size(); ++k)
    if (content[k] > 0.0) scale[k] = 1.0 / (kSlotWeight[k % kSlots] * content[k]);
  return scale;
}

Rgb slots(const Coefficients& c, size_t first, const std::vector<double>* scale) {
  Rgb v(0.0);
  for (size_t j = 0; j < kSlots && first + j < c.size(); ++j)
    v[static_cast<int>(j)] = c[first + j] * (scale ? (*scale)[first + j] : 1.0);
  return v;
}

// The scene with channels first..first+2 in the place of red, green and blue.
Scene groupScene(const Scene& scene, const SpectralScene& sp, size_t first, const std::vector<double>& scale) {
  Scene g = scene;
  for (size_t i = 0; i < g.materials.size(); ++i) {
    g.materials[i].reflectance = slots(sp.reflectance[i], first, nullptr);
    g.materials[i].luminance = slots(sp.emission[i], first, &scale);
  }
  for (size_t i = 0; i < g.lights.size(); ++i) g.lights[i].intensity = slots(sp.lights[i], first, &scale);
  return g;
}

bool groupHasLight(const std::vector<double>& scale, size_t first) {
  for (size_t k = first; k < first + kSlots && k < scale.size(); ++k)
    if (scale[k] > 0.0) return true;
  return false;
}

std::vector<SurfaceHierarchy> zeroedCopy(const Solution& solution) {
  std::vector<SurfaceHierarchy> out;
  for (uint32_t s = 0; s < solution.surfaces.size(); ++s) {
    SurfaceHierarchy copy = *solution.hierarchy(s);
    for (Element& e : copy.elements) e.irradiance = e.radiosity = e.unshot = e.gathered = Rgb(0.0);
    std::fill(copy.higher.begin(), copy.higher.end(), Rgb(0.0));
    out.push_back(std::move(copy));
  }
  return out;
}

// Adds one group's answer, back in real units and turned into Rec.709, to the sum.
// Every coefficient is linear in the emission, so the higher M2/M3 coefficients add up like
// the means.
void accumulate(std::vector<SurfaceHierarchy>& sum, const Solution& group, const SpectralBasis& basis,
                size_t first, const std::vector<double>& scale) {
  for (size_t s = 0; s < sum.size(); ++s) {
    const auto held = group.hierarchy(uint32_t(s));
    const SurfaceHierarchy& h = *held;
    const auto& elements = h.elements;
    if (elements.size() != sum[s].elements.size() || h.higher.size() != sum[s].higher.size())
      throw std::logic_error("spectral solve: the mesh changed between channel groups (surface " + std::to_string(s) + ")");
    for (size_t j = 0; j < kSlots && first + j < scale.size(); ++j) {
      const size_t k = first + j;
      if (scale[k] <= 0.0) continue;
      const Rgb unit = basis.channelRec709(k) / scale[k];
      const int slot = static_cast<int>(j);
      for (size_t i = 0; i < elements.size(); ++i) {
        Element& out = sum[s].elements[i];
        out.irradiance += elements[i].irradiance[slot] * unit;
        out.radiosity += elements[i].radiosity[slot] * unit;
        out.unshot += elements[i].unshot[slot] * unit;
      }
      for (size_t i = 0; i < h.higher.size(); ++i) sum[s].higher[i] += h.higher[i][slot] * unit;
    }
  }
}

void storeHierarchies(storage::ElementStore& store, const Solution& solution) {
  for (uint32_t s = 0; s < solution.hierarchies.size(); ++s)
    putHierarchy(store, {storage::RecordKind::hierarchy, s}, solution.hierarchies[s]);
  store.checkpoint();
}

}  // namespace

ChannelSolveStats solveChannels(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                                storage::ElementStore& store, const BakeOptions& options,
                                const SpectralScene& spectral, Solution& solution, double elapsed_s,
                                const std::function<void(const ConvergencePoint&, size_t)>& progress) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::vector<double> scale = channelScale(spectral);
  std::vector<SurfaceHierarchy> sum = zeroedCopy(solution);
  ChannelSolveStats stats;
  stats.total.converged = true;
  // Resumed with its own state, a group added the stored answer up once per group (a finished
  // bake resumed to a fifth of its light): frozenMeshOptions keeps none.
  BakeOptions group_options = frozenMeshOptions(options);
  for (size_t first = 0; first < spectral.basis.channels(); first += kSlots) {
    if (!groupHasLight(scale, first)) {
      ++stats.groups_skipped;
      continue;
    }
    const double offset = elapsed_s + std::chrono::duration<double>(Clock::now() - t0).count();
    // A bake over its time limit still solves the direct light of every channel.
    group_options.time_limit_s = std::max(1e-9, options.time_limit_s - offset);
    const Scene group_scene = groupScene(scene, spectral, first, scale);
    ShootingSolver solver(group_scene, polygons, vis, store, group_options);
    solver.loadHierarchies();
    const SolveStats group = solver.solve([&](const ConvergencePoint& c, size_t shots) {
      if (!progress) return;
      ConvergencePoint shifted = c;
      shifted.t_s += offset;
      progress(shifted, shots);
    });
    accumulate(sum, solver.solution(), spectral.basis, first, scale);
    accumulateStats(stats.total, group, offset, stats.total.passes);
    ++stats.group_solves;
  }
  for (size_t s = 0; s < sum.size(); ++s) solution.hierarchies[s] = std::move(sum[s]);
  solution.paged_out.reset();  // every hierarchy is the sum in memory
  storeHierarchies(store, solution);
  return stats;
}

}  // namespace rad::spectral
