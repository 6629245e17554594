#include "jobs/job_spec.h"
#include "jobs/grid_spec.h"
#include "jobs/json_guard.h"

#include "engine/core/types.h"
#include "engine/scene/light_group_options.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace rad::jobs {
namespace {

using nlohmann::json;

std::string shortNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// ---- the spec file --------------------------------------------------------------------------

std::string withoutExceptionTag(const std::string& what) {
  // nlohmann prefixes "[json.exception.parse_error.101] "; the rest names line and column.
  const auto close = what.find("] ");
  return what.starts_with("[json.exception.") && close != std::string::npos
             ? what.substr(close + 2)
             : what;
}

json parseSpecText(std::string_view text, const std::filesystem::path& path) {
  checkJsonText(text, path.string());
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(path.string() + ": invalid JSON: " + withoutExceptionTag(e.what()));
  }
}

std::string readSpecFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open job spec");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string typeName(const json& value) { return value.type_name(); }

class SpecReader {
 public:
  SpecReader(std::filesystem::path path, BakeOptions defaults, SpecPaths paths)
      : path_(std::move(path)), paths_(paths), spec_{std::move(defaults), std::nullopt, {}} {}

  JobSpec read(const json& root) {
    if (!root.is_object())
      throw InputError(path_.string() + ": the job spec must be a JSON object, not " +
                       typeName(root));
    for (const auto& [key, value] : root.items()) readEntry(key, value);
    return spec_;
  }

 private:
  [[noreturn]] void fail(std::string_view key, const std::string& what) const {
    throw InputError(path_.string() + ": " + std::string(key) + ": " + what);
  }

  void readEntry(const std::string& key, const json& value) {
    if (isChoiceOption(key)) return readChoice(key, value);
    if (isNumberOption(key)) return readNumber(key, value);
    if (key == "points") return readPoints(value);
    if (key == "spectra") return readSpectra(value);
    if (key == "lights") return readLights(value);
    if (key == "sky") return readSky(value);
    if (key == "version") return readVersion(value);
    if (key == "limits") return readLimits(value);
    if (key == "lightmap_checker") return readFlag(key, value, spec_.options.lightmap_checker);
    if (key == "directional_lightmaps") return readFlag(key, value, spec_.options.directional_lightmaps);
    if (key == "light_groups") return readLightGroups(value);
    if (key == "light_scenes") return readLightScenes(value);
    if (isLightingKey(key)) {
      try {
        return readLightingKey(key, value, spec_.options.lighting);
      } catch (const SpecKeyError& e) {
        fail(e.key, e.what());
      }
    }
    fail(key, "unknown key (valid: " + validKeys() + ")");
  }

  static std::string validKeys() {
    std::vector<std::string_view> keys{"version"};
    for (const auto kind : componentKinds()) keys.push_back(kind);
    for (const auto key : numberOptionKeys()) keys.push_back(key);
    for (const auto key : {"points", "spectra", "lights", "sky", "limits", "lightmap_checker", "directional_lightmaps", "light_groups", "light_scenes",
                           "maintenance_factor", "automatic_grids", "grids"})
      keys.push_back(key);
    return joinedNames(keys);
  }

  // One option set by two keys (a flat key and a component's parameter) is ambiguous.
  void noteOptionSet(std::string_view option, const std::string& key) {
    const auto [it, inserted] = option_keys_.emplace(std::string(option), key);
    if (!inserted && it->second != key)
      fail(key, "sets the same option as '" + it->second + "'; give it once");
  }

  void readFlag(const std::string& key, const json& value, bool& flag) {
    if (!value.is_boolean()) fail(key, "expected true or false, got " + typeName(value));
    flag = value.get<bool>();
  }

  // texel_density is texel_size's inverse: the two together would contradict each other.
  void noteTexelDensity(const std::string& key) {
    const std::string other = key == "texel_size" ? "texel_density" : "texel_size";
    if (option_keys_.count(other))
      fail(key, "the spec gives " + other + " too; texel_density (texels per metre) is the inverse of texel_size "
                "(metres), give one");
  }

  void readVersion(const json& value) {
    if (!value.is_number_integer() || value.get<int64_t>() != kJobSpecVersion)
      fail("version", "this program reads version " + std::to_string(kJobSpecVersion) + ", got " + value.dump());
  }

