#pragma once
// The lighting results of a bake: its calculation grids laid out (engine/lighting/grid_layout.h),
// their illuminance from the solution, EN 12464-1's statistics, the daylight factor, the rooms'
// wall and ceiling figures and the luminaire schedule; report.json's "lighting" object, and each
// grid's CSV under DIR/grids/ (docs/outputs.md describes both).
#include "engine/lighting/lighting_options.h"
#include "engine/mesh/solution.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/visibility/visibility.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <utility>
#include <vector>

namespace rad {

// Computes everything and writes DIR/grids/*.csv; returns the "lighting" object.
nlohmann::json lightingResults(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                               const Solution& solution, const LightingOptions& options,
                               const std::filesystem::path& out_dir);

// The same grids and rooms lit by one light group's scene and solution (maintained Ē, Emin, U0 per
// grid and its points' maintained lux; the rooms' wall and ceiling means; the daylight factor
// where the group is the sky alone),
// for report.json's "light_groups": no file written.
nlohmann::json groupLightingResults(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                                    const Solution& solution, const LightingOptions& options);

// A light scene's grid statistics from its groups' groupLightingResults (each grid's maintained
// "lux", null outside) and weights: light adds up, so each point is the weighted sum.
nlohmann::json lightSceneLighting(const std::vector<std::pair<const nlohmann::json*, double>>& weighted);

}  // namespace rad
