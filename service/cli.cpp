// The `radiosity` command line: subcommands bake and illuminance.
// Exit codes: 0 ok, 1 failure (bad input files, a scene without light, errors), 2 bad usage.
// Every error is one line on stderr; results go to stdout.
#include "service/cli.h"

#include "engine/bake.h"
#include "engine/components.h"
#include "engine/core/process_settings.h"
#include "engine/core/types.h"
#include "engine/photometry/photometry_file.h"
#include "jobs/job_spec.h"
#include "jobs/progress.h"
#include "jobs/resume_record.h"
#include "service/cli_args.h"
#include "service/commands.h"
#include "service/photometry_report.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <new>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#ifndef RADIOSITY_VERSION
#define RADIOSITY_VERSION "unknown"
#endif

namespace rad::cli {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kProgramUsage =
    "usage: radiosity <command> [options]\n"
    "\n"
    "Diffuse global illumination (wavelet radiosity) of a glTF 2.0 scene, baked into lightmaps.\n"
    "\n"
    "commands:\n"
    "  bake SCENE --out DIR [options]        bake lightmaps, report and preview into DIR\n"
    "  resume DIR                            continue a killed bake from its last checkpoint\n"
    "  illuminance DIR --points FILE.csv     illuminance (lux) at points, from a finished bake\n"
    "  serve --data DIR [--listen A:P]       the job service: queue, workers and HTTP endpoint\n"
    "  submit SCENE --server URL [--wait]    upload a bake to a server; prints the job id\n"
    "  status|cancel ID --server URL         a job's state and progress; cancel it\n"
    "  fetch ID --out DIR --server URL       download a finished job's outputs\n"
    "  list --server URL                     the server's jobs\n"
    "  photometry FILE.(ies|ldt) [--json]    header, symmetry, integrated lumens, beam angle\n"
    "  view DIR [--port N]                   a three.js viewer of a bake folder, on loopback\n"
    "\n"
    "options:\n"
    "  -h, --help     this help; 'radiosity <command> --help' for a command's options\n"
    "  --version      the program's version\n"
    "\n"
    "exit codes: 0 ok, 1 failure, 2 bad usage\n";

constexpr std::string_view kBakeUsage =
    "usage: radiosity bake SCENE.(gltf|glb) --out DIR [options]\n"
    "\n"
    "Bakes SCENE into DIR: scene.glb (with TEXCOORD_1 and lightmap references),\n"
    "lightmaps/page_*.exr, report.json, convergence.svg, preview.png, and\n"
    "illuminance.csv when --points is given. Flags override the --config file.\n"
    "\n"
    "options:\n"
    "  --out DIR              output folder (created if missing)\n"
    "  --config JOB.json      job spec (keys: basis, visibility, links, solver, oracle,\n"
    "                         spectral: a name or {\"type\": NAME, PARAMETER: NUMBER};\n"
    "                         residual, time_limit_s, threads, texel_size, oracle_tolerance,\n"
    "                         min_element_size, voxel_size, link_rays, mutual_link_share,\n"
    "                         passes, max_links,\n"
    "                         strip_aspect, mesh_cache_mib, locality_window,\n"
    "                         checkpoint_interval_s, input_geometry, points, spectra,\n"
    "                         bands, lights, sky, limits, version)\n"
    "  --light NODE=FILE      photometric file (.ies or .ldt) for the glTF nodes named NODE;\n"
    "                         nadir along the node's -Z, C0 along its +X (repeatable)\n"
    "  --basis NAME           element basis (available: {basis}): haar, linear (bilinear, 4\n"
    "                         functions) or quadratic (biquadratic, 9); m1, m2, m3 the same\n"
    "  --strip-aspect A       cut an element longer than A times its width into four strips\n"
    "                         across its length; 0: always quadrants (4)\n"
    "  --visibility NAME      shadow-ray visibility (available: {visibility})\n"
    "  --voxel-size M         cell edge of the voxel/hybrid grid in metres, 0 from the scene (0)\n"
    "  --links NAME           link policy (available: {links})\n"
    "  --solver NAME          solver (available: {solver})\n"
    "  --resume               continue DIR's checkpoint when this same command (same\n"
    "                         arguments, unchanged scene) left one; else bake from the start\n"
    "  --checkpoint-interval S  commit the solver's state to DIR/checkpoint.sqlite at most\n"
    "                         S seconds apart, for `radiosity resume DIR` (30; 0: none)\n"
    "  --input-geometry NAME  polygons (merge coplanar triangles into complex polygons) or\n"
    "                         triangles (each triangle its own polygon) (polygons)\n"
    "  --residual R           stop when the unshot fraction is below R, 0 < R <= 1 (0.05;\n"
    "                         0.01 with --solver gathering or --unshot-light ignored)\n"
    "  --time-limit S         stop after S seconds of solving (no limit)\n"
    "  --unshot-light NAME    the light still unshot when shooting stops (available:\n"
    "                         {unshot_light}): where rounds keep most of it, shot in\n"
    "                         sweeps and the series extrapolated, else its further\n"
    "                         bounces estimated as an ambient term; only that estimate;\n"
    "                         or left out (geometric_tail)\n"
    "  --memory-budget SIZE   keep the bake's resident memory within SIZE (512MiB, 2GiB):\n"
    "                         the mesh's share paged to DIR/checkpoint.sqlite (checkpoints\n"
    "                         off: a coarser mesh where it runs out); a scene that cannot\n"
    "                         fit is refused at once, saying what it needs (none)\n"
    "  --mesh-cache SIZE      keep at most SIZE of the shooting solve's hierarchies in memory,\n"
    "                         the rest paged to DIR/checkpoint.sqlite (needs checkpoints on)\n"
    "  --threads N            worker threads, 0 for all cores (0)\n"
    "  --lightmap-texels NAME  what a lightmap texel holds (available: {lightmap_texels}):\n"
    "                         the light gathered at the texel, or the element function (gathered)\n"
    "  --texel-size METRES    lightmap texel edge, 0 to pick one from the scene (0)\n"
    "  --points FILE.csv      also write illuminance at these points (header x,y,z,nx,ny,nz)\n"
    "  --points-series        with --points, also record the illuminance there while the\n"
    "                         solve runs, into DIR/illuminance_series.csv (error against time)\n"
    "  --spectrum material:NAME=FILE.csv | light:NAME=FILE.csv\n"
    "                         reflectance of a material, or relative spectral power of a light\n"
    "                         or emissive material (its candela, lux or cd/m2 stay as given);\n"
    "                         FILE.csv#COLUMN picks a column; repeatable\n"
    "  --spectral NAME        light's representation (available: {spectral})\n"
    "  --bands N              bands over 380-780 nm for 'bands' (81)\n"
    "  --progress-file F      keep F up to date with the progress as JSON (phase, residual,\n"
    "                         elapsed, ETA, convergence series); the job runner reads it\n"
    "  --confine-inputs       refuse job-spec paths outside the spec's folder (uploaded jobs)\n"
    "  -h, --help             this help\n"
    "\n"
    "Progress goes to stderr, the summary to stdout. A scene with no light is baked\n"
    "(black lightmaps) but the command exits 1.\n";

constexpr std::string_view kResumeUsage =
    "usage: radiosity resume DIR\n"
    "\n"
    "Continues the bake whose --out folder is DIR from its last checkpoint (DIR/checkpoint.sqlite,\n"
    "committed every --checkpoint-interval seconds), with the arguments it was started with\n"
    "(DIR/resume.json), and writes every output into DIR as the bake would have (a folder moved\n"
    "or copied since goes on where it is). Without a checkpoint the bake starts over. A scene\n"
    "changed since the bake began is refused.\n";

constexpr std::string_view kIlluminanceUsage =
    "usage: radiosity illuminance DIR --points FILE.csv [--group NAME | --mix NAME=W,...]\n"
    "\n"
    "Prints the total illuminance (lux) at each point of FILE.csv, from the bake in DIR,\n"
    "as CSV on stdout: x,y,z,nx,ny,nz,lux. FILE.csv has the header x,y,z,nx,ny,nz: world\n"
    "coordinates (metres) and the normal of the receiving side.\n"
    "\n"
    "options:\n"
    "  --points FILE.csv      the points (required)\n"
    "  --group NAME           the illuminance from one light group of the bake (its spec's\n"
    "                         light_groups) instead of every light\n"
    "  --mix NAME=W,...       the weighted sum of light groups: 'perimeter=0.3,presentation=1'\n"
    "                         (each group's answer is solved on its own, and light adds up)\n"
    "  --every-facing-surface gather from every surface facing a point, each leaf seen or not\n"
    "                         by its own shadow rays, instead of only the surfaces the point's\n"
    "                         4096 hemisphere rays reach (and the emitting ones): the check of\n"
    "                         that default, at points x leaves of cost\n"
    "  -h, --help             this help\n";

constexpr std::string_view kPhotometryUsage =
    "usage: radiosity photometry FILE.(ies|ldt) [--json]\n"
    "\n"
    "Reads an IES LM-63 (1986-2019) or EULUMDAT file and prints its header, format,\n"
    "photometric type and symmetry, the header's lumens (x multiplier), the lumens the\n"
    "distribution integrates to, its maximum intensity (cd) and its beam angle (where the\n"
    "intensity falls to half the maximum), in the planes C0-C180 and C90-C270.\n"
    "\n"
    "options:\n"
    "  --json                 the same as one JSON object\n"
    "  -h, --help             this help\n";

// The bake usage with each "{KIND}" replaced by the names the component registry lists, so
// the help never offers a name the build lacks.
std::string bakeUsage() {
  std::string text(kBakeUsage);
  for (const auto kind : componentKinds()) {
    // Built by appending: GCC 12 warns falsely (-Wrestrict) on "{" + string + "}" here.
    std::string token(1, '{');
    token.append(kind).push_back('}');
    for (auto at = text.find(token); at != std::string::npos; at = text.find(token))
      text.replace(at, token.size(), joinedNames(componentNames(kind)));
  }
  return text;
}

// Command-line flag → job-spec key, for the options the spec and the command line share.
struct SharedOption {
  std::string_view flag;
  std::string_view key;
};
constexpr std::array kSharedOptions{
    SharedOption{"--basis", "basis"},         SharedOption{"--visibility", "visibility"},
    SharedOption{"--links", "links"},         SharedOption{"--solver", "solver"},
    SharedOption{"--residual", "residual"},   SharedOption{"--time-limit", "time_limit_s"},
    SharedOption{"--threads", "threads"},     SharedOption{"--texel-size", "texel_size"},
    SharedOption{"--spectral", "spectral"},   SharedOption{"--bands", "bands"},
    SharedOption{"--input-geometry", "input_geometry"},
    SharedOption{"--checkpoint-interval", "checkpoint_interval_s"},
    SharedOption{"--voxel-size", "voxel_size"},
    SharedOption{"--strip-aspect", "strip_aspect"},
    SharedOption{"--memory-budget", "memory_budget_mib"},
    SharedOption{"--mesh-cache", "mesh_cache_mib"},
    SharedOption{"--lightmap-texels", "lightmap_texels"},
    SharedOption{"--unshot-light", "unshot_light"},
};
constexpr auto kBakeFlags = [] {
  std::array<std::string_view, 6 + kSharedOptions.size()> flags{"--out", "--config", "--points",
                                                               "--progress-file", "--spectrum", "--light"};
  for (size_t i = 0; i < kSharedOptions.size(); ++i) flags[6 + i] = kSharedOptions[i].flag;
  return flags;
}();
constexpr std::array<std::string_view, 3> kBakeSwitches{"--confine-inputs", "--resume", "--points-series"};
constexpr std::array<std::string_view, 3> kIlluminanceFlags{"--points", "--group", "--mix"};
constexpr std::array<std::string_view, 1> kIlluminanceSwitches{"--every-facing-surface"};
constexpr std::array<std::string_view, 1> kPhotometrySwitches{"--json"};

// A usage error of one subcommand: printed as "radiosity <command>: <what>".
struct CommandUsageError {
  std::string command;
  std::string what;
};

std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

// ---- bake -----------------------------------------------------------------------------------

struct BakeRequest {
  fs::path scene;
  fs::path out_dir;
  BakeOptions options;
  std::optional<fs::path> points;
  std::optional<fs::path> progress_file;
};

void requireFile(const fs::path& path, std::string_view what) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(path.string() + ": no such file");
  if (fs::is_directory(status))
    throw InputError(path.string() + ": is a folder, expected " + std::string(what));
}

