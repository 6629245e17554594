// Validated accessor reads: every index, offset, stride and count is checked against the
// buffer before a byte is read, and every value read is checked finite.
#include "engine/scene/gltf_accessors.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace rad::gltf {
namespace {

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

}  // namespace

double AccessorView::get(size_t i, int c) const {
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

void Accessors::checkBufferViews() const {
  for (size_t i = 0; i < model_.bufferViews.size(); ++i) bufferViewBytes(static_cast<int>(i), "bufferViews");
}

std::pair<const unsigned char*, size_t> Accessors::bufferViewBytes(int index, const std::string& user) const {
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

AccessorView Accessors::accessor(int index, const std::string& user) const {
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
std::vector<glm::vec<N, double>> Accessors::readVectors(int index, const std::string& user) const {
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

template std::vector<glm::vec<2, double>> Accessors::readVectors<2>(int, const std::string&) const;
template std::vector<glm::vec<3, double>> Accessors::readVectors<3>(int, const std::string&) const;

std::vector<uint32_t> Accessors::readIndices(int index, size_t vertexCount, const std::string& user) const {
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

}  // namespace rad::gltf
