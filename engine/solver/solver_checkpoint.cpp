#include "engine/solver/solver_checkpoint.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rad {
namespace {

using Clock = std::chrono::steady_clock;

// The solver's record in the store's meta records (the bake's own records use other ids).
constexpr storage::RecordKey kSolverStateKey{storage::RecordKind::meta, 1};
constexpr int kCheckpointVersion = 1;

nlohmann::json convergenceToJson(const std::vector<ConvergencePoint>& series) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : series)
    out.push_back({c.t_s, c.residual, c.unshot_fraction, c.elements, c.rss_bytes, c.pass});
  return out;
}

std::vector<ConvergencePoint> convergenceFromJson(const nlohmann::json& j) {
  std::vector<ConvergencePoint> series;
  for (const auto& row : j)
    series.push_back({row.at(0).get<double>(), row.at(1).get<double>(), row.at(2).get<double>(),
                      row.at(3).get<size_t>(), row.at(4).get<size_t>(), row.at(5).get<int>()});
  return series;
}

}  // namespace

bool hasSolverCheckpoint(const storage::ElementStore& store) { return store.contains(kSolverStateKey); }

void SolverCheckpoint::save(const LoopState& loop, const SolveStats& stats, double elapsed_s, bool finished) {
  putDirtyHierarchies();
  // Channel-group solves (checkpoints off) share the store's links and hierarchies but keep
  // the luminance solve's state record.
  if (mesh_.options.checkpoint_interval_s > 0.0) {
    const nlohmann::json state = {
        {"version", kCheckpointVersion},
        {"surfaces", mesh_.solution.surfaces.size()},
        {"finished", finished},
        {"elapsed_s", elapsed_s},
        {"pass", loop.pass},
        {"mesh_before", loop.mesh_before},
        {"injected", loop.injected},
        {"refined_interactions", loop.refined_interactions},
        {"mesh_frozen", mesh_.mesh_frozen},
        {"direct_coarsening", mesh_.direct_coarsening},
        {"mesh_frozen_at_elements", mesh_.mesh_frozen_at_elements},
        {"stats", {{"shots", stats.shots},
                   {"passes", stats.passes},
                   {"injected_flux_lm", stats.injected_flux_lm},
                   {"direct_s", stats.direct_s},
                   {"direct_light_pairs", stats.direct_light_pairs},
                   {"shooting_s", stats.shooting_s},
                   {"converged", stats.converged},
                   {"stopped_by_time", stats.stopped_by_time},
                   {"max_form_factor_sum", stats.max_form_factor_sum},
                   {"max_raw_form_factor_sum", stats.max_raw_form_factor_sum},
                   {"max_closure_deficit", stats.max_closure_deficit},
                   {"closed_shots", stats.closed_shots},
                   {"enclosed_shots", stats.enclosed_shots},
                   {"enclosed_shot_lm", stats.enclosed_shot_lm},
                   {"enclosed_lost_lm", stats.enclosed_lost_lm},
                   {"max_form_factor_surface", stats.max_form_factor_surface},
                   {"max_power_created_lm", stats.max_power_created_lm},
                   {"unshot_at_stop_lm", stats.unshot_at_stop_lm},
                   {"ambient_flux_lm", stats.ambient_flux_lm},
                   {"ambient_scale", stats.ambient_scale},
                   {"ambient_applied", stats.ambient_applied},
                   {"tail_sweeps", stats.tail_sweeps},
                   {"tail_extrapolated", stats.tail_extrapolated},
                   {"tail_change", stats.tail_change},
                   {"top_level_links", stats.top_level_links},
                   {"refined_interactions", stats.refined_interactions},
                   {"convergence", convergenceToJson(stats.convergence)}}}};
    const std::string text = state.dump();
    mesh_.store.put(kSolverStateKey, toBytes(text.data(), text.size()));
  }
  mesh_.store.checkpoint();
  last_checkpoint_ = Clock::now();
}

