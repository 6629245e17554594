#include "jobs/job_spec.h"

#include "engine/core/types.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

namespace rad::jobs {
namespace {

using nlohmann::json;

// ---- choice options -------------------------------------------------------------------------

template <class Enum>
struct Named {
  std::string_view name;
  Enum value;
};

// m1, m2, m3: the seed's names for the same bases.
constexpr std::array kBases{Named<BasisKind>{"haar", BasisKind::haar},     Named<BasisKind>{"linear", BasisKind::linear},
                            Named<BasisKind>{"quadratic", BasisKind::quadratic}, Named<BasisKind>{"m1", BasisKind::haar},
                            Named<BasisKind>{"m2", BasisKind::linear},     Named<BasisKind>{"m3", BasisKind::quadratic}};
constexpr std::array kVisibilities{Named<VisibilityKind>{"embree", VisibilityKind::embree}};
constexpr std::array kLinkPolicies{Named<LinkPolicy>{"top", LinkPolicy::top}};
constexpr std::array kSolvers{Named<SolverKind>{"shooting", SolverKind::shooting}};
constexpr std::array kSpectral{Named<SpectralChoice>{"auto", SpectralChoice::automatic},
                               Named<SpectralChoice>{"rgb", SpectralChoice::rgb},
                               Named<SpectralChoice>{"four_sample", SpectralChoice::four_sample},
                               Named<SpectralChoice>{"bands", SpectralChoice::bands}};

template <class Enum, size_t N>
std::vector<std::string_view> namesOf(const std::array<Named<Enum>, N>& table) {
  std::vector<std::string_view> names;
  for (const auto& entry : table) names.push_back(entry.name);
  return names;
}

std::string joined(const std::vector<std::string_view>& names) {
  std::string out;
  for (const auto name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

template <class Enum, size_t N>
Enum lookUp(const std::array<Named<Enum>, N>& table, std::string_view value) {
  for (const auto& entry : table)
    if (entry.name == value) return entry.value;
  throw OptionValueError("'" + std::string(value) + "' is not available (available: " +
                         joined(namesOf(table)) + ")");
}

// ---- numeric options ------------------------------------------------------------------------

enum class Range { positive, non_negative, unit_interval, at_least_two, zero_or_at_least_one };

struct NumberRule {
  std::string_view key;
  Range range;
  bool whole;          // counts something: must be an integer
  double max;          // inclusive upper bound
  void (*set)(BakeOptions&, double);
};

constexpr double kUnbounded = 1e300;

const std::array kNumberRules{
    NumberRule{"residual", Range::unit_interval, false, 1.0,
               [](BakeOptions& o, double v) { o.residual = v; }},
    NumberRule{"time_limit_s", Range::positive, false, kUnbounded,
               [](BakeOptions& o, double v) { o.time_limit_s = v; }},
    NumberRule{"threads", Range::non_negative, true, 4096.0,
               [](BakeOptions& o, double v) { o.threads = static_cast<int>(v); }},
    NumberRule{"texel_size", Range::non_negative, false, kUnbounded,
               [](BakeOptions& o, double v) { o.texel_size = v; }},
    NumberRule{"oracle_tolerance", Range::positive, false, kUnbounded,
               [](BakeOptions& o, double v) { o.oracle_tolerance = v; }},
    NumberRule{"min_element_size", Range::non_negative, false, kUnbounded,
               [](BakeOptions& o, double v) { o.min_element_size = v; }},
    NumberRule{"link_rays", Range::positive, true, 16777216.0,
               [](BakeOptions& o, double v) { o.link_rays = static_cast<int>(v); }},
    NumberRule{"passes", Range::positive, true, 16.0,
               [](BakeOptions& o, double v) { o.passes = static_cast<int>(v); }},
    NumberRule{"strip_aspect", Range::zero_or_at_least_one, false, kUnbounded,
               [](BakeOptions& o, double v) { o.strip_aspect = v; }},
    NumberRule{"bands", Range::at_least_two, true, 1000.0,
               [](BakeOptions& o, double v) { o.bands = static_cast<int>(v); }},
};

const NumberRule* findNumberRule(std::string_view key) {
  for (const auto& rule : kNumberRules)
    if (rule.key == key) return &rule;
  return nullptr;
}

std::string shortNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void checkNumber(const NumberRule& rule, double value) {
  const std::string got = ", got " + shortNumber(value);
  if (!std::isfinite(value)) throw OptionValueError("must be a finite number" + got);
  switch (rule.range) {
    case Range::positive:
      if (value <= 0.0) throw OptionValueError("must be positive" + got);
      break;
    case Range::non_negative:
      if (value < 0.0) throw OptionValueError("must not be negative" + got);
      break;
    case Range::unit_interval:
      if (value <= 0.0 || value > 1.0) throw OptionValueError("must be in (0, 1]" + got);
      break;
    case Range::at_least_two:
      if (value < 2.0) throw OptionValueError("must be at least 2" + got);
      break;
    case Range::zero_or_at_least_one:
      if (value != 0.0 && value < 1.0) throw OptionValueError("must be 0 (quadtree only) or at least 1" + got);
      break;
  }
  if (value > rule.max) throw OptionValueError("must be at most " + shortNumber(rule.max) + got);
  if (rule.whole && std::floor(value) != value)
    throw OptionValueError("must be a whole number" + got);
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
    fail(key, "unknown key (valid: " + validKeys() + ")");
  }

  static std::string validKeys() {
    std::string keys = "version, basis, visibility, links, solver, spectral";
    for (const auto& rule : kNumberRules) keys += ", " + std::string(rule.key);
    return keys + ", points, spectra, lights, sky, limits";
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

  void readChoice(const std::string& key, const json& value) {
    if (!value.is_string()) fail(key, "expected a string, got " + typeName(value));
    try {
      setChoiceOption(spec_.options, key, value.get<std::string>());
    } catch (const OptionValueError& e) {
      fail(key, e.what());
    }
  }

  void readNumber(const std::string& key, const json& value) {
    if (!value.is_number()) fail(key, "expected a number, got " + typeName(value));
    try {
      setNumberOption(spec_.options, key, value.get<double>());
    } catch (const OptionValueError& e) {
      fail(key, e.what());
    }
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

bool isChoiceOption(std::string_view key) {
  return key == "basis" || key == "visibility" || key == "links" || key == "solver" || key == "spectral";
}

std::vector<std::string_view> availableChoices(std::string_view key) {
  if (key == "basis") return namesOf(kBases);
  if (key == "visibility") return namesOf(kVisibilities);
  if (key == "links") return namesOf(kLinkPolicies);
  if (key == "solver") return namesOf(kSolvers);
  if (key == "spectral") return namesOf(kSpectral);
  throw std::invalid_argument("not a choice option: " + std::string(key));
}

void setChoiceOption(BakeOptions& options, std::string_view key, std::string_view value) {
  if (key == "basis") options.basis = lookUp(kBases, value);
  else if (key == "visibility") options.visibility = lookUp(kVisibilities, value);
  else if (key == "links") options.links = lookUp(kLinkPolicies, value);
  else if (key == "solver") options.solver = lookUp(kSolvers, value);
  else if (key == "spectral") options.spectral = lookUp(kSpectral, value);
  else throw std::invalid_argument("not a choice option: " + std::string(key));
}

bool isNumberOption(std::string_view key) { return findNumberRule(key) != nullptr; }

void setNumberOption(BakeOptions& options, std::string_view key, double value) {
  const NumberRule* rule = findNumberRule(key);
  if (rule == nullptr) throw std::invalid_argument("not a numeric option: " + std::string(key));
  checkNumber(*rule, value);
  rule->set(options, value);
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
