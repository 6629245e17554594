#pragma once
#include "engine/scene/scene.h"

#include <filesystem>

namespace rad {

// Loads a .gltf or .glb. External buffers and images are resolved only inside the scene's
// folder. Throws InputError with a one-line message naming the file and the problem.
Scene loadGltf(const std::filesystem::path& path);

}  // namespace rad
