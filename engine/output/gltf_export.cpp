#include "engine/output/gltf_export.h"

#include "engine/core/safe_path.h"
#include "engine/output/exr_pages.h"
#include "engine/output/gltf_lightmap_extension.h"
#include "engine/scene/tinygltf_base64.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <limits>
#include <map>
#include <set>
#include <tuple>

namespace rad {
namespace {

namespace fs = std::filesystem;
using tinygltf::Value;

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;
constexpr int kArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER;

// Extensions that describe geometry we replace: dropped from the output.
const std::set<std::string> kDroppedExtensions{
    "KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_mesh_quantization",
    "EXT_mesh_gpu_instancing"};

// ---- reading the source -------------------------------------------------------------

// Keeps an image's encoded bytes as they are (no decoding): they are copied into the glb.
bool keepEncodedImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  return true;
}

// Files are read only inside the scene's folder.
bool readInsideFolder(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                      void* user) {
  const fs::path& folder = *static_cast<const fs::path*>(user);
  const fs::path file = fs::weakly_canonical(path);
  const auto rel = file.lexically_relative(folder);
  if (rel.empty() || *rel.begin() == "..") {
    if (err) *err += path + ": outside the scene folder\n";
    return false;
  }
  return tinygltf::ReadWholeFile(out, err, file.string(), nullptr);
}

tinygltf::Model loadSource(const fs::path& source) {
  tinygltf::TinyGLTF loader;
  const fs::path folder = fs::weakly_canonical(fs::absolute(source).parent_path());
  loader.SetImageLoader(keepEncodedImage, nullptr);
  loader.SetFsCallbacks({&tinygltf::FileExists, &tinygltf::ExpandFilePath, &readInsideFolder,
                         &tinygltf::WriteWholeFile, const_cast<fs::path*>(&folder)});
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = source.extension() == ".glb" || source.extension() == ".GLB";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, source.string())
                         : loader.LoadASCIIFromFile(&model, &err, &warn, source.string());
  if (!ok) throw std::runtime_error(source.string() + ": cannot re-read the scene: " + err);
  return model;
}

tinygltf::Material materialFrom(const Material& m) {
  tinygltf::Material out;
  out.name = m.name;
  out.pbrMetallicRoughness.baseColorFactor = {m.reflectance.r, m.reflectance.g, m.reflectance.b,
                                              1.0};
  out.pbrMetallicRoughness.metallicFactor = 0.0;
  out.pbrMetallicRoughness.roughnessFactor = 1.0;
  out.doubleSided = m.double_sided;
  return out;
}

// A stand-in source for a scene built in code: nodes carry the primitives' world matrices.
tinygltf::Model synthesiseSource(const Scene& scene) {
  tinygltf::Model model;
  int node_count = 0;
  for (const SourcePrimitive& p : scene.primitives) node_count = std::max(node_count, p.node + 1);
  model.nodes.resize(node_count);
  tinygltf::Scene root;
  for (int n = 0; n < node_count; ++n) {
    model.nodes[n].name = "node_" + std::to_string(n);
    root.nodes.push_back(n);
  }
  for (const SourcePrimitive& p : scene.primitives) {
    if (p.node < 0) continue;
    auto& matrix = model.nodes[p.node].matrix;
    if (!matrix.empty() || p.world == Mat4(1.0)) continue;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) matrix.push_back(p.world[c][r]);  // column-major
  }
  model.scenes.push_back(root);
  model.defaultScene = 0;
  for (const Material& m : scene.materials) model.materials.push_back(materialFrom(m));
  return model;
}

// ---- writing the output -------------------------------------------------------------

// The glb's BIN chunk, laid out before it is written: the JSON chunk, which comes first, names
// every view's offset and length, and the bytes are then streamed to the file piece by piece in
// the same order, so that the writer never holds the whole buffer, nor a model, a serialisation
// or a file copy of it, each as large again.
struct Bounds3f {
  std::array<double, 3> lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity()};
  std::array<double, 3> hi{-lo[0], -lo[1], -lo[2]};
  void add(const std::array<float, 3>& x) {
    for (size_t c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], double(x[c]));
      hi[c] = std::max(hi[c], double(x[c]));
    }
  }
};

