#pragma once
// The job spec: a JSON object naming the algorithmic components and the numbers of one bake.
//
//   { "version": 1,
//     "basis": "haar", "visibility": "embree", "links": "top", "solver": "shooting",
//     "residual": 0.01, "time_limit_s": 600, "threads": 0, "texel_size": 0.05,
//     "oracle_tolerance": 2e-4, "min_element_size": 0.01, "link_rays": 2048, "passes": 4,
//     "max_links": 20000000, "points": "grid.csv",
//     "spectra": { "material:wall": "paint.csv", "light:Lamp": "lamp_sodium.csv" },
//     "spectral": "auto", "bands": 81,
//     "lights": {"NODE": "luminaire.ies"},
//     "sky": {"type": "cie_overcast", "horizontal_illuminance_lux": 10000},
//     "limits": { "wall_s": 3600, "memory_mib": 2048 } }
//
// A component (basis, visibility, links, solver, oracle, spectral) is a name or an object
// {"type": NAME, PARAMETER: NUMBER, ...}; engine/components.cpp lists the names and their
// parameters, which set the same options as the flat keys ("solver": {"residual": 0.01} is
// "residual": 0.01; one option given both ways is an error). Every key is optional; docs/job-spec.md
// is the reference. `points`, the spectrum files and the `lights` files are
// relative to the spec file's folder. `lights` gives the glTF nodes of
// each name a photometric file (.ies or .ldt); `sky` adds the CIE standard overcast sky of that
// unobstructed horizontal illuminance. `limits` are enforced by the job runner (the bake is
// killed past them), not by the engine. The same option names and checks serve the command line
// (service/cli.cpp), so a value the CLI refuses is refused here too, with the same words.
#include "engine/components.h"
#include "engine/options.h"

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rad::jobs {

// The version of the spec format this program reads (the optional "version" key).
constexpr int kJobSpecVersion = 1;

struct JobSpecLimits {
  double wall_s = 0.0;        // 0: none
  uint64_t memory_bytes = 0;  // 0: none
};

struct JobSpec {
  BakeOptions options;
  std::optional<std::filesystem::path> points;  // absolute or relative to the working folder
  JobSpecLimits limits;
};

// Where the files a spec names may be. `confined`: only inside the spec file's folder (no
// absolute paths, no `..`, no symbolic link out), as for uploaded jobs.
enum class SpecPaths { anywhere, confined };

// Reads a job spec on top of `defaults`. Throws InputError "<file>: <key>: <what is wrong>",
// or "<file>: invalid JSON: <parse position and reason>".
JobSpec readJobSpecFile(const std::filesystem::path& path, BakeOptions defaults = {},
                        SpecPaths paths = SpecPaths::anywhere);
// The same from the text of a spec; `path` names it in messages and anchors relative paths.
JobSpec parseJobSpec(std::string_view text, const std::filesystem::path& path, BakeOptions defaults = {},
                     SpecPaths paths = SpecPaths::anywhere);
// The options part of readJobSpecFile().
BakeOptions readJobSpec(const std::filesystem::path& path, BakeOptions defaults = {});

// `name` resolved against `folder` when it stays inside it; nothing otherwise (absolute,
// `..` out, or a symbolic link that leads out).
std::optional<std::filesystem::path> resolveInside(const std::filesystem::path& folder,
                                                   const std::filesystem::path& name);

// The registry's error for a value an option does not accept (engine/components.h).
using rad::OptionValueError;

// Throws OptionValueError unless `file` ends in .ies or .ldt (any case).
void checkLightFileName(const std::string& file);
// `NODE=FILE` of `--light`. Throws OptionValueError naming what is wrong.
LightFile parseLightAssignment(std::string_view text);

// Options chosen by name: the component kinds of engine/components.h (basis, visibility,
// links, solver, oracle, spectral).
bool isChoiceOption(std::string_view key);
// The names `key` accepts today, e.g. {"haar"} for basis.
std::vector<std::string_view> availableChoices(std::string_view key);
// Sets a choice option. Throws OptionValueError for a name that is not available and
// std::invalid_argument for a key that is not a choice option.
void setChoiceOption(BakeOptions& options, std::string_view key, std::string_view value);

// Numeric options (engine/components.h): residual, time_limit_s, threads, texel_size,
// oracle_tolerance, min_element_size, link_rays, mutual_link_share, passes, max_links, bands.
using rad::isNumberOption;
using rad::setNumberOption;

// A spectrum for a material or a light: `target` is "material:NAME" or "light:NAME", `file`
// is "FILE.csv" or "FILE.csv#COLUMN" (a column of a file with several). Throws OptionValueError.
SpectrumAssignment parseSpectrumAssignment(std::string_view target, std::string_view file);
// Adds a spectrum; one given before for the same target is replaced.
void setSpectrum(BakeOptions& options, SpectrumAssignment assignment);

}  // namespace rad::jobs
