#pragma once
// bake.json: what `radiosity illuminance DIR` needs to read a finished bake again: the scene it
// came from, the lights, the sky and the light groups it was given, its input geometry and
// visibility, and the basis the element store's records are in.
#include "engine/options.h"
#include "engine/visibility/visibility.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <filesystem>

namespace rad {

void writeBakeRecord(const std::filesystem::path& out_dir, const std::filesystem::path& scene_path,
                     const BakeOptions& options, size_t polygons, size_t surfaces, const VisibilityReport& visibility);

// A bake directory's bake.json, read back. Each value is read when asked for, so a bad one is
// reported at the step that needs it.
class BakeRecord {
 public:
  // Throws InputError when DIR has no bake.json or it is not JSON.
  explicit BakeRecord(const std::filesystem::path& bake_dir);

  // The scene; a path recorded relative (a confined bake's) is the bake folder's.
  std::filesystem::path source() const;
  // The lights, the sky, the input geometry and the visibility the bake used. Throws InputError.
  BakeOptions lighting() const;
  size_t polygons() const;
  // The receiver quadrature and the basis of the store's records. Throws InputError.
  BakeOptions solutionOptions() const;

 private:
  std::filesystem::path inBakeFolder(const std::filesystem::path& recorded) const;

  std::filesystem::path file_;
  nlohmann::json meta_;
};

}  // namespace rad
