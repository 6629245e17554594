#include "engine/output/report_pictures.h"

#include "engine/output/grid_plan.h"

#include <cctype>
#include <cmath>
#include <limits>
#include <set>

namespace rad {
namespace {

const Rgb8 kNothing{128, 128, 128};

PictureFile previewFalseColour(const BakeRun& run, const TexelIrradiance& texels, const std::filesystem::path& out_dir) {
  const PreviewView& view = run.preview;
  const PreviewImage image = renderRadiance(run.scene, run.polygons, run.solver.solution(), run.visibility, view.camera,
                                            view.width, view.height, &texels, PreviewQuantity::irradiance);
  std::vector<float> lux(image.radiance.size());
  for (size_t k = 0; k < lux.size(); ++k) {
    const glm::vec3& e = image.radiance[k];
    lux[k] = std::isnan(e.x) ? std::numeric_limits<float>::quiet_NaN() : float(luminance(Rgb(e)));
  }
  const LuxScale scale = luxScales(lux).log;
  writePng(out_dir / "preview_falsecolour.png", falseColourPicture(image.width, image.height, lux, scale));
  return {"preview_falsecolour.png", "preview", scale};
}

}  // namespace

RgbImage falseColourPicture(int width, int height, std::span<const float> lux, const LuxScale& scale) {
  RgbImage img(width, height + legendHeight());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float v = lux[size_t(y) * width + x];
      img.set(x, y, std::isnan(v) ? kNothing : falseColour(v, scale));
    }
  img.paste(legendImage(width, scale), 0, height);
  return img;
}

std::string gridPictureFile(const std::string& name) {
  std::string plain;
  for (const char c : name) plain += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ? c : '_';
  if (plain.empty() || plain.front() == '.') plain = "_" + plain;
  return "grids/" + plain + ".png";
}

std::vector<PictureFile> writeGridPlans(const nlohmann::json& report, const std::filesystem::path& out_dir) {
  std::vector<PictureFile> out;
  const auto lighting = report.find("lighting");
  if (lighting == report.end() || !lighting->is_object()) return out;
  std::set<std::string> used;
  for (const nlohmann::json& grid : lighting->value("grids", nlohmann::json::array())) {
    const GridValues values = gridValues(grid, *lighting);
    std::string file = gridPictureFile(values.name);
    for (int k = 2; !used.insert(file).second; ++k) file = gridPictureFile(values.name + "_" + std::to_string(k));
    const GridPlan plan = drawGridPlan(values);
    std::filesystem::create_directories(out_dir / "grids");
    writePng(out_dir / file, plan.image);
    out.push_back({file, "Grid " + values.name, plan.scale});
  }
  return out;
}

void writeReportPicturesAndHtml(const BakeRun& run, const TexelIrradiance& texels, const nlohmann::json& report,
                                const std::filesystem::path& out_dir) {
  ReportPictures pictures;
  pictures.preview_falsecolour = previewFalseColour(run, texels, out_dir);
  pictures.grids = writeGridPlans(report, out_dir);
  writeReportHtml(out_dir / "report.html", report, pictures);
}

}  // namespace rad
