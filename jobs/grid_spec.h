#pragma once
// The job spec's lighting keys: "maintenance_factor", "automatic_grids" and "grids" (the user's
// calculation grids and task areas), read into LightingOptions. docs/job-spec.md is the reference.
#include "engine/lighting/lighting_options.h"
#include "engine/lighting/user_grid_json.h"

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>

namespace rad::jobs {

// A value the lighting keys refuse: the key path ("grids[1].u") and what is wrong, which the
// spec reader turns into its one-line "<file>: <key>: <what>".
using SpecKeyError = LightingKeyError;

bool isLightingKey(std::string_view key);
// Reads one of the lighting keys into `options`. Throws SpecKeyError.
void readLightingKey(std::string_view key, const nlohmann::json& value, LightingOptions& options);

}  // namespace rad::jobs
