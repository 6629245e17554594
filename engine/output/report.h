#pragma once
// report.json: the scene, the plan with what the solve did, the options, the convergence series,
// the result, the lightmaps, memory, timings and warnings; and the summary a bake returns.
#include "engine/core/phase_clock.h"
#include "engine/options.h"
#include "engine/output/atlas.h"
#include "engine/output/bake_summary.h"
#include "engine/output/exr_pages.h"
#include "engine/output/gltf_export.h"
#include "engine/output/preview.h"
#include "engine/plan/plan.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/solver/solver.h"
#include "engine/spectral/channel_solve.h"
#include "engine/visibility/visibility.h"
#include "storage/element_store.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rad {

// A finished bake as the report reads it; every reference outlives the report's building.
struct BakeRun {
  const std::filesystem::path& scene_path;
  const Scene& scene;
  const std::vector<Polygon>& polygons;
  const Visibility& visibility;
  const Plan& plan;
  const BakeOptions& options;
  const Solver& solver;
  const SolveStats& stats;
  const spectral::ChannelSolveStats* channels;  // when the channel groups were solved
  bool resumed;                                 // the solve continued a checkpoint
  const Atlas& atlas;
  const std::vector<LightmapPageFiles>& pages;
  const GlbExportStats& glb;
  const storage::ElementStore& store;
  const PhaseClock& clock;
  const PreviewView& preview;
};

// The solve's warnings: stopped by the time limit, and what a memory budget cost the mesh.
void addSolveWarnings(std::vector<std::string>& warnings, const SolveStats& stats, const BakeOptions& options,
                      const std::optional<MemoryPlan>& memory);

// Fills the summary's counts, wall time since `t0` and peak resident memory (its residual
// estimate and warnings are the bake's).
void summarize(const BakeRun& run, std::chrono::steady_clock::time_point t0, BakeSummary& summary);

nlohmann::json reportJson(const BakeRun& run, const BakeSummary& summary);

// Writes `j` indented by two, with a final newline; throws std::runtime_error when it cannot.
void writeJson(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace rad
