#include "service/http_report.h"

#include "engine/core/safe_path.h"
#include "service/content_types.h"

#include <httplib.h>

#include <fstream>
#include <sstream>

namespace rad::service {
namespace {

namespace fs = std::filesystem;

constexpr uintmax_t kMaxInlinedBytes = 64ull << 20;  // all pictures together

std::optional<std::string> readFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::string base64(std::string_view bytes) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t v = 0;
    for (size_t k = 0; k < 3; ++k) v = v << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? kDigits[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

// The data: URI of a picture the report names (its src as written, HTML-escaped), or nullopt.
std::optional<std::string> dataUri(const fs::path& base, const std::string& src, uintmax_t& budget) {
  std::string unescaped;  // report.html escapes & as &amp; in attributes
  for (size_t k = 0; k < src.size(); ++k) {
    unescaped += src[k];
    if (src.compare(k, 5, "&amp;") == 0) k += 4;
  }
  const std::string name = percentDecode(unescaped);
  if (name.empty() || referenceEscape(name)) return std::nullopt;
  const fs::path file = base / fs::path(name).relative_path();
  const std::string type = artifactContentType(file);
  std::error_code ec;
  if ((type != "image/png" && type != "image/svg+xml") || !isInsideFolder(base, file) ||
      !fs::is_regular_file(fs::symlink_status(file, ec)))
    return std::nullopt;
  const uintmax_t size = fs::file_size(file, ec);
  if (ec || size > budget) return std::nullopt;
  const auto bytes = readFile(file);
  if (!bytes) return std::nullopt;
  budget -= size;
  return "data:" + type + ";base64," + base64(*bytes);
}

}  // namespace

std::optional<std::string> reportPage(const fs::path& bake_dir) {
  std::error_code ec;
  const fs::path base = fs::canonical(bake_dir, ec);
  if (ec || !fs::is_regular_file(fs::symlink_status(base / "report.html", ec))) return std::nullopt;
  const auto html = readFile(base / "report.html");
  if (!html) return std::nullopt;
  std::string page;
  uintmax_t budget = kMaxInlinedBytes;
  size_t from = 0;
  static constexpr std::string_view kSrc = "<img ";
  for (size_t img; (img = html->find(kSrc, from)) != std::string::npos;) {
    const size_t src = html->find(" src=\"", img);
    const size_t tag_end = html->find('>', img);
    if (src == std::string::npos || src > tag_end) {
      page.append(*html, from, img + kSrc.size() - from);
      from = img + kSrc.size();
      continue;
    }
    const size_t value = src + 6, end = html->find('"', value);
    if (end == std::string::npos) break;
    page.append(*html, from, value - from);
    const std::string written = html->substr(value, end - value);
    page += dataUri(base, written, budget).value_or(written);
    from = end;
  }
  page.append(*html, from);
  return page;
}

void sendReportPage(httplib::Response& res, std::string page) {
  res.status = 200;
  res.set_header("Content-Security-Policy", std::string(kReportPolicy));
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_content(std::move(page), "text/html; charset=utf-8");
}

}  // namespace rad::service
