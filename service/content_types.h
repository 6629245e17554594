#pragma once
// The Content-Type a file is served with, by its extension, in one place for the job endpoint's
// artifacts, `radiosity view`'s bake files and the viewer's own files. An artifact is only ever
// passive content (JSON, images, CSV, binaries): an uploaded scene's bake cannot make a browser
// run anything at the server's origin. Only the viewer's own files are HTML, scripts and styles.
#include <filesystem>
#include <string>

namespace httplib {
struct Response;
}

namespace rad::service {

// A bake's file: .json, .glb, .png, .svg, .csv, .exr by type, everything else (report.html
// included) application/octet-stream.
std::string artifactContentType(const std::filesystem::path& file);

// The viewer's files: .html, .js/.mjs, .css (scripts must be text/javascript, or a browser refuses
// them as modules); the rest as artifactContentType.
std::string viewerContentType(const std::filesystem::path& file);

// What every artifact answer carries besides its type: no sniffing, and a policy that runs
// nothing should a browser open one (an SVG opened on its own could otherwise run a script).
void setArtifactHeaders(httplib::Response& res);

}  // namespace rad::service
