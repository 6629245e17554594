// glTF cameras: perspective only, position and orientation from the node's world transform.
#include "engine/scene/gltf_cameras.h"

#include <cmath>

namespace rad::gltf {

void Cameras::importCamera(int index, const Mat4& world, const std::string& element) {
  if (static_cast<size_t>(index) >= model_.cameras.size()) fail(element, "camera " + std::to_string(index) + " does not exist");
  const tinygltf::Camera& in = model_.cameras[static_cast<size_t>(index)];
  const std::string cameraElement = indexed("cameras", static_cast<size_t>(index));
  if (in.type != "perspective") {
    warn(cameraElement, "only perspective cameras are imported; skipped");
    return;
  }
  Camera out;
  out.name = in.name.empty() ? cameraElement : in.name;
  out.yfov = finite(in.perspective.yfov, cameraElement, "yfov");
  if (!(out.yfov > 0.0 && out.yfov < M_PI)) fail(cameraElement, "yfov must be in (0, π)");
  const double aspect = finite(in.perspective.aspectRatio, cameraElement, "aspectRatio");
  if (aspect < 0.0) fail(cameraElement, "aspectRatio is negative");
  if (aspect > 0.0) out.aspect = aspect;  // 0: not given, the viewport decides
  out.position = Vec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
  out.forward = unit(transformDirection(world, Vec3(0.0, 0.0, -1.0)), element, "the camera direction");
  // Gram–Schmidt: a non-uniform scale may skew +Y away from perpendicular.
  const Vec3 up = transformDirection(world, Vec3(0.0, 1.0, 0.0));
  out.up = unit(up - glm::dot(up, out.forward) * out.forward, element, "the camera up vector");
  scene_.cameras.push_back(out);
}

}  // namespace rad::gltf
