#pragma once
// Internal to the glTF import: calculation grids from node extras
// {"radiosity": {"grid": {"name", "kind", "spacing_m", "task_area", "surrounding_m", "room"}}}.
// The rectangle is the node's: its local unit square x, z in [0, 1] (y = 0) for a horizontal or
// cylindrical grid, x, y in [0, 1] (z = 0, facing local +Z) for a vertical one, under the node's
// world transform; an empty node scaled to the grid's size is the usual way to place one.
#include "engine/scene/gltf_context.h"

#include <string>

namespace rad::gltf {

class Grids : public ImportContext {
 public:
  explicit Grids(const ImportContext& context) : ImportContext(context) {}

  // The node's grid into scene.grids, when its extras have one; `room`: its region's room, the
  // grid's own unless it names one.
  void importNodeGrid(const tinygltf::Node& node, const Mat4& world, const std::string& element,
                      const std::optional<std::string>& room);
};

}  // namespace rad::gltf