class BinLayout {
 public:
  using Writer = std::function<void(std::ostream&)>;

  explicit BinLayout(tinygltf::Model& model) : model_(model) {}

  int addView(size_t bytes, int target, Writer write) {
    const size_t offset = (size_ + 3) & ~size_t(3);  // 4-byte alignment for floats
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = bytes;
    view.target = target;
    model_.bufferViews.push_back(view);
    pieces_.push_back({offset, bytes, std::move(write)});
    size_ = offset + bytes;
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  // A float VEC2/VEC3 accessor of `count` elements over its own view, written by `write`.
  int addFloats(size_t count, int components, const std::optional<Bounds3f>& bounds, Writer write) {
    tinygltf::Accessor acc;
    acc.bufferView = addView(count * components * sizeof(float), kArrayBuffer, std::move(write));
    acc.componentType = kFloat;
    acc.count = count;
    acc.type = components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC2;
    if (bounds) {
      acc.minValues.assign(bounds->lo.begin(), bounds->lo.end());
      acc.maxValues.assign(bounds->hi.begin(), bounds->hi.end());
    }
    model_.accessors.push_back(acc);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  size_t size() const { return size_; }

  // Writes every piece at its offset, zero-padded between them; a piece that writes other than
  // its length would shift every view after it, so it is caught here.
  void writeTo(std::ostream& out, const fs::path& path) const {
    size_t at = 0;
    for (const Piece& piece : pieces_) {
      static constexpr char kZeros[4] = {};
      out.write(kZeros, static_cast<std::streamsize>(piece.offset - at));
      const std::streamoff before = out.tellp();
      piece.write(out);
      if (!out || size_t(out.tellp() - before) != piece.bytes)
        throw std::runtime_error(path.string() + ": cannot write the glb's buffer view at byte " +
                                 std::to_string(piece.offset));
      at = piece.offset + piece.bytes;
    }
  }

 private:
  struct Piece {
    size_t offset = 0, bytes = 0;
    Writer write;
  };
  tinygltf::Model& model_;
  std::vector<Piece> pieces_;
  size_t size_ = 0;
};

std::string sniffMimeType(const std::vector<unsigned char>& b) {
  if (b.size() >= 8 && std::memcmp(b.data(), "\x89PNG", 4) == 0) return "image/png";
  if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return "image/jpeg";
  if (b.size() >= 12 && std::memcmp(b.data() + 8, "WEBP", 4) == 0) return "image/webp";
  if (b.size() >= 12 && std::memcmp(b.data() + 1, "KTX 20", 6) == 0) return "image/ktx2";
  return "application/octet-stream";
}

void copyImages(const tinygltf::Model& src, tinygltf::Model& out, BinLayout& bin) {
  for (const tinygltf::Image& image : src.images) {
    tinygltf::Image copy;
    copy.name = image.name;
    copy.extras = image.extras;
    copy.extensions = image.extensions;
    copy.mimeType = image.mimeType.empty() ? sniffMimeType(image.image) : image.mimeType;
    const std::vector<unsigned char>& bytes = image.image;
    copy.bufferView = bin.addView(bytes.size(), 0, [&bytes](std::ostream& o) {
      o.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    });
    out.images.push_back(std::move(copy));
  }
}

template <class Named>
void dropGeometryExtensions(Named& object) {
  for (const std::string& name : kDroppedExtensions) object.extensions.erase(name);
}

void copyNodeTree(const tinygltf::Model& src, tinygltf::Model& out) {
  out.scenes = src.scenes;
  out.defaultScene = src.defaultScene;
  out.nodes = src.nodes;
  for (tinygltf::Node& node : out.nodes) {
    node.mesh = -1;  // reassigned to the rebuilt meshes
    node.skin = -1;
    node.weights.clear();
    dropGeometryExtensions(node);
  }
  out.cameras = src.cameras;
  // Lights stay in the raw root extension (model.lights left empty), so every field of the
  // source's KHR_lights_punctual survives, including ones tinygltf does not model.
  out.extensions = src.extensions;
  for (const std::string& e : src.extensionsUsed)
    if (!kDroppedExtensions.count(e)) out.extensionsUsed.push_back(e);
  for (const std::string& e : src.extensionsRequired)
    if (!kDroppedExtensions.count(e)) out.extensionsRequired.push_back(e);
  out.extras = src.extras;
}

// The bytes of one EXT_lights_ies profile of the source: its file beside the source (the
// importer's confinement again) or its bufferView. Empty when it cannot be had.
std::string iesProfileBytes(const tinygltf::Model& src, const fs::path& source, const Value& light) {
  if (!light.IsObject()) return {};
  if (light.Has("uri") && light.Get("uri").IsString()) {
    const std::string uri = light.Get("uri").Get<std::string>();
    if (uri.rfind("data:", 0) == 0 || referenceEscape(uri)) return {};
    const fs::path folder = fs::weakly_canonical(fs::absolute(source)).parent_path();
    const fs::path path = folder / percentDecode(uri);
    if (!isInsideFolder(folder, path)) return {};
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }
  if (!light.Has("bufferView") || !light.Get("bufferView").IsInt()) return {};
  const int v = light.Get("bufferView").GetNumberAsInt();
  if (v < 0 || static_cast<size_t>(v) >= src.bufferViews.size()) return {};
  const tinygltf::BufferView& view = src.bufferViews[static_cast<size_t>(v)];
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= src.buffers.size()) return {};
  const auto& data = src.buffers[static_cast<size_t>(view.buffer)].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) return {};
  return std::string(data.begin() + static_cast<long>(view.byteOffset),
                     data.begin() + static_cast<long>(view.byteOffset + view.byteLength));
}

