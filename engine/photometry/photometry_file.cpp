#include "engine/photometry/photometry_file.h"

#include "engine/photometry/eulumdat.h"
#include "engine/photometry/ies.h"
#include "engine/photometry/number_tokens.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

namespace rad::photometry {

namespace {

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

PhotometricDistribution parsePhotometry(std::string_view text, const std::filesystem::path& name) {
  const std::string ext = lowerExtension(name);
  if (ext == ".ies") return parseIes(text, name);
  if (ext == ".ldt") return parseEulumdat(text, name);
  throw InputError(name.string() + ": file: not a photometric file (expected .ies or .ldt)");
}

PhotometricDistribution loadPhotometry(const std::filesystem::path& path) {
  std::error_code ec;
  const std::string file = path.string();
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(file + ": file: does not exist or is not a file");
  if (std::filesystem::file_size(path, ec) > kMaxPhotometryBytes) throw InputError(file + ": file: is larger than 64 MiB");
  const std::string ext = lowerExtension(path);
  if (ext != ".ies" && ext != ".ldt") throw InputError(file + ": file: not a photometric file (expected .ies or .ldt)");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw InputError(file + ": file: cannot be read");
  return parsePhotometry(text.str(), path);
}

}  // namespace rad::photometry
