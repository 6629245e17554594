#pragma once
// The pictures report.html shows beside preview.png, and report.html itself, written after
// report.json from the same JSON object:
//   preview_falsecolour.png  the preview's irradiance (lux received) in false colour, on the
//                            viewer's log scale, with its legend below
//   grids/<name>.png         each grid of lighting.grids as a plan (engine/output/grid_plan.h)
#include "engine/output/report.h"
#include "engine/output/report_html.h"
#include "engine/output/texel_irradiance.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <span>
#include <string>

namespace rad {

// Lux per pixel (luminance of the received irradiance; NaN where nothing receiving is seen) in
// false colour, grey where NaN, with the legend below the picture.
RgbImage falseColourPicture(int width, int height, std::span<const float> lux, const LuxScale& scale);

// The file a grid's plan goes to: grids/<name>.png, its name reduced to letters, digits, '.',
// '_' and '-' (others become '_'), so no grid name can point outside grids/.
std::string gridPictureFile(const std::string& name);

// Writes grids/<name>.png for each grid of report["lighting"]["grids"] (none without it).
std::vector<PictureFile> writeGridPlans(const nlohmann::json& report, const std::filesystem::path& out_dir);

// The preview's false-colour picture and the grid plans, then report.html.
void writeReportPicturesAndHtml(const BakeRun& run, const TexelIrradiance& texels, const nlohmann::json& report,
                                const std::filesystem::path& out_dir);

}  // namespace rad
