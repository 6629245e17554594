#pragma once
// A user's calculation grid read from JSON: the job spec's "grids" entries and a glTF node's
// extras.radiosity.grid (which the import completes with the rectangle of the node's transform).
// docs/job-spec.md is the reference.
#include "engine/lighting/lighting_options.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <stdexcept>
#include <string>

namespace rad {

// A value refused: the key path ("grids[1].u") and what is wrong; the reader of the spec or the
// glTF file puts its own file and element in front.
struct LightingKeyError : std::runtime_error {
  LightingKeyError(std::string key_path, const std::string& what) : std::runtime_error(what), key(std::move(key_path)) {}
  std::string key;
};

constexpr size_t kMaxGridPoints = 1'000'000;

// {"name", "origin", "u", "v", "kind", "spacing_m", "task_area", "surrounding_m", "room"}, `key`
// its path. Throws LightingKeyError.
UserGrid readUserGrid(const nlohmann::json& v, const std::string& key);

// A number in (0, at_most], or in [lo, hi]. Throw LightingKeyError naming `key`.
double positiveLightingNumber(const nlohmann::json& v, const std::string& key, double at_most);
double lightingNumber(const nlohmann::json& v, const std::string& key, double lo, double hi);

}  // namespace rad
