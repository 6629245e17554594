#include "engine/core/safe_path.h"

#include <cctype>

namespace rad {

namespace fs = std::filesystem;

std::string percentDecode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::optional<std::string> referenceEscape(const std::string& raw) {
  const std::string uri = percentDecode(raw);
  if (uri.find("://") != std::string::npos) return "is a URL, only files beside the scene are read";
  if (!uri.empty() && (uri[0] == '/' || uri[0] == '\\')) return "is an absolute path";
  if (uri.size() > 1 && uri[1] == ':') return "is an absolute path";
  std::string part;
  for (const char c : uri + "/") {
    if (c == '/' || c == '\\') {
      if (part == "..") return "leads outside the scene folder";
      part.clear();
    } else {
      part += c;
    }
  }
  return std::nullopt;
}

bool isInsideFolder(const fs::path& root, const fs::path& p) {
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(p, ec);
  if (ec) return false;
  const fs::path rel = resolved.lexically_relative(root);
  return !rel.empty() && rel.is_relative() && *rel.begin() != "..";
}

}  // namespace rad
