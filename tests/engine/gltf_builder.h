#pragma once
// Small glTF documents built in a test: one base64 data: URI buffer, root nodes, meshes.
#include "tests/test_paths.h"

#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace rad::test {

using nlohmann::json;
namespace fs = std::filesystem;

inline std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t n = (uint32_t{bytes[i]} << 16) | (i + 1 < bytes.size() ? uint32_t{bytes[i + 1]} << 8 : 0) |
                       (i + 2 < bytes.size() ? uint32_t{bytes[i + 2]} : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

// Builds a glTF document whose single buffer is a base64 data: URI.
class GltfBuilder {
 public:
  GltfBuilder() {
    doc_ = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", json::array({{{"nodes", json::array()}}})},
            {"nodes", json::array()}, {"meshes", json::array()}, {"accessors", json::array()},
            {"bufferViews", json::array()}};
  }

  int floats(const std::vector<float>& values, const char* type) {
    const int count = static_cast<int>(values.size()) / (std::string(type) == "VEC2" ? 2 : 3);
    return accessor(values.data(), values.size() * sizeof(float), 5126, count, type);
  }
  int indices(const std::vector<uint32_t>& values) {
    return accessor(values.data(), values.size() * 4, 5125, static_cast<int>(values.size()), "SCALAR");
  }
  int mesh(const std::vector<json>& primitives) {
    doc_["meshes"].push_back({{"primitives", primitives}});
    return static_cast<int>(doc_["meshes"].size()) - 1;
  }
  // A root node; returns its index.
  int node(json node) {
    doc_["nodes"].push_back(std::move(node));
    const int index = static_cast<int>(doc_["nodes"].size()) - 1;
    doc_["scenes"][0]["nodes"].push_back(index);
    return index;
  }
  // A child of `parent`; returns its index.
  int child(int parent, json node) {
    doc_["nodes"].push_back(std::move(node));
    const int index = static_cast<int>(doc_["nodes"].size()) - 1;
    doc_["nodes"][static_cast<size_t>(parent)]["children"].push_back(index);
    return index;
  }
  json& doc() { return doc_; }
  // A bufferView over raw bytes (an embedded IES profile); returns its index.
  int view(const std::string& bytes) {
    while (bytes_.size() % 4 != 0) bytes_.push_back(0);
    const size_t offset = bytes_.size();
    bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
    doc_["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes.size()}});
    return static_cast<int>(doc_["bufferViews"].size()) - 1;
  }

  std::string text() {
    json out = doc_;
    if (!bytes_.empty())
      out["buffers"] = json::array({{{"byteLength", bytes_.size()},
                                     {"uri", "data:application/octet-stream;base64," + base64(bytes_)}}});
    return out.dump();
  }
  fs::path write(const std::string& test) {
    const fs::path path = freshTempDir("gltf_" + test) / "scene.gltf";
    std::ofstream(path, std::ios::binary) << text();
    return path;
  }
  const std::vector<unsigned char>& bytes() const { return bytes_; }

 private:
  int accessor(const void* data, size_t size, int componentType, int count, const char* type) {
    while (bytes_.size() % 4 != 0) bytes_.push_back(0);
    const size_t offset = bytes_.size();
    bytes_.resize(offset + size);
    std::memcpy(bytes_.data() + offset, data, size);
    doc_["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
    doc_["accessors"].push_back({{"bufferView", doc_["bufferViews"].size() - 1},
                                 {"componentType", componentType}, {"count", count}, {"type", type}});
    return static_cast<int>(doc_["accessors"].size()) - 1;
  }

  json doc_;
  std::vector<unsigned char> bytes_;
};

}  // namespace rad::test