// scene.glb lives in the output folder with buffers of its own: a profile referenced by a
// relative uri or a source bufferView would dangle there, so each is embedded as a data URI.
void embedIesProfiles(const tinygltf::Model& src, const fs::path& source, tinygltf::Model& out) {
  const auto ext = out.extensions.find("EXT_lights_ies");
  if (ext == out.extensions.end() || !ext->second.IsObject() || !ext->second.Has("lights") ||
      !ext->second.Get("lights").IsArray())
    return;
  const Value& lights = ext->second.Get("lights");
  Value::Array embedded;
  for (size_t i = 0; i < lights.ArrayLen(); ++i) {
    const Value& light = lights.Get(static_cast<int>(i));
    const bool data_uri = light.IsObject() && light.Has("uri") && light.Get("uri").IsString() &&
                          light.Get("uri").Get<std::string>().rfind("data:", 0) == 0;
    const std::string bytes = data_uri ? std::string() : iesProfileBytes(src, source, light);
    if (data_uri || bytes.empty()) {
      embedded.push_back(light);
      continue;
    }
    Value::Object entry;
    if (light.Has("name")) entry["name"] = light.Get("name");
    entry["uri"] = Value("data:application/x-ies-lm-63;base64," +
                         tinygltf::base64_encode(reinterpret_cast<const unsigned char*>(bytes.data()),
                                                 static_cast<unsigned int>(bytes.size())));
    embedded.push_back(Value(std::move(entry)));
  }
  Value::Object root = ext->second.Get<Value::Object>();
  root["lights"] = Value(std::move(embedded));
  ext->second = Value(std::move(root));
}

Value lightmapExtras(int page) {
  Value::Object lightmap{{"uri", Value(lightmapPageUri(page))},
                         {"page", Value(page)},
                         {"texCoord", Value(1)},
                         {"quantity", Value(std::string(kLightmapQuantity))}};
  return Value(Value::Object{{"lightmap", Value(lightmap)}});
}

