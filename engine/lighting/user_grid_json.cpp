#include "engine/lighting/user_grid_json.h"

#include "engine/lighting/grid_spacing.h"

#include <cmath>
#include <set>
#include <sstream>

namespace rad {
namespace {

using nlohmann::json;

// A grid wider than this is an error in the units, not a building.
constexpr double kMaxSide_m = 10'000.0;
// Sides within this (relative) of perpendicular, or of horizontal, count as such.
constexpr double kSquareness = 1e-6;

[[noreturn]] void fail(const std::string& key, const std::string& what) { throw LightingKeyError(key, what); }

std::string shortNumber(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

double positiveNumberIn(const json& v, const std::string& key, double at_most) {
  if (!v.is_number()) fail(key, "expected a number, got " + std::string(v.type_name()));
  const double x = v.get<double>();
  if (!std::isfinite(x) || x <= 0.0 || x > at_most)
    fail(key, "must be positive and at most " + shortNumber(at_most) + ", got " + v.dump());
  return x;
}

double numberIn(const json& v, const std::string& key, double lo, double hi) {
  if (!v.is_number()) fail(key, "expected a number, got " + std::string(v.type_name()));
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    fail(key, "must lie in [" + shortNumber(lo) + ", " + shortNumber(hi) + "], got " + v.dump());
  return x;
}

Vec3 vec3(const json& v, const std::string& key) {
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    fail(key, "expected [x, y, z] (three numbers, metres), got " + v.dump());
  const Vec3 x(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!isFinite(x) || glm::length(x) > 1e7) fail(key, "must be finite and within 10,000 km, got " + v.dump());
  return x;
}

GridKind kindNamed(const json& v, const std::string& key) {
  if (v == "horizontal") return GridKind::horizontal;
  if (v == "vertical") return GridKind::vertical;
  if (v == "cylindrical") return GridKind::cylindrical;
  fail(key, "must be \"horizontal\", \"vertical\" or \"cylindrical\", got " + v.dump());
}

void readSpacing(const json& v, const std::string& key, UserGrid& g) {
  if (v.is_array()) {
    if (v.size() != 2) fail(key, "expected a number or [along u, along v], got " + v.dump());
    g.spacing_u = positiveNumberIn(v[0], key + "[0]", kMaxSide_m);
    g.spacing_v = positiveNumberIn(v[1], key + "[1]", kMaxSide_m);
  } else {
    g.spacing_u = g.spacing_v = positiveNumberIn(v, key, kMaxSide_m);
  }
}

// The rectangle's sides: perpendicular, of a sane length, lying as the kind needs.
void checkSides(const UserGrid& g, const std::string& key) {
  const double lu = glm::length(g.u), lv = glm::length(g.v);
  if (lu <= 0.0 || lu > kMaxSide_m) fail(key + ".u", "its length must be positive and at most 10000 m");
  if (lv <= 0.0 || lv > kMaxSide_m) fail(key + ".v", "its length must be positive and at most 10000 m");
  if (std::abs(glm::dot(g.u, g.v)) > kSquareness * lu * lv) fail(key + ".v", "must be perpendicular to u (a rectangle)");
  if (g.kind == GridKind::vertical) {
    if (std::abs(glm::normalize(glm::cross(g.u, g.v)).y) > kSquareness)
      fail(key + ".u", "a vertical grid's sides must span a vertical plane (u x v horizontal; up is +Y)");
  } else if (std::abs(g.u.y) > kSquareness * lu || std::abs(g.v.y) > kSquareness * lv) {
    fail(key + ".u", std::string("a ") + (g.kind == GridKind::cylindrical ? "cylindrical" : "horizontal") +
                         " grid's sides must be horizontal (their y 0; up is +Y)");
  }
  const GridCells cells = gridCells(lu, lv, g.spacing_u, g.spacing_v);
  if (static_cast<double>(cells.nu) * cells.nv > static_cast<double>(kMaxGridPoints))
    fail(key + ".spacing_m", "gives " + std::to_string(cells.nu) + " x " + std::to_string(cells.nv) +
                                 " points, more than " + std::to_string(kMaxGridPoints));
}

}  // namespace

UserGrid readUserGrid(const json& v, const std::string& key) {
  if (!v.is_object()) fail(key, "expected an object {\"name\", \"origin\", \"u\", \"v\", ...}, got " + std::string(v.type_name()));
  static const std::set<std::string> known = {"name", "kind", "origin", "u", "v", "spacing_m", "task_area", "surrounding_m", "room"};
  for (const auto& [k, x] : v.items())
    if (!known.contains(k))
      fail(key + "." + k, "unknown key (valid: name, kind, origin, u, v, spacing_m, task_area, surrounding_m, room)");
  for (const char* required : {"name", "origin", "u", "v"})
    if (!v.contains(required)) fail(key + "." + required, "missing (a grid needs name, origin, u and v)");
  UserGrid g;
  if (!v["name"].is_string() || v["name"].get<std::string>().empty()) fail(key + ".name", "expected a non-empty string");
  g.name = v["name"].get<std::string>();
  if (v.contains("kind")) g.kind = kindNamed(v["kind"], key + ".kind");
  g.origin = vec3(v["origin"], key + ".origin");
  g.u = vec3(v["u"], key + ".u");
  g.v = vec3(v["v"], key + ".v");
  if (v.contains("spacing_m")) readSpacing(v["spacing_m"], key + ".spacing_m", g);
  if (v.contains("task_area")) {
    if (!v["task_area"].is_boolean()) fail(key + ".task_area", "expected true or false, got " + v["task_area"].dump());
    g.task_area = v["task_area"].get<bool>();
  }
  if (v.contains("surrounding_m")) {
    if (!g.task_area) fail(key + ".surrounding_m", "only a task area (\"task_area\": true) has a surrounding band");
    g.surrounding_m = positiveNumberIn(v["surrounding_m"], key + ".surrounding_m", 100.0);
  }
  if (v.contains("room")) {
    if (!v["room"].is_string() || v["room"].get<std::string>().empty()) fail(key + ".room", "expected a non-empty string");
    g.room = v["room"].get<std::string>();
  }
  checkSides(g, key);
  return g;
}

double positiveLightingNumber(const json& v, const std::string& key, double at_most) {
  return positiveNumberIn(v, key, at_most);
}

double lightingNumber(const json& v, const std::string& key, double lo, double hi) { return numberIn(v, key, lo, hi); }

}  // namespace rad
