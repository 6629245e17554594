// Sandboxed file access for the glTF import: tinygltf opens files only through the callbacks
// here, which refuse anything outside the scene's folder and never write.
#include "engine/scene/gltf_files.h"

#include "engine/core/safe_path.h"
#include "engine/scene/gltf_context.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

namespace rad::gltf {
namespace {

namespace fs = std::filesystem;

// tinygltf takes the file length as unsigned int.
constexpr uint64_t kMaxFileBytes = uint64_t{1} << 31;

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

}  // namespace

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

}  // namespace rad::gltf