void requireFolder(const fs::path& path, std::string_view what) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(path.string() + ": no such folder");
  if (!fs::is_directory(status))
    throw InputError(path.string() + ": is not a folder, expected " + std::string(what));
}

void applySharedOption(BakeOptions& options, const SharedOption& option, const std::string& text) {
  try {
    if (jobs::isChoiceOption(option.key))
      jobs::setChoiceOption(options, option.key, text);
    else
      jobs::setNumberOption(options, option.key,
                            option.key == "memory_budget_mib" || option.key == "mesh_cache_mib" ? double(parseSize(option.flag, text)) / 1048576.0
                                                              : parseNumber(option.flag, text));
  } catch (const jobs::OptionValueError& e) {
    throw UsageError(std::string(option.flag) + ": " + e.what());
  }
}

// --spectrum material:NAME=FILE.csv: the target is up to the first '='.
SpectrumAssignment spectrumFlag(const std::string& text) {
  const auto equals = text.find('=');
  if (equals == std::string::npos)
    throw UsageError("--spectrum: expected material:NAME=FILE.csv or light:NAME=FILE.csv, got '" + text + "'");
  try {
    return jobs::parseSpectrumAssignment(std::string_view(text).substr(0, equals),
                                         std::string_view(text).substr(equals + 1));
  } catch (const jobs::OptionValueError& e) {
    throw UsageError(std::string("--spectrum: ") + e.what());
  }
}