  void readLimits(const json& value) {
    if (!value.is_object()) fail("limits", "expected an object, got " + typeName(value));
    for (const auto& [key, limit] : value.items()) {
      const std::string name = "limits." + key;
      if (key != "wall_s" && key != "memory_mib") fail(name, "unknown key (valid: wall_s, memory_mib)");
      if (!limit.is_number()) fail(name, "expected a number, got " + typeName(limit));
      const double v = limit.get<double>();
      if (!std::isfinite(v) || v <= 0.0 || v > 1e9) fail(name, "must be positive and at most 1e9, got " + limit.dump());
      if (key == "wall_s") spec_.limits.wall_s = v;
      else spec_.limits.memory_bytes = static_cast<uint64_t>(v * 1048576.0);
    }
  }

  std::filesystem::path filePath(std::string_view key, const std::filesystem::path& name) const {
    if (paths_ == SpecPaths::anywhere) return name.is_absolute() ? name : path_.parent_path() / name;
    const auto inside = resolveInside(path_.parent_path(), name);
    if (!inside) fail(key, "'" + name.string() + "' is outside the job's folder (use a file name of the upload)");
    return *inside;
  }

  // {"NODE": "file.ies", ...}: paths relative to the spec file's folder.
  void readLights(const json& value) {
    if (!value.is_object()) fail("lights", "expected an object {\"NODE\": \"file.ies\"}, got " + typeName(value));
    for (const auto& [node, file] : value.items()) {
      const std::string key = "lights." + node;
      if (node.empty()) fail("lights", "a node name is empty");
      if (!file.is_string()) fail(key, "expected a string (a .ies or .ldt path), got " + typeName(file));
      const std::filesystem::path path = file.get<std::string>();
      if (path.empty()) fail(key, "the path is empty");
      try {
        checkLightFileName(path.string());
      } catch (const OptionValueError& e) {
        fail(key, e.what());
      }
      spec_.options.light_files.push_back({node, filePath(key, path)});
    }
  }

  // "extras", or {"NAME": ["MEMBER", ...], ...} (engine/scene/light_group_options.h).
  void readLightGroups(const json& value) {
    LightGroupOptions& groups = spec_.options.light_groups;
    if (value.is_string()) {
      if (value.get<std::string>() != "extras")
        fail("light_groups", "expected \"extras\" or an object {\"NAME\": [\"MEMBER\", ...]}, got \"" +
                                 value.get<std::string>() + "\"");
      groups.from_extras = true;
      return;
    }
    if (!value.is_object() || value.empty())
      fail("light_groups", "expected \"extras\" or a non-empty object {\"NAME\": [\"MEMBER\", ...]}, got " +
                               (value.is_object() ? std::string("{}") : typeName(value)));
    for (const auto& [name, members] : value.items()) {
      const std::string key = "light_groups." + name;
      if (!isLightGroupName(name))
        fail(key, "a group name is 1 to 64 letters, digits, '_', '-' or '.', not starting with '.'");
      if (!members.is_array() || members.empty())
        fail(key, "expected a non-empty list of light, node or emissive material names (or \"sky\"), got " +
                      (members.is_array() ? std::string("[]") : typeName(members)));
      LightGroupSpec& group = groups.groups.emplace_back(LightGroupSpec{name, {}});
      for (const json& member : members) {
        if (!member.is_string() || member.get<std::string>().empty())
          fail(key, "a member must be a non-empty string, got " + member.dump());
        group.members.push_back(member.get<std::string>());
      }
    }
  }

  // {"NAME": {"GROUP": WEIGHT, ...}, ...}: the groups are checked against the scene's when it is
  // read (engine/scene/light_groups.cpp).
  void readLightScenes(const json& value) {
    if (!value.is_object() || value.empty())
      fail("light_scenes", "expected a non-empty object {\"NAME\": {\"GROUP\": WEIGHT, ...}}, got " +
                               (value.is_object() ? std::string("{}") : typeName(value)));
    for (const auto& [name, weights] : value.items()) {
      const std::string key = "light_scenes." + name;
      if (name.empty()) fail("light_scenes", "a light scene's name is empty");
      if (!weights.is_object() || weights.empty())
        fail(key, "expected a non-empty object {\"GROUP\": WEIGHT, ...}, got " +
                      (weights.is_object() ? std::string("{}") : typeName(weights)));
      LightScene& scene = spec_.options.light_groups.scenes.emplace_back(LightScene{name, {}});
      for (const auto& [group, weight] : weights.items()) {
        if (!weight.is_number() || !std::isfinite(weight.get<double>()) || weight.get<double>() < 0.0)
          fail(key + "." + group, "expected a finite weight of at least 0, got " + weight.dump());
        scene.weights.emplace_back(group, weight.get<double>());
      }
    }
  }

