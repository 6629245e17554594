// The glTF node tree: which roots to import, each node's world transform, and the meshes,
// camera, lights and region parameters it carries.
#include "engine/scene/gltf_nodes.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

namespace rad::gltf {

std::vector<int> Nodes::rootNodes() {
  if (!model_.scenes.empty()) {
    const int chosen = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    if (static_cast<size_t>(chosen) >= model_.scenes.size())
      fail("scene", "scene " + std::to_string(chosen) + " does not exist");
    return model_.scenes[static_cast<size_t>(chosen)].nodes;
  }
  // No scenes: the spec leaves it to us; importing every root is what users expect.
  std::vector<bool> isChild(model_.nodes.size(), false);
  for (const auto& n : model_.nodes)
    for (const int c : n.children)
      if (c >= 0 && static_cast<size_t>(c) < isChild.size()) isChild[static_cast<size_t>(c)] = true;
  std::vector<int> roots;
  for (size_t i = 0; i < model_.nodes.size(); ++i)
    if (!isChild[i]) roots.push_back(static_cast<int>(i));
  if (!roots.empty()) warn("scenes", "none defined; importing every root node");
  return roots;
}

Mat4 Nodes::localTransform(const tinygltf::Node& n, const std::string& element) const {
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) fail(element, "matrix must have 16 numbers");
    checkFinite(n.matrix, element, "matrix");
    Mat4 m(1.0);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[static_cast<size_t>(c * 4 + r)];  // column-major
    return m;
  }
  if (!n.translation.empty() && n.translation.size() != 3) fail(element, "translation must have 3 numbers");
  if (!n.rotation.empty() && n.rotation.size() != 4) fail(element, "rotation must have 4 numbers");
  if (!n.scale.empty() && n.scale.size() != 3) fail(element, "scale must have 3 numbers");
  checkFinite(n.translation, element, "translation");
  checkFinite(n.rotation, element, "rotation");
  checkFinite(n.scale, element, "scale");
  Mat4 m(1.0);
  if (!n.translation.empty()) m = glm::translate(m, Vec3(n.translation[0], n.translation[1], n.translation[2]));
  if (!n.rotation.empty()) {
    // glTF stores x, y, z, w; glm's constructor takes w first.
    glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    const double len = glm::length(q);
    if (!(len > 1e-12)) fail(element, "rotation is not a unit quaternion");
    m *= glm::mat4_cast(q / len);
  }
  if (!n.scale.empty()) m = glm::scale(m, Vec3(n.scale[0], n.scale[1], n.scale[2]));
  return m;
}

// Depth-first over the node tree without recursion (a deep or cyclic file must not
// overflow the stack); a node met twice is a cycle or a shared child, both invalid.
void Nodes::importNodeTree() {
  std::vector<bool> visited(model_.nodes.size(), false);
  scene_.nodes.assign(model_.nodes.size(), SceneNode{});
  struct Pending {
    int index;
    Mat4 parent;
    uint32_t region;  // the parent's region, which the node inherits
  };
  std::vector<Pending> stack;
  const std::vector<int> roots = rootNodes();
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, Mat4(1.0), 0});
  while (!stack.empty()) {
    const auto [index, parent, parent_region] = stack.back();
    stack.pop_back();
    if (index < 0 || static_cast<size_t>(index) >= model_.nodes.size())
      fail("nodes", "node " + std::to_string(index) + " does not exist");
    const std::string element = indexed("nodes", static_cast<size_t>(index));
    if (visited[static_cast<size_t>(index)]) fail(element, "reached twice in the node tree (a cycle or a shared child)");
    visited[static_cast<size_t>(index)] = true;
    const tinygltf::Node& node = model_.nodes[static_cast<size_t>(index)];
    const Mat4 world = parent * localTransform(node, element);
    scene_.nodes[static_cast<size_t>(index)] = {node.name, world};
    const uint32_t region = regions_.nodeRegion(node, element, parent_region);
    importNodeContent(index, node, world, element, region);
    for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) stack.push_back({*c, world, region});
  }
}

void Nodes::importNodeContent(int index, const tinygltf::Node& node, const Mat4& world,
                              const std::string& element, uint32_t region) {
  if (node.mesh >= 0) {
    if (static_cast<size_t>(node.mesh) >= model_.meshes.size()) fail(element, "mesh " + std::to_string(node.mesh) + " does not exist");
    const auto& mesh = model_.meshes[static_cast<size_t>(node.mesh)];
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
      primitives_.importPrimitive(index, node.mesh, static_cast<int>(p), world, region);
  }
  if (node.camera >= 0) cameras_.importCamera(node.camera, world, element);
  const size_t lights_before = scene_.lights.size();
  const auto light = node.extensions.find("KHR_lights_punctual");
  if (light != node.extensions.end()) lights_.importLight(index, light->second, world, element);
  const auto ies = node.extensions.find("EXT_lights_ies");
  if (ies != node.extensions.end()) lights_.importIesLight(index, ies->second, world, element);
  grids_.importNodeGrid(node, world, element, scene_.regions[region].room);
  const std::optional<std::string>& group = scene_.regions[region].group;
  for (size_t l = lights_before; group && l < scene_.lights.size(); ++l) scene_.lights[l].group = *group;
}

}  // namespace rad::gltf