Value assetExtras(const tinygltf::Model& src, int pages) {
  Value::Array uris;
  for (int p = 0; p < pages; ++p) uris.emplace_back(lightmapPageUri(p));
  Value::Object lightmaps{
      {"texCoord", Value(1)},
      {"quantity", Value(std::string(kLightmapQuantity))},
      {"description",
       Value(std::string("Each texel holds the irradiance the surface receives (direct and "
                         "indirect, excluding its own emission) in lux, as linear Rec.709 RGB "
                         "whose luminance is the illuminance. Outgoing radiance = albedo * "
                         "texel / pi, the convention of three.js lightMap. Double-sided "
                         "materials are split into front and back geometry with their own "
                         "charts and a single-sided clone of the material."))},
      {"pages", Value(uris)}};
  Value::Object extras;
  if (src.asset.extras.IsObject())
    for (const std::string& key : src.asset.extras.Keys()) extras[key] = src.asset.extras.Get(key);
  extras["lightmaps"] = Value(lightmaps);
  return Value(extras);
}

// ---- geometry -----------------------------------------------------------------------

struct GroupKey {
  uint32_t source = 0;  // index into Scene::primitives
  int side = 0;         // 0 front, 1 back
  int page = -1;        // -1: the side has no surface (TEXCOORD_1 = 0)
  bool split = false;   // uses the single-sided clone of a double-sided material
  auto tie() const { return std::tie(source, side, page, split); }
  bool operator<(const GroupKey& o) const { return tie() < o.tie(); }
};

// One output primitive: its faces in the order they are written, each as triangle index × 2 +
// side, so that a face costs 4 bytes here rather than its vertices' attributes.
struct Group {
  std::vector<uint32_t> faces;
  bool source_uv0 = false;  // the source primitive has TEXCOORD_0
  bool normals = false;     // the source primitive has NORMAL
  Bounds3f bounds;          // of the positions as written (floats)
  size_t vertexCount() const { return faces.size() * 3; }
};

enum class Attribute { kPosition, kNormal, kTexcoord0, kTexcoord1 };

struct TriangleSite {
  int32_t polygon = -1;
  uint32_t local = 0;  // index into Polygon::triangles / local_tris
};

std::vector<TriangleSite> siteOfTriangles(const Scene& scene, const std::vector<Polygon>& polygons) {
  std::vector<TriangleSite> sites(scene.triangles.size());
  for (uint32_t p = 0; p < polygons.size(); ++p)
    for (uint32_t k = 0; k < polygons[p].triangles.size(); ++k)
      sites.at(polygons[p].triangles[k]) = {int32_t(p), k};
  return sites;
}

Vec3 localNormal(const Triangle& tri, int corner, bool has_normals) {
  const Vec3 face = glm::cross(tri.p_local[1] - tri.p_local[0], tri.p_local[2] - tri.p_local[0]);
  const Vec3 n = has_normals ? tri.n_local[corner] : face;
  const double len = glm::length(n);
  if (len > 0.0 && std::isfinite(len)) return n / len;
  const double face_len = glm::length(face);
  return face_len > 0.0 ? face / face_len : Vec3(0.0, 0.0, 1.0);
}

std::array<float, 3> floats(const Vec3& x) { return {float(x.x), float(x.y), float(x.z)}; }

// Which output primitive each side of each triangle joins (groups()), and, primitive by primitive,
// the vertex attributes written straight to the file (write()).
class GeometryBuilder {
 public:
  GeometryBuilder(const Scene& scene, const std::vector<Polygon>& polygons,
                  const Solution& solution, const Atlas& atlas,
                  const std::vector<bool>& double_sided_material)
      : scene_(scene), polygons_(polygons), solution_(solution), atlas_(atlas),
        double_sided_(double_sided_material), sites_(siteOfTriangles(scene, polygons)) {
    if (scene.triangles.size() >= (size_t{1} << 31))
      throw std::runtime_error("scene.glb: " + std::to_string(scene.triangles.size()) +
                               " triangles, more than the writer's 2^31");
  }

  std::map<GroupKey, Group> groups(GlbExportStats& stats) const {
    std::map<GroupKey, Group> groups;
    for (uint32_t s = 0; s < scene_.primitives.size(); ++s) {
      const SourcePrimitive& prim = scene_.primitives[s];
      for (uint32_t t = prim.first_triangle; t < prim.first_triangle + prim.triangle_count; ++t)
        for (int side = 0; side < 2; ++side)
          if (assign(s, t, side, groups)) {
            ++stats.triangles;
            stats.back_faces += side;
          }
    }
    return groups;
  }