std::vector<LightFile> lightAssignments(const ParsedArgs& args);

// Checks what can be checked without reading files; throws UsageError.
void checkBakeUsage(const ParsedArgs& args) {
  if (args.positional.empty()) throw UsageError("missing SCENE (a .gltf or .glb file)");
  if (args.positional.size() > 1)
    throw UsageError("unexpected argument '" + args.positional[1] + "' (one SCENE only)");
  if (!args.value("--out")) throw UsageError("missing --out DIR");
  if (args.value("--out")->empty()) throw UsageError("--out: empty path");
  // Values are checked before any file is read, so bad usage exits 2 whatever the files hold.
  BakeOptions scratch;
  for (const auto& option : kSharedOptions)
    if (const auto text = args.value(option.flag)) applySharedOption(scratch, option, *text);
  for (const auto& text : args.valuesOf("--spectrum")) spectrumFlag(text);
  lightAssignments(args);
}

// `--light NODE=FILE`, in the order given; a node named again takes the later file.
std::vector<LightFile> lightAssignments(const ParsedArgs& args) {
  std::vector<LightFile> out;
  for (const auto& text : args.valuesOf("--light")) {
    try {
      out.push_back(jobs::parseLightAssignment(text));
    } catch (const jobs::OptionValueError& e) {
      throw UsageError(std::string("--light: ") + e.what());
    }
  }
  return out;
}

