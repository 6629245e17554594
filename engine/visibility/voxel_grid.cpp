#include "engine/visibility/voxel_grid.h"

#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace rad {
namespace {

namespace fs = std::filesystem;

// Where the module may be, in order: beside the running program (`bin/../lib/radiosity` once
// installed, `build/lib/radiosity` for build/service/radiosity and build/tests/*), then the
// build tree this binary came from (the benchmarks, one folder deeper).
std::vector<fs::path> moduleCandidates() {
  std::vector<fs::path> out;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back(exe.parent_path().parent_path() / "lib" / "radiosity" / kVoxelGridModuleFile);
  out.push_back(fs::path(RADIOSITY_BUILD_MODULE_DIR) / kVoxelGridModuleFile);
  return out;
}

// RTLD_NODELETE: OpenVDB registers its grid types once per process (openvdb::initialize), and
// TBB's threads may still run its code after the last grid goes; the library stays mapped.
std::shared_ptr<void> loadModule(MakeVoxelGrid& make) {
  std::string tried;
  for (const fs::path& path : moduleCandidates()) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path.string() + " (absent)";
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!handle) {
      const char* why = dlerror();
      tried += (tried.empty() ? "" : ", ") + path.string() + " (" + (why ? why : "dlopen failed") + ")";
      continue;
    }
    std::shared_ptr<void> module(handle, [](void* h) { dlclose(h); });
    make = reinterpret_cast<MakeVoxelGrid>(dlsym(handle, kMakeVoxelGridSymbol));
    if (!make)
      throw std::runtime_error("voxel grid: " + path.string() + " has no " + kMakeVoxelGridSymbol +
                               ": not a radiosity OpenVDB module");
    return module;
  }
  throw std::runtime_error(std::string("voxel grid: cannot load the OpenVDB module ") + kVoxelGridModuleFile +
                           " (tried " + tried + "); the voxel and hybrid visibility need it, embree does not");
}

}  // namespace

VoxelGrid::VoxelGrid(const Scene& scene, const std::vector<Polygon>& polygons, double voxel_size, double epsilon) {
  MakeVoxelGrid make = nullptr;
  module_ = loadModule(make);
  make(VoxelGridInput{scene.triangles, polygons, scene.diagonal(), voxel_size, epsilon}, grid_);
}

VoxelGrid::~VoxelGrid() = default;

}  // namespace rad
