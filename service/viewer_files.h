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

// Streams the file `relative` (a URL path, already decoded) names inside `root` and returns
// true; returns false, sending nothing, when it names nothing there: not a regular file, an
// absolute path, a `..` component, a symbolic link leading out (engine/core/safe_path.h), or
// one of a bake's own state files (engine/bake.h). A viewer file goes with viewerContentType, a
// bake's file with artifactContentType and setArtifactHeaders (service/content_types.h).
enum class ServedAs { viewer_file, artifact };
bool sendFileInside(const std::filesystem::path& root, const std::string& relative, httplib::Response& res,
                    ServedAs as);

}  // namespace rad::service