BakeRequest bakeRequestFrom(const ParsedArgs& args) {
  checkBakeUsage(args);
  BakeRequest request{args.positional[0], *args.value("--out"), BakeOptions{}, std::nullopt,
                      args.value("--progress-file")};
  if (const auto config = args.value("--config")) {
    requireFile(*config, "a job spec (.json)");
    const auto paths = args.has("--confine-inputs") ? jobs::SpecPaths::confined : jobs::SpecPaths::anywhere;
    const jobs::JobSpec spec = jobs::readJobSpecFile(*config, {}, paths);
    request.options = spec.options;
    request.points = spec.points;
  }
  for (const auto& option : kSharedOptions)
    if (const auto text = args.value(option.flag))
      applySharedOption(request.options, option, *text);
  if (const auto points = args.value("--points")) request.points = fs::path(*points);
  request.options.points_series = args.has("--points-series");
  request.options.confined_paths = args.has("--confine-inputs");
  for (const auto& text : args.valuesOf("--spectrum")) jobs::setSpectrum(request.options, spectrumFlag(text));
  // The command line's lights come after the spec's, so a node both name takes its file from
  // the command line (attachLightFiles applies them in order).
  for (auto& light : lightAssignments(args)) request.options.light_files.push_back(std::move(light));
  return request;
}

