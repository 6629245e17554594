#pragma once
// scene.glb: the input scene rebuilt with a second UV set (TEXCOORD_1) on the lightmap atlas.
//
// What is kept from the input (re-read from Scene::source): the node tree (names, transforms,
// cameras, KHR_lights_punctual and other node extensions), materials, textures, samplers and
// images (image bytes embedded in the glb's buffer). What is rebuilt: every node with a mesh
// gets its own new mesh, because a vertex shared by two polygons, or a mesh instanced by two
// nodes, needs different lightmap UVs. Its primitives are non-indexed triangle lists with
// POSITION (node-local), NORMAL and TEXCOORD_0 where the source had them, and TEXCOORD_1,
// one primitive per (source primitive, side, lightmap page).
//
// Double-sided materials: each side of such a polygon is its own surface with its own chart,
// so the back side is emitted as its own geometry (reversed winding, negated normals) and
// both sides use a single-sided clone of the material ("<name> (lightmapped, single-sided)").
// Without the split a renderer would shade both faces with the front chart.
//
// Each lightmapped primitive names its page in the vendor extension RADIOSITY_lightmap
// (engine/output/gltf_lightmap_extension.h, docs/outputs.md), whose root object lists the
// pages (the EXR, and its RGBM PNG as a glTF texture) and the texel density by region; and,
// as before the extension, in its extras:
//   {"lightmap": {"uri": "lightmaps/page_000.exr", "page": 0, "texCoord": 1,
//                 "quantity": "irradiance_lux_rec709_linear"}}
// and asset.extras.lightmaps describes the convention (texel = irradiance in lux, linear
// Rec.709; outgoing radiance = albedo × texel / π, as three.js's lightMap expects).
//
// Left out: skins, morph targets and animations (they reference the replaced accessors),
// non-triangle primitives, and mesh compression/instancing extensions.
#include "engine/output/atlas.h"
#include "engine/output/exr_pages.h"
#include "engine/output/texel_density.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/mesh/solution.h"

#include <filesystem>

namespace rad {

inline constexpr const char* kLightmapQuantity = "irradiance_lux_rec709_linear";

struct GlbExportStats {
  size_t meshes = 0;
  size_t primitives = 0;
  size_t triangles = 0;   // front and back copies
  size_t back_faces = 0;  // triangles emitted for the back side of double-sided polygons
};

// Writes out_path (a .glb). When scene.source is empty (a scene built in code), the node
// tree is synthesised: one node per SourcePrimitive::node with its world matrix, and one
// material per Scene material. Throws std::runtime_error naming the file on failure.
// `pages` are the files writeLightmapPages wrote, `density` the atlas's table by region.
GlbExportStats writeLightmappedGlb(const Scene& scene, const std::vector<Polygon>& polygons,
                                   const Solution& solution, const Atlas& atlas,
                                   const std::vector<LightmapPageFiles>& pages,
                                   const std::vector<RegionDensity>& density,
                                   const std::filesystem::path& out_path,
                                   const std::vector<LightmapGroupPages>& groups = {});

}  // namespace rad
