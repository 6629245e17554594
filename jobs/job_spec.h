#pragma once
// The job spec: a JSON object naming the algorithmic components and the numbers of one bake.
//
//   { "basis": "haar", "visibility": "embree", "links": "top", "solver": "shooting",
//     "residual": 0.01, "time_limit_s": 600, "threads": 0, "texel_size": 0.05,
//     "oracle_tolerance": 2e-4, "min_element_size": 0.01, "link_rays": 2048,
//     "points": "grid.csv",
//     "spectra": { "material:wall": "paint.csv", "light:Lamp": "lamp_sodium.csv" },
//     "spectral": "auto", "bands": 81 }
//
// Every key is optional. `points` and the spectrum files are relative to the spec file's folder. The same option names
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

// Options chosen by name: basis, visibility, links, solver, spectral.
bool isChoiceOption(std::string_view key);
// The names `key` accepts today, e.g. {"haar"} for basis.
std::vector<std::string_view> availableChoices(std::string_view key);
// Sets a choice option. Throws OptionValueError for a name that is not available and
// std::invalid_argument for a key that is not a choice option.
void setChoiceOption(BakeOptions& options, std::string_view key, std::string_view value);

// Numeric options: residual, time_limit_s, threads, texel_size, oracle_tolerance,
// min_element_size, link_rays, passes, bands.
bool isNumberOption(std::string_view key);
// Sets a numeric option after checking it is finite, in range, and whole where it counts
// something. Throws OptionValueError, or std::invalid_argument for an unknown key.
void setNumberOption(BakeOptions& options, std::string_view key, double value);

// A spectrum for a material or a light: `target` is "material:NAME" or "light:NAME", `file`
// is "FILE.csv" or "FILE.csv#COLUMN" (a column of a file with several). Throws OptionValueError.
SpectrumAssignment parseSpectrumAssignment(std::string_view target, std::string_view file);
// Adds a spectrum; one given before for the same target is replaced.
void setSpectrum(BakeOptions& options, SpectrumAssignment assignment);

}  // namespace rad::jobs
