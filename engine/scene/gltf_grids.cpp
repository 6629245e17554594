#include "engine/scene/gltf_grids.h"

#include "engine/lighting/user_grid_json.h"

#include <nlohmann/json.hpp>

namespace rad::gltf {
namespace {

using nlohmann::json;

// The import's JSON nesting is bounded before parsing (jobs/json_guard.h); this bound only keeps
// the conversion's recursion finite for a file that reaches the import by another path.
constexpr int kMaxDepth = 16;

// tinygltf's parsed value as nlohmann's, for the shared grid reader; nullopt past kMaxDepth.
std::optional<json> toJson(const tinygltf::Value& v, int depth) {
  if (depth > kMaxDepth) return std::nullopt;
  if (v.IsBool()) return json(v.Get<bool>());
  if (v.IsNumber()) return json(v.GetNumberAsDouble());
  if (v.IsString()) return json(v.Get<std::string>());
  if (v.IsArray()) {
    json out = json::array();
    for (size_t i = 0; i < v.ArrayLen(); ++i) {
      auto e = toJson(v.Get(static_cast<int>(i)), depth + 1);
      if (!e) return std::nullopt;
      out.push_back(std::move(*e));
    }
    return out;
  }
  if (v.IsObject()) {
    json out = json::object();
    for (const std::string& key : v.Keys()) {
      auto e = toJson(v.Get(key), depth + 1);
      if (!e) return std::nullopt;
      out[key] = std::move(*e);
    }
    return out;
  }
  return json(nullptr);
}

json point(const Vec3& p) { return json::array({p.x, p.y, p.z}); }

}  // namespace

void Grids::importNodeGrid(const tinygltf::Node& node, const Mat4& world, const std::string& element,
                           const std::optional<std::string>& room) {
  if (!node.extras.IsObject() || !node.extras.Has("radiosity")) return;
  const tinygltf::Value& params = node.extras.Get("radiosity");
  if (!params.IsObject() || !params.Has("grid")) return;
  const std::string where = element + (node.name.empty() ? "" : " '" + node.name + "'") + ".extras.radiosity.grid";
  std::optional<json> grid = toJson(params.Get("grid"), 0);
  if (!grid) fail(where, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
  if (!grid->is_object()) fail(where, "expected an object {\"name\", \"kind\", \"spacing_m\", \"task_area\", \"surrounding_m\", \"room\"}");
  for (const char* placed : {"origin", "u", "v"})
    if (grid->contains(placed))
      fail(where + "." + placed, "set by the node's transform (its local unit square), not given");
  if (!grid->contains("name")) {
    if (node.name.empty()) fail(where + ".name", "missing (and the node has no name to give it)");
    (*grid)["name"] = node.name;
  }
  if (!grid->contains("room") && room) (*grid)["room"] = *room;
  const bool vertical = grid->value("kind", json("horizontal")) == "vertical";
  const auto at = [&](double x, double y, double z) { return Vec3(world * glm::dvec4(x, y, z, 1.0)); };
  const Vec3 origin = at(0, 0, 0);
  (*grid)["origin"] = point(origin);
  (*grid)["u"] = point(at(1, 0, 0) - origin);
  (*grid)["v"] = point(vertical ? at(0, 1, 0) - origin : at(0, 0, 1) - origin);
  try {
    UserGrid g = readUserGrid(*grid, "grid");
    g.source = "gltf";
    for (const UserGrid& other : scene_.grids)
      if (other.name == g.name) fail(where + ".name", "'" + g.name + "' names another node's grid too");
    scene_.grids.push_back(std::move(g));
  } catch (const LightingKeyError& e) {
    // The key path starts with "grid": the element's own.
    fail(element + (node.name.empty() ? "" : " '" + node.name + "'") + ".extras.radiosity." + e.key, e.what());
  }
}

}  // namespace rad::gltf