std::vector<IlluminancePoint> readRequestedPoints(const std::optional<fs::path>& path) {
  if (!path) return {};
  requireFile(*path, "a points file (.csv)");
  return readPointsCsv(*path);
}

void checkOutputFolder(const fs::path& out_dir) {
  std::error_code ec;
  const auto status = fs::status(out_dir, ec);
  if (fs::exists(status) && !fs::is_directory(status))
    throw InputError(out_dir.string() + ": exists and is not a folder");
}

// Prints progress to stderr, at most two lines a second. Safe to call from several threads.
class ProgressPrinter {
 public:
  void operator()(const Progress& p) {
    const std::scoped_lock lock(mutex_);
    // Phase changes go to the progress file only: a failing bake prints one line, its error.
    if (p.phase != "solve" && p.phase != "light_groups") return;
    const auto now = std::chrono::steady_clock::now();
    if (printed_any_ && now - last_ < std::chrono::milliseconds(500)) return;
    printed_any_ = true;
    last_ = now;
    std::fprintf(stderr, "radiosity: %s %7.1f s  unshot %.4g%%  elements %zu  shots %zu\n",
                 p.phase == "solve" ? "bake" : "light group", p.t_s, 100.0 * p.unshot_fraction, p.elements, p.shots);
  }

 private:
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_{};
  bool printed_any_ = false;
};

std::string mebibytes(size_t bytes) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.1f MiB", static_cast<double>(bytes) / 1048576.0);
  return text.data();
}

void printSummary(std::ostream& out, const BakeSummary& s, const fs::path& out_dir) {
  out << "baked " << out_dir.string() << "\n"
      << "  input triangles    " << s.input_triangles << "\n"
      << "  polygons           " << s.polygons << "\n"
      << "  surfaces           " << s.surfaces << "\n"
      << "  elements           " << s.elements << "\n"
      << "  top-level links    " << s.top_level_links << "\n"
      << "  stored links       " << s.stored_links << " (" << mebibytes(s.stored_link_bytes) << ")\n"
      << "  rays cast          " << s.rays_cast << "\n"
      << "  unshot fraction    " << s.unshot_fraction
      << (s.converged ? " (reached the residual)" : " (stopped by the time limit)") << "\n"
      << "  residual estimate  " << s.residual_estimate << "\n"
      << "  spectral           " << s.spectral << "\n"
      << "  wall time          " << s.wall_s << " s\n"
      << "  peak RSS           " << mebibytes(s.peak_rss_bytes) << "\n";
}

bool isNoLightWarning(const std::string& warning) { return warning.starts_with("no light"); }

// Prints the warnings to stderr; returns whether one says the scene has no light.
bool reportWarnings(const std::vector<std::string>& warnings) {
  bool no_light = false;
  for (const auto& warning : warnings) {
    std::cerr << "radiosity: warning: " << oneLine(warning) << "\n";
    no_light = no_light || isNoLightWarning(warning);
  }
  return no_light;
}

