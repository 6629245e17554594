#pragma once
// GET /v1/jobs/{id}/report (and `radiosity view`'s /report): a bake's report.html as a page. The
// page has no script, so it cannot send the bearer token that its pictures' artifact URLs need;
// the answer carries them instead, each <img src="FILE"> of a PNG or SVG inside the bake folder
// turned into a data: URI. The policy then lets the page load nothing from anywhere: no script,
// no request, inline styles and data: images only.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace httplib {
struct Response;
}

namespace rad::service {

inline constexpr std::string_view kReportPolicy =
    "default-src 'none'; img-src data:; style-src 'unsafe-inline'; base-uri 'none'; form-action 'none'; "
    "frame-ancestors 'none'; sandbox";

// The page, or nullopt when the folder has no report.html (the bake has not ended). A picture
// that is not there, is not PNG or SVG, or would leave the folder keeps its src (and does not load).
std::optional<std::string> reportPage(const std::filesystem::path& bake_dir);

// Answers 200 with the page, text/html, kReportPolicy and nosniff.
void sendReportPage(httplib::Response& res, std::string page);

}  // namespace rad::service
