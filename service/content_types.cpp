#include "service/content_types.h"

#include <httplib.h>

namespace rad::service {

std::string artifactContentType(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".json") return "application/json";
  if (ext == ".glb") return "model/gltf-binary";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".csv") return "text/csv";
  if (ext == ".exr") return "image/x-exr";
  return "application/octet-stream";
}

std::string viewerContentType(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  return artifactContentType(file);
}

void setArtifactHeaders(httplib::Response& res) {
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Content-Security-Policy", "default-src 'none'; sandbox");
}

}  // namespace rad::service
