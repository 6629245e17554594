#include "engine/visibility/embree_scene.h"

#include "engine/core/thread_counters.h"

#include <embree3/rtcore.h>

#include <limits>
#include <stdexcept>
#include <string>

namespace rad {

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<uint32_t> polygon_of_primitive;
  std::vector<Vec3> polygon_normals;
  enum Counter { kRays, kShadowQueries };
  ThreadCounters<2> counts;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

void throwOnDeviceError(RTCDevice device, const char* what) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE)
    throw std::runtime_error(std::string("Embree: ") + what + " failed (error " +
                             std::to_string(static_cast<int>(error)) + ")");
}

RTCRay makeRay(const Vec3& origin, const Vec3& direction, double tnear, double tfar) {
  RTCRay ray{};
  ray.org_x = static_cast<float>(origin.x);
  ray.org_y = static_cast<float>(origin.y);
  ray.org_z = static_cast<float>(origin.z);
  ray.dir_x = static_cast<float>(direction.x);
  ray.dir_y = static_cast<float>(direction.y);
  ray.dir_z = static_cast<float>(direction.z);
  ray.tnear = static_cast<float>(tnear);
  ray.tfar = static_cast<float>(tfar);
  ray.mask = 0xFFFFFFFFu;
  ray.time = 0.0f;
  ray.flags = 0;
  return ray;
}

}  // namespace

EmbreeScene::EmbreeScene(const Scene& scene, const std::vector<Polygon>& polygons)
    : impl_(std::make_unique<Impl>()) {
  epsilon_ = std::max(1e-5 * scene.diagonal(), 1e-9);
  far_ = 4.0 * scene.diagonal() + 1.0;
  impl_->device = rtcNewDevice("threads=0");
  if (!impl_->device) throw std::runtime_error("Embree: cannot create a device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);

  size_t triangle_count = 0;
  for (const auto& p : polygons) triangle_count += p.triangles.size();
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * triangle_count));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangle_count));
  throwOnDeviceError(impl_->device, "allocating geometry");
  impl_->polygon_of_primitive.reserve(triangle_count);
  for (const auto& p : polygons) impl_->polygon_normals.push_back(p.normal);
  size_t v = 0;
  for (uint32_t pi = 0; pi < polygons.size(); ++pi) {
    for (const uint32_t ti : polygons[pi].triangles) {
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = scene.triangles[ti].p[k];
        vertices[3 * v + 0] = static_cast<float>(p.x);
        vertices[3 * v + 1] = static_cast<float>(p.y);
        vertices[3 * v + 2] = static_cast<float>(p.z);
        indices[v] = static_cast<unsigned>(v);
        ++v;
      }
      impl_->polygon_of_primitive.push_back(pi);
    }
  }
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl_->scene);
  throwOnDeviceError(impl_->device, "building the scene");
}

EmbreeScene::~EmbreeScene() = default;

bool EmbreeScene::occluded(const Vec3& a, const Vec3& b) const {
  impl_->counts.add(Impl::kShadowQueries);
  const Vec3 d = b - a;
  const double length = glm::length(d);
  if (!(length > 2.0 * epsilon_)) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = makeRay(a, d / length, epsilon_, length - epsilon_);
  rtcOccluded1(impl_->scene, &context, &ray);
  impl_->counts.add(Impl::kRays);
  return ray.tfar < 0.0f;
}

std::optional<RayHit> EmbreeScene::intersect(const Vec3& origin, const Vec3& direction,
                                             double tnear, double tfar) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rayhit{};
  rayhit.ray = makeRay(origin, direction, tnear,
                       std::min(tfar, static_cast<double>(std::numeric_limits<float>::max())));
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rayhit);
  impl_->counts.add(Impl::kRays);
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.polygon = impl_->polygon_of_primitive[rayhit.hit.primID];
  // The side comes from our polygon's normal, not from Embree's winding convention.
  hit.back = glm::dot(impl_->polygon_normals[hit.polygon], direction) > 0.0;
  hit.t = rayhit.ray.tfar;
  hit.point = origin + hit.t * direction;
  return hit;
}

uint64_t EmbreeScene::raysCast() const { return impl_->counts.total(Impl::kRays); }

VisibilityReport EmbreeScene::report() const {
  VisibilityReport r;
  r.component = "embree";
  r.shadow_queries = impl_->counts.total(Impl::kShadowQueries);
  r.embree_rays = raysCast();
  return r;
}

}  // namespace rad
