#pragma once
// References from one input file to another (glTF buffers and images, EXT_lights_ies profiles,
// IES TILT files) are resolved only inside the referring file's folder: a scene handed to the
// service must not make it read anything else on the machine.
#include <filesystem>
#include <optional>
#include <string>

namespace rad {

// %XX escapes of a URI decoded; anything else kept as it is.
std::string percentDecode(const std::string& s);

// Why a relative reference (a URI, percent-decoded first) would leave its folder: a URL, an
// absolute path or a `..` component. nullopt when it stays inside.
std::optional<std::string> referenceEscape(const std::string& raw);

// True when `p`, with symlinks resolved, lies inside `root` (canonical).
bool isInsideFolder(const std::filesystem::path& root, const std::filesystem::path& p);

}  // namespace rad
