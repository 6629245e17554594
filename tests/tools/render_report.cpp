// render_report BAKE_DIR [LIGHTING_JSON]: report.html (and the grid plans) of a bake folder
// rendered afresh from its report.json, after setting report.json's `lighting` to the object in
// LIGHTING_JSON when given: the browser test's way to a report with grids before a bake makes them.
#include "engine/output/report.h"
#include "engine/output/report_pictures.h"

#include <nlohmann/json.hpp>

#include <limits>
#include <fstream>
#include <iostream>

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::cerr << "usage: render_report BAKE_DIR [LIGHTING_JSON]\n";
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    nlohmann::json report = nlohmann::json::parse(std::ifstream(dir / "report.json"));
    if (argc == 3) {
      report["lighting"] = nlohmann::json::parse(std::ifstream(argv[2]));
      rad::writeJson(dir / "report.json", report);
    }
    rad::ReportPictures pictures;
    pictures.grids = rad::writeGridPlans(report, dir);
    if (std::filesystem::exists(dir / "preview_falsecolour.png")) {
      // The bake's range is not in report.json, only in the picture's legend: the caption omits it.
      const double unknown = std::numeric_limits<double>::quiet_NaN();
      pictures.preview_falsecolour = rad::PictureFile{"preview_falsecolour.png", "preview", {unknown, unknown, true}};
    }
    rad::writeReportHtml(dir / "report.html", report, pictures);
  } catch (const std::exception& e) {
    std::cerr << "render_report: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
