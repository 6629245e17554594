#include "engine/output/preview.h"

#include <stb_image_write.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace rad {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Bounds {
  Vec3 lo{std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity()};
  Vec3 centre() const { return 0.5 * (lo + hi); }
  Vec3 extent() const { return hi - lo; }
};

Bounds sceneBounds(const Scene& scene) {
  Bounds b;
  for (const Triangle& t : scene.triangles)
    for (const Vec3& p : t.p) {
      b.lo = glm::min(b.lo, p);
      b.hi = glm::max(b.hi, p);
    }
  if (scene.triangles.empty()) b = {Vec3(-1.0), Vec3(1.0)};
  return b;
}

bool enclosedFrom(const Vec3& centre, const Visibility& vis) {
  const std::array<Vec3, 6> axes{Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0),
                                 Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  return std::all_of(axes.begin(), axes.end(), [&](const Vec3& d) {
    return vis.intersect(centre, d, 0.0, std::numeric_limits<double>::infinity()).has_value();
  });
}

// Frame coordinates of a point on the polygon's plane.
Vec2 frameCoords(const Frame& f, const Vec3& x) {
  const Vec3 d = x - f.origin;
  const double uu = glm::dot(f.u, f.u), uv = glm::dot(f.u, f.v), vv = glm::dot(f.v, f.v);
  const double det = uu * vv - uv * uv;
  if (!(std::abs(det) > 0.0)) return Vec2(0.5);
  const double du = glm::dot(d, f.u), dv = glm::dot(d, f.v);
  return {(du * vv - dv * uv) / det, (dv * uu - du * uv) / det};
}

// A primary ray's hit between tracing a band of the image and shading it.
struct PixelHit {
  uint32_t pixel = 0;
  int32_t surface = -1;  // -1: the hit side receives nothing (only its emission is seen)
  uint32_t polygon = 0;
  bool back = false;
  Vec2 st{0.0};
};

PixelHit pixelHit(const std::vector<Polygon>& polygons, const Solution& solution, const RayHit& hit, size_t pixel) {
  const Polygon& polygon = polygons.at(hit.polygon);
  const int side = hit.back ? 1 : 0;
  const int32_t surface =
      hit.polygon < solution.surface_of.size() ? solution.surface_of[hit.polygon][side] : -1;
  return {uint32_t(pixel), surface, hit.polygon, hit.back,
          glm::clamp(frameCoords(polygon.frame, hit.point), Vec2(0.0), Vec2(1.0))};
}

Rgb emittedAt(const Scene& scene, const std::vector<Polygon>& polygons, const PixelHit& hit) {
  const Material& material = scene.materials.at(polygons[hit.polygon].material);
  return (!hit.back || material.double_sided) ? material.luminance : Rgb(0.0);
}

// Pixels traced together before they are shaded surface by surface.
constexpr size_t kBandPixels = 8192;

// Shades a band's hits grouped by surface, the groups in parallel, so that a paged-out hierarchy
// is read once per band and one is held per thread (a floor is megabytes).
void shadeBySurface(const Scene& scene, const std::vector<Polygon>& polygons, const Solution& solution,
                    const TexelIrradiance& texels, std::vector<PixelHit>& hits, std::vector<glm::vec3>& radiance,
                    PreviewQuantity quantity) {
  std::sort(hits.begin(), hits.end(), [](const PixelHit& a, const PixelHit& b) {
    return a.surface != b.surface ? a.surface < b.surface : a.pixel < b.pixel;
  });
  std::vector<size_t> starts;
  for (size_t k = 0; k < hits.size(); ++k)
    if (k == 0 || hits[k].surface != hits[k - 1].surface) starts.push_back(k);
  starts.push_back(hits.size());
  tbb::parallel_for(size_t(0), starts.size() - 1, [&](size_t g) {
    const size_t begin = starts[g], end = starts[g + 1];
    const int32_t surface = hits[begin].surface;
    std::vector<Rgb> irradiance;
    if (surface >= 0) {
      std::vector<TexelSite> sites(end - begin);
      for (size_t k = begin; k < end; ++k) sites[k - begin].st = hits[k].st;
      irradiance = texels.evaluate(uint32_t(surface), sites);
    }
    for (size_t k = begin; k < end; ++k) {
      const PixelHit& hit = hits[k];
      if (quantity == PreviewQuantity::irradiance) {
        if (surface >= 0) radiance[hit.pixel] = glm::vec3(irradiance[k - begin]);
        continue;
      }
      Rgb c = emittedAt(scene, polygons, hit);
      if (surface >= 0) c = solution.surfaces[surface].reflectance * irradiance[k - begin] / kPi + c;
      radiance[hit.pixel] = glm::vec3(c);
    }
  });
}

