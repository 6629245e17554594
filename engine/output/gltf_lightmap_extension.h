#pragma once
// The vendor extension RADIOSITY_lightmap of scene.glb (docs/outputs.md), declared in
// extensionsUsed and not required, so a loader without it still shows the scene:
//   primitive: "extensions": {"RADIOSITY_lightmap": {"page": P, "texCoord": 1}}
//   root:      "extensions": {"RADIOSITY_lightmap": {"quantity": "irradiance_lux", "texCoord": 1,
//                "pages": [{"hdr": URI, "encoded": {"texture": T, "encoding": "RGBM", "range": R},
//                           "width": W, "height": H[, "checker": URI]}, ...],
//                "texel_density": {...},
//                "groups": [{"name": N, "pages": [as above, without "checker"]}, ...]}}
// "groups" (light groups only) holds each group's pages on the same atlas: a mix of groups is
// the weighted sum of their pages' texels.
// T indexes textures[]: the page's RGBM PNG as an external image, with a linear, clamped sampler.
#include "engine/output/exr_pages.h"
#include "engine/output/texel_density.h"

#include <tiny_gltf.h>

#include <vector>

namespace rad {

inline constexpr const char* kLightmapExtension = "RADIOSITY_lightmap";
inline constexpr const char* kLightmapExtensionQuantity = "irradiance_lux";

// Adds one image, texture (and a shared sampler) per page and the root extension.
void addLightmapExtension(tinygltf::Model& model, const std::vector<LightmapPageFiles>& pages,
                          const std::vector<RegionDensity>& density,
                          const std::vector<LightmapGroupPages>& groups = {});

// The primitive's {"page": P, "texCoord": 1}.
tinygltf::Value primitiveLightmapExtension(int page);

// A JSON value as a tinygltf value (integers that fit an int stay integers).
tinygltf::Value toGltfValue(const nlohmann::json& j);

}  // namespace rad
