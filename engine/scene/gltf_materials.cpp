// glTF materials: reflectance from baseColorFactor × the mean of baseColorTexture, luminance
// from emissiveFactor × emissiveTexture × KHR_materials_emissive_strength.
#include "engine/scene/gltf_materials.h"

#include <stb_image.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace rad::gltf {
namespace {

// A base colour texture only contributes its mean: refuse to decode absurd declared sizes.
constexpr uint64_t kMaxImagePixels = uint64_t{1} << 26;
constexpr double kMaxReflectance = 0.999;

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

}  // namespace

void Materials::importMaterials() {
  for (size_t i = 0; i < model_.materials.size(); ++i) scene_.materials.push_back(importMaterial(i));
}

Material Materials::importMaterial(size_t index) {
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

double Materials::emissiveStrength(const tinygltf::Material& m, const std::string& element) const {
  const auto it = m.extensions.find("KHR_materials_emissive_strength");
  if (it == m.extensions.end() || !it->second.IsObject() || !it->second.Has("emissiveStrength")) return 1.0;
  const tinygltf::Value& v = it->second.Get("emissiveStrength");
  const std::string where = element + ".KHR_materials_emissive_strength";
  if (!v.IsNumber()) fail(where, "emissiveStrength is not a number");
  const double strength = finite(v.GetNumberAsDouble(), where, "emissiveStrength");
  if (strength < 0.0) fail(where, "emissiveStrength is negative");
  return strength;
}

Rgb Materials::clampReflectance(const Rgb& r, const std::string& element) {
  const Rgb clamped = glm::clamp(r, Rgb(0.0), Rgb(kMaxReflectance));
  if (clamped != r)
    warn(element, "reflectance (" + std::to_string(r.r) + ", " + std::to_string(r.g) + ", " + std::to_string(r.b) +
                       ") clamped into [0, 0.999]: a surface must absorb something");
  return clamped;
}

// Mean linear colour of a texture; nullopt (with a warning) when it cannot be had.
std::optional<Rgb> Materials::meanTexture(int texture, const std::string& element) {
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
    const auto [bytes, size] = accessors_.bufferViewBytes(image.bufferView, imageElement);
    mean = meanLinearColour(bytes, size);
  } else {
    mean = meanLinearColour(image.image.data(), image.image.size());
  }
  if (!mean) warn(imageElement, "cannot be decoded; using the factor alone");
  return mean;
}

uint32_t Materials::materialIndex(int gltfMaterial, const std::string& element) {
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

}  // namespace rad::gltf
