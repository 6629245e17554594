#pragma once
// What `radiosity photometry FILE` prints: the header, the table's shape, and the numbers
// computed from the distribution (integrated lumens, maximum intensity, beam angles).
#include "engine/photometry/distribution.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <ostream>

namespace rad::cli {

nlohmann::json photometryJson(const photometry::PhotometricDistribution& d, const std::filesystem::path& file);
void printPhotometry(std::ostream& out, const photometry::PhotometricDistribution& d,
                     const std::filesystem::path& file);

}  // namespace rad::cli
