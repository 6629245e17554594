#pragma once
// Checks on an uploaded job before it is queued: file names that are safe to write, and a glTF
// whose every reference stays inside its upload and whose declared sizes fit what was uploaded,
// checked from the JSON alone, before any buffer is read or allocated.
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

// Throws InputError naming the file, the element (e.g. "buffers[0].byteLength") and the problem
// when the glTF (.gltf or .glb) at `scene` refers to anything outside `folder` or missing from
// it, or declares a buffer, buffer view or accessor larger than the data behind it.
void checkGltfUpload(const std::filesystem::path& scene, const std::filesystem::path& folder);

// The external files a glTF refers to (buffer, image and extension "uri"s that are not data:
// URIs), percent-decoded, in document order without repeats. The submit client sends them with
// the scene. Throws InputError when the file is not a glTF.
std::vector<std::string> externalReferences(const std::filesystem::path& scene);

}  // namespace rad::jobs