  // One attribute of every vertex of `group`, three per face, as floats.
  void write(const GroupKey& key, const Group& group, Attribute attribute, std::ostream& out) const {
    const SourcePrimitive& prim = scene_.primitives[key.source];
    for (const uint32_t face : group.faces) {
      const uint32_t t = face >> 1;
      const int side = int(face & 1);
      const TriangleSite site = sites_[t];
      const int32_t surface = surfaceOf(site, side);
      const Triangle& tri = scene_.triangles[t];
      std::array<float, 9> values{};
      size_t n = 0;
      for (const int corner : cornerOrder(side)) {
        const auto put = [&](std::initializer_list<double> xs) {
          for (const double x : xs) values[n++] = float(x);
        };
        switch (attribute) {
          case Attribute::kPosition: {
            const Vec3& p = tri.p_local[corner];
            put({p.x, p.y, p.z});
            break;
          }
          case Attribute::kNormal: {
            const Vec3 nrm = localNormal(tri, corner, prim.has_normals);
            const Vec3 v = side == 0 ? nrm : -nrm;
            put({v.x, v.y, v.z});
            break;
          }
          case Attribute::kTexcoord0: {
            // glTF requires TEXCOORD_n to follow TEXCOORD_0: without source UVs, the lightmap
            // UVs serve as TEXCOORD_0 too.
            const Vec2 uv = prim.has_texcoord0 ? tri.uv0[corner] : lightmapUv(site, surface, corner);
            put({uv.x, uv.y});
            break;
          }
          case Attribute::kTexcoord1: {
            const Vec2 uv = lightmapUv(site, surface, corner);
            put({uv.x, uv.y});
            break;
          }
        }
      }
      out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(n * sizeof(float)));
    }
  }

 private:
  static std::array<int, 3> cornerOrder(int side) { return side == 0 ? std::array{0, 1, 2} : std::array{0, 2, 1}; }

  int32_t surfaceOf(const TriangleSite& site, int side) const {
    if (site.polygon < 0 || size_t(site.polygon) >= solution_.surface_of.size()) return -1;
    return solution_.surface_of[site.polygon][side];
  }

  bool assign(uint32_t source, uint32_t t, int side, std::map<GroupKey, Group>& groups) const {
    const TriangleSite site = sites_.at(t);
    const int32_t surface = surfaceOf(site, side);
    if (side == 1 && surface < 0) return false;
    const SourcePrimitive& prim = scene_.primitives[source];
    const bool split = prim.material >= 0 && size_t(prim.material) < double_sided_.size() &&
                       double_sided_[prim.material] && surfaceOf(site, 1) >= 0;
    const int page = surface >= 0 ? atlas_.chart(surface).page : -1;
    Group& g = groups[GroupKey{source, side, page, split}];
    g.source_uv0 = prim.has_texcoord0;
    g.normals = prim.has_normals;
    g.faces.push_back(t * 2 + uint32_t(side));
    const Triangle& tri = scene_.triangles[t];
    for (const int corner : cornerOrder(side)) g.bounds.add(floats(tri.p_local[corner]));
    return true;
  }

  Vec2 lightmapUv(const TriangleSite& site, int32_t surface, int corner) const {
    if (surface < 0) return Vec2(0.0);
    const Polygon& polygon = polygons_[site.polygon];
    const Vec2 st = site.local < polygon.local_tris.size()
                        ? polygon.local_tris[site.local][corner]
                        : Vec2(0.5);
    return atlas_.uv(uint32_t(surface), st.x, st.y);
  }

  const Scene& scene_;
  const std::vector<Polygon>& polygons_;
  const Solution& solution_;
  const Atlas& atlas_;
  const std::vector<bool>& double_sided_;
  std::vector<TriangleSite> sites_;
};

