#include "jobs/grid_spec.h"

#include "engine/lighting/user_grid_json.h"

#include <set>

namespace rad::jobs {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& key, const std::string& what) { throw SpecKeyError(key, what); }

void readGrids(const json& value, LightingOptions& options) {
  if (!value.is_array()) fail("grids", "expected an array of grid objects, got " + std::string(value.type_name()));
  std::set<std::string> names;
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string key = "grids[" + std::to_string(i) + "]";
    UserGrid g = readUserGrid(value[i], key);
    if (!names.insert(g.name).second) fail(key + ".name", "'" + g.name + "' names another grid too");
    options.grids.push_back(std::move(g));
  }
}

void readAutomaticGrids(const json& value, LightingOptions& options) {
  if (value.is_boolean()) {
    options.automatic_grids = value.get<bool>();
    return;
  }
  if (!value.is_object()) fail("automatic_grids", "expected true, false or {\"height_m\": H, \"wall_band_m\": B}, got " + value.dump());
  options.automatic_grids = true;
  for (const auto& [k, x] : value.items()) {
    if (k == "height_m") options.work_plane_height_m = lightingNumber(x, "automatic_grids.height_m", 0.0, 10.0);
    else if (k == "wall_band_m") options.wall_band_m = lightingNumber(x, "automatic_grids.wall_band_m", 0.0, 5.0);
    else fail("automatic_grids." + k, "unknown key (valid: height_m, wall_band_m)");
  }
}

}  // namespace

bool isLightingKey(std::string_view key) {
  return key == "maintenance_factor" || key == "automatic_grids" || key == "grids";
}

void readLightingKey(std::string_view key, const json& value, LightingOptions& options) {
  if (key == "maintenance_factor") options.maintenance_factor = positiveLightingNumber(value, "maintenance_factor", 1.0);
  else if (key == "automatic_grids") readAutomaticGrids(value, options);
  else readGrids(value, options);
}

}  // namespace rad::jobs
