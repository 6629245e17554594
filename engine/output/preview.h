#pragma once
// preview.png: a ray-cast view of the solved scene. Pixel = reflectance × E / π + emitted
// luminance (cd/m²), exposed so that the 95th percentile of the lit pixels' luminance maps
// to 0.9, then sRGB-encoded.
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/mesh/solution.h"
#include "engine/output/texel_irradiance.h"
#include "engine/visibility/visibility.h"

#include <glm/vec3.hpp>

#include <filesystem>
#include <optional>
#include <vector>

namespace rad {

// The first glTF camera, or an automatic view: for a closed room (rays from the bounding
// box's centre hit something in all six axis directions) from inside, at the centre moved
// back by 0.45 of the extent along the longest horizontal axis, looking along it; otherwise
// from outside the bounding box towards its centre.
Camera choosePreviewCamera(const Scene& scene, const Visibility& vis);

struct PreviewImage {
  int width = 0, height = 0;
  // cd/m², row-major from the top row, in single precision (an 8-bit PNG needs no more): the
  // preview comes at the end of a bake that a memory budget may hold, where its peak can fall.
  std::vector<glm::vec3> radiance;
};

// What a pixel holds: the radiance seen, or the irradiance (lux in its luminance) received where
// the ray lands, NaN where it lands on nothing that receives light (preview_falsecolour.png).
enum class PreviewQuantity { radiance, irradiance };

// Linear radiance per pixel (black where the ray hits nothing), the irradiance at each hit from
// `texels` (the lightmaps' own method), else the element functions.
PreviewImage renderRadiance(const Scene& scene, const std::vector<Polygon>& polygons,
                            const Solution& solution, const Visibility& vis,
                            const Camera& camera, int width, int height,
                            const TexelIrradiance* texels = nullptr,
                            PreviewQuantity quantity = PreviewQuantity::radiance);

// What preview.png shows and how it was exposed (report.json's "preview"), so that a viewer can
// reproduce it: pixel = sRGB(clamp(exposure × linear radiance)), channel by channel.
struct PreviewView {
  Camera camera;
  int width = 0, height = 0;
  double exposure = 1.0;
};

// Renders from `camera`, or from choosePreviewCamera when it is empty, and writes an 8-bit
// sRGB PNG. Throws std::runtime_error naming the file when it cannot be written.
PreviewView renderPreview(const Scene& scene, const std::vector<Polygon>& polygons,
                   const Solution& solution, const Visibility& vis,
                   const std::optional<Camera>& camera, int width, int height,
                   const std::filesystem::path& path, const TexelIrradiance* texels = nullptr);

}  // namespace rad
