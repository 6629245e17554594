#pragma once
// Internal to the glTF import: reading and parsing the file, confined to the scene's folder.
#include "engine/scene/scene.h"

#include <tiny_gltf.h>

#include <filesystem>
#include <string>

namespace rad::gltf {

// Parses the .gltf or .glb at `path` (`file` names it in messages). Every external buffer and
// image is checked before tinygltf opens it and read only from inside the scene's folder;
// images are kept undecoded. tinygltf's warnings go to scene.warnings.
tinygltf::Model parseModel(const std::filesystem::path& path, const std::string& file, Scene& scene);

}  // namespace rad::gltf