  // {"type": "cie_overcast", "horizontal_illuminance_lux": E}
  void readSky(const json& value) {
    if (!value.is_object()) fail("sky", "expected an object, got " + typeName(value));
    for (const auto& [key, v] : value.items())
      if (key != "type" && key != "horizontal_illuminance_lux")
        fail("sky." + key, "unknown key (valid: type, horizontal_illuminance_lux)");
    if (!value.contains("type") || !value["type"].is_string() || value["type"].get<std::string>() != "cie_overcast")
      fail("sky.type", "must be \"cie_overcast\" (the one sky available)");
    if (!value.contains("horizontal_illuminance_lux") || !value["horizontal_illuminance_lux"].is_number())
      fail("sky.horizontal_illuminance_lux", "expected a number (lux)");
    const double lux = value["horizontal_illuminance_lux"].get<double>();
    if (!std::isfinite(lux) || lux <= 0.0)
      fail("sky.horizontal_illuminance_lux", "must be a positive finite number, got " + shortNumber(lux));
    spec_.options.sky_horizontal_illuminance_lux = lux;
  }

  // A component: "NAME", or {"type": NAME, PARAMETER: NUMBER, ...} where a missing type keeps
  // the current (default) name.
  void readChoice(const std::string& kind, const json& value) {
    if (value.is_string()) return selectNamed(kind, value.get<std::string>());
    if (!value.is_object())
      fail(kind, "expected a string, got " + typeName(value) + " (a name, or an object {\"type\": NAME, ...})");
    if (value.contains("type")) {
      if (!value["type"].is_string()) fail(kind + ".type", "expected a string, got " + typeName(value["type"]));
      selectNamed(kind, value["type"].get<std::string>());
    }
    const std::string name(selectedComponent(spec_.options, kind));
    for (const auto& [parameter, number] : value.items())
      if (parameter != "type") readParameter(kind, name, parameter, number);
  }

  void readParameter(const std::string& kind, const std::string& name, const std::string& parameter,
                     const json& number) {
    const std::string key = kind + "." + parameter;
    const std::string_view option = optionOf(kind, name, parameter);
    try {
      if (option.empty()) setComponentParameter(spec_.options, kind, name, parameter, 0.0);  // throws, listing the valid ones
    } catch (const OptionValueError& e) {
      fail(kind, e.what());
    }
    if (!number.is_number()) fail(key, "expected a number, got " + typeName(number));
    try {
      setComponentParameter(spec_.options, kind, name, parameter, number.get<double>());
    } catch (const OptionValueError& e) {
      fail(key, e.what());
    }
    noteOptionSet(option, key);
  }

  void selectNamed(const std::string& kind, const std::string& name) {
    try {
      setChoiceOption(spec_.options, kind, name);
    } catch (const OptionValueError& e) {
      fail(kind, e.what());
    }
  }

  static std::string_view optionOf(std::string_view kind, std::string_view name, std::string_view parameter) {
    for (const auto& p : componentParameters(kind, name))
      if (p.name == parameter) return p.option;
    return {};
  }

  void readNumber(const std::string& key, const json& value) {
    if (!value.is_number()) fail(key, "expected a number, got " + typeName(value));
    try {
      setNumberOption(spec_.options, key, value.get<double>());
    } catch (const OptionValueError& e) {
      fail(key, e.what());
    }
    if (key == "texel_size" || key == "texel_density") noteTexelDensity(key);
    noteOptionSet(key, key);
  }

  void readPoints(const json& value) {
    if (!value.is_string()) fail("points", "expected a string (a path), got " + typeName(value));
    const std::filesystem::path points = value.get<std::string>();
    if (points.empty()) fail("points", "the path is empty");
    spec_.points = filePath("points", points);
  }

