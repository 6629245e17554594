#pragma once
// The job spec: a JSON object naming the algorithmic components and the numbers of one bake.
//
//   { "basis": "haar", "visibility": "embree", "links": "top", "solver": "shooting",
//     "residual": 0.01, "time_limit_s": 600, "threads": 0, "texel_size": 0.05,
//     "oracle_tolerance": 2e-4, "min_element_size": 0.01, "link_rays": 2048,
//     "points": "grid.csv" }
//
//     "lights": {"NODE": "luminaire.ies"},
//     "sky": {"type": "cie_overcast", "horizontal_illuminance_lux": 10000}
//
// Every key is optional. `points` and the `lights` files are relative to the spec file's folder.
// `lights` gives the glTF nodes of each name a photometric file (.ies or .ldt); `sky` adds the
// CIE standard overcast sky of that unobstructed horizontal illuminance. The same option names
// and checks serve the command line (service/cli.cpp), so a value the CLI refuses is refused
// here too, with the same words.
#include "engine/options.h"

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rad::jobs {

struct JobSpec {
  BakeOptions options;
  std::optional<std::filesystem::path> points;  // absolute or relative to the working folder
};

// Reads a job spec on top of `defaults`. Throws InputError "<file>: <key>: <what is wrong>",
// or "<file>: invalid JSON: <parse position and reason>".
JobSpec readJobSpecFile(const std::filesystem::path& path, BakeOptions defaults = {});
// The options part of readJobSpecFile().
BakeOptions readJobSpec(const std::filesystem::path& path, BakeOptions defaults = {});

// A value that an option does not accept. what() says what is wrong, without naming the option,
// e.g. "'linear' is not available (available: haar)" or "must be positive, got -1".
class OptionValueError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Throws OptionValueError unless `file` ends in .ies or .ldt (any case).
void checkLightFileName(const std::string& file);
// `NODE=FILE` of `--light`. Throws OptionValueError naming what is wrong.
LightFile parseLightAssignment(std::string_view text);

// Options chosen by name: basis, visibility, links, solver.
bool isChoiceOption(std::string_view key);
// The names `key` accepts today, e.g. {"haar"} for basis.
std::vector<std::string_view> availableChoices(std::string_view key);
// Sets a choice option. Throws OptionValueError for a name that is not available and
// std::invalid_argument for a key that is not a choice option.
void setChoiceOption(BakeOptions& options, std::string_view key, std::string_view value);

// Numeric options: residual, time_limit_s, threads, texel_size, oracle_tolerance,
// min_element_size, link_rays.
bool isNumberOption(std::string_view key);
// Sets a numeric option after checking it is finite, in range, and whole where it counts
// something. Throws OptionValueError, or std::invalid_argument for an unknown key.
void setNumberOption(BakeOptions& options, std::string_view key, double value);

}  // namespace rad::jobs
