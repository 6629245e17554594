#pragma once
// The viewer's web files (viewer/ and the parts of three.js it imports, copied to
// share/radiosity/viewer) and a bake folder's files, answered over HTTP by `radiosity view`
// (service/view_command.cpp) and by the job endpoint (service/http_viewer.cpp) alike.
#include <filesystem>
#include <string>

namespace httplib {
struct Response;
}

namespace rad::service {

// share/radiosity/viewer, found from this program's folder as ../share/radiosity/viewer: the
// build tree (build/service → build/share) and an install (bin → share) are laid out alike.
// Throws std::runtime_error naming the folder when its index.html is missing.
std::filesystem::path viewerFolder();

// The Content-Type of a file, by its extension: scripts must be text/javascript, or a browser
// refuses them as modules.
std::string contentTypeOf(const std::filesystem::path& file);

// Streams the file `relative` (a URL path, already decoded) names inside `root` and returns
// true; returns false, sending nothing, when it names nothing there: not a regular file, an
// absolute path, a `..` component, a symbolic link leading out (engine/core/safe_path.h), or
// one of a bake's own state files (engine/bake.h).
bool sendFileInside(const std::filesystem::path& root, const std::string& relative, httplib::Response& res);

}  // namespace rad::service