double exposureScale(const PreviewImage& image) {
  std::vector<float> lum;
  lum.reserve(image.radiance.size());
  for (const glm::vec3& c : image.radiance)
    if (const double y = luminance(Rgb(c)); y > 0.0 && std::isfinite(y)) lum.push_back(static_cast<float>(y));
  if (lum.empty()) return 1.0;
  const size_t k = std::min(lum.size() - 1, static_cast<size_t>(0.95 * double(lum.size())));
  std::nth_element(lum.begin(), lum.begin() + k, lum.end());
  return 0.9 / lum[k];
}

uint8_t srgb8(double linear) {
  if (!std::isfinite(linear)) linear = 0.0;
  const double c = std::clamp(linear, 0.0, 1.0);
  const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(s * 255.0));
}

}  // namespace

Camera choosePreviewCamera(const Scene& scene, const Visibility& vis) {
  if (!scene.cameras.empty()) return scene.cameras.front();
  const Bounds b = sceneBounds(scene);
  const Vec3 centre = b.centre(), extent = b.extent();
  Camera cam;
  cam.name = "auto";
  cam.up = Vec3(0.0, 1.0, 0.0);
  cam.yfov = 0.9;
  if (enclosedFrom(centre, vis)) {
    const bool along_x = extent.x > extent.z;
    const Vec3 axis = along_x ? Vec3(1, 0, 0) : Vec3(0, 0, 1);
    const double length = along_x ? extent.x : extent.z;
    cam.position = centre - axis * (0.45 * length);
    cam.forward = axis;
  } else {
    const Vec3 dir = glm::normalize(Vec3(0.6, 0.5, 1.0));
    const double radius = std::max(0.5 * glm::length(extent), 1e-3);
    cam.position = centre + dir * (radius / std::tan(0.5 * cam.yfov) * 1.1);
    cam.forward = -dir;
  }
  return cam;
}

PreviewImage renderRadiance(const Scene& scene, const std::vector<Polygon>& polygons,
                            const Solution& solution, const Visibility& vis,
                            const Camera& camera, int width, int height, const TexelIrradiance* texels,
                            PreviewQuantity quantity) {
  const ElementTexels element_texels(solution);
  const TexelIrradiance& source = texels ? *texels : element_texels;
  if (width <= 0 || height <= 0) throw std::invalid_argument("preview size must be positive");
  const float background = quantity == PreviewQuantity::irradiance ? std::numeric_limits<float>::quiet_NaN() : 0.0f;
  PreviewImage image{width, height, std::vector<glm::vec3>(size_t(width) * height, glm::vec3(background))};
  const Vec3 forward = glm::normalize(camera.forward);
  Vec3 right = glm::cross(forward, camera.up);
  if (glm::length(right) < 1e-9) right = glm::cross(forward, Vec3(1, 0, 0));
  right = glm::normalize(right);
  const Vec3 up = glm::cross(right, forward);
  const double tan_half = std::tan(0.5 * camera.yfov);
  const double aspect = double(width) / height;
  const int band_rows = std::max(1, int(kBandPixels / size_t(width)));
  std::vector<std::optional<PixelHit>> traced;
  std::vector<PixelHit> hits;
  for (int y0 = 0; y0 < height; y0 += band_rows) {
    const int y1 = std::min(height, y0 + band_rows);
    traced.assign(size_t(y1 - y0) * width, std::nullopt);
    tbb::parallel_for(y0, y1, [&](int y) {
      for (int x = 0; x < width; ++x) {
        const double px = (2.0 * (x + 0.5) / width - 1.0) * tan_half * aspect;
        const double py = (1.0 - 2.0 * (y + 0.5) / height) * tan_half;
        const Vec3 dir = glm::normalize(forward + px * right + py * up);
        const auto hit = vis.intersect(camera.position, dir, 0.0, std::numeric_limits<double>::infinity());
        const size_t pixel = size_t(y) * width + x;
        if (hit) traced[pixel - size_t(y0) * width] = pixelHit(polygons, solution, *hit, pixel);
      }
    });
    hits.clear();
    for (const auto& t : traced)
      if (t) hits.push_back(*t);
    shadeBySurface(scene, polygons, solution, source, hits, image.radiance, quantity);
  }
  return image;
}

PreviewView renderPreview(const Scene& scene, const std::vector<Polygon>& polygons,
                   const Solution& solution, const Visibility& vis,
                   const std::optional<Camera>& camera, int width, int height,
                   const std::filesystem::path& path, const TexelIrradiance* texels) {
  const Camera cam = camera ? *camera : choosePreviewCamera(scene, vis);
  const PreviewImage image = renderRadiance(scene, polygons, solution, vis, cam, width, height, texels);
  const double scale = exposureScale(image);
  std::vector<uint8_t> pixels;
  pixels.reserve(image.radiance.size() * 3);
  for (const glm::vec3& c : image.radiance)
    for (int k = 0; k < 3; ++k) pixels.push_back(srgb8(double(c[k]) * scale));
  if (!stbi_write_png(path.c_str(), width, height, 3, pixels.data(), width * 3))
    throw std::runtime_error(path.string() + ": cannot write the preview PNG");
  return {cam, width, height, scale};
}

}  // namespace rad
