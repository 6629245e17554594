// glTF 2.0 import with tinygltf. tinygltf parses the JSON and resolves buffers; everything
// this file reads from the parsed model is validated here first (indices, bounds, finite
// numbers), because tinygltf 2.7 does not bounds-check accessors and a malformed file must
// end in an InputError, never in undefined behaviour.
#include "engine/scene/gltf_import.h"

#include "engine/components.h"
#include "engine/core/safe_path.h"
#include "engine/photometry/ies.h"
#include "engine/photometry/photometry_file.h"
#include "engine/scene/luminaire.h"
#include "engine/scene/tinygltf_base64.h"

#include <tiny_gltf.h>
#include <stb_image.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string_view>

namespace rad {
namespace {

namespace fs = std::filesystem;

// tinygltf takes the file length as unsigned int.
constexpr uint64_t kMaxFileBytes = uint64_t{1} << 31;
// A base colour texture only contributes its mean: refuse to decode absurd declared sizes.
constexpr uint64_t kMaxImagePixels = uint64_t{1} << 26;
constexpr double kMaxReflectance = 0.999;

std::string indexed(std::string_view array, size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

// One line, whatever tinygltf or a file put into the text.
std::string oneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\r', '\n');
  std::string out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    if (!out.empty()) out += "; ";
    out += line;
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// File access confined to the scene's folder.

struct SceneFolder {
  fs::path root;  // canonical
  std::string refused;  // an existing file that a symlink leads outside, for the message
};

bool folderFileExists(const std::string& path, void* user) {
  auto* folder = static_cast<SceneFolder*>(user);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  if (isInsideFolder(folder->root, path)) return true;
  // tinygltf also tries the working directory; only a path below the root is a symlink escape.
  const fs::path rel = fs::path(path).lexically_normal().lexically_relative(folder->root);
  if (folder->refused.empty() && !rel.empty() && *rel.begin() != "..") folder->refused = rel.string();
  return false;
}

// No `~` or environment expansion (tinygltf's default uses wordexp): a scene must not
// name files by the importing user's environment.
std::string folderExpandPath(const std::string& path, void*) { return path; }

bool readBytes(const fs::path& path, std::vector<unsigned char>* out, std::string* err) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) {
    *err = "cannot read the file (" + ec.message() + ")";
    return false;
  }
  if (size > kMaxFileBytes) {
    *err = "file is larger than 2 GiB";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  out->resize(size);
  if (!in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size))) {
    *err = "cannot read the file";
    return false;
  }
  return true;
}

bool folderReadFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                    void* user) {
  const auto* folder = static_cast<const SceneFolder*>(user);
  if (!isInsideFolder(folder->root, path)) {
    *err = "refused: leads outside the scene folder";
    return false;
  }
  return readBytes(path, out, err);
}

bool refuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  *err = "the importer never writes files";
  return false;
}

// Images are decoded later, and only those a material uses. Images inside a buffer view are
// left alone here: tinygltf hands them over without checking the view against its buffer.
bool keepImageBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void*) {
  image->as_is = true;
  if (image->bufferView < 0 && bytes != nullptr && size > 0) image->image.assign(bytes, bytes + size);
  return true;
}

// The JSON text of a .gltf, or the JSON chunk of a .glb (empty when the header is broken:
// tinygltf then reports the problem).
std::string jsonText(const std::vector<unsigned char>& bytes, bool binary) {
  if (!binary) return std::string(bytes.begin(), bytes.end());
  if (bytes.size() < 20) return {};
  uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  if (std::memcmp(bytes.data() + 16, "JSON", 4) != 0 || length > bytes.size() - 20) return {};
  return std::string(bytes.begin() + 20, bytes.begin() + 20 + length);
}

// Checks every external reference before tinygltf opens anything, so that a refusal names
// the element; the confined file callbacks stay as the second line (symlinks).
void checkExternalUris(const std::string& file, const std::string& json) {
  const nlohmann::json doc = nlohmann::json::parse(json, nullptr, false);
  if (!doc.is_object()) return;
  for (const char* array : {"buffers", "images"}) {
    const auto it = doc.find(array);
    if (it == doc.end() || !it->is_array()) continue;
    for (size_t i = 0; i < it->size(); ++i) {
      const auto& item = (*it)[i];
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string uri = item["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      if (const auto why = referenceEscape(uri))
        throw InputError(file + ": " + indexed(array, i) + ": uri \"" + uri + "\" " + *why);
    }
  }
}

bool looksLikeJsonObject(const std::vector<unsigned char>& bytes) {
  size_t i = 0;
  if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3;
  while (i < bytes.size() && std::isspace(bytes[i])) ++i;
  return i < bytes.size() && bytes[i] == '{';
}

tinygltf::Model parseModel(const fs::path& path, const std::string& file, Scene& scene) {
  std::vector<unsigned char> bytes;
  std::string err;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(file + ": file: does not exist or is not a file");
  if (!readBytes(path, &bytes, &err)) throw InputError(file + ": file: " + err);
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (!binary && !looksLikeJsonObject(bytes))
    throw InputError(file + ": file: not a glTF file (neither GLB nor glTF JSON)");
  checkExternalUris(file, jsonText(bytes, binary));

  SceneFolder folder{fs::weakly_canonical(fs::absolute(path)).parent_path(), {}};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&folderFileExists, &folderExpandPath, &folderReadFile, &refuseWrite, &folder});
  loader.SetImageLoader(&keepImageBytes, nullptr);
  tinygltf::Model model;
  std::string warn;
  const std::string base = folder.root.string();
  const auto size = static_cast<unsigned int>(bytes.size());
  const bool ok = binary
      ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), size, base)
      : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                   size, base);
  if (!folder.refused.empty())
    throw InputError(file + ": uri: \"" + folder.refused + "\" resolves outside the scene folder (symlink); refused");
  if (!ok) throw InputError(file + ": glTF: " + oneLine(err.empty() ? "cannot be parsed" : err));
  if (!warn.empty()) scene.warnings.push_back(file + ": " + oneLine(warn));
  return model;
}

