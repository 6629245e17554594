#pragma once
// The direct pass: the light of the punctual lights and the sky, refined on each surface to a
// tenth of the shooting tolerance before any shot, culled by each light's own rays. Under a
// memory budget it starts again coarser until the mesh fits.
#include "engine/scene/scene.h"
#include "engine/solver/sky_light.h"
#include "engine/solver/solver_mesh.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rad {

// One source of the direct pass: a punctual light or the sky.
struct DirectSource {
  const PunctualLight* light = nullptr;
  const OvercastSky* sky = nullptr;
  // The light's own rays met the surface (LightCulling): where they did
  // not and every Gauss point is in shadow, no grid of probes looks for a lit patch.
  bool hit_by_light_rays = true;
};

class DirectPass {
 public:
  explicit DirectPass(SolverMesh& mesh) : mesh_(mesh) {}

  // Adds every light's irradiance into the hierarchies' gathered light and pushes it; returns
  // the (surface, light) pairs the culling let through.
  size_t run();

 private:
  void refine(uint32_t surface, int32_t element, const Pieces& pieces, const DirectSource& source, double eps,
              int depth);

  SolverMesh& mesh_;
};

}  // namespace rad
