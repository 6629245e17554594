#pragma once
// The luminaire schedule: the scene's lights grouped by photometric file, luminaire and circuit,
// with the lamp flux the file states and the flux each luminaire emits as the bake lights it;
// then its emissive surfaces, one row per material and flux.
#include "engine/scene/scene.h"

#include <optional>
#include <string>
#include <vector>

namespace rad {

struct LuminaireEntry {
  std::string kind;       // the light's type (point, spot, directional, photometric) or "emissive surface"
  std::string file;       // the photometric file ("" for a plain glTF light)
  std::string luminaire;  // the file's luminaire name (LM-63 [LUMINAIRE], EULUMDAT's), else the light's
                          // node name; an emissive surface's material name
  std::optional<double> lamp_lumens;       // the rated lamp flux the file states
  std::optional<double> luminaire_lumens;  // emitted, as lit: ∫ I dω × the light's factor; a point light's
                                           // 4π I; an emissive primitive's π L A per emitting side
  size_t count = 0;  // lights, or glTF primitive instances of the emissive material
  std::string group;  // circuit or group (glTF extras.radiosity.group), "" if none
};

std::vector<LuminaireEntry> luminaireSchedule(const Scene& scene);

}  // namespace rad
