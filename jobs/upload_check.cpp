#include "jobs/upload_check.h"

#include "engine/core/types.h"
#include "jobs/job_spec.h"
#include "jobs/json_guard.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <vector>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

struct Document {
  json root;
  std::optional<uint64_t> glb_bin_bytes;  // size of the GLB's BIN chunk, if it has one
};

[[noreturn]] void fail(const fs::path& file, const std::string& element, const std::string& what) {
  throw InputError(file.filename().string() + ": " + element + (element.empty() ? "" : ": ") + what);
}

uint32_t readU32(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;  // little-endian host (x86-64, aarch64)
}

json parseJson(const fs::path& file, std::string_view text) {
  checkJsonText(text, file.filename().string());
  // The check reads objects' members (buffers, views, accessors, uris), never an array's numbers
  // or strings (matrices, min/max, extras): those, and arrays in arrays, are dropped as they are
  // parsed, so that a scene of numbers costs the server little memory.
  std::vector<bool> in_array;  // for each open container: is it an array
  const json::parser_callback_t keep = [&in_array](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        in_array.push_back(false);
        return true;
      case json::parse_event_t::array_start:
        in_array.push_back(true);
        return true;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!in_array.empty()) in_array.pop_back();
        return !(parsed.is_array() && !in_array.empty() && in_array.back());
      case json::parse_event_t::value:
        return !(parsed.is_primitive() && !in_array.empty() && in_array.back());
      default:
        return true;
    }
  };
  json root = json::parse(text, keep, false);
  if (root.is_discarded()) fail(file, "", "not valid JSON");
  if (!root.is_object()) fail(file, "", "the glTF JSON must be an object");
  return root;
}

