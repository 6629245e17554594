#pragma once
// Checks on an uploaded job before it is queued: file names that are safe to write, and a glTF
// whose every reference stays inside its upload and whose declared sizes fit what was uploaded,
// checked from the JSON alone, before any buffer is read or allocated.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rad::jobs {

// A name an uploaded file may have: a relative path of at most 8 '/'-separated segments, each of
// letters, digits, '.', '_', '-' and '+', not starting with '.' (so no "..", no hidden files),
// at most 128 characters. Nothing otherwise.
std::optional<std::string> safeUploadName(std::string_view name);

// What an uploaded scene may ask of the server (the JSON is parsed in its memory) and of a bake.
struct UploadLimits {
  uint64_t max_json_bytes = 8ull << 20;          // the .gltf, or the .glb's JSON chunk
  uint64_t max_accessor_elements = 1ull << 25;   // one accessor's count
};

// Throws InputError naming the file, the element (e.g. "buffers[0].byteLength") and the problem
// when the glTF (.gltf or .glb) at `scene` refers to anything outside `folder` or missing from
// it, declares a buffer, buffer view or accessor (sparse or not, with or without a buffer view)
// larger than the data behind it, or goes past `limits`. Its JSON is checked by checkJsonText
// (json_guard.h) before it is parsed; of a .glb only the header and the JSON chunk are read.
void checkGltfUpload(const std::filesystem::path& scene, const std::filesystem::path& folder,
                     const UploadLimits& limits = {});

// The external files a glTF refers to (buffer, image and extension "uri"s that are not data:
// URIs), percent-decoded, in document order without repeats. The submit client sends them with
// the scene. Throws InputError when the file is not a glTF.
std::vector<std::string> externalReferences(const std::filesystem::path& scene);

}  // namespace rad::jobs
