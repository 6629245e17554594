#pragma once
// A photometric file from disk, by its extension: .ies (LM-63) or .ldt (EULUMDAT).
#include "engine/photometry/distribution.h"

#include <filesystem>

namespace rad::photometry {

// Throws InputError naming the file when it is missing, too large, of another kind, or bad.
PhotometricDistribution loadPhotometry(const std::filesystem::path& path);

// Parses in-memory bytes as the kind `name`'s extension says (for files inside a glTF buffer).
PhotometricDistribution parsePhotometry(std::string_view text, const std::filesystem::path& name);

}  // namespace rad::photometry
