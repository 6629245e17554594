#include "engine/components.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

namespace rad {
namespace {

// ---- numeric options ------------------------------------------------------------------------

enum class Range { positive, non_negative, unit_interval, at_least_two, zero_or_at_least_one };

struct NumberRule {
  std::string_view key;
  Range range;
  bool whole;  // counts something: must be an integer
  double max;  // inclusive upper bound
  void (*set)(BakeOptions&, double);
  double (*get)(const BakeOptions&);
};

constexpr double kUnbounded = 1e300;

const std::array kNumberRules{
    NumberRule{"residual", Range::unit_interval, false, 1.0,
               [](BakeOptions& o, double v) { o.residual = v; }, [](const BakeOptions& o) { return residualOf(o); }},
    NumberRule{"time_limit_s", Range::positive, false, kUnbounded,
               [](BakeOptions& o, double v) { o.time_limit_s = v; },
               [](const BakeOptions& o) { return o.time_limit_s; }},
    NumberRule{"memory_budget_mib", Range::non_negative, false, kUnbounded,
               [](BakeOptions& o, double v) { o.memory_budget_mib = v; },
               [](const BakeOptions& o) { return o.memory_budget_mib; }},
    NumberRule{"mesh_cache_mib", Range::non_negative, false, kUnbounded,
               [](BakeOptions& o, double v) { o.mesh_cache_mib = v; },
               [](const BakeOptions& o) { return o.mesh_cache_mib; }},
    NumberRule{"locality_window", Range::non_negative, false, 0.99,
               [](BakeOptions& o, double v) { o.locality_window = v; },
               [](const BakeOptions& o) { return o.locality_window; }},
    NumberRule{"threads", Range::non_negative, true, 4096.0,
               [](BakeOptions& o, double v) { o.threads = static_cast<int>(v); },
               [](const BakeOptions& o) { return static_cast<double>(o.threads); }},
    NumberRule{"texel_size", Range::non_negative, false, kUnbounded,
               [](BakeOptions& o, double v) { o.texel_size = v; }, [](const BakeOptions& o) { return o.texel_size; }},
    NumberRule{"texel_density", Range::non_negative, false, kUnbounded,
               [](BakeOptions& o, double v) { o.texel_density = v; },
               [](const BakeOptions& o) { return o.texel_density; }},
    NumberRule{"oracle_tolerance", Range::positive, false, kUnbounded,
               [](BakeOptions& o, double v) { o.oracle_tolerance = v; },
               [](const BakeOptions& o) { return o.oracle_tolerance; }},
    NumberRule{"min_element_size", Range::non_negative, false, kUnbounded,
               [](BakeOptions& o, double v) { o.min_element_size = v; },
               [](const BakeOptions& o) { return o.min_element_size; }},
    NumberRule{"voxel_size", Range::non_negative, false, kUnbounded,
               [](BakeOptions& o, double v) { o.voxel_size = v; }, [](const BakeOptions& o) { return o.voxel_size; }},
    NumberRule{"link_rays", Range::positive, true, 16777216.0,
               [](BakeOptions& o, double v) { o.link_rays = static_cast<int>(v); },
               [](const BakeOptions& o) { return static_cast<double>(o.link_rays); }},
    NumberRule{"mutual_link_share", Range::non_negative, false, 1.0,
               [](BakeOptions& o, double v) { o.mutual_link_share = v; },
               [](const BakeOptions& o) { return o.mutual_link_share; }},
    NumberRule{"passes", Range::positive, true, 16.0,
               [](BakeOptions& o, double v) { o.passes = static_cast<int>(v); },
               [](const BakeOptions& o) { return static_cast<double>(o.passes); }},
    NumberRule{"max_links", Range::positive, true, 1e12,
               [](BakeOptions& o, double v) { o.max_links = static_cast<size_t>(v); },
               [](const BakeOptions& o) { return static_cast<double>(o.max_links); }},
    NumberRule{"checkpoint_interval_s", Range::non_negative, false, kUnbounded,
               [](BakeOptions& o, double v) { o.checkpoint_interval_s = v; },
               [](const BakeOptions& o) { return o.checkpoint_interval_s; }},
    NumberRule{"strip_aspect", Range::zero_or_at_least_one, false, kUnbounded,
               [](BakeOptions& o, double v) { o.strip_aspect = v; }, [](const BakeOptions& o) { return o.strip_aspect; }},
    NumberRule{"bands", Range::at_least_two, true, 1000.0,
               [](BakeOptions& o, double v) { o.bands = static_cast<int>(v); },
               [](const BakeOptions& o) { return static_cast<double>(o.bands); }},
};

const NumberRule* findNumberRule(std::string_view key) {
  for (const auto& rule : kNumberRules)
    if (rule.key == key) return &rule;
  return nullptr;
}

const NumberRule& numberRule(std::string_view key) {
  const NumberRule* rule = findNumberRule(key);
  if (rule == nullptr) throw std::invalid_argument("not a numeric option: " + std::string(key));
  return *rule;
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
  if (rule.whole && std::floor(value) != value) throw OptionValueError("must be a whole number" + got);
}

// ---- the component tables -------------------------------------------------------------------

using Parameters = std::span<const ComponentParameter>;

template <class Enum>
struct Named {
  std::string_view name;
  Enum value;
  Parameters parameters = {};
};

// Parameters shared by several names; a name without any takes none.
constexpr std::array kLinkParameters{ComponentParameter{"link_rays", "link_rays"},
                                     ComponentParameter{"mutual_share", "mutual_link_share"}};
constexpr std::array kSolverParameters{ComponentParameter{"residual", "residual"},
                                       ComponentParameter{"passes", "passes"},
                                       ComponentParameter{"time_limit_s", "time_limit_s"},
                                       ComponentParameter{"checkpoint_interval_s", "checkpoint_interval_s"}};
constexpr std::array kGatheringParameters{ComponentParameter{"residual", "residual"},
                                          ComponentParameter{"passes", "passes"},
                                          ComponentParameter{"time_limit_s", "time_limit_s"},
                                          ComponentParameter{"max_links", "max_links"}};
constexpr std::array kOracleParameters{ComponentParameter{"tolerance", "oracle_tolerance"},
                                       ComponentParameter{"min_element_size", "min_element_size"}};
constexpr std::array kBandParameters{ComponentParameter{"bands", "bands"}};

// One line per name a build implements.
constexpr std::array kStripParameters{ComponentParameter{"strip_aspect", "strip_aspect"}};
// m1, m2, m3: the seed's names for the same bases.
constexpr std::array kBases{Named<BasisKind>{"haar", BasisKind::haar, kStripParameters},
                            Named<BasisKind>{"linear", BasisKind::linear, kStripParameters},
                            Named<BasisKind>{"quadratic", BasisKind::quadratic, kStripParameters},
                            Named<BasisKind>{"m1", BasisKind::haar, kStripParameters},
                            Named<BasisKind>{"m2", BasisKind::linear, kStripParameters},
                            Named<BasisKind>{"m3", BasisKind::quadratic, kStripParameters}};
constexpr std::array kVoxelParameters{ComponentParameter{"voxel_size", "voxel_size"}};
constexpr std::array kVisibilities{Named<VisibilityKind>{"embree", VisibilityKind::embree},
                                   Named<VisibilityKind>{"voxel", VisibilityKind::voxel, kVoxelParameters},
                                   Named<VisibilityKind>{"hybrid", VisibilityKind::hybrid, kVoxelParameters}};
constexpr std::array kLinkPolicies{Named<LinkPolicy>{"none", LinkPolicy::none, kLinkParameters},
                                   Named<LinkPolicy>{"top", LinkPolicy::top, kLinkParameters},
                                   Named<LinkPolicy>{"all", LinkPolicy::all, kLinkParameters}};
constexpr std::array kSolvers{Named<SolverKind>{"shooting", SolverKind::shooting, kSolverParameters},
                              Named<SolverKind>{"gathering", SolverKind::gathering, kGatheringParameters}};
constexpr std::array kInputGeometries{Named<InputGeometry>{"polygons", InputGeometry::polygons},
                                      Named<InputGeometry>{"triangles", InputGeometry::triangles}};
constexpr std::array kTexelMethods{Named<TexelMethod>{"gathered", TexelMethod::gathered},
                                   Named<TexelMethod>{"element", TexelMethod::element}};
constexpr std::array kUnshotLights{Named<UnshotLight>{"geometric_tail", UnshotLight::geometric_tail},
                                   Named<UnshotLight>{"ambient", UnshotLight::ambient},
                                   Named<UnshotLight>{"ignored", UnshotLight::ignored}};
constexpr std::array kOracles{Named<OracleKind>{"transfer_error", OracleKind::transfer_error, kOracleParameters}};
constexpr std::array kSpectral{Named<SpectralChoice>{"auto", SpectralChoice::automatic, kBandParameters},
                               Named<SpectralChoice>{"rgb", SpectralChoice::rgb},
                               Named<SpectralChoice>{"four_sample", SpectralChoice::four_sample},
                               Named<SpectralChoice>{"bands", SpectralChoice::bands, kBandParameters}};

template <class Table>
std::vector<std::string_view> namesOf(const Table& table) {
  std::vector<std::string_view> names;
  for (const auto& entry : table) names.push_back(entry.name);
  return names;
}

template <class Table>
const auto& entryNamed(const Table& table, std::string_view name) {
  for (const auto& entry : table)
    if (entry.name == name) return entry;
  throw OptionValueError("'" + std::string(name) + "' is not available (available: " +
                         joinedNames(namesOf(table)) + ")");
}

// One component kind, its table type erased.
struct Kind {
  std::string_view key;
  std::vector<std::string_view> (*names)();
  void (*select)(BakeOptions&, std::string_view);
  std::string_view (*selected)(const BakeOptions&);
  Parameters (*parameters)(std::string_view name);
};

template <const auto& table, auto field>
constexpr Kind kindOf(std::string_view key) {
  return {key, [] { return namesOf(table); },
          [](BakeOptions& o, std::string_view name) { o.*field = entryNamed(table, name).value; },
          [](const BakeOptions& o) {
            for (const auto& entry : table)
              if (entry.value == o.*field) return entry.name;
            return std::string_view("(not available)");
          },
          [](std::string_view name) { return entryNamed(table, name).parameters; }};
}

const std::array kKinds{
    kindOf<kBases, &BakeOptions::basis>("basis"),
    kindOf<kVisibilities, &BakeOptions::visibility>("visibility"),
    kindOf<kLinkPolicies, &BakeOptions::links>("links"),
    kindOf<kSolvers, &BakeOptions::solver>("solver"),
    kindOf<kOracles, &BakeOptions::oracle>("oracle"),
    kindOf<kSpectral, &BakeOptions::spectral>("spectral"),
    kindOf<kInputGeometries, &BakeOptions::input_geometry>("input_geometry"),
    kindOf<kTexelMethods, &BakeOptions::lightmap_texels>("lightmap_texels"),
    kindOf<kUnshotLights, &BakeOptions::unshot_light>("unshot_light"),
};

const Kind& kindNamed(std::string_view key) {
  for (const auto& kind : kKinds)
    if (kind.key == key) return kind;
  throw std::invalid_argument("not a component kind: " + std::string(key));
}

}  // namespace

std::string joinedNames(const std::vector<std::string_view>& names) {
  std::string out;
  for (const auto name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

bool isNumberOption(std::string_view key) { return findNumberRule(key) != nullptr; }

std::vector<std::string_view> numberOptionKeys() {
  std::vector<std::string_view> keys;
  for (const auto& rule : kNumberRules) keys.push_back(rule.key);
  return keys;
}

void setNumberOption(BakeOptions& options, std::string_view key, double value) {
  const NumberRule& rule = numberRule(key);
  checkNumber(rule, value);
  rule.set(options, value);
}

double numberOption(const BakeOptions& options, std::string_view key) { return numberRule(key).get(options); }

bool isWholeNumberOption(std::string_view key) { return numberRule(key).whole; }

std::vector<std::string_view> componentKinds() {
  std::vector<std::string_view> keys;
  for (const auto& kind : kKinds) keys.push_back(kind.key);
  return keys;
}

bool isComponentKind(std::string_view kind) {
  return std::any_of(kKinds.begin(), kKinds.end(), [&](const Kind& k) { return k.key == kind; });
}

std::vector<std::string_view> componentNames(std::string_view kind) { return kindNamed(kind).names(); }

void selectComponent(BakeOptions& options, std::string_view kind, std::string_view name) {
  kindNamed(kind).select(options, name);
}

std::string_view selectedComponent(const BakeOptions& options, std::string_view kind) {
  return kindNamed(kind).selected(options);
}

std::span<const ComponentParameter> componentParameters(std::string_view kind, std::string_view name) {
  const Kind& k = kindNamed(kind);
  return k.parameters(name);
}

void setComponentParameter(BakeOptions& options, std::string_view kind, std::string_view name,
                           std::string_view parameter, double value) {
  const auto parameters = componentParameters(kind, name);
  const auto found = std::find_if(parameters.begin(), parameters.end(),
                                  [&](const ComponentParameter& p) { return p.name == parameter; });
  if (found == parameters.end()) {
    std::vector<std::string_view> valid;
    for (const auto& p : parameters) valid.push_back(p.name);
    throw OptionValueError("unknown parameter '" + std::string(parameter) + "' (valid: " +
                           (valid.empty() ? "none, '" + std::string(name) + "' takes no parameters" : joinedNames(valid)) +
                           ")");
  }
  setNumberOption(options, found->option, value);
}

BasisKind basisNamed(std::string_view name) { return entryNamed(kBases, name).value; }

}  // namespace rad
