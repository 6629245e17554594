#include "service/viewer_files.h"

#include "engine/bake.h"
#include "engine/core/safe_path.h"
#include "service/content_types.h"

#include <httplib.h>

#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

namespace rad::service {

namespace fs = std::filesystem;

fs::path viewerFolder() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program's folder (/proc/self/exe)");
  const fs::path folder = fs::weakly_canonical(self.parent_path() / ".." / "share" / "radiosity" / "viewer", ec);
  if (ec || !fs::is_regular_file(folder / "index.html", ec))
    throw std::runtime_error((self.parent_path() / ".." / "share" / "radiosity" / "viewer").string() +
                             ": the viewer's files are missing (built with the radiosity_viewer target, "
                             "installed with cmake --install)");
  return folder;
}

bool sendFileInside(const fs::path& root, const std::string& relative, httplib::Response& res, ServedAs as) {
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec || relative.empty() || referenceEscape(relative) || isBakeStateFile(relative)) return false;
  const fs::path file = base / fs::path(relative).relative_path();
  if (!isInsideFolder(base, file) || !fs::is_regular_file(fs::symlink_status(file, ec))) return false;
  const uintmax_t size = fs::file_size(file, ec);
  auto in = std::make_shared<std::ifstream>(file, std::ios::binary);
  if (ec || !*in) return false;
  if (as == ServedAs::artifact) setArtifactHeaders(res);
  res.set_content_provider(
      static_cast<size_t>(size), as == ServedAs::artifact ? artifactContentType(file) : viewerContentType(file),
      [in](size_t offset, size_t length, httplib::DataSink& sink) {
        std::vector<char> chunk(std::min<size_t>(length, 1 << 16));
        in->seekg(static_cast<std::streamoff>(offset));
        in->read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
        const auto got = in->gcount();
        return got > 0 && sink.write(chunk.data(), static_cast<size_t>(got));
      },
      [in](bool) {});
  return true;
}

}  // namespace rad::service