  void readSpectra(const json& value) {
    if (!value.is_object())
      fail("spectra", "expected an object {\"material:NAME\": \"FILE.csv\", ...}, got " + typeName(value));
    for (const auto& [target, file] : value.items()) {
      if (!file.is_string()) fail("spectra", target + ": expected a string (a path), got " + typeName(file));
      try {
        SpectrumAssignment a = parseSpectrumAssignment(target, file.get<std::string>());
        a.file = filePath("spectra", a.file);
        setSpectrum(spec_.options, std::move(a));
      } catch (const OptionValueError& e) {
        fail("spectra", e.what());
      }
    }
  }

  std::filesystem::path path_;
  SpecPaths paths_;
  JobSpec spec_;
  std::map<std::string, std::string, std::less<>> option_keys_;  // option → the spec key that set it
};

}  // namespace

void checkLightFileName(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".ies" && ext != ".ldt") throw OptionValueError("'" + file + "' is not an .ies or .ldt file");
}

LightFile parseLightAssignment(std::string_view text) {
  const size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 == text.size())
    throw OptionValueError("expected NODE=FILE.ies|.ldt, got '" + std::string(text) + "'");
  const std::string file(text.substr(eq + 1));
  checkLightFileName(file);
  return {std::string(text.substr(0, eq)), file};
}

bool isChoiceOption(std::string_view key) { return isComponentKind(key); }

std::vector<std::string_view> availableChoices(std::string_view key) {
  if (!isComponentKind(key)) throw std::invalid_argument("not a choice option: " + std::string(key));
  return componentNames(key);
}

void setChoiceOption(BakeOptions& options, std::string_view key, std::string_view value) {
  if (!isComponentKind(key)) throw std::invalid_argument("not a choice option: " + std::string(key));
  selectComponent(options, key, value);
}

SpectrumAssignment parseSpectrumAssignment(std::string_view target, std::string_view file) {
  SpectrumAssignment a;
  const auto colon = target.find(':');
  const std::string_view kind = target.substr(0, colon);
  if (colon == std::string_view::npos || (kind != "material" && kind != "light"))
    throw OptionValueError("'" + std::string(target) + "': expected material:NAME or light:NAME");
  a.target = kind == "material" ? SpectrumAssignment::Target::material : SpectrumAssignment::Target::light;
  a.name = std::string(target.substr(colon + 1));
  if (a.name.empty()) throw OptionValueError("'" + std::string(target) + "': the name is empty");
  // FILE.csv#COLUMN picks one value column. The last '#' starts the column, so a path that has
  // a '#' of its own must name a column too.
  const auto hash = file.rfind('#');
  a.file = std::string(file.substr(0, hash));
  if (hash != std::string_view::npos) a.column = std::string(file.substr(hash + 1));
  if (a.file.empty()) throw OptionValueError(a.key() + ": the file is empty");
  if (hash != std::string_view::npos && a.column.empty())
    throw OptionValueError(a.key() + ": '" + std::string(file) + "' names no column after '#'");
  return a;
}

void setSpectrum(BakeOptions& options, SpectrumAssignment assignment) {
  std::erase_if(options.spectra, [&](const SpectrumAssignment& a) { return a.key() == assignment.key(); });
  options.spectra.push_back(std::move(assignment));
}

JobSpec parseJobSpec(std::string_view text, const std::filesystem::path& path, BakeOptions defaults,
                     SpecPaths paths) {
  return SpecReader(path, std::move(defaults), paths).read(parseSpecText(text, path));
}

JobSpec readJobSpecFile(const std::filesystem::path& path, BakeOptions defaults, SpecPaths paths) {
  return parseJobSpec(readSpecFile(path), path, std::move(defaults), paths);
}

std::optional<std::filesystem::path> resolveInside(const std::filesystem::path& folder,
                                                   const std::filesystem::path& name) {
  if (name.empty() || name.is_absolute() || name.has_root_name()) return std::nullopt;
  for (const auto& part : name)
    if (part == "..") return std::nullopt;
  std::error_code ec;
  const auto base = std::filesystem::weakly_canonical(folder, ec);
  if (ec) return std::nullopt;
  const auto resolved = std::filesystem::weakly_canonical(folder / name, ec);
  if (ec) return std::nullopt;
  const auto [end, _] = std::mismatch(base.begin(), base.end(), resolved.begin(), resolved.end());
  if (end != base.end()) return std::nullopt;
  return folder / name;
}

BakeOptions readJobSpec(const std::filesystem::path& path, BakeOptions defaults) {
  return readJobSpecFile(path, std::move(defaults)).options;
}

}  // namespace rad::jobs
