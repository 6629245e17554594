#pragma once
// The registry of a bake's components, as Mitsuba builds plugins from a property list: per
// component kind (basis, visibility, links, solver, oracle, spectral) the names a build
// accepts, each name's parameters, and how a name and its parameters set BakeOptions. The job
// spec, the command line and the glTF region extras all read it, so each accepts the same
// names and refuses the same values with the same words.
//
// A name is one line of its kind's table in components.cpp (kBases, kVisibilities, ...). A name
// with parameters points at an array of them; each parameter sets a numeric option of
// kNumberRules (which holds its range), so a new parameter is a BakeOptions field, a rule and
// an array entry.
#include "engine/options.h"

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rad {

// A value that an option does not accept. what() says what is wrong, without naming the option,
// e.g. "'linear' is not available (available: haar)" or "must be positive, got -1".
class OptionValueError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// ---- numeric options (the flat keys of the job spec) ----------------------------------------

// Numeric options: residual, time_limit_s, threads, texel_size, oracle_tolerance, max_links,
// checkpoint_interval_s, min_element_size, link_rays, mutual_link_share, passes, bands.
bool isNumberOption(std::string_view key);
std::vector<std::string_view> numberOptionKeys();
// Sets a numeric option after checking it is finite, in range, and whole where it counts
// something. Throws OptionValueError, or std::invalid_argument for an unknown key.
void setNumberOption(BakeOptions& options, std::string_view key, double value);
// The option's value in `options`. Throws std::invalid_argument for an unknown key.
double numberOption(const BakeOptions& options, std::string_view key);
// Whether the option counts something (threads, link_rays, passes, bands): a whole number.
bool isWholeNumberOption(std::string_view key);

// ---- components -----------------------------------------------------------------------------

// A parameter of a component: its name inside the component's object and the numeric option
// it sets (which carries the range check).
struct ComponentParameter {
  std::string_view name;    // "tolerance"
  std::string_view option;  // "oracle_tolerance"
};

// basis, visibility, links, solver, oracle, spectral, input_geometry.
std::vector<std::string_view> componentKinds();
bool isComponentKind(std::string_view kind);
// The names `kind` accepts today, e.g. {"haar"} for basis. Throws std::invalid_argument for a
// kind that is not a component kind.
std::vector<std::string_view> componentNames(std::string_view kind);
// Chooses `name` for `kind`. Throws OptionValueError for a name that is not available.
void selectComponent(BakeOptions& options, std::string_view kind, std::string_view name);
// The name `options` has chosen for `kind`.
std::string_view selectedComponent(const BakeOptions& options, std::string_view kind);
// The parameters of `name` (of the kind's current name when `name` is empty).
std::span<const ComponentParameter> componentParameters(std::string_view kind, std::string_view name);
// Sets parameter `parameter` of the component `kind` named `name`. Throws OptionValueError for a
// parameter `name` does not have (listing the valid ones) or a value out of range.
void setComponentParameter(BakeOptions& options, std::string_view kind, std::string_view name,
                           std::string_view parameter, double value);

// The basis of a name (the glTF region extras choose bases per surface).
BasisKind basisNamed(std::string_view name);

// "a, b, c".
std::string joinedNames(const std::vector<std::string_view>& names);

}  // namespace rad
