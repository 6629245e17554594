#include "engine/output/report_html.h"

#include "engine/output/validation_statement.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace rad {
namespace {

using nlohmann::json;

constexpr std::string_view kStyle = R"(
@page { size: A4; margin: 14mm 12mm; }
* { box-sizing: border-box; }
body { font: 10pt/1.35 "DejaVu Sans", "Liberation Sans", Arial, sans-serif; color: #111; margin: 0 auto; max-width: 186mm; }
@media screen { body { padding: 8mm 6mm; } }
h1 { font-size: 17pt; margin: 0 0 2mm; }
h2 { font-size: 13pt; margin: 6mm 0 2mm; border-bottom: 1.5pt solid #333; }
h3 { font-size: 11pt; margin: 4mm 0 1mm; }
section { break-before: page; }
section.first { break-before: auto; }
table { border-collapse: collapse; width: 100%; font-size: 8.5pt; margin: 1mm 0 3mm; }
th, td { border-bottom: 0.5pt solid #bbb; padding: 1.2mm 1.5mm; text-align: left; vertical-align: top; }
th { background: #eee; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
td.num { white-space: nowrap; }
table.grids { font-size: 7.5pt; }
table.grids th, table.grids td { padding: 1mm 1mm; }
tr, figure { break-inside: avoid; }
figure { margin: 3mm 0; }
figcaption { font-size: 8.5pt; color: #333; }
img { max-width: 100%; height: auto; }
img.plan { max-height: 120mm; }
p.note { font-size: 8.5pt; color: #444; }
ul.plain { margin: 0; padding-left: 4mm; }
code { font-size: 8.5pt; }
)";

std::string str(const json& j, const char* key, const std::string& fallback = "") {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : fallback;
}

std::string fixed(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, v);
  return text;
}

class Html {
 public:
  void raw(std::string_view s) { out_ += s; }
  void text(std::string_view s) { out_ += htmlEscape(s); }
  void element(std::string_view tag, std::string_view content) {
    // Appended piece by piece: GCC 12 at -O3 warns falsely on "<" + std::string (bug 105329).
    out_ += '<';
    out_ += tag;
    out_ += '>';
    text(content);
    out_ += "</";
    out_ += tag;
    out_ += '>';
  }
  // A cell holding the number at `pointer` in the report (`value` is report[pointer]).
  void number(const json& value, const std::string& pointer, int decimals) {
    if (!value.is_number()) return raw("<td class=\"num\">&ndash;</td>");
    out_ += "<td class=\"num\" data-pointer=\"" + htmlEscape(pointer) + "\" data-value=\"" + htmlEscape(value.dump()) +
            "\" data-decimals=\"" + std::to_string(decimals) + "\">" + fixed(value.get<double>(), decimals) + "</td>";
  }
  void cell(std::string_view content) { element("td", content); }
  void headerRow(std::initializer_list<std::pair<std::string_view, bool>> columns) {
    raw("<thead><tr>");
    for (const auto& [name, numeric] : columns) {
      raw(numeric ? "<th class=\"num\">" : "<th>");
      text(name);
      raw("</th>");
    }
    raw("</tr></thead>");
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

// A plan entry in words: strings as they are, objects as nested lists.
void describe(Html& h, const json& j, int depth = 0) {
  if (j.is_string()) return h.text(j.get<std::string>());
  if (j.is_boolean()) return h.text(j.get<bool>() ? "yes" : "no");
  if (j.is_null()) return h.text("none");
  if (!j.is_structured()) return h.text(j.dump());
  if (j.empty()) return h.text(j.is_array() ? "none" : "-");
  if (depth >= 3) return h.text(j.dump(-1, ' ', false, json::error_handler_t::replace));
  h.raw("<ul class=\"plain\">");
  for (auto it = j.begin(); it != j.end(); ++it) {
    h.raw("<li>");
    if (j.is_object()) {
      h.text(it.key());
      h.raw(": ");
    }
    describe(h, it.value(), depth + 1);
    h.raw("</li>");
  }
  h.raw("</ul>");
}

void summarySection(Html& h, const json& r) {
  const json& scene = r.value("scene", json::object());
  const json& result = r.value("result", json::object());
  const std::string file = str(scene, "file", "scene");
  h.raw("<section class=\"first\" id=\"summary\"><h1>Lighting report: ");
  h.text(std::filesystem::path(file).filename().string());
  h.raw("</h1><p class=\"note\">Diffuse global illumination (wavelet radiosity) computed by radiosity; the "
        "numbers below are those of <code>report.json</code> in the same folder.</p>");
  h.raw("<h2>Scene and solve</h2><table class=\"summary\"><tbody>");
  h.raw("<tr><th>scene file</th>");
  h.cell(file);
  h.raw("</tr>");
  const auto row = [&](std::string_view label, const json& parent, const char* key, const std::string& base, int decimals) {
    h.raw("<tr><th>");
    h.text(label);
    h.raw("</th>");
    h.number(parent.value(key, json()), base + "/" + key, decimals);
    h.raw("</tr>");
  };
  row("input triangles", scene, "input_triangles", "/scene", 0);
  row("polygons", scene, "polygons", "/scene", 0);
  row("surfaces", scene, "surfaces", "/scene", 0);
  row("materials", scene, "materials", "/scene", 0);
  row("lights", scene, "lights", "/scene", 0);
  row("photometric lights", scene, "photometric_lights", "/scene", 0);
  h.raw("<tr><th>sky</th>");
  const json sky = scene.value("sky", json());
  h.cell(sky.is_object() ? "CIE standard overcast sky, horizontal illuminance " +
                               fixed(sky.value("horizontal_illuminance_lux", 0.0), 0) + " lx"
                         : std::string("none"));
  h.raw("</tr><tr><th>converged</th>");
  h.cell(result.value("converged", false) ? "yes" : "no");
  h.raw("</tr>");
  row("unshot fraction", result, "unshot_fraction", "/result", 5);
  row("residual estimate", result, "residual_estimate", "/result", 5);
  // What the solve did with the light still unshot when it stopped (engine/solver/unshot_light.h).
  const json unshot = result.value("unshot_light", json::object());
  h.raw("<tr><th>unshot light</th>");
  h.cell(str(unshot, "method", "-"));
  h.raw("</tr>");
  if (unshot.value("method", "") == "ambient")
    row("its ambient estimate (lm)", unshot, "ambient_flux_lm", "/result/unshot_light", 1);
  row("elements", result, "elements", "/result", 0);
  row("injected flux (lm)", result, "injected_flux_lm", "/result", 1);
  row("rays cast", result, "rays_cast", "/result", 0);
  row("wall time (s)", r, "wall_s", "", 1);
  h.raw("</tbody></table>");
  const json warnings = r.value("warnings", json::array());
  h.raw("<h3>Warnings</h3>");
  if (warnings.empty()) h.raw("<p>None.</p>");
  else {
    h.raw("<ul class=\"warnings\">");
    for (const json& w : warnings) h.element("li", w.is_string() ? w.get<std::string>() : w.dump());
    h.raw("</ul>");
  }
  h.raw("</section>");
}

void gridTable(Html& h, const json& grids) {
  h.raw("<h3>Calculation grids</h3><table class=\"grids\">");
  h.headerRow({{"grid", false}, {"room", false}, {"kind", false}, {"height m", true}, {"points", true},
               {"Ē lx", true}, {"Emin lx", true}, {"Emax lx", true}, {"U0", true}, {"Emin/Emax", true},
               {"DF mean %", true}, {"DF min %", true}});
  h.raw("<tbody>");
  for (size_t k = 0; k < grids.size(); ++k) {
    const json& g = grids[k];
    const std::string base = "/lighting/grids/" + std::to_string(k);
    const json& stats = g.value("stats", json::object());
    const json& df = g.value("daylight_factor", json::object());
    h.raw("<tr>");
    h.cell(str(g, "name") + (g.value("task_area", false) ? " (task area)" : ""));
    h.cell(str(g, "room", "-"));
    h.cell(str(g, "kind") + (g.contains("source") ? ", " + str(g, "source") : ""));
    h.number(g.value("height_m", json()), base + "/height_m", 2);
    h.raw("<td class=\"num\">" + std::to_string(g.value("nu", 0)) + " &times; " + std::to_string(g.value("nv", 0)) + "</td>");
    h.number(stats.value("E_mean", json()), base + "/stats/E_mean", 1);
    h.number(stats.value("E_min", json()), base + "/stats/E_min", 1);
    h.number(stats.value("E_max", json()), base + "/stats/E_max", 1);
    h.number(stats.value("U0", json()), base + "/stats/U0", 2);
    h.number(stats.value("Emin_Emax", json()), base + "/stats/Emin_Emax", 2);
    h.number(df.value("mean_percent", json()), base + "/daylight_factor/mean_percent", 2);
    h.number(df.value("min_percent", json()), base + "/daylight_factor/min_percent", 2);
    h.raw("</tr>");
  }
  h.raw("</tbody></table>");
}

// Task areas with their grids' and surroundings' statistics (looked up by grid name).
void taskAreaTable(Html& h, const json& lighting) {
  const json& areas = lighting.value("task_areas", json::array());
  if (areas.empty()) return;
  const json& grids = lighting.value("grids", json::array());
  const auto gridIndex = [&](const std::string& name) -> std::optional<size_t> {
    for (size_t k = 0; k < grids.size(); ++k)
      if (str(grids[k], "name") == name) return k;
    return std::nullopt;
  };
  h.raw("<h3>Task areas and their surroundings</h3><table class=\"task-areas\">");
  h.headerRow({{"task area", false}, {"grid", false}, {"Ē lx", true}, {"U0", true}, {"surrounding grid", false},
               {"Ē lx", true}, {"U0", true}});
  h.raw("<tbody>");
  for (const json& a : areas) {
    h.raw("<tr>");
    h.cell(str(a, "name"));
    for (const char* key : {"grid", "surrounding_grid"}) {
      const std::string name = str(a, key, "-");
      h.cell(name);
      const auto k = gridIndex(name);
      const json stats = k ? grids[*k].value("stats", json::object()) : json::object();
      const std::string base = k ? "/lighting/grids/" + std::to_string(*k) + "/stats" : "";
      h.number(stats.value("E_mean", json()), base + "/E_mean", 1);
      h.number(stats.value("U0", json()), base + "/U0", 2);
    }
    h.raw("</tr>");
  }
  h.raw("</tbody></table>");
}

void roomTable(Html& h, const json& rooms) {
  if (rooms.empty()) return;
  h.raw("<h3>Rooms</h3><table class=\"rooms\">");
  h.headerRow({{"room", false}, {"floor area m²", true}, {"walls Ē lx", true}, {"ceiling Ē lx", true}, {"grids", false}});
  h.raw("<tbody>");
  for (size_t k = 0; k < rooms.size(); ++k) {
    const json& room = rooms[k];
    const std::string base = "/lighting/rooms/" + std::to_string(k);
    h.raw("<tr>");
    h.cell(str(room, "name"));
    h.number(room.value("floor_area_m2", json()), base + "/floor_area_m2", 2);
    h.number(room.value("wall_mean_lux", json()), base + "/wall_mean_lux", 1);
    h.number(room.value("ceiling_mean_lux", json()), base + "/ceiling_mean_lux", 1);
    std::string names;
    for (const json& g : room.value("grids", json::array())) names += (names.empty() ? "" : ", ") + (g.is_string() ? g.get<std::string>() : g.dump());
    h.cell(names.empty() ? "-" : names);
    h.raw("</tr>");
  }
  h.raw("</tbody></table>");
}

void luminaireTable(Html& h, const json& luminaires) {
  h.raw("<h3>Luminaire schedule</h3>");
  if (luminaires.empty()) return h.raw("<p>No lights and no emissive surfaces.</p>");
  h.raw("<table class=\"luminaires\">");
  h.headerRow({{"type", false}, {"file", false}, {"luminaire", false}, {"lamp lm", true}, {"luminaire lm", true}, {"count", true}, {"group", false}});
  h.raw("<tbody>");
  for (size_t k = 0; k < luminaires.size(); ++k) {
    const json& l = luminaires[k];
    const std::string base = "/lighting/luminaires/" + std::to_string(k);
    h.raw("<tr>");
    h.cell(str(l, "kind"));
    h.cell(str(l, "file", "-"));
    h.cell(str(l, "luminaire"));
    h.number(l.value("lamp_lumens", json()), base + "/lamp_lumens", 0);
    h.number(l.value("luminaire_lumens", json()), base + "/luminaire_lumens", 0);
    h.number(l.value("count", json()), base + "/count", 0);
    h.cell(str(l, "group", "-"));
    h.raw("</tr>");
  }
  h.raw("</tbody></table>");
}

void lightingSection(Html& h, const json& r) {
  h.raw("<section id=\"lighting\"><h2>Illuminance</h2>");
  const auto it = r.find("lighting");
  if (it == r.end() || !it->is_object()) {
    h.raw("<p>This bake has no calculation grids, room statistics or luminaire schedule (its report.json "
          "has no <code>lighting</code> section).</p></section>");
    return;
  }
  const json& lighting = *it;
  h.raw("<p>Maintained values, maintenance factor ");
  h.raw(lighting.value("maintenance_factor", json()).is_number()
            ? "<span data-pointer=\"/lighting/maintenance_factor\" data-value=\"" +
                  htmlEscape(lighting["maintenance_factor"].dump()) + "\">" +
                  fixed(lighting["maintenance_factor"].get<double>(), 2) + "</span>"
            : std::string("&ndash;"));
  h.raw(". U0 = Emin / Ē. DF: daylight factor under the CIE overcast sky, where the bake has one.</p>");
  gridTable(h, lighting.value("grids", json::array()));
  taskAreaTable(h, lighting);
  roomTable(h, lighting.value("rooms", json::array()));
  luminaireTable(h, lighting.value("luminaires", json::array()));
  if (const std::string method = str(lighting, "method"); !method.empty()) {
    h.raw("<h3>Method</h3><p class=\"method\">");
    h.text(method);
    h.raw("</p>");
  }
  h.raw("</section>");
}

// Rows of one group's or light scene's grids: Ē, Emin, Emax, U0 (maintained).
void groupGridRows(Html& h, const std::string& label, const json& grids, const std::string& base) {
  for (size_t j = 0; j < grids.size(); ++j) {
    const json& stats = grids[j].value("stats", json::object());
    const std::string at = base + "/grids/" + std::to_string(j) + "/stats";
    h.raw("<tr>");
    h.cell(label);
    h.cell(str(grids[j], "name"));
    h.number(stats.value("E_mean", json()), at + "/E_mean", 1);
    h.number(stats.value("E_min", json()), at + "/E_min", 1);
    h.number(stats.value("E_max", json()), at + "/E_max", 1);
    h.number(stats.value("U0", json()), at + "/U0", 2);
    h.raw("</tr>");
  }
}

void lightGroupsSection(Html& h, const json& r) {
  const json groups = r.value("light_groups", json::array());
  if (groups.empty()) return;
  const json scenes = r.value("light_scenes", json::array());
  h.raw("<section id=\"light-groups\"><h2>Light groups and light scenes</h2><p>Each group solved on its own "
        "with only its sources lit, on the bake's mesh; light adds up, so a light scene is the weighted sum of its "
        "groups, point by point.</p><table class=\"groups\">");
  h.headerRow({{"group", false}, {"members", false}, {"lights", true}, {"emissive surfaces", true}, {"sky", false},
               {"shots", true}, {"solve s", true}});
  h.raw("<tbody>");
  for (size_t i = 0; i < groups.size(); ++i) {
    const json& g = groups[i];
    const std::string base = "/light_groups/" + std::to_string(i);
    std::string members;
    for (const json& m : g.value("members", json::array())) members += (members.empty() ? "" : ", ") + m.get<std::string>();
    h.raw("<tr>");
    h.cell(str(g, "name"));
    h.cell(members.empty() ? "(every source no other group names)" : members);
    h.number(g.value("lights", json()), base + "/lights", 0);
    h.number(g.value("emissive_polygons", json()), base + "/emissive_polygons", 0);
    h.cell(g.value("sky", false) ? "yes" : "no");
    h.number(g.value("shots", json()), base + "/shots", 0);
    h.number(g.value("solve_s", json()), base + "/solve_s", 1);
    h.raw("</tr>");
  }
  h.raw("</tbody></table><h3>Grids by group and light scene</h3><table class=\"grids\">");
  h.headerRow({{"group or light scene", false}, {"grid", false}, {"Ē lx", true}, {"Emin lx", true}, {"Emax lx", true}, {"U0", true}});
  h.raw("<tbody>");
  for (size_t i = 0; i < groups.size(); ++i)
    groupGridRows(h, "group " + str(groups[i], "name"), groups[i].value("lighting", json::object()).value("grids", json::array()),
                  "/light_groups/" + std::to_string(i) + "/lighting");
  for (size_t i = 0; i < scenes.size(); ++i) {
    std::string label = "scene " + str(scenes[i], "name") + " (";
    bool first = true;
    const json weights = scenes[i].value("weights", json::object());
    for (const auto& [name, w] : weights.items()) {
      label += (first ? "" : ", ") + name + " × " + fixed(w.get<double>(), 2);
      first = false;
    }
    groupGridRows(h, label + ")", scenes[i].value("grids", json::array()), "/light_scenes/" + std::to_string(i));
  }
  h.raw("</tbody></table></section>");
}

// The scale in words; its range where known (a picture's legend always shows it).
std::string scaleWords(const LuxScale& s) {
  const std::string kind = std::string(s.log ? "logarithmic" : "linear") + " lux scale";
  if (!std::isfinite(s.min) || !std::isfinite(s.max)) return kind;
  return kind + " from " + formatLux(s.min) + " to " + formatLux(s.max) + " lx";
}

void figure(Html& h, const std::string& file, const std::string& caption, const char* cls) {
  h.raw("<figure><img class=\"" + std::string(cls) + "\" src=\"" + htmlEscape(file) + "\" alt=\"" + htmlEscape(caption) +
        "\"><figcaption>");
  h.text(caption);
  h.raw("</figcaption></figure>");
}

void picturesSection(Html& h, const json& r, const ReportPictures& pictures) {
  h.raw("<section id=\"pictures\"><h2>Pictures</h2>");
  for (const PictureFile& g : pictures.grids)
    figure(h, g.file, g.title + ": false colour on a " + scaleWords(g.scale) + ", isolux lines labelled in lx", "plan");
  const json preview = r.value("preview", json::object());
  figure(h, str(preview, "file", "preview.png"), "The preview: luminance seen from the preview camera, tone-mapped",
         "preview");
  if (pictures.preview_falsecolour)
    figure(h, pictures.preview_falsecolour->file,
           "The preview's illuminance (lux received) in false colour on a " +
               scaleWords(pictures.preview_falsecolour->scale) + "; grey: nothing that receives light",
           "preview");
  h.raw("</section>");
}

void planSection(Html& h, const json& r) {
  const json plan = r.value("plan", json::object());
  h.raw("<section id=\"plan\"><h2>The plan: what the bake computed</h2><table class=\"chosen\">");
  h.headerRow({{"component", false}, {"chosen", false}});
  h.raw("<tbody>");
  const json chosen = plan.value("chosen", json::object());
  for (const auto& [key, value] : chosen.items()) {
    h.raw("<tr>");
    h.cell(key);
    h.raw("<td>");
    describe(h, value);
    h.raw("</td></tr>");
  }
  h.raw("</tbody></table><h3>Left out, and why</h3>");
  const json left_out = plan.value("left_out", json::array());
  if (left_out.empty()) h.raw("<p>Nothing.</p>");
  else {
    h.raw("<table class=\"left-out\">");
    h.headerRow({{"left out", false}, {"why", false}});
    h.raw("<tbody>");
    for (const json& o : left_out) {
      h.raw("<tr>");
      h.cell(str(o, "what"));
      h.cell(str(o, "reason"));
      h.raw("</tr>");
    }
    h.raw("</tbody></table>");
  }
  h.raw("</section>");
}

void convergenceSection(Html& h, const json& r) {
  const json& series = r.value("convergence", json::array());
  h.raw("<section id=\"convergence\"><h2>Convergence</h2>");
  figure(h, "convergence.svg", "Unshot fraction of the injected power against wall time (" +
                                   std::to_string(series.size()) + " samples)", "convergence");
  if (!series.empty()) {
    const std::string base = "/convergence/" + std::to_string(series.size() - 1);
    h.raw("<table class=\"convergence\"><tbody><tr><th>last sample: time (s)</th>");
    h.number(series.back().value("t_s", json()), base + "/t_s", 2);
    h.raw("<th>unshot fraction</th>");
    h.number(series.back().value("unshot_fraction", json()), base + "/unshot_fraction", 5);
    h.raw("</tr></tbody></table>");
  }
  h.raw("</section>");
}

void validationSection(Html& h) {
  h.raw("<section id=\"validation\"><h2>Validation</h2><p>The program is checked against the analytical test "
        "cases of ");
  h.text(std::string(kValidationSuite) + ", " + std::string(kValidationSuiteTitle));
  h.raw(", that a diffuse simulator can run: the references are the cases' closed forms, computed in the "
        "program's test suite and tabled in its docs/validation.md. The largest error per case:</p>"
        "<table class=\"validation\">");
  h.headerRow({{"case", false}, {"what", false}, {"points", true}, {"largest error", true}, {"criterion per point", false}});
  h.raw("<tbody>");
  for (const ValidationCase& c : validationCases()) {
    h.raw("<tr>");
    h.cell(c.id);
    h.cell(c.title);
    h.raw("<td class=\"num\">" + std::to_string(c.points) + "</td><td class=\"num\">" +
          fixed(c.worst_error_percent, 2) + "%</td>");
    h.cell(c.criterion);
    h.raw("</tr>");
  }
  h.raw("</tbody></table><p class=\"note\">");
  h.text(validationLeftOut());
  h.raw("</p></section>");
}

}  // namespace

std::string htmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  return out;
}

std::string reportHtml(const json& report, const ReportPictures& pictures) {
  Html h;
  h.raw("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>");
  h.text("Lighting report: " + std::filesystem::path(str(report.value("scene", json::object()), "file", "scene")).filename().string());
  h.raw("</title><style>");
  h.raw(kStyle);
  h.raw("</style></head><body>\n");
  summarySection(h, report);
  lightingSection(h, report);
  lightGroupsSection(h, report);
  picturesSection(h, report, pictures);
  planSection(h, report);
  convergenceSection(h, report);
  validationSection(h);
  h.raw("\n</body></html>\n");
  return h.take();
}

void writeReportHtml(const std::filesystem::path& path, const json& report, const ReportPictures& pictures) {
  std::ofstream out(path, std::ios::binary);
  out << reportHtml(report, pictures);
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace rad
