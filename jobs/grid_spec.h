#pragma once
// The job spec's lighting keys: "maintenance_factor", "automatic_grids" and "grids" (the user's
// calculation grids and task areas), read into LightingOptions. docs/job-spec.md is the reference.
#include "engine/lighting/lighting_options.h"

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>

namespace rad::jobs {

// A value the lighting keys refuse: the key path ("grids[1].u") and what is wrong, which the
// spec reader turns into its one-line "<file>: <key>: <what>".
struct SpecKeyError : std::runtime_error {
  SpecKeyError(std::string key_path, const std::string& what) : std::runtime_error(what), key(std::move(key_path)) {}
  std::string key;
};

constexpr size_t kMaxGridPoints = 1'000'000;

bool isLightingKey(std::string_view key);
// Reads one of the lighting keys into `options`. Throws SpecKeyError.
void readLightingKey(std::string_view key, const nlohmann::json& value, LightingOptions& options);

}  // namespace rad::jobs
