// glTF lights: KHR_lights_punctual (point, spot, directional) and EXT_lights_ies (photometric
// profiles by uri, data: uri or bufferView), placed by the node's world transform.
#include "engine/scene/gltf_lights.h"

#include "engine/core/safe_path.h"
#include "engine/photometry/ies.h"
#include "engine/photometry/photometry_file.h"
#include "engine/scene/luminaire.h"
#include "engine/scene/tinygltf_base64.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string_view>

namespace rad::gltf {

namespace fs = std::filesystem;

void Lights::importLight(int nodeIndex, const tinygltf::Value& ext, const Mat4& world, const std::string& element) {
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

void Lights::importIesLight(int nodeIndex, const tinygltf::Value& ext, const Mat4& world, const std::string& element) {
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

// Each profile is parsed once, when a node first uses it.
const Lights::Profile& Lights::iesProfile(int index, const std::string& user) {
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
Lights::Profile Lights::embeddedProfile(const std::string& uri, const std::string& element) const {
  const size_t comma = uri.find(',');
  if (comma == std::string::npos || uri.substr(0, comma).find(";base64") == std::string::npos)
    fail(element, "a data: uri must be base64");
  const std::string bytes = tinygltf::base64_decode(uri.substr(comma + 1));
  const fs::path name = file_ + "#" + element;
  return {std::make_shared<const photometry::PhotometricDistribution>(photometry::parseIes(bytes, name)), name.string()};
}

Lights::Profile Lights::loadIesProfile(const tinygltf::Value& light, const std::string& element) const {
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
  const auto [bytes, size] = accessors_.bufferViewBytes(light.Get("bufferView").GetNumberAsInt(), element);
  // Named after the glTF file, so that messages point into it and a TILT file is looked
  // for beside it.
  const fs::path name = file_ + "#" + element;
  const std::string_view text(reinterpret_cast<const char*>(bytes), size);
  return {std::make_shared<const photometry::PhotometricDistribution>(photometry::parseIes(text, name)), name.string()};
}

}  // namespace rad::gltf
