#pragma once
// Internal to the glTF import (engine/scene/gltf_*.cpp): what every part of it shares. Nothing
// outside engine/scene includes this; the entry point is engine/scene/gltf_import.h.
#include "engine/scene/scene.h"

#include <tiny_gltf.h>

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace rad::gltf {

inline std::string indexed(std::string_view array, size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

// The parsed model, the file name that starts every message, the scene being filled, and the
// checks that end the import in an InputError naming the element. Each part of the import
// derives from it; copies share the model and the scene.
class ImportContext {
 public:
  ImportContext(const tinygltf::Model& model, std::string file, Scene& scene)
      : model_(model), file_(std::move(file)), scene_(scene) {}

 protected:
  [[noreturn]] void fail(const std::string& element, const std::string& what) const {
    throw InputError(file_ + ": " + element + ": " + what);
  }
  void warn(const std::string& element, const std::string& what) {
    scene_.warnings.push_back(file_ + ": " + element + ": " + what);
  }

  double finite(double x, const std::string& element, const char* what) const {
    if (!std::isfinite(x)) fail(element, std::string(what) + " is not a finite number");
    return x;
  }
  void checkFinite(const std::vector<double>& values, const std::string& element, const char* what) const {
    for (const double x : values) finite(x, element, what);
  }

  static Vec3 transformDirection(const Mat4& world, const Vec3& d) { return glm::dmat3(world) * d; }

  Vec3 unit(const Vec3& d, const std::string& element, const char* what) const {
    const double len = glm::length(d);
    if (!(len > 0.0) || !std::isfinite(len)) fail(element, std::string(what) + " collapses under the node transform");
    return d / len;
  }

  const tinygltf::Model& model_;
  const std::string file_;
  Scene& scene_;
};

}  // namespace rad::gltf