std::optional<SolverCheckpoint::Resumed> SolverCheckpoint::load(LoopState& loop, LinkSet& links, SolveStats& stats) {
  const auto bytes = mesh_.store.get(kSolverStateKey);
  if (!bytes) return std::nullopt;
  const std::string text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  const nlohmann::json state = nlohmann::json::parse(text, nullptr, false);
  if (state.is_discarded() || state.value("version", 0) != kCheckpointVersion)
    throw std::runtime_error("checkpoint: the solver state record is unreadable or of another version");
  if (state.value("surfaces", size_t{0}) != mesh_.solution.surfaces.size())
    throw std::runtime_error("checkpoint: it has " + std::to_string(state.value("surfaces", size_t{0})) +
                             " surfaces, the scene " + std::to_string(mesh_.solution.surfaces.size()) +
                             ": not a checkpoint of this scene");
  try {
    mesh_.loadHierarchies();
    loop.pass = state.at("pass").get<int>();
    loop.mesh_before = state.at("mesh_before").get<size_t>();
    loop.injected = state.at("injected").get<double>();
    loop.refined_interactions = state.at("refined_interactions").get<size_t>();
    mesh_.mesh_frozen = state.value("mesh_frozen", false);
    mesh_.direct_coarsening = state.value("direct_coarsening", 1.0);
    mesh_.mesh_frozen_at_elements = state.value("mesh_frozen_at_elements", size_t{0});
    const auto& j = state.at("stats");
    stats.shots = j.at("shots").get<size_t>();
    stats.passes = j.at("passes").get<int>();
    stats.injected_flux_lm = j.at("injected_flux_lm").get<double>();
    stats.direct_s = j.at("direct_s").get<double>();
    stats.direct_light_pairs = j.at("direct_light_pairs").get<size_t>();
    stats.shooting_s = j.at("shooting_s").get<double>();
    stats.converged = j.at("converged").get<bool>();
    stats.stopped_by_time = j.at("stopped_by_time").get<bool>();
    stats.max_form_factor_sum = j.at("max_form_factor_sum").get<double>();
    stats.max_raw_form_factor_sum = j.at("max_raw_form_factor_sum").get<double>();
    stats.max_closure_deficit = j.value("max_closure_deficit", 0.0);
    stats.closed_shots = j.value("closed_shots", size_t{0});
    stats.enclosed_shots = j.value("enclosed_shots", size_t{0});
    stats.enclosed_shot_lm = j.value("enclosed_shot_lm", 0.0);
    stats.enclosed_lost_lm = j.value("enclosed_lost_lm", 0.0);
    stats.max_form_factor_surface = j.at("max_form_factor_surface").get<uint32_t>();
    stats.max_power_created_lm = j.at("max_power_created_lm").get<double>();
    stats.unshot_at_stop_lm = j.value("unshot_at_stop_lm", 0.0);
    stats.ambient_flux_lm = j.value("ambient_flux_lm", 0.0);
    stats.ambient_scale = j.value("ambient_scale", 0.0);
    stats.ambient_applied = j.value("ambient_applied", false);
    stats.tail_sweeps = j.value("tail_sweeps", size_t{0});
    stats.tail_extrapolated = j.value("tail_extrapolated", false);
    stats.tail_change = j.value("tail_change", 0.0);
    stats.top_level_links = j.at("top_level_links").get<size_t>();
    stats.refined_interactions = j.at("refined_interactions").get<size_t>();
    stats.convergence = convergenceFromJson(j.at("convergence"));
    std::fill(mesh_.dirty.begin(), mesh_.dirty.end(), 0);
    // The link lists found before the kill count as found (and are not searched again).
    for (uint32_t s = 0; s < mesh_.solution.surfaces.size(); ++s)
      if (mesh_.store.contains({storage::RecordKind::links, s})) links.of(s);
    return Resumed{state.at("elapsed_s").get<double>(), state.at("finished").get<bool>()};
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("checkpoint: the solver state record is damaged: ") + e.what());
  }
}

void SolverCheckpoint::storeHierarchies() {
  std::fill(mesh_.dirty.begin(), mesh_.dirty.end(), 1);
  putDirtyHierarchies();
  mesh_.store.checkpoint();
}

void SolverCheckpoint::putDirtyHierarchies() {
  for (uint32_t s = 0; s < mesh_.solution.hierarchies.size(); ++s) {
    // A paged-out hierarchy was put when it was evicted.
    if (!mesh_.dirty[s] || !mesh_.pager.resident(s)) continue;
    putHierarchy(mesh_.store, {storage::RecordKind::hierarchy, s}, mesh_.solution.hierarchies[s]);
    mesh_.dirty[s] = 0;
  }
}

}  // namespace rad
