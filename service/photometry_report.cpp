#include "service/photometry_report.h"

#include "engine/photometry/header_text.h"

#include <cstdio>
#include <string>

namespace rad::cli {
namespace {

std::string fixed(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

}  // namespace

nlohmann::json photometryJson(const photometry::PhotometricDistribution& d, const std::filesystem::path& file) {
  const photometry::PhotometricData& p = d.data();
  nlohmann::json header = nlohmann::json::array();
  for (const auto& [key, value] : p.header) header.push_back({{"key", key}, {"value", value}});
  nlohmann::json tilt = nullptr;
  if (p.tilt) tilt = {{"source", p.tilt->source}, {"lamp_geometry", p.tilt->lamp_geometry}, {"angles", p.tilt->angles_deg.size()}};
  return {
      // A path is bytes on Linux; JSON needs UTF-8 (the header text is converted when parsed).
      {"file", photometry::headerText(file.string(), file.string().size())},
      {"format", photometry::formatName(p.format)},
      {"photometric_type", photometry::typeName(p.type)},
      {"symmetry", photometry::symmetryName(p.symmetry)},
      {"header", header},
      {"tilt", tilt},
      {"vertical_angles", p.vertical_deg.size()},
      {"horizontal_angles", p.horizontal_deg.size()},
      {"absolute_photometry", p.absolute},
      {"lamp_lumens", p.absolute ? nlohmann::json(nullptr) : nlohmann::json(p.lamp_lumens)},
      {"multiplier", p.multiplier},
      {"header_lumens", p.stated_lumens ? nlohmann::json(*p.stated_lumens) : nlohmann::json(nullptr)},
      {"integrated_lumens", d.integratedLumens()},
      {"max_intensity_cd", d.maxIntensity()},
      {"beam_angle_deg", {{"plane_0_180", d.beamAngles().plane_0_180}, {"plane_90_270", d.beamAngles().plane_90_270}}},
  };
}

void printPhotometry(std::ostream& out, const photometry::PhotometricDistribution& d, const std::filesystem::path& file) {
  const photometry::PhotometricData& p = d.data();
  const bool c = p.type == photometry::PhotometricType::c;
  out << file.string() << "\n"
      << "  format             " << photometry::formatName(p.format) << "\n"
      << "  photometric type   " << photometry::typeName(p.type) << "\n"
      << "  symmetry           " << photometry::symmetryName(p.symmetry) << "\n"
      << "  angles             " << p.vertical_deg.size() << " vertical x " << p.horizontal_deg.size() << " horizontal\n";
  if (p.tilt) out << "  tilt               " << p.tilt->source << " (" << p.tilt->angles_deg.size() << " angles)\n";
  out << "  header\n";
  for (const auto& [key, value] : p.header) out << "    " << key << ": " << value << "\n";
  out << "  photometry         " << (p.absolute ? "absolute" : "relative") << "\n";
  if (!p.absolute) out << "  lamp lumens        " << fixed(p.lamp_lumens, 1) << "\n";
  out << "  multiplier         " << p.multiplier << "\n"
      << "  header lumens      " << (p.stated_lumens ? fixed(*p.stated_lumens, 1) : std::string("not stated")) << "\n"
      << "  integrated lumens  " << fixed(d.integratedLumens(), 1) << "\n"
      << "  max intensity      " << fixed(d.maxIntensity(), 1) << " cd\n"
      << "  beam angle         " << fixed(d.beamAngles().plane_0_180, 1) << " deg (" << (c ? "C0-C180" : "H, V = 0")
      << "), " << fixed(d.beamAngles().plane_90_270, 1) << " deg (" << (c ? "C90-C270" : "V, H = 0") << ")\n";
}

}  // namespace rad::cli
