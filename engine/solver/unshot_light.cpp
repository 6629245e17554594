#include "engine/solver/unshot_light.h"

#include "engine/mesh/hierarchy.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace rad {
namespace {

// The estimate's record beside the solver state's (solver_checkpoint.cpp uses id 1).
constexpr storage::RecordKey kUnshotLightKey{storage::RecordKind::meta, 2};

// U / (P0 − U) per channel; 0 where nothing was shot net (or nothing is left).
double channelScale(double unshot, double direct_unshot) {
  const double shot = direct_unshot - unshot;
  return unshot > 0.0 && shot > 0.0 ? unshot / shot : 0.0;
}

}  // namespace

void UnshotLightEstimate::recordDirectPass() {
  // Left out, only the light still unshot is reported (apply), which needs no record.
  if (!estimatesUnshotLight(mesh_.options.unshot_light)) return;
  mesh_.measureFluxes(direct_flux_, direct_unshot_);  // the size it has: no allocation
  recorded_ = true;
  changed_ = true;
}

void UnshotLightEstimate::apply(SolveStats& stats, bool add) {
  const size_t n = mesh_.solution.surfaces.size();
  // Per surface, the interreflected share of its irradiance flux, w_r / E_r (0 where it has none).
  std::vector<Rgb>& share = reached_;
  share.assign(n, Rgb(0.0));
  Rgb unshot(0.0), reached(0.0);
  for (uint32_t s = 0; s < n; ++s) {
    mesh_.pager.pin(s);
    const Frame& frame = mesh_.polygons[mesh_.solution.surfaces[s].polygon].frame;
    const SurfaceHierarchy& h = mesh_.solution.hierarchies[s];
    unshot += unshotFlux(h, frame);
    if (recorded_) {
      const Rgb e = fieldFlux(h, frame, Field::irradiance);
      const Rgb w = glm::max(e - direct_flux_[s], Rgb(0.0));
      for (int c = 0; c < 3; ++c) share[s][c] = e[c] > 0.0 ? std::min(w[c] / e[c], 1.0) : 0.0;
      reached += share[s] * e;
    }
    mesh_.pager.release();
  }
  stats.unshot_at_stop_lm = luminance(unshot);
  if (!estimatesUnshotLight(mesh_.options.unshot_light) || !recorded_ || !add) return;
  const Rgb scale{channelScale(unshot.r, direct_unshot_.r), channelScale(unshot.g, direct_unshot_.g),
                  channelScale(unshot.b, direct_unshot_.b)};
  if (!(std::isfinite(scale.r) && std::isfinite(scale.g) && std::isfinite(scale.b)))
    throw std::runtime_error("solver: the unshot light's estimate is not finite");
  for (uint32_t s = 0; s < n; ++s) {
    if (!(share[s].r > 0.0 || share[s].g > 0.0 || share[s].b > 0.0)) continue;
    mesh_.pager.pin(s);
    addIrradianceShare(mesh_.solution.hierarchies[s], scale * share[s], mesh_.solution.surfaces[s].reflectance);
    mesh_.markDirty(s);
    mesh_.pager.release();
  }
  stats.ambient_flux_lm = luminance(scale * reached);
  stats.ambient_scale = channelScale(luminance(unshot), luminance(direct_unshot_));
  stats.ambient_applied = true;
}

void UnshotLightEstimate::put(storage::ElementStore& store) {
  if (!changed_) return;
  std::vector<Rgb> record;
  record.reserve(direct_flux_.size() + 1);
  record.push_back(direct_unshot_);
  record.insert(record.end(), direct_flux_.begin(), direct_flux_.end());
  store.put(kUnshotLightKey, toBytes(record.data(), record.size() * sizeof(Rgb)));
  changed_ = false;
}

bool UnshotLightEstimate::get(const storage::ElementStore& store) {
  const auto bytes = store.get(kUnshotLightKey);
  if (!bytes) return false;
  const size_t n = mesh_.solution.surfaces.size();
  if (bytes->size() != (n + 1) * sizeof(Rgb))
    throw std::runtime_error("checkpoint: the unshot light's record does not fit the scene's " + std::to_string(n) +
                             " surfaces");
  std::vector<Rgb> record(n + 1);
  std::memcpy(record.data(), bytes->data(), bytes->size());
  direct_unshot_ = record[0];
  direct_flux_.assign(record.begin() + 1, record.end());
  recorded_ = true;
  changed_ = false;
  return true;
}

}  // namespace rad
