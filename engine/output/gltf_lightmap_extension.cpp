#include "engine/output/gltf_lightmap_extension.h"

#include <algorithm>
#include <limits>

namespace rad {
namespace {

using nlohmann::json;

int addPageSampler(tinygltf::Model& model) {
  tinygltf::Sampler sampler;
  sampler.name = "lightmap (linear, clamped)";
  // No mipmaps: RGBM texels do not average linearly, and a page is sampled near 1:1.
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  model.samplers.push_back(sampler);
  return static_cast<int>(model.samplers.size() - 1);
}

// One of the page's PNGs (its RGBM copy, its directions) as an external image and its texture;
// returns the texture's index.
int addPageTexture(tinygltf::Model& model, const std::string& uri, int sampler) {
  tinygltf::Image image;
  image.name = uri;
  image.uri = uri;
  image.mimeType = "image/png";  // written by the glb writer beside the uri
  model.images.push_back(image);
  tinygltf::Texture texture;
  texture.name = uri;
  texture.sampler = sampler;
  texture.source = static_cast<int>(model.images.size() - 1);
  model.textures.push_back(texture);
  return static_cast<int>(model.textures.size() - 1);
}

json pageEntry(tinygltf::Model& model, const LightmapPageFiles& page, int sampler) {
  json entry = {{"hdr", page.hdr},
                {"encoded",
                 {{"texture", addPageTexture(model, page.encoded, sampler)}, {"encoding", "RGBM"}, {"range", page.range}}},
                {"width", page.width},
                {"height", page.height}};
  if (!page.checker.empty()) entry["checker"] = page.checker;
  if (!page.direction.empty())
    entry["direction"] = {{"hdr", page.direction_hdr},
                          {"texture", addPageTexture(model, page.direction, sampler)},
                          {"encoding", "0.5 + 0.5 D, world space"}};
  return entry;
}

void declareUsed(tinygltf::Model& model) {
  auto& used = model.extensionsUsed;
  if (std::find(used.begin(), used.end(), kLightmapExtension) == used.end()) used.emplace_back(kLightmapExtension);
}

}  // namespace

tinygltf::Value toGltfValue(const json& j) {
  switch (j.type()) {
    case json::value_t::boolean: return tinygltf::Value(j.get<bool>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: {
      const double v = j.get<double>();
      const bool fits = v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max();
      return fits ? tinygltf::Value(j.get<int>()) : tinygltf::Value(v);
    }
    case json::value_t::number_float: return tinygltf::Value(j.get<double>());
    case json::value_t::string: return tinygltf::Value(j.get<std::string>());
    case json::value_t::array: {
      tinygltf::Value::Array items;
      for (const json& item : j) items.push_back(toGltfValue(item));
      return tinygltf::Value(std::move(items));
    }
    case json::value_t::object: {
      tinygltf::Value::Object members;
      for (const auto& [key, item] : j.items()) members[key] = toGltfValue(item);
      return tinygltf::Value(std::move(members));
    }
    default: return tinygltf::Value();
  }
}

void addLightmapExtension(tinygltf::Model& model, const std::vector<LightmapPageFiles>& pages,
                          const std::vector<RegionDensity>& density, const std::vector<LightmapGroupPages>& groups) {
  const int sampler = pages.empty() ? -1 : addPageSampler(model);
  const auto entries = [&](const std::vector<LightmapPageFiles>& files) {
    json out = json::array();
    for (const LightmapPageFiles& page : files) out.push_back(pageEntry(model, page, sampler));
    return out;
  };
  json root = {{"quantity", kLightmapExtensionQuantity},
               {"texCoord", 1},
               {"pages", entries(pages)},
               {"texel_density", densityJson(density)}};
  if (!groups.empty()) {
    json list = json::array();
    for (const LightmapGroupPages& g : groups) list.push_back({{"name", g.name}, {"pages", entries(g.pages)}});
    root["groups"] = list;
  }
  model.extensions[kLightmapExtension] = toGltfValue(root);
  declareUsed(model);
}

tinygltf::Value primitiveLightmapExtension(int page) {
  return toGltfValue({{"page", page}, {"texCoord", 1}});
}

}  // namespace rad
