#include "engine/lighting/lighting_report.h"

#include "engine/lighting/daylight_factor.h"
#include "engine/lighting/grid_csv.h"
#include "engine/lighting/grid_illuminance.h"
#include "engine/lighting/grid_layout.h"
#include "engine/lighting/grid_spacing.h"
#include "engine/lighting/grid_stats.h"
#include "engine/lighting/luminaire_schedule.h"
#include "engine/lighting/room_surfaces.h"
#include "engine/lighting/rooms.h"
#include "engine/output/points_series.h"

#include <numeric>
#include <set>
#include <sstream>

namespace rad {
namespace {

using nlohmann::json;

json vec(const Vec3& x) { return json::array({x.x, x.y, x.z}); }

const char* kindName(GridKind k) {
  switch (k) {
    case GridKind::horizontal: return "horizontal";
    case GridKind::vertical: return "vertical";
    case GridKind::cylindrical: return "cylindrical";
  }
  return "horizontal";
}

json optionalNumber(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }
json optionalName(const std::string& s) { return s.empty() ? json(nullptr) : json(s); }

// The values of the points computed; null where a point is left out.
json pointValues(const CalcGrid& g, const std::vector<double>& values) {
  json out = json::array();
  for (size_t k = 0; k < g.size(); ++k) out.push_back(g.inside[k] ? json(values[k]) : json(nullptr));
  return out;
}

json statsJson(const GridStats& s) {
  return {{"E_mean", s.mean}, {"E_min", s.min}, {"E_max", s.max}, {"U0", s.u0}, {"Emin_Emax", s.min_over_max},
          {"points", s.points}};
}

// The grids to compute, and the task areas' pairs of names.
struct Layout {
  std::vector<CalcGrid> grids;
  json task_areas = json::array();
  std::vector<std::string> notes;
};

// `placed`: the grids the glTF nodes place (scene.grids), after the spec's.
Layout layOut(const std::vector<Room>& rooms, const LightingOptions& options, const std::vector<UserGrid>& placed) {
  Layout l;
  if (options.automatic_grids)
    for (const Room& room : rooms) {
      if (auto g = workPlaneGrid(room, options.work_plane_height_m, options.wall_band_m))
        l.grids.push_back(std::move(*g));
      else
        l.notes.push_back(room.name + ": no work plane, nothing of its floor lies " +
                          std::to_string(options.wall_band_m) + " m from its walls");
    }
  std::vector<UserGrid> users = options.grids;
  users.insert(users.end(), placed.begin(), placed.end());
  for (const UserGrid& spec : users) {
    l.grids.push_back(userGrid(spec, rooms));
    if (!spec.task_area) continue;
    l.grids.push_back(surroundingGrid(l.grids.back(), spec));
    l.task_areas.push_back({{"name", spec.name}, {"grid", spec.name}, {"surrounding_grid", l.grids.back().name}});
  }
  // The spec's names are unique (jobs/grid_spec.cpp), and the nodes' (gltf_grids.cpp); one that
  // meets a room's work plane or the other's is numbered.
  std::set<std::string> names;
  for (CalcGrid& g : l.grids) {
    const std::string base = g.name;
    for (int k = 2; !names.insert(g.name).second; ++k) g.name = base + " (" + std::to_string(k) + ")";
  }
  return l;
}

// grids/<name>.csv, made unique where two names give one file name.
std::string csvName(const CalcGrid& g, std::set<std::string>& taken) {
  const std::string base = safeGridFileName(g.name);
  std::string name = base;
  for (int k = 2; !taken.insert(name).second; ++k) name = base + "_" + std::to_string(k);
  return "grids/" + name + ".csv";
}

json gridJson(const CalcGrid& g, const std::vector<double>& lux, const GridStats& stats, const std::string& csv) {
  return {{"name", g.name}, {"room", g.room ? json(*g.room) : json(nullptr)}, {"kind", kindName(g.kind)},
          {"source", g.source}, {"task_area", g.task_area}, {"height_m", g.height_m}, {"origin", vec(g.origin)},
          {"u", vec(g.u)}, {"v", vec(g.v)}, {"normal", vec(g.normal)}, {"spacing_m", {g.pu, g.pv}}, {"nu", g.nu},
          {"nv", g.nv}, {"lux", pointValues(g, lux)}, {"csv", csv}, {"stats", statsJson(stats)}};
}

double meanLux(const std::vector<double>& lux) {
  return lux.empty() ? 0.0 : std::accumulate(lux.begin(), lux.end(), 0.0) / static_cast<double>(lux.size());
}

json roomJson(const Room& room, const std::vector<CalcGrid>& grids, const Scene& scene,
              const std::vector<Polygon>& polygons, const Visibility& vis, const Solution& solution, double mf) {
  const std::vector<IlluminancePoint> walls = wallPoints(room), ceiling = ceilingPoints(room);
  json names = json::array();
  for (const CalcGrid& g : grids)
    if (g.room == room.name) names.push_back(g.name);
  return {{"name", room.name}, {"source", room.named ? "gltf" : "automatic"}, {"floor_y_m", room.floor_y},
          {"floor_area_m2", room.floor_area_m2},
          {"wall_mean_lux", mf * meanLux(illuminanceAt(scene, polygons, vis, solution, walls))},
          {"ceiling_mean_lux", mf * meanLux(illuminanceAt(scene, polygons, vis, solution, ceiling))},
          {"wall_points", walls.size()}, {"ceiling_points", ceiling.size()}, {"grids", names}};
}

json luminairesJson(const Scene& scene) {
  json out = json::array();
  for (const LuminaireEntry& e : luminaireSchedule(scene))
    out.push_back({{"kind", e.kind}, {"file", optionalName(e.file)}, {"luminaire", e.luminaire}, {"lamp_lumens", optionalNumber(e.lamp_lumens)},
                   {"luminaire_lumens", optionalNumber(e.luminaire_lumens)}, {"count", e.count},
                   {"group", optionalName(e.group)}});
  return out;
}

std::string methodText(const LightingOptions& o) {
  std::ostringstream s;
  s << "Rooms: floors are upward-facing horizontal surfaces with no other less than 2 m below them and a "
       "ceiling at least 2 m above; walls are vertical polygons reaching from at most 2.2 m to at least 2 m "
       "above the floor; a room is a region of floor (on a 0.1 m raster) connected without crossing a wall, "
       "of 1 m2 or more, or the floors a glTF node's extras.radiosity.room names. Work planes "
    << o.work_plane_height_m << " m above each room's floor, a " << o.wall_band_m
    << " m band along the walls left out; points at the centres of cells no larger than EN 12464-1's "
       "p = 0.2 x 5^log10(d) (d the calculation area's longer side, p at most 10 m), cell aspect 0.5 to 2. "
       "Illuminance from the solution's point query (the `illuminance` command's); cylindrical illuminance is "
       "the mean of the vertical illuminance over "
    << kCylinderDirections << " horizontal directions. Maintained values = computed x MF " << o.maintenance_factor
    << "; U0 = Emin / Emean over each grid's points.";
  return s.str();
}

// A grid's maintained lux, their statistics and, where the sky is the only light, the daylight
// factor (of the computed lux: the maintenance factor is not the sky's).
struct GridResult {
  std::vector<double> lux, df;
  GridStats stats;
};

GridResult computeGrid(const CalcGrid& g, const Scene& scene, const std::vector<Polygon>& polygons,
                       const Visibility& vis, const Solution& solution, double mf, bool daylight) {
  GridResult r;
  const std::vector<double> raw = gridIlluminance(g, scene, polygons, vis, solution);
  r.lux.resize(raw.size());
  std::transform(raw.begin(), raw.end(), r.lux.begin(), [&](double e) { return mf * e; });
  r.stats = gridStats(r.lux, g.inside);
  if (daylight) r.df = daylightFactorPercent(raw, *scene.sky);
  return r;
}

json daylightJson(const CalcGrid& g, const GridResult& r, bool with_values) {
  const GridStats d = gridStats(r.df, g.inside);
  json out = {{"mean_percent", d.mean}, {"min_percent", d.min}};
  if (with_values) out["values_percent"] = pointValues(g, r.df);
  return out;
}

}  // namespace

json lightingResults(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                     const Solution& solution, const LightingOptions& options, const std::filesystem::path& out_dir) {
  const std::vector<Room> rooms = findRooms(scene, polygons);
  Layout layout = layOut(rooms, options, scene.grids);
  const double mf = options.maintenance_factor;
  const bool daylight = skyIsOnlyLight(scene);
  if (scene.sky && !daylight)
    layout.notes.push_back("no daylight factor: the scene has lights besides the sky, whose share the solution does not separate");
  if (!layout.grids.empty()) std::filesystem::create_directories(out_dir / "grids");
  std::set<std::string> files;
  json grids = json::array();
  for (const CalcGrid& g : layout.grids) {
    const GridResult r = computeGrid(g, scene, polygons, vis, solution, mf, daylight);
    const std::string csv = csvName(g, files);
    writeGridCsv(out_dir / csv, g, r.lux, r.df);
    json entry = gridJson(g, r.lux, r.stats, csv);
    if (daylight) entry["daylight_factor"] = daylightJson(g, r, true);
    grids.push_back(std::move(entry));
  }
  json room_list = json::array();
  for (const Room& room : rooms) room_list.push_back(roomJson(room, layout.grids, scene, polygons, vis, solution, mf));
  return {{"maintenance_factor", mf}, {"grids", grids}, {"task_areas", layout.task_areas}, {"rooms", room_list},
          {"luminaires", luminairesJson(scene)},
          {"daylight", daylight ? json({{"sky", "cie_overcast"}, {"outside_horizontal_lux", scene.sky->horizontalIlluminance()}})
                                : json(nullptr)},
          {"method", methodText(options)}, {"notes", layout.notes}};
}

json groupLightingResults(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                          const Solution& solution, const LightingOptions& options) {
  const std::vector<Room> rooms = findRooms(scene, polygons);
  const Layout layout = layOut(rooms, options, scene.grids);
  const double mf = options.maintenance_factor;
  const bool daylight = skyIsOnlyLight(scene);
  json grids = json::array();
  for (const CalcGrid& g : layout.grids) {
    const GridResult r = computeGrid(g, scene, polygons, vis, solution, mf, daylight);
    json entry = {{"name", g.name}, {"lux", pointValues(g, r.lux)}, {"stats", statsJson(r.stats)}};
    if (daylight) entry["daylight_factor"] = daylightJson(g, r, false);
    grids.push_back(std::move(entry));
  }
  json room_list = json::array();
  for (const Room& room : rooms) {
    const json r = roomJson(room, layout.grids, scene, polygons, vis, solution, mf);
    room_list.push_back({{"name", r["name"]}, {"wall_mean_lux", r["wall_mean_lux"]}, {"ceiling_mean_lux", r["ceiling_mean_lux"]}});
  }
  return {{"grids", grids}, {"rooms", room_list}, {"daylight", daylight}};
}

json lightSceneLighting(const std::vector<std::pair<const json*, double>>& weighted) {
  json grids = json::array();
  if (weighted.empty()) return {{"grids", grids}};
  const json& first = weighted.front().first->at("grids");
  for (size_t j = 0; j < first.size(); ++j) {
    const size_t n = first[j].at("lux").size();
    std::vector<double> lux(n, 0.0);
    std::vector<char> inside(n, 1);
    for (const auto& [lighting, w] : weighted) {
      const json& values = lighting->at("grids").at(j).at("lux");
      for (size_t k = 0; k < n; ++k)
        if (values.at(k).is_number()) lux[k] += w * values[k].get<double>();
        else inside[k] = 0;
    }
    grids.push_back({{"name", first[j].at("name")}, {"stats", statsJson(gridStats(lux, inside))}});
  }
  return {{"grids", grids}};
}

}  // namespace rad
