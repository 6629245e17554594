#include "engine/output/bake_record.h"

#include "engine/core/types.h"
#include "engine/mesh/basis.h"
#include "engine/output/report.h"

#include <fstream>
#include <string>

namespace rad {

using nlohmann::json;

void writeBakeRecord(const std::filesystem::path& out_dir, const std::filesystem::path& scene_path,
                     const BakeOptions& options, size_t polygons, size_t surfaces, const VisibilityReport& visibility) {
  // Confined, relative to the bake folder: the job server serves bake.json.
  const auto recorded = [&](const std::filesystem::path& file) {
    const std::filesystem::path whole = std::filesystem::absolute(file);
    return (options.confined_paths ? std::filesystem::relative(whole, std::filesystem::absolute(out_dir)) : whole).string();
  };
  json light_files = json::array();
  for (const auto& f : options.light_files) light_files.push_back({{"node", f.node}, {"file", recorded(f.file)}});
  json groups = json::object();
  for (const auto& g : options.light_groups.groups) groups[g.name] = g.members;
  writeJson(out_dir / "bake.json", {{"source", recorded(scene_path)},
                                    {"light_files", light_files},
                                    {"light_groups", options.light_groups.from_extras ? json("extras") : groups},
                                    {"sky_horizontal_illuminance_lux", options.sky_horizontal_illuminance_lux},
                                    {"input_geometry", options.input_geometry == InputGeometry::polygons ? "polygons" : "triangles"},
                                    {"polygons", polygons},
                                    {"surfaces", surfaces},
                                    {"receiver_quadrature", options.receiver_quadrature},
                                    {"visibility", visibility.component},
                                    {"voxel_size_m", visibility.voxel_size_m},
                                    {"basis", basisName(options.basis)}});
}

BakeRecord::BakeRecord(const std::filesystem::path& bake_dir) : file_(bake_dir / "bake.json") {
  std::ifstream in(file_);
  if (!in) throw InputError(file_.string() + ": not a bake directory (bake.json missing)");
  try {
    in >> meta_;
  } catch (const json::exception& e) {
    throw InputError(file_.string() + ": " + e.what());
  }
}

std::filesystem::path BakeRecord::source() const { return inBakeFolder(meta_.value("source", std::string())); }

std::filesystem::path BakeRecord::inBakeFolder(const std::filesystem::path& recorded) const {
  return recorded.is_relative() && !recorded.empty() ? file_.parent_path() / recorded : recorded;
}

BakeOptions BakeRecord::lighting() const {
  BakeOptions lighting;
  try {
    for (const auto& f : meta_.value("light_files", json::array()))
      lighting.light_files.push_back({f.at("node").get<std::string>(), inBakeFolder(f.at("file").get<std::string>())});
    lighting.sky_horizontal_illuminance_lux = meta_.value("sky_horizontal_illuminance_lux", 0.0);
    // Bakes before light groups were recorded had none.
    const json groups = meta_.value("light_groups", json::object());
    if (groups.is_string()) lighting.light_groups.from_extras = groups.get<std::string>() == "extras";
    else
      for (const auto& [name, members] : groups.items())
        lighting.light_groups.groups.push_back({name, members.get<std::vector<std::string>>()});
    if (meta_.value("input_geometry", std::string("polygons")) == "triangles")
      lighting.input_geometry = InputGeometry::triangles;
    // The points are read with the visibility the bake used (bakes before it was recorded: embree).
    const std::string visibility = meta_.value("visibility", std::string("embree"));
    if (visibility == "voxel") lighting.visibility = VisibilityKind::voxel;
    else if (visibility == "hybrid") lighting.visibility = VisibilityKind::hybrid;
    else if (visibility != "embree") throw InputError(file_.string() + ": visibility: unknown component '" + visibility + "'");
    lighting.voxel_size = meta_.value("voxel_size_m", 0.0);
  } catch (const json::exception& e) {
    throw InputError(file_.string() + ": light_files: " + e.what());
  }
  return lighting;
}

size_t BakeRecord::polygons() const { return meta_.value("polygons", size_t{0}); }

BakeOptions BakeRecord::solutionOptions() const {
  BakeOptions options;
  options.receiver_quadrature = meta_.value("receiver_quadrature", options.receiver_quadrature);
  // The store's records are in the bake's basis; a bake from before the bases is Haar.
  const std::string basis = meta_.value("basis", std::string("haar"));
  const auto kind = basisFromName(basis);
  if (!kind) throw InputError(file_.string() + ": basis: unknown basis '" + basis + "'");
  options.basis = *kind;
  return options;
}

}  // namespace rad