// The single-sided clone of each double-sided material that gets split, made on first use.
class MaterialClones {
 public:
  explicit MaterialClones(tinygltf::Model& model) : model_(model) {}
  int materialFor(int source_material, bool split) {
    if (!split || source_material < 0) return source_material;
    auto [it, inserted] = clones_.try_emplace(source_material, -1);
    if (inserted) {
      tinygltf::Material clone = model_.materials.at(source_material);
      clone.doubleSided = false;
      clone.name = (clone.name.empty() ? "material_" + std::to_string(source_material)
                                       : clone.name) +
                   " (lightmapped, single-sided)";
      model_.materials.push_back(std::move(clone));
      it->second = static_cast<int>(model_.materials.size() - 1);
    }
    return it->second;
  }

 private:
  tinygltf::Model& model_;
  std::map<int, int> clones_;
};

// The primitive's accessors, each over its own view of the BIN chunk that `geometry` writes.
tinygltf::Primitive makePrimitive(const GroupKey& key, const Group& g, int material,
                                  const GeometryBuilder& geometry, BinLayout& bin) {
  const auto attribute = [&, key](Attribute a) {
    return [&geometry, &g, key, a](std::ostream& o) { geometry.write(key, g, a, o); };
  };
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.material = material;
  prim.attributes["POSITION"] = bin.addFloats(g.vertexCount(), 3, g.bounds, attribute(Attribute::kPosition));
  if (g.normals)
    prim.attributes["NORMAL"] = bin.addFloats(g.vertexCount(), 3, std::nullopt, attribute(Attribute::kNormal));
  // Without a lightmap (a bake: false region) the primitive keeps only the source's UVs.
  if (key.page >= 0 || g.source_uv0)
    prim.attributes["TEXCOORD_0"] =
        bin.addFloats(g.vertexCount(), 2, std::nullopt, attribute(Attribute::kTexcoord0));
  if (key.page >= 0) {
    prim.attributes["TEXCOORD_1"] =
        bin.addFloats(g.vertexCount(), 2, std::nullopt, attribute(Attribute::kTexcoord1));
    prim.extras = lightmapExtras(key.page);
    prim.extensions[kLightmapExtension] = primitiveLightmapExtension(key.page);
  }
  return prim;
}

void addMeshes(const Scene& scene, const std::map<GroupKey, Group>& groups, const GeometryBuilder& geometry,
               tinygltf::Model& out, BinLayout& bin, GlbExportStats& stats) {
  MaterialClones clones(out);
  std::map<int, tinygltf::Mesh> mesh_of_node;  // ordered by node: deterministic output
  for (const auto& [key, group] : groups) {
    const SourcePrimitive& src = scene.primitives[key.source];
    if (src.node < 0 || size_t(src.node) >= out.nodes.size()) continue;
    tinygltf::Mesh& mesh = mesh_of_node[src.node];
    if (mesh.name.empty())
      mesh.name = (out.nodes[src.node].name.empty() ? "node_" + std::to_string(src.node)
                                                    : out.nodes[src.node].name) +
                  " (lightmapped)";
    mesh.primitives.push_back(
        makePrimitive(key, group, clones.materialFor(src.material, key.split), geometry, bin));
  }
  for (auto& [node, mesh] : mesh_of_node) {
    stats.primitives += mesh.primitives.size();
    out.nodes[node].mesh = static_cast<int>(out.meshes.size());
    out.meshes.push_back(std::move(mesh));
  }
  stats.meshes = out.meshes.size();
}

// ---- the glb container ------------------------------------------------------------

void writeU32(std::ostream& out, uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); }

// tinygltf 2.7 writes "zfar": 0 for infinite perspective cameras, which is invalid glTF:
// the JSON chunk is patched to leave zfar out, as the source did.
void dropZeroZfar(nlohmann::json& gltf) {
  if (!gltf.contains("cameras")) return;
  for (auto& camera : gltf["cameras"])
    if (camera.contains("perspective") && camera["perspective"].value("zfar", 1.0) == 0.0)
      camera["perspective"].erase("zfar");
}

// External images (the RGBM pages) keep their uri as it is: tinygltf would try to embed them.
bool keepImageUri(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) {
  return false;
}