// ---------------------------------------------------------------------------------------
// Validated accessor reads.

size_t componentBytes(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

int componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}

template <typename T>
T load(const unsigned char* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

// A bounds-checked window onto one accessor's elements. No bytes: the spec's all-zero
// accessor (no bufferView).
struct AccessorView {
  const unsigned char* bytes = nullptr;
  size_t count = 0;
  size_t stride = 0;
  int component_type = 0;
  int components = 0;
  bool normalized = false;

  // Component c of element i as a double; normalized integers per glTF 3.11.
  double get(size_t i, int c) const {
    if (bytes == nullptr) return 0.0;
    const unsigned char* p = bytes + i * stride + static_cast<size_t>(c) * componentBytes(component_type);
    switch (component_type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double v = load<int8_t>(p);
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const double v = load<uint8_t>(p);
        return normalized ? v / 255.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const double v = load<int16_t>(p);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const double v = load<uint16_t>(p);
        return normalized ? v / 65535.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load<uint32_t>(p);
      default: return load<float>(p);
    }
  }
};

struct Vertices {
  std::vector<Vec3> position;
  std::vector<Vec3> normal;  // empty when absent
  std::vector<Vec2> uv0;     // empty when absent
};

// Mirror a triangle so that its world winding stays counter-clockwise from the front.
void swapWinding(Triangle& t) {
  std::swap(t.p[1], t.p[2]);
  std::swap(t.p_local[1], t.p_local[2]);
  std::swap(t.n_local[1], t.n_local[2]);
  std::swap(t.uv0[1], t.uv0[2]);
}

// Zero area relative to the triangle's size: collinear vertices give a rounding-level cross.
bool isDegenerate(const Triangle& t) {
  const Vec3 e0 = t.p[1] - t.p[0], e1 = t.p[2] - t.p[0], e2 = t.p[2] - t.p[1];
  const double longest2 = std::max({glm::dot(e0, e0), glm::dot(e1, e1), glm::dot(e2, e2)});
  const double cross = glm::length(glm::cross(e0, e1));
  return !(cross > 1e-12 * longest2);
}

// Triangles of a primitive as vertex-index triples, per glTF 3.7.2.1 (strip and fan orders).
std::vector<std::array<uint32_t, 3>> assembleTriangles(int mode, const std::vector<uint32_t>& idx) {
  std::vector<std::array<uint32_t, 3>> tris;
  const size_t n = idx.size();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    for (size_t i = 0; i + 2 < n; i += 3) tris.push_back({idx[i], idx[i + 1], idx[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < n; ++i)
      tris.push_back({idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 0; i + 2 < n; ++i) tris.push_back({idx[i + 1], idx[i + 2], idx[0]});
  }
  return tris;
}

double srgbToLinear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

struct StbiFree {
  void operator()(void* p) const { stbi_image_free(p); }
};

// Mean linear RGB of an sRGB-encoded image, or nullopt when it cannot be decoded.
std::optional<Rgb> meanLinearColour(const unsigned char* bytes, size_t size) {
  if (bytes == nullptr || size == 0 || size > static_cast<size_t>(std::numeric_limits<int>::max()))
    return std::nullopt;
  const int len = static_cast<int>(size);
  int w = 0, h = 0, comp = 0;
  if (!stbi_info_from_memory(bytes, len, &w, &h, &comp) || w <= 0 || h <= 0 ||
      static_cast<uint64_t>(w) * static_cast<uint64_t>(h) > kMaxImagePixels)
    return std::nullopt;
  const bool wide = stbi_is_16_bit_from_memory(bytes, len);
  const double scale = wide ? 65535.0 : 255.0;
  std::unique_ptr<void, StbiFree> pixels(
      wide ? static_cast<void*>(stbi_load_16_from_memory(bytes, len, &w, &h, &comp, 3))
           : static_cast<void*>(stbi_load_from_memory(bytes, len, &w, &h, &comp, 3)));
  if (!pixels) return std::nullopt;
  // A lookup table per code value: the sRGB curve is the cost, not the sum.
  std::vector<double> linear(wide ? 65536 : 256);
  for (size_t v = 0; v < linear.size(); ++v) linear[v] = srgbToLinear(static_cast<double>(v) / scale);
  const size_t values = static_cast<size_t>(w) * static_cast<size_t>(h) * 3;
  Rgb sum(0.0);
  for (size_t i = 0; i < values; ++i) {
    const size_t code = wide ? static_cast<const uint16_t*>(pixels.get())[i]
                             : static_cast<const uint8_t*>(pixels.get())[i];
    sum[static_cast<int>(i % 3)] += linear[code];
  }
  return sum / (static_cast<double>(values) / 3.0);
}

// ---------------------------------------------------------------------------------------

class Importer {
 public:
  Importer(const tinygltf::Model& model, std::string file, Scene& scene)
      : model_(model), file_(std::move(file)), scene_(scene) {}

  void run() {
    checkRequiredExtensions();
    checkBufferViews();
    importMaterials();
    importNodeTree();
    if (scene_.triangles.empty()) fail("scene", "no geometry (no triangles to light)");
  }

 private:
  [[noreturn]] void fail(const std::string& element, const std::string& what) const {
    throw InputError(file_ + ": " + element + ": " + what);
  }
  void warn(const std::string& element, const std::string& what) {
    scene_.warnings.push_back(file_ + ": " + element + ": " + what);
  }

  double finite(double x, const std::string& element, const char* what) const {
    if (!std::isfinite(x)) fail(element, std::string(what) + " is not a finite number");
    return x;
  }
  void checkFinite(const std::vector<double>& values, const std::string& element, const char* what) const {
    for (const double x : values) finite(x, element, what);
  }

  void checkRequiredExtensions() const {
    static constexpr std::string_view kSupported[] = {
        "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_mesh_quantization",
        "KHR_texture_transform", "KHR_materials_unlit", "EXT_lights_ies"};
    for (const auto& ext : model_.extensionsRequired)
      if (std::find(std::begin(kSupported), std::end(kSupported), ext) == std::end(kSupported))
        fail("extensionsRequired", "extension " + ext + " is not supported");
  }

  // Every view must fit its buffer, used or not: a view that does not is a corrupt file.
  void checkBufferViews() const {
    for (size_t i = 0; i < model_.bufferViews.size(); ++i) bufferViewBytes(static_cast<int>(i), "bufferViews");
  }

  // ---- materials

  void importMaterials() {
    for (size_t i = 0; i < model_.materials.size(); ++i) scene_.materials.push_back(importMaterial(i));
  }

  Material importMaterial(size_t index) {
    const tinygltf::Material& m = model_.materials[index];
    const std::string element = indexed("materials", index);
    Material out;
    out.name = m.name.empty() ? element : m.name;
    out.double_sided = m.doubleSided;

    const auto& base = m.pbrMetallicRoughness.baseColorFactor;
    if (base.size() != 4) fail(element, "baseColorFactor must have 4 components");
    checkFinite(base, element, "baseColorFactor");
    Rgb reflectance(base[0], base[1], base[2]);
    if (const auto mean = meanTexture(m.pbrMetallicRoughness.baseColorTexture.index, element)) reflectance *= *mean;
    // The warning names the material by index and by name: the index finds it in the file, the
    // name is what a designer knows it by.
    out.reflectance = clampReflectance(reflectance, m.name.empty() ? element : element + " \"" + m.name + "\"");

    const auto& emissive = m.emissiveFactor;
    if (!emissive.empty() && emissive.size() != 3) fail(element, "emissiveFactor must have 3 components");
    checkFinite(emissive, element, "emissiveFactor");
    Rgb luminance = emissive.empty() ? Rgb(0.0) : Rgb(emissive[0], emissive[1], emissive[2]);
    if (glm::any(glm::lessThan(luminance, Rgb(0.0)))) fail(element, "emissiveFactor is negative");
    if (const auto mean = meanTexture(m.emissiveTexture.index, element)) luminance *= *mean;
    out.luminance = luminance * emissiveStrength(m, element);
    // Each number finite is not enough: a factor near 1e308 times a strength above 1 overflows.
    if (!isFinite(out.luminance)) fail(element, "emissiveFactor × emissiveStrength is not a finite number");
    return out;
  }

  double emissiveStrength(const tinygltf::Material& m, const std::string& element) const {
    const auto it = m.extensions.find("KHR_materials_emissive_strength");
    if (it == m.extensions.end() || !it->second.IsObject() || !it->second.Has("emissiveStrength")) return 1.0;
    const tinygltf::Value& v = it->second.Get("emissiveStrength");
    const std::string where = element + ".KHR_materials_emissive_strength";
    if (!v.IsNumber()) fail(where, "emissiveStrength is not a number");
    const double strength = finite(v.GetNumberAsDouble(), where, "emissiveStrength");
    if (strength < 0.0) fail(where, "emissiveStrength is negative");
    return strength;
  }

  Rgb clampReflectance(const Rgb& r, const std::string& element) {
    const Rgb clamped = glm::clamp(r, Rgb(0.0), Rgb(kMaxReflectance));
    if (clamped != r)
      warn(element, "reflectance (" + std::to_string(r.r) + ", " + std::to_string(r.g) + ", " + std::to_string(r.b) +
                         ") clamped into [0, 0.999]: a surface must absorb something");
    return clamped;
  }

  // Mean linear colour of a texture; nullopt (with a warning) when it cannot be had.
  std::optional<Rgb> meanTexture(int texture, const std::string& element) {
    if (texture < 0) return std::nullopt;
    if (static_cast<size_t>(texture) >= model_.textures.size()) fail(element, "texture " + std::to_string(texture) + " does not exist");
    const int source = model_.textures[static_cast<size_t>(texture)].source;
    if (source < 0 || static_cast<size_t>(source) >= model_.images.size()) {
      warn(indexed("textures", static_cast<size_t>(texture)), "no image the importer can read; using the factor alone");
      return std::nullopt;
    }
    const tinygltf::Image& image = model_.images[static_cast<size_t>(source)];
    const std::string imageElement = indexed("images", static_cast<size_t>(source));
    std::optional<Rgb> mean;
    if (image.bufferView >= 0) {
      const auto [bytes, size] = bufferViewBytes(image.bufferView, imageElement);
      mean = meanLinearColour(bytes, size);
    } else {
      mean = meanLinearColour(image.image.data(), image.image.size());
    }
    if (!mean) warn(imageElement, "cannot be decoded; using the factor alone");
    return mean;
  }

  // ---- buffers and accessors

  std::pair<const unsigned char*, size_t> bufferViewBytes(int index, const std::string& user) const {
    if (index < 0 || static_cast<size_t>(index) >= model_.bufferViews.size())
      fail(user, "bufferView " + std::to_string(index) + " does not exist");
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<size_t>(index)];
    const std::string element = indexed("bufferViews", static_cast<size_t>(index));
    if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model_.buffers.size())
      fail(element, "buffer " + std::to_string(view.buffer) + " does not exist");
    const auto& data = model_.buffers[static_cast<size_t>(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
      fail(element, "byteOffset + byteLength exceeds the buffer's " + std::to_string(data.size()) + " bytes");
    return {data.data() + view.byteOffset, view.byteLength};
  }

  AccessorView accessor(int index, const std::string& user) const {
    if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size())
      fail(user, "accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[static_cast<size_t>(index)];
    const std::string element = indexed("accessors", static_cast<size_t>(index));
    if (a.sparse.isSparse) fail(element, "sparse accessors are not supported");
    AccessorView view;
    view.count = a.count;
    view.component_type = a.componentType;
    view.components = componentCount(a.type);
    view.normalized = a.normalized;
    const size_t component = componentBytes(a.componentType);
    if (component == 0) fail(element, "componentType " + std::to_string(a.componentType) + " is not valid here");
    if (view.components == 0) fail(element, "type is not valid here");
    const size_t elementBytes = component * static_cast<size_t>(view.components);
    if (a.bufferView < 0) return view;  // all zeros (glTF 3.6.2.1)
    const auto [bytes, length] = bufferViewBytes(a.bufferView, element);
    const size_t declared = model_.bufferViews[static_cast<size_t>(a.bufferView)].byteStride;
    if (declared != 0 && (declared < elementBytes || declared % component != 0))
      fail(element, "byteStride " + std::to_string(declared) + " does not fit the element size");
    view.stride = declared != 0 ? declared : elementBytes;
    // byteOffset + stride·(count − 1) + elementBytes ≤ byteLength, without overflow.
    if (a.count > 0) {
      const bool fits = a.byteOffset <= length && elementBytes <= length - a.byteOffset &&
                        (a.count - 1) <= (length - a.byteOffset - elementBytes) / view.stride;
      if (!fits) fail(element, "reads past the end of its bufferView (" + std::to_string(length) + " bytes)");
    }
    view.bytes = bytes + a.byteOffset;
    return view;
  }

  template <int N>
  std::vector<glm::vec<N, double>> readVectors(int index, const std::string& user) const {
    const AccessorView view = accessor(index, user);
    const std::string element = indexed("accessors", static_cast<size_t>(index));
    if (view.components != N) fail(element, "must be VEC" + std::to_string(N) + " for " + user);
    std::vector<glm::vec<N, double>> out(view.count);
    for (size_t i = 0; i < view.count; ++i)
      for (int c = 0; c < N; ++c) {
        const double x = view.get(i, c);
        if (!std::isfinite(x)) fail(element, "element " + std::to_string(i) + " is not finite");
        out[i][c] = x;
      }
    return out;
  }

  std::vector<uint32_t> readIndices(int index, size_t vertexCount, const std::string& user) const {
    const AccessorView view = accessor(index, user);
    const std::string element = indexed("accessors", static_cast<size_t>(index));
    const int type = view.component_type;
    if (view.components != 1 || !(type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                  type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                                  type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      fail(element, "indices must be SCALAR unsigned byte, short or int");
    std::vector<uint32_t> out(view.count);
    for (size_t i = 0; i < view.count; ++i) {
      const double v = view.get(i, 0);
      if (!(v < static_cast<double>(vertexCount)))
        fail(element, "index " + std::to_string(static_cast<uint64_t>(v)) + " at " + std::to_string(i) +
                          " is not below the vertex count " + std::to_string(vertexCount));
      out[i] = static_cast<uint32_t>(v);
    }
    return out;
  }

  // ---- node tree

  std::vector<int> rootNodes() {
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

  Mat4 localTransform(const tinygltf::Node& n, const std::string& element) const {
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
  void importNodeTree() {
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
      const uint32_t region = nodeRegion(node, element, parent_region);
      importNodeContent(index, node, world, element, region);
      for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) stack.push_back({*c, world, region});
    }
  }

  // ---- region parameters: node extras {"radiosity": {"tolerance": T, "basis": NAME, "bake": B}}

  // The region of a node: its parent's, or a new one when its extras set parameters (the
  // parent's with these overriding).
  uint32_t nodeRegion(const tinygltf::Node& node, const std::string& element, uint32_t parent_region) {
    if (!node.extras.IsObject() || !node.extras.Has("radiosity")) return parent_region;
    const std::string where = element + (node.name.empty() ? "" : " '" + node.name + "'") + ".extras.radiosity";
    const tinygltf::Value& params = node.extras.Get("radiosity");
    if (!params.IsObject()) fail(where, "must be an object {\"tolerance\": T, \"basis\": NAME, \"bake\": BOOL}");
    Region region = scene_.regions[parent_region];
    region.node = node.name.empty() ? element : node.name;
    for (const std::string& key : params.Keys()) readRegionKey(region, key, params.Get(key), where + "." + key);
    scene_.regions.push_back(std::move(region));
    return static_cast<uint32_t>(scene_.regions.size() - 1);
  }

  void readRegionKey(Region& region, const std::string& key, const tinygltf::Value& v, const std::string& where) const {
    if (key == "tolerance") {
      if (!v.IsNumber()) fail(where, "expected a number");
      const double tolerance = v.GetNumberAsDouble();
      if (!std::isfinite(tolerance) || tolerance <= 0.0) fail(where, "must be a positive finite number");
      region.tolerance = tolerance;
    } else if (key == "basis") {
      if (!v.IsString()) fail(where, "expected a string (available: " + joinedNames(componentNames("basis")) + ")");
      try {
        region.basis = basisNamed(v.Get<std::string>());
      } catch (const OptionValueError& e) {
        fail(where, e.what());
      }
    } else if (key == "bake") {
      if (!v.IsBool()) fail(where, "expected true or false");
      region.bake = v.Get<bool>();
    } else {
      fail(where, "unknown key (valid: tolerance, basis, bake)");
    }
  }

  void importNodeContent(int index, const tinygltf::Node& node, const Mat4& world, const std::string& element,
                         uint32_t region) {
    if (node.mesh >= 0) {
      if (static_cast<size_t>(node.mesh) >= model_.meshes.size()) fail(element, "mesh " + std::to_string(node.mesh) + " does not exist");
      const auto& mesh = model_.meshes[static_cast<size_t>(node.mesh)];
      for (size_t p = 0; p < mesh.primitives.size(); ++p)
        importPrimitive(index, node.mesh, static_cast<int>(p), world, region);
    }
    if (node.camera >= 0) importCamera(node.camera, world, element);
    const auto light = node.extensions.find("KHR_lights_punctual");
    if (light != node.extensions.end()) importLight(index, light->second, world, element);
    const auto ies = node.extensions.find("EXT_lights_ies");
    if (ies != node.extensions.end()) importIesLight(index, ies->second, world, element);
  }

  // ---- EXT_lights_ies: root `extensions.EXT_lights_ies.lights[]` (uri, or bufferView +
  // mimeType), node `extensions.EXT_lights_ies` {light, multiplier, color}.

  void importIesLight(int nodeIndex, const tinygltf::Value& ext, const Mat4& world, const std::string& element) {
    const std::string where = element + ".EXT_lights_ies";
    if (!ext.IsObject() || !ext.Has("light") || !ext.Get("light").IsInt()) fail(where, "light must be an index");
    const int index = ext.Get("light").GetNumberAsInt();
    double multiplier = 1.0;
    if (ext.Has("multiplier")) {
      if (!ext.Get("multiplier").IsNumber()) fail(where, "multiplier is not a number");
      multiplier = finite(ext.Get("multiplier").GetNumberAsDouble(), where, "multiplier");
      if (multiplier < 0.0) fail(where, "multiplier is negative");
    }
    Rgb colour(1.0);
    if (ext.Has("color")) {
      const tinygltf::Value& c = ext.Get("color");
      if (!c.IsArray() || c.ArrayLen() != 3) fail(where, "color must have 3 numbers");
      for (int k = 0; k < 3; ++k) {
        if (!c.Get(k).IsNumber()) fail(where, "color must have 3 numbers");
        colour[k] = finite(c.Get(k).GetNumberAsDouble(), where, "color");
      }
      if (glm::any(glm::lessThan(colour, Rgb(0.0)))) fail(where, "color is negative");
    }
    const auto& [distribution, source] = iesProfile(index, where);
    // A node may carry a KHR_lights_punctual light as well, for viewers without this
    // extension: the profile replaces it.
    const auto replaced = std::find_if(scene_.lights.begin(), scene_.lights.end(),
                                       [&](const PunctualLight& l) { return l.node == nodeIndex; });
    if (replaced != scene_.lights.end()) {
      warn(where, "the node also has a KHR_lights_punctual light; the IES profile replaces it");
      scene_.lights.erase(replaced);
    }
    const std::string name = model_.nodes[static_cast<size_t>(nodeIndex)].name;
    scene_.lights.push_back(photometricLight(name.empty() ? element : name, nodeIndex, world, distribution, colour,
                                             multiplier, source, file_ + ": " + where));
  }

  using Profile = std::pair<std::shared_ptr<const photometry::PhotometricDistribution>, std::string>;

  // Each profile is parsed once, when a node first uses it.
  const Profile& iesProfile(int index, const std::string& user) {
    const auto root = model_.extensions.find("EXT_lights_ies");
    if (root == model_.extensions.end() || !root->second.IsObject() || !root->second.Has("lights") ||
        !root->second.Get("lights").IsArray())
      fail(user, "light " + std::to_string(index) + " does not exist (no extensions.EXT_lights_ies.lights)");
    const tinygltf::Value& lights = root->second.Get("lights");
    if (index < 0 || static_cast<size_t>(index) >= lights.ArrayLen())
      fail(user, "light " + std::to_string(index) + " does not exist");
    if (profiles_.empty()) profiles_.resize(lights.ArrayLen());
    Profile& profile = profiles_[static_cast<size_t>(index)];
    if (!profile.first) profile = loadIesProfile(lights.Get(index), "EXT_lights_ies.lights[" + std::to_string(index) + "]");
    return profile;
  }

  // data:[<mime>][;base64],<bytes>: how scene.glb carries its profiles.
  Profile embeddedProfile(const std::string& uri, const std::string& element) const {
    const size_t comma = uri.find(',');
    if (comma == std::string::npos || uri.substr(0, comma).find(";base64") == std::string::npos)
      fail(element, "a data: uri must be base64");
    const std::string bytes = tinygltf::base64_decode(uri.substr(comma + 1));
    const fs::path name = file_ + "#" + element;
    return {std::make_shared<const photometry::PhotometricDistribution>(photometry::parseIes(bytes, name)), name.string()};
  }

  Profile loadIesProfile(const tinygltf::Value& light, const std::string& element) const {
    if (!light.IsObject()) fail(element, "must be an object");
    if (light.Has("uri")) {
      if (!light.Get("uri").IsString()) fail(element, "uri must be a string");
      const std::string uri = light.Get("uri").Get<std::string>();
      if (uri.rfind("data:", 0) == 0) return embeddedProfile(uri, element);
      if (const auto why = referenceEscape(uri)) fail(element, "uri \"" + uri + "\" " + *why);
      const fs::path folder = fs::weakly_canonical(fs::absolute(fs::path(file_))).parent_path();
      const fs::path path = folder / percentDecode(uri);
      std::error_code ec;
      if (fs::exists(path, ec) && !isInsideFolder(folder, path))
        fail(element, "uri \"" + uri + "\" resolves outside the scene folder (symlink); refused");
      try {
        return {std::make_shared<const photometry::PhotometricDistribution>(photometry::loadPhotometry(path)), path.string()};
      } catch (const InputError& e) {
        fail(element, std::string("uri \"") + uri + "\": " + e.what());
      }
    }
    if (!light.Has("bufferView") || !light.Get("bufferView").IsInt()) fail(element, "needs a uri or a bufferView");
    if (!light.Has("mimeType") || !light.Get("mimeType").IsString() ||
        light.Get("mimeType").Get<std::string>() != "application/x-ies-lm-63")
      fail(element, "a bufferView profile needs mimeType \"application/x-ies-lm-63\"");
    const auto [bytes, size] = bufferViewBytes(light.Get("bufferView").GetNumberAsInt(), element);
    // Named after the glTF file, so that messages point into it and a TILT file is looked
    // for beside it.
    const fs::path name = file_ + "#" + element;
    const std::string_view text(reinterpret_cast<const char*>(bytes), size);
    return {std::make_shared<const photometry::PhotometricDistribution>(photometry::parseIes(text, name)), name.string()};
  }

  // ---- geometry

  uint32_t materialIndex(int gltfMaterial, const std::string& element) {
    if (gltfMaterial >= 0) {
      if (static_cast<size_t>(gltfMaterial) >= model_.materials.size())
        fail(element, "material " + std::to_string(gltfMaterial) + " does not exist");
      return static_cast<uint32_t>(gltfMaterial);
    }
    if (!default_material_) {
      // glTF's default material: baseColorFactor 1, which no physical surface reaches.
      Material m;
      m.name = "default";
      m.reflectance = Rgb(kMaxReflectance);
      scene_.materials.push_back(m);
      default_material_ = static_cast<uint32_t>(scene_.materials.size() - 1);
      warn(element, "no material: glTF's default (base colour 1) clamped to reflectance 0.999");
    }
    return *default_material_;
  }

  Vertices readVertices(const tinygltf::Primitive& prim, const std::string& element) const {
    Vertices v;
    v.position = readVectors<3>(prim.attributes.at("POSITION"), element + ".POSITION");
    if (const auto n = prim.attributes.find("NORMAL"); n != prim.attributes.end()) {
      v.normal = readVectors<3>(n->second, element + ".NORMAL");
      if (v.normal.size() != v.position.size()) fail(element, "NORMAL and POSITION counts differ");
    }
    if (const auto t = prim.attributes.find("TEXCOORD_0"); t != prim.attributes.end()) {
      v.uv0 = readVectors<2>(t->second, element + ".TEXCOORD_0");
      if (v.uv0.size() != v.position.size()) fail(element, "TEXCOORD_0 and POSITION counts differ");
    }
    return v;
  }

  // All attributes of a primitive describe the same vertices (glTF 3.7.2.1).
  void checkAttributeCounts(const tinygltf::Primitive& prim, const std::string& element) const {
    const size_t count = accessor(prim.attributes.at("POSITION"), element + ".POSITION").count;
    for (const auto& [name, index] : prim.attributes)
      if (accessor(index, element + "." + name).count != count)
        fail(element, "attribute " + name + " has a different count than POSITION");
  }

  void importPrimitive(int node, int mesh, int primitive, const Mat4& world, uint32_t region) {
    const tinygltf::Primitive& prim = model_.meshes[static_cast<size_t>(mesh)].primitives[static_cast<size_t>(primitive)];
    const std::string element = indexed("meshes", static_cast<size_t>(mesh)) + "." +
                                indexed("primitives", static_cast<size_t>(primitive));
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode <= TINYGLTF_MODE_LINE_STRIP) {
      warn(element, "points and lines carry no area; skipped");
      return;
    }
    if (mode > TINYGLTF_MODE_TRIANGLE_FAN) fail(element, "mode " + std::to_string(mode) + " is not valid");
    if (prim.attributes.count("POSITION") == 0) {
      warn(element, "no POSITION; skipped");
      return;
    }
    checkAttributeCounts(prim, element);
    const Vertices v = readVertices(prim, element);
    std::vector<uint32_t> indices;
    if (prim.indices >= 0) {
      indices = readIndices(prim.indices, v.position.size(), element + ".indices");
    } else {
      indices.resize(v.position.size());
      for (size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<uint32_t>(i);
    }
    if (mode == TINYGLTF_MODE_TRIANGLES && indices.size() % 3 != 0)
      warn(element, "vertex count is not a multiple of 3; the rest is ignored");

    SourcePrimitive source;
    source.node = node;
    source.mesh = mesh;
    source.primitive = primitive;
    source.material = prim.material;
    source.material_id = materialIndex(prim.material, element);
    source.world = world;
    source.has_normals = !v.normal.empty();
    source.has_texcoord0 = !v.uv0.empty();
    source.first_triangle = static_cast<uint32_t>(scene_.triangles.size());
    const auto sourceIndex = static_cast<uint32_t>(scene_.primitives.size());
    // A mirroring transform turns counter-clockwise into clockwise (glTF 3.7.4).
    const bool mirrored = glm::determinant(glm::dmat3(world)) < 0.0;

    for (const auto& tri : assembleTriangles(mode, indices)) {
      ++scene_.input_triangles;
      Triangle t;
      for (int k = 0; k < 3; ++k) {
        const uint32_t i = tri[static_cast<size_t>(k)];
        t.p_local[k] = v.position[i];
        t.p[k] = Vec3(world * glm::dvec4(v.position[i], 1.0));
        if (!isFinite(t.p[k])) fail(element, "a transformed position is not finite");
        if (!v.normal.empty()) t.n_local[k] = v.normal[i];
        if (!v.uv0.empty()) t.uv0[k] = v.uv0[i];
      }
      if (mirrored) swapWinding(t);
      if (isDegenerate(t)) continue;
      t.material = source.material_id;
      t.source = sourceIndex;
      t.region = region;
      scene_.triangles.push_back(t);
    }
    source.triangle_count = static_cast<uint32_t>(scene_.triangles.size()) - source.first_triangle;
    scene_.primitives.push_back(source);
  }

  // ---- lights and cameras

  static Vec3 transformDirection(const Mat4& world, const Vec3& d) { return glm::dmat3(world) * d; }

  Vec3 unit(const Vec3& d, const std::string& element, const char* what) const {
    const double len = glm::length(d);
    if (!(len > 0.0) || !std::isfinite(len)) fail(element, std::string(what) + " collapses under the node transform");
    return d / len;
  }

  void importLight(int nodeIndex, const tinygltf::Value& ext, const Mat4& world, const std::string& element) {
    const std::string where = element + ".KHR_lights_punctual";
    if (!ext.IsObject() || !ext.Has("light") || !ext.Get("light").IsInt()) fail(where, "light must be an index");
    const int index = ext.Get("light").GetNumberAsInt();
    if (index < 0 || static_cast<size_t>(index) >= model_.lights.size())
      fail(where, "light " + std::to_string(index) + " does not exist");
    const tinygltf::Light& in = model_.lights[static_cast<size_t>(index)];
    const std::string lightElement = "KHR_lights_punctual.lights[" + std::to_string(index) + "]";

    PunctualLight out;
    out.node = nodeIndex;
    out.name = in.name.empty() ? lightElement : in.name;
    if (in.type == "point") out.type = LightType::point;
    else if (in.type == "spot") out.type = LightType::spot;
    else if (in.type == "directional") out.type = LightType::directional;
    else {
      // A later revision of the extension may add types: skip, as the validator accepts it.
      warn(lightElement, "type \"" + in.type + "\" is not point, spot or directional; skipped");
      return;
    }

    if (!in.color.empty() && in.color.size() != 3) fail(lightElement, "color must have 3 numbers");
    checkFinite(in.color, lightElement, "color");
    const Rgb color = in.color.empty() ? Rgb(1.0) : Rgb(in.color[0], in.color[1], in.color[2]);
    const double intensity = finite(in.intensity, lightElement, "intensity");
    if (intensity < 0.0 || glm::any(glm::lessThan(color, Rgb(0.0)))) fail(lightElement, "color and intensity must not be negative");
    out.intensity = color * intensity;
    // Each finite, the product may still overflow (a colour of 1e200 times an intensity of 1e200).
    if (!isFinite(out.intensity)) fail(lightElement, "color × intensity is not a finite number");
    out.range = finite(in.range, lightElement, "range");
    if (out.range < 0.0) fail(lightElement, "range is negative");

    if (out.type == LightType::spot) {
      out.inner_cone = finite(in.spot.innerConeAngle, lightElement, "innerConeAngle");
      out.outer_cone = finite(in.spot.outerConeAngle, lightElement, "outerConeAngle");
      if (!(out.inner_cone >= 0.0 && out.inner_cone < out.outer_cone && out.outer_cone <= M_PI / 2 + 1e-12))
        fail(lightElement, "needs 0 ≤ innerConeAngle < outerConeAngle ≤ π/2");
    }
    out.position = Vec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
    out.direction = unit(transformDirection(world, Vec3(0.0, 0.0, -1.0)), element, "the light direction");
    scene_.lights.push_back(out);
  }

  void importCamera(int index, const Mat4& world, const std::string& element) {
    if (static_cast<size_t>(index) >= model_.cameras.size()) fail(element, "camera " + std::to_string(index) + " does not exist");
    const tinygltf::Camera& in = model_.cameras[static_cast<size_t>(index)];
    const std::string cameraElement = indexed("cameras", static_cast<size_t>(index));
    if (in.type != "perspective") {
      warn(cameraElement, "only perspective cameras are imported; skipped");
      return;
    }
    Camera out;
    out.name = in.name.empty() ? cameraElement : in.name;
    out.yfov = finite(in.perspective.yfov, cameraElement, "yfov");
    if (!(out.yfov > 0.0 && out.yfov < M_PI)) fail(cameraElement, "yfov must be in (0, π)");
    const double aspect = finite(in.perspective.aspectRatio, cameraElement, "aspectRatio");
    if (aspect < 0.0) fail(cameraElement, "aspectRatio is negative");
    if (aspect > 0.0) out.aspect = aspect;  // 0: not given, the viewport decides
    out.position = Vec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
    out.forward = unit(transformDirection(world, Vec3(0.0, 0.0, -1.0)), element, "the camera direction");
    // Gram–Schmidt: a non-uniform scale may skew +Y away from perpendicular.
    const Vec3 up = transformDirection(world, Vec3(0.0, 1.0, 0.0));
    out.up = unit(up - glm::dot(up, out.forward) * out.forward, element, "the camera up vector");
    scene_.cameras.push_back(out);
  }

  const tinygltf::Model& model_;
  const std::string file_;
  Scene& scene_;
  std::optional<uint32_t> default_material_;
  std::vector<Profile> profiles_;  // EXT_lights_ies profiles, by index, parsed on first use
};

}  // namespace

Scene loadGltf(const std::filesystem::path& path) {
  Scene scene;
  scene.source = path;
  const std::string file = path.string();
  const tinygltf::Model model = parseModel(path, file, scene);
  Importer(model, file, scene).run();
  return scene;
}

}  // namespace rad
