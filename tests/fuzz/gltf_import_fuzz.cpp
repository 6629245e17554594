// libFuzzer target: glTF import, the upload check before it, and the references the submit
// client collects. The input is written as a .glb when it starts with the GLB magic and as a
// .gltf otherwise, in a folder of its own, so external references resolve (or are refused)
// exactly as for an upload.
#include "engine/core/types.h"
#include "engine/scene/gltf_import.h"
#include "jobs/upload_check.h"

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace {

const std::filesystem::path& folder() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("radiosity-gltf-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    std::ofstream(d / "buffer.bin", std::ios::binary) << std::string(1024, '\0');
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const auto file = folder() / (glb ? "scene.glb" : "scene.gltf");
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    rad::jobs::checkGltfUpload(file, folder());
  } catch (const rad::InputError&) {
  }
  try {
    rad::jobs::externalReferences(file);
  } catch (const rad::InputError&) {
  }
  try {
    rad::loadGltf(file);
  } catch (const rad::InputError&) {
  }
  return 0;
}