int runBakeRequest(const BakeRequest& request) {
  requireFile(request.scene, "a .gltf or .glb file");
  checkOutputFolder(request.out_dir);
  const auto points = readRequestedPoints(request.points);

  ProgressPrinter printer;
  jobs::ProgressTracker tracker(request.progress_file.value_or(fs::path()), residualOf(request.options));
  const ProgressCallback progress = [&](const Progress& p) {
    printer(p);
    tracker.update(p);
  };
  // The allocator's and TBB's settings are the process's: held from here, put back on return.
  const ProcessSettings process(request.options);
  const BakeSummary summary = bake(request.scene, request.out_dir, request.options, points, progress);
  tracker.finish();

  printSummary(std::cout, summary, request.out_dir);
  std::cout.flush();
  const bool no_light = reportWarnings(summary.warnings);
  if (no_light) {
    std::cerr << "radiosity: " << request.scene.string()
              << ": the scene has no light; the lightmaps are black\n";
    return kFailure;
  }
  return kOk;
}

int runBake(std::span<const std::string> raw_args) {
  const ParsedArgs args = parseArgs(raw_args, kBakeFlags, kBakeSwitches);
  if (args.help) {
    std::cout << bakeUsage();
    return kOk;
  }
  BakeRequest request = bakeRequestFrom(args);
  requireFile(request.scene, "a .gltf or .glb file");
  checkOutputFolder(request.out_dir);
  // --resume: the job runner's form, the same command after a crash or a Slurm requeue
  // continues the checkpoint this very command left.
  if (args.has("--resume") && jobs::sameBakeRecorded(request.out_dir, raw_args, request.scene))
    request.options.resume = true;
  else
    jobs::writeResumeRecord(request.out_dir, request.scene, raw_args);
  return runBakeRequest(request);
}

int runResume(const ParsedArgs& args) {
  if (args.help) {
    std::cout << kResumeUsage;
    return kOk;
  }
  if (args.positional.size() != 1) throw UsageError("expected one DIR (the --out folder of a bake)");
  const fs::path dir = fs::absolute(args.positional[0]);
  requireFolder(dir, "the --out folder of a bake");
  const jobs::ResumeRecord record = jobs::ResumeRecord::enter(dir);
  BakeRequest request = bakeRequestFrom(parseArgs(record.args(), kBakeFlags, kBakeSwitches));
  // The bake goes on in DIR, where its checkpoint is: a folder copied or moved since would
  // otherwise be resumed into the --out it was first given.
  request.out_dir = dir;
  requireFile(request.scene, "a .gltf or .glb file");
  record.checkSceneUnchanged(request.scene);
  request.options.resume = true;
  return runBakeRequest(request);
}

// ---- illuminance ----------------------------------------------------------------------------

// "--mix a=0.3,b=1" or "--group a" (weight 1).
LightMix parseLightMix(const ParsedArgs& args) {
  const auto group = args.value("--group"), mix = args.value("--mix");
  if (group && mix) throw UsageError("--group and --mix: give one (a group is the mix NAME=1)");
  if (group) {
    if (group->empty()) throw UsageError("--group: the group name is empty");
    return {{*group, 1.0}};
  }
  LightMix out;
  if (!mix) return out;
  std::string_view rest = *mix;
  while (true) {
    const size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    const size_t eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0)
      throw UsageError("--mix: '" + std::string(item) + "' is not NAME=WEIGHT (e.g. --mix perimeter=0.3,presentation=1)");
    const std::string name(item.substr(0, eq));
    for (const auto& [other, w] : out)
      if (other == name) throw UsageError("--mix: group '" + name + "' is given twice");
    out.emplace_back(name, parseNumber("--mix " + name, item.substr(eq + 1)));
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  return out;
}

