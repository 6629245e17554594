#pragma once
// A whole store written to one file and read back, so a finished bake's elements can be
// queried later (`radiosity illuminance DIR`). The file is written to a temporary name and
// renamed, and carries a checksum: a torn or altered file is refused, never half-read.
#include "storage/element_store.h"

#include <filesystem>

namespace rad::storage {

void saveSnapshot(const ElementStore& store, const std::filesystem::path& path);
// Throws std::runtime_error naming the file when it is missing, truncated or corrupt.
void loadSnapshot(ElementStore& store, const std::filesystem::path& path);

}  // namespace rad::storage
