#pragma once
// Internal to the glTF import: KHR_lights_punctual and EXT_lights_ies lights at nodes.
#include "engine/scene/gltf_accessors.h"
#include "engine/scene/gltf_context.h"
#include "engine/photometry/distribution.h"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace rad::gltf {

class Lights : public ImportContext {
 public:
  Lights(const ImportContext& context, const Accessors& accessors)
      : ImportContext(context), accessors_(accessors) {}

  // A node's `extensions.KHR_lights_punctual` {light}: appends the light to scene.lights.
  void importLight(int nodeIndex, const tinygltf::Value& ext, const Mat4& world, const std::string& element);
  // A node's `extensions.EXT_lights_ies` {light, multiplier, color}, the light indexing the root
  // `extensions.EXT_lights_ies.lights[]` (uri, or bufferView + mimeType). The photometric light
  // replaces the node's KHR_lights_punctual light, if it has one.
  void importIesLight(int nodeIndex, const tinygltf::Value& ext, const Mat4& world, const std::string& element);

 private:
  using Profile = std::pair<std::shared_ptr<const photometry::PhotometricDistribution>, std::string>;

  const Profile& iesProfile(int index, const std::string& user);
  Profile embeddedProfile(const std::string& uri, const std::string& element) const;
  Profile loadIesProfile(const tinygltf::Value& light, const std::string& element) const;

  const Accessors& accessors_;
  std::vector<Profile> profiles_;  // EXT_lights_ies profiles, by index, parsed on first use
};

}  // namespace rad::gltf