int runIlluminance(const ParsedArgs& args) {
  if (args.help) {
    std::cout << kIlluminanceUsage;
    return kOk;
  }
  if (args.positional.empty()) throw UsageError("missing DIR (the folder of a finished bake)");
  if (args.positional.size() > 1)
    throw UsageError("unexpected argument '" + args.positional[1] + "' (one DIR only)");
  const auto points_file = args.value("--points");
  if (!points_file) throw UsageError("missing --points FILE.csv");

  const fs::path bake_dir = args.positional[0];
  requireFolder(bake_dir, "the folder of a finished bake");
  requireFile(*points_file, "a points file (.csv)");
  const auto points = readPointsCsv(*points_file);
  const LightMix mix = parseLightMix(args);
  const auto lux = illuminanceFromBake(bake_dir, points,
                                       args.has("--every-facing-surface") ? QueryScope::facing : QueryScope::seen, mix);
  writeIlluminanceCsv(std::cout, points, lux);
  std::cout.flush();
  if (!std::cout) throw std::runtime_error("cannot write to standard output");
  return kOk;
}

// ---- photometry -----------------------------------------------------------------------------

int runPhotometry(const ParsedArgs& args) {
  if (args.help) {
    std::cout << kPhotometryUsage;
    return kOk;
  }
  if (args.positional.empty()) throw UsageError("missing FILE (an .ies or .ldt file)");
  if (args.positional.size() > 1)
    throw UsageError("unexpected argument '" + args.positional[1] + "' (one FILE only)");
  const fs::path file = args.positional[0];
  requireFile(file, "an .ies or .ldt file");
  const photometry::PhotometricDistribution d = photometry::loadPhotometry(file);
  if (args.has("--json"))
    std::cout << photometryJson(d, file).dump(2) << "\n";
  else
    printPhotometry(std::cout, d, file);
  std::cout.flush();
  if (!std::cout) throw std::runtime_error("cannot write to standard output");
  return kOk;
}

// ---- dispatch -------------------------------------------------------------------------------

int runCommand(const std::string& command, std::span<const std::string> rest) {
  try {
    if (command == "bake") return runBake(rest);
    if (command == "resume") return runResume(parseArgs(rest, {}));
    if (command == "illuminance") return runIlluminance(parseArgs(rest, kIlluminanceFlags, kIlluminanceSwitches));
    if (isHttpCommand(command)) return runHttpCommand(command, rest);
    if (command == "photometry") return runPhotometry(parseArgs(rest, {}, kPhotometrySwitches));
  } catch (const UsageError& e) {
    throw CommandUsageError{command, e.what()};
  }
  throw CommandUsageError{"", "unknown command '" + command +
                                  "' (available: bake, resume, illuminance, photometry, serve, submit, status, fetch, cancel, list, view; see 'radiosity --help')"};
}

int runProgram(const std::vector<std::string>& args) {
  if (args.empty()) {
    std::cerr << kProgramUsage;
    return kUsage;
  }
  const std::string& first = args.front();
  if (first == "-h" || first == "--help" || first == "help") {
    std::cout << kProgramUsage;
    return kOk;
  }
  if (first == "--version") {
    std::cout << "radiosity " << RADIOSITY_VERSION << "\n";
    return kOk;
  }
  if (first.starts_with('-'))
    throw CommandUsageError{"", "unknown option '" + first + "' (see 'radiosity --help')"};
  return runCommand(first, std::span(args).subspan(1));
}

}  // namespace

int run(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + std::min(argc, 1), argv + argc);
    return runProgram(args);
  } catch (const CommandUsageError& e) {
    const std::string prefix = e.command.empty() ? "radiosity" : "radiosity " + e.command;
    std::cerr << prefix << ": " << oneLine(e.what) << "\n";
    return kUsage;
  } catch (const InputError& e) {
    std::cerr << "radiosity: " << oneLine(e.what()) << "\n";
    return kFailure;
  } catch (const std::bad_alloc&) {
    std::cerr << "radiosity: out of memory\n";
    return kFailure;
  } catch (const std::exception& e) {
    std::cerr << "radiosity: error: " << oneLine(e.what()) << "\n";
    return kFailure;
  } catch (...) {
    std::cerr << "radiosity: error: unknown failure\n";
    return kFailure;
  }
}

}  // namespace rad::cli
