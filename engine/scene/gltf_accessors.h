#pragma once
// Internal to the glTF import: bounds-checked reads of buffer views and accessors. tinygltf 2.7
// does not check them, so every read goes through here.
#include "engine/scene/gltf_context.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace rad::gltf {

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
  double get(size_t i, int c) const;
};

class Accessors : public ImportContext {
 public:
  explicit Accessors(const ImportContext& context) : ImportContext(context) {}

  // Every view must fit its buffer, used or not: a view that does not is a corrupt file.
  void checkBufferViews() const;

  std::pair<const unsigned char*, size_t> bufferViewBytes(int index, const std::string& user) const;
  AccessorView accessor(int index, const std::string& user) const;
  // The accessor's elements as VECN, each component finite (instantiated for N = 2 and 3).
  template <int N>
  std::vector<glm::vec<N, double>> readVectors(int index, const std::string& user) const;
  std::vector<uint32_t> readIndices(int index, size_t vertexCount, const std::string& user) const;
};

}  // namespace rad::gltf
