#pragma once
// report.html: the bake's report for a person, printable on A4 and self-contained (inline CSS, no
// script, no external URL; pictures by relative path to files in the bake folder). It is written
// from the same JSON object as report.json, so its numbers are report.json's: each table value is
// a cell with data-pointer (a JSON pointer into report.json) and data-value (the number exactly).
// Every string taken from the scene, the spec or the plan is HTML-escaped.
#include "engine/output/false_colour.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rad {

// & < > " ' as character references: safe in text and in a double-quoted attribute.
std::string htmlEscape(std::string_view text);

struct PictureFile {
  std::string file;   // relative to the bake folder
  std::string title;  // the figure's caption (escaped when written)
  LuxScale scale;
};

// The false-colour pictures written beside report.json (engine/output/report_pictures.h).
struct ReportPictures {
  std::optional<PictureFile> preview_falsecolour;
  std::vector<PictureFile> grids;  // in the order of lighting.grids
};

std::string reportHtml(const nlohmann::json& report, const ReportPictures& pictures);

// Throws std::runtime_error naming the file when it cannot be written.
void writeReportHtml(const std::filesystem::path& path, const nlohmann::json& report, const ReportPictures& pictures);

}  // namespace rad