// tinygltf 2.7 writes an image's mimeType only beside a bufferView; glTF allows it beside a
// uri too, and the external lightmap pages name theirs.
void addExternalImageMimeTypes(const tinygltf::Model& model, nlohmann::json& gltf) {
  for (size_t i = 0; i < model.images.size(); ++i)
    if (!model.images[i].uri.empty() && !model.images[i].mimeType.empty())
      gltf["images"][i]["mimeType"] = model.images[i].mimeType;
}

// The JSON chunk: tinygltf serialises the model (which has no buffer of its own: its bytes are
// streamed), and the one buffer, the glb's BIN chunk, is named here.
std::string jsonChunk(const tinygltf::Model& model, size_t bin_bytes, const fs::path& path) {
  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(keepImageUri, nullptr);
  if (!writer.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/false, /*writeBinary=*/false))
    throw std::runtime_error(path.string() + ": cannot serialise the glb");
  nlohmann::json gltf = nlohmann::json::parse(stream.str());
  dropZeroZfar(gltf);
  addExternalImageMimeTypes(model, gltf);
  if (bin_bytes > 0) gltf["buffers"] = nlohmann::json::array({{{"byteLength", bin_bytes}}});
  std::string json = gltf.dump();
  json.resize((json.size() + 3) & ~size_t(3), ' ');
  return json;
}

void writeGlb(const tinygltf::Model& model, const BinLayout& bin, const fs::path& path) {
  const std::string json = jsonChunk(model, bin.size(), path);
  const size_t bin_chunk = (bin.size() + 3) & ~size_t(3);
  const size_t total = 12 + 8 + json.size() + (bin.size() > 0 ? 8 + bin_chunk : 0);
  if (total > std::numeric_limits<uint32_t>::max())
    throw std::runtime_error(path.string() + ": the glb would take " + std::to_string(total) +
                             " bytes, more than the format's 4 GiB");
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream file(path, std::ios::binary);
  writeU32(file, 0x46546C67u);  // "glTF"
  writeU32(file, 2);
  writeU32(file, static_cast<uint32_t>(total));
  writeU32(file, static_cast<uint32_t>(json.size()));
  writeU32(file, 0x4E4F534Au);  // "JSON"
  file << json;
  if (bin.size() > 0) {
    writeU32(file, static_cast<uint32_t>(bin_chunk));
    writeU32(file, 0x004E4942u);  // "BIN"
    bin.writeTo(file, path);
    file.write("\0\0\0", static_cast<std::streamsize>(bin_chunk - bin.size()));
  }
  if (!file) throw std::runtime_error(path.string() + ": cannot write the glb");
}

}  // namespace

GlbExportStats writeLightmappedGlb(const Scene& scene, const std::vector<Polygon>& polygons,
                                   const Solution& solution, const Atlas& atlas,
                                   const std::vector<LightmapPageFiles>& pages,
                                   const std::vector<RegionDensity>& density, const fs::path& out_path,
                                   const std::vector<LightmapGroupPages>& light_groups) {
  tinygltf::Model src = scene.source.empty() ? synthesiseSource(scene) : loadSource(scene.source);

  tinygltf::Model out;
  out.asset.version = "2.0";
  out.asset.generator = "radiosity";
  out.asset.copyright = src.asset.copyright;
  out.asset.extras = assetExtras(src, atlas.pageCount());
  copyNodeTree(src, out);
  if (!scene.source.empty()) embedIesProfiles(src, scene.source, out);
  // The source's geometry is not copied (images already hold their bytes): its buffers go now.
  std::vector<tinygltf::Buffer>().swap(src.buffers);
  out.materials = src.materials;
  out.textures = src.textures;
  out.samplers = src.samplers;

  BinLayout bin(out);
  copyImages(src, out, bin);
  addLightmapExtension(out, pages, density, light_groups);

  std::vector<bool> double_sided;
  for (const tinygltf::Material& m : src.materials) double_sided.push_back(m.doubleSided);
  GlbExportStats stats;
  const GeometryBuilder geometry(scene, polygons, solution, atlas, double_sided);
  const auto groups = geometry.groups(stats);
  addMeshes(scene, groups, geometry, out, bin, stats);

  writeGlb(out, bin, out_path);
  return stats;
}

}  // namespace rad