std::string readBytes(std::ifstream& in, uint64_t at, uint64_t count) {
  std::string bytes(count, '\0');
  in.clear();
  in.seekg(static_cast<std::streamoff>(at));
  in.read(bytes.data(), static_cast<std::streamsize>(count));
  bytes.resize(static_cast<size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return bytes;
}

void checkJsonSize(const fs::path& file, uint64_t bytes, const UploadLimits& limits) {
  if (bytes > limits.max_json_bytes)
    fail(file, "", "its JSON is " + std::to_string(bytes) + " bytes, more than the server's limit of " +
                       std::to_string(limits.max_json_bytes) + " (--max-scene-json)");
}

// Of a GLB only the header, the JSON chunk and the BIN chunk's header are read.
Document readGlb(const fs::path& file, std::ifstream& in, uint64_t file_bytes, const UploadLimits& limits) {
  const std::string header = readBytes(in, 0, 20);
  if (header.size() < 20) fail(file, "", "truncated GLB header (" + std::to_string(header.size()) + " bytes)");
  if (readU32(header, 4) != 2) fail(file, "", "GLB version " + std::to_string(readU32(header, 4)) + ", expected 2");
  const uint64_t declared = readU32(header, 8);
  if (declared > file_bytes)
    fail(file, "", "GLB header declares " + std::to_string(declared) + " bytes, the file has " +
                       std::to_string(file_bytes));
  const uint64_t json_bytes = readU32(header, 12);
  if (readU32(header, 16) != kChunkJson) fail(file, "chunk 0", "the first chunk must be JSON");
  if (20 + json_bytes > declared) fail(file, "chunk 0", "JSON chunk runs past the end of the file");
  checkJsonSize(file, json_bytes, limits);
  Document doc{parseJson(file, readBytes(in, 20, json_bytes)), std::nullopt};
  const uint64_t bin_at = 20 + ((json_bytes + 3) & ~uint64_t{3});
  const std::string bin_header = bin_at + 8 <= declared ? readBytes(in, bin_at, 8) : "";
  if (bin_header.size() == 8 && readU32(bin_header, 4) == kChunkBin) {
    const uint64_t bin_bytes = readU32(bin_header, 0);
    if (bin_at + 8 + bin_bytes > declared) fail(file, "chunk 1", "BIN chunk runs past the end of the file");
    doc.glb_bin_bytes = bin_bytes;
  }
  return doc;
}

Document readDocument(const fs::path& file, const UploadLimits& limits = {}) {
  std::ifstream in(file, std::ios::binary);
  std::error_code ec;
  const uint64_t file_bytes = fs::file_size(file, ec);
  if (!in || ec) fail(file, "", "cannot open");
  const std::string magic = readBytes(in, 0, 4);
  if (magic.size() == 4 && readU32(magic, 0) == kGlbMagic) return readGlb(file, in, file_bytes, limits);
  checkJsonSize(file, file_bytes, limits);
  return {parseJson(file, readBytes(in, 0, file_bytes)), std::nullopt};
}

std::string percentDecoded(std::string_view uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      out += static_cast<char>(std::stoi(std::string(uri.substr(i + 1, 2)), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

// Bytes a data: URI holds (base64 or plain), from its text alone.
uint64_t dataUriBytes(std::string_view uri) {
  const auto comma = uri.find(',');
  if (comma == std::string_view::npos) return 0;
  const std::string_view header = uri.substr(0, comma);
  const std::string_view payload = uri.substr(comma + 1);
  if (header.find(";base64") == std::string_view::npos) return payload.size();
  const size_t padding = payload.ends_with("==") ? 2 : payload.ends_with('=') ? 1 : 0;
  return payload.size() / 4 * 3 - std::min<size_t>(padding, payload.size() / 4 * 3);
}

// The size of the file an external URI names; fails unless it is a regular file inside `folder`.
uint64_t externalFileBytes(const fs::path& file, const fs::path& folder, const std::string& element,
                           const std::string& uri) {
  const std::string name = percentDecoded(uri);
  if (name.find("://") != std::string::npos) fail(file, element, "'" + uri + "' is not a file of the upload");
  const auto inside = resolveInside(folder, name);
  if (!inside) fail(file, element, "'" + uri + "' points outside the upload");
  std::error_code ec;
  const auto status = fs::status(*inside, ec);
  if (!fs::is_regular_file(status)) fail(file, element, "'" + uri + "' is not among the uploaded files");
  return fs::file_size(*inside, ec);
}

uint64_t unsignedField(const fs::path& file, const json& object, const std::string& element,
                       const char* key, uint64_t fallback, bool required = false) {
  const auto found = object.find(key);
  if (found == object.end()) {
    if (required) fail(file, element + "." + key, "missing");
    return fallback;
  }
  if (!found->is_number_unsigned() && !(found->is_number_integer() && found->get<int64_t>() >= 0))
    fail(file, element + "." + key, "must be a non-negative integer, got " + found->dump());
  return found->get<uint64_t>();
}

const json& arrayField(const json& root, const char* key) {
  static const json kEmpty = json::array();
  const auto found = root.find(key);
  return found != root.end() && found->is_array() ? *found : kEmpty;
}

std::vector<uint64_t> checkBuffers(const fs::path& file, const fs::path& folder, const Document& doc) {
  std::vector<uint64_t> sizes;
  const json& buffers = arrayField(doc.root, "buffers");
  for (size_t i = 0; i < buffers.size(); ++i) {
    const std::string element = "buffers[" + std::to_string(i) + "]";
    if (!buffers[i].is_object()) fail(file, element, "must be an object");
    const uint64_t declared = unsignedField(file, buffers[i], element, "byteLength", 0, true);
    uint64_t available = 0;
    std::string source;
    const auto uri = buffers[i].find("uri");
    if (uri == buffers[i].end()) {
      if (i != 0 || !doc.glb_bin_bytes) fail(file, element, "has no uri and there is no GLB BIN chunk");
      available = *doc.glb_bin_bytes;
      source = "the GLB BIN chunk";
    } else if (!uri->is_string()) {
      fail(file, element + ".uri", "must be a string");
    } else if (uri->get<std::string>().starts_with("data:")) {
      available = dataUriBytes(uri->get<std::string>());
      source = "its data: URI";
    } else {
      available = externalFileBytes(file, folder, element + ".uri", uri->get<std::string>());
      source = "'" + uri->get<std::string>() + "'";
    }
    if (declared > available)
      fail(file, element + ".byteLength",
           std::to_string(declared) + " bytes declared, " + source + " holds " + std::to_string(available));
    sizes.push_back(declared);
  }
  return sizes;
}

std::vector<uint64_t> checkBufferViews(const fs::path& file, const json& root, const std::vector<uint64_t>& buffers) {
  std::vector<uint64_t> sizes;
  const json& views = arrayField(root, "bufferViews");
  for (size_t i = 0; i < views.size(); ++i) {
    const std::string element = "bufferViews[" + std::to_string(i) + "]";
    if (!views[i].is_object()) fail(file, element, "must be an object");
    const uint64_t buffer = unsignedField(file, views[i], element, "buffer", 0, true);
    if (buffer >= buffers.size()) fail(file, element + ".buffer", "no buffer " + std::to_string(buffer));
    const uint64_t offset = unsignedField(file, views[i], element, "byteOffset", 0);
    const uint64_t length = unsignedField(file, views[i], element, "byteLength", 0, true);
    if (offset > buffers[buffer] || length > buffers[buffer] - offset)
      fail(file, element, "bytes " + std::to_string(offset) + "+" + std::to_string(length) +
                              " lie outside buffer " + std::to_string(buffer) + " (" +
                              std::to_string(buffers[buffer]) + " bytes)");
    sizes.push_back(length);
  }
  return sizes;
}

uint64_t componentBytes(uint64_t component_type) {
  switch (component_type) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: return 0;
  }
}

uint64_t componentCount(const std::string& type) {
  constexpr std::array<std::pair<std::string_view, uint64_t>, 7> kTypes{
      {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT2", 4}, {"MAT3", 9}, {"MAT4", 16}}};
  for (const auto& [name, n] : kTypes)
    if (name == type) return n;
  return 0;
}

struct AccessorShape {
  uint64_t count = 0;
  uint64_t element_bytes = 0;  // components × component size
  uint64_t component_bytes = 0;
};

AccessorShape accessorShape(const fs::path& file, const json& a, const std::string& element, const UploadLimits& limits) {
  AccessorShape shape;
  shape.count = unsignedField(file, a, element, "count", 0, true);
  shape.component_bytes = componentBytes(unsignedField(file, a, element, "componentType", 0, true));
  const uint64_t components = componentCount(a.value("type", std::string()));
  if (shape.component_bytes == 0) fail(file, element + ".componentType", "not a glTF component type");
  if (components == 0) fail(file, element + ".type", "not a glTF accessor type");
  if (shape.count > limits.max_accessor_elements)
    fail(file, element + ".count", std::to_string(shape.count) + " elements, more than the server's limit of " +
                                       std::to_string(limits.max_accessor_elements) + " (--max-accessor-elements)");
  shape.element_bytes = shape.component_bytes * components;
  return shape;
}

// `count` items of `item_bytes` (at `stride`) from `offset` must lie inside buffer view `view`.
void checkInsideView(const fs::path& file, const json& root, const std::vector<uint64_t>& views, const json& holder,
                     const std::string& element, uint64_t count, uint64_t item_bytes, bool strided) {
  const uint64_t view = unsignedField(file, holder, element, "bufferView", 0, true);
  if (view >= views.size()) fail(file, element + ".bufferView", "no buffer view " + std::to_string(view));
  if (count == 0) return;
  const uint64_t offset = unsignedField(file, holder, element, "byteOffset", 0);
  const std::string view_element = "bufferViews[" + std::to_string(view) + "]";
  const uint64_t stride =
      strided ? std::max(item_bytes, unsignedField(file, arrayField(root, "bufferViews")[view], view_element, "byteStride", 0))
              : item_bytes;
  // glTF allows 252; far above it, count × stride could wrap around.
  if (stride > (uint64_t{1} << 20)) fail(file, view_element + ".byteStride", "larger than 1 MiB");
  const uint64_t needed = offset + (count - 1) * stride + item_bytes;
  if (offset > views[view] || needed > views[view])
    fail(file, element, std::to_string(count) + " elements need " + std::to_string(needed) + " bytes, buffer view " +
                            std::to_string(view) + " has " + std::to_string(views[view]));
}

// A sparse accessor's indices and values, each inside its own buffer view.
void checkSparse(const fs::path& file, const json& root, const std::vector<uint64_t>& views, const json& sparse,
                 const std::string& element, const AccessorShape& shape) {
  if (!sparse.is_object()) fail(file, element, "must be an object");
  const uint64_t count = unsignedField(file, sparse, element, "count", 0, true);
  if (count > shape.count)
    fail(file, element + ".count", std::to_string(count) + " sparse elements in an accessor of " + std::to_string(shape.count));
  const auto part = [&](const char* key) -> const json& {
    const auto found = sparse.find(key);
    if (found == sparse.end() || !found->is_object()) fail(file, element + "." + key, "missing or not an object");
    return *found;
  };
  const json& indices = part("indices");
  const uint64_t index_type = unsignedField(file, indices, element + ".indices", "componentType", 0, true);
  const uint64_t index_bytes = componentBytes(index_type);
  if (index_type != 5121 && index_type != 5123 && index_type != 5125)
    fail(file, element + ".indices.componentType", "must be an unsigned integer type (5121, 5123, 5125)");
  checkInsideView(file, root, views, indices, element + ".indices", count, index_bytes, false);
  checkInsideView(file, root, views, part("values"), element + ".values", count, shape.element_bytes, false);
}

// `upload_bytes`: all the data the upload holds; an accessor without a buffer view (zeros, or
// sparse values on zeros) may not stand for more.
void checkAccessors(const fs::path& file, const json& root, const std::vector<uint64_t>& views, uint64_t upload_bytes,
                    const UploadLimits& limits) {
  const json& accessors = arrayField(root, "accessors");
  for (size_t i = 0; i < accessors.size(); ++i) {
    const std::string element = "accessors[" + std::to_string(i) + "]";
    const json& a = accessors[i];
    if (!a.is_object()) fail(file, element, "must be an object");
    const AccessorShape shape = accessorShape(file, a, element, limits);
    if (const auto sparse = a.find("sparse"); sparse != a.end()) checkSparse(file, root, views, *sparse, element + ".sparse", shape);
    if (a.contains("bufferView")) {
      checkInsideView(file, root, views, a, element, shape.count, shape.element_bytes, true);
    } else if (shape.count * shape.element_bytes > upload_bytes) {
      fail(file, element, std::to_string(shape.count) + " elements without a buffer view stand for " +
                              std::to_string(shape.count * shape.element_bytes) + " bytes, more than the " +
                              std::to_string(upload_bytes) + " the upload holds");
    }
  }
}

// Every "uri" string in the document with where it is (e.g. "images[0].uri").
std::vector<std::pair<std::string, std::string>> urisIn(const json& root) {
  std::vector<std::pair<std::string, std::string>> uris;
  std::vector<std::pair<const json*, std::string>> pending{{&root, ""}};
  while (!pending.empty()) {
    const auto [node, where] = pending.back();
    pending.pop_back();
    if (node->is_array()) {
      for (size_t i = node->size(); i-- > 0;) pending.emplace_back(&(*node)[i], where + "[" + std::to_string(i) + "]");
    } else if (node->is_object()) {
      std::vector<std::pair<const json*, std::string>> children;
      for (const auto& [key, value] : node->items()) {
        const std::string element = where.empty() ? key : where + "." + key;
        if (key == "uri" && value.is_string()) uris.emplace_back(element, value.get<std::string>());
        else children.emplace_back(&value, element);
      }
      pending.insert(pending.end(), children.rbegin(), children.rend());
    }
  }
  return uris;
}

// Every uri but the buffers' (checked with their sizes) must name an uploaded file or be data:.
void checkOtherUris(const fs::path& file, const fs::path& folder, const json& root) {
  for (const auto& [element, uri] : urisIn(root))
    if (!element.starts_with("buffers[") && !uri.starts_with("data:")) externalFileBytes(file, folder, element, uri);
}

}  // namespace

std::optional<std::string> safeUploadName(std::string_view name) {
  if (name.empty() || name.size() > 255) return std::nullopt;
  size_t segments = 0;
  for (size_t start = 0; start <= name.size();) {
    const size_t end = std::min(name.find('/', start), name.size());
    const std::string_view segment = name.substr(start, end - start);
    const bool plain = !segment.empty() && segment.size() <= 128 && segment.front() != '.' &&
                       std::all_of(segment.begin(), segment.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' ||
                                c == '-' || c == '+';
                       });
    if (!plain || ++segments > 8) return std::nullopt;
    start = end + 1;
  }
  return std::string(name);
}

std::vector<std::string> externalReferences(const fs::path& scene) {
  std::vector<std::string> names;
  // The client's own scene: no server's limits apply to it here.
  constexpr uint64_t kNone = std::numeric_limits<uint64_t>::max();
  for (const auto& [element, uri] : urisIn(readDocument(scene, {kNone, kNone}).root)) {
    if (uri.starts_with("data:")) continue;
    std::string name = percentDecoded(uri);
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(std::move(name));
  }
  return names;
}

void checkGltfUpload(const fs::path& scene, const fs::path& folder, const UploadLimits& limits) {
  const Document doc = readDocument(scene, limits);
  const auto buffers = checkBuffers(scene, folder, doc);
  const auto views = checkBufferViews(scene, doc.root, buffers);
  uint64_t upload_bytes = 0;
  for (const uint64_t b : buffers) upload_bytes += b;
  checkAccessors(scene, doc.root, views, upload_bytes, limits);
  checkOtherUris(scene, folder, doc.root);
}

}  // namespace rad::jobs
