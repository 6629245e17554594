// The built `radiosity` command, run as a subprocess: exit codes, one-line errors, outputs.
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace rad {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int exit_code = -1;  // -1: killed by a signal
  std::string out;
  std::string err;
};

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs `radiosity args...` (or another `program`) with stdout and stderr captured to files in
// `dir`, and `extra_env` ("NAME=value") added to the environment.
CliResult runCli(const std::vector<std::string>& args, const fs::path& dir,
                 const std::vector<std::string>& extra_env = {}, const fs::path& program_path = test::cliPath()) {
  const std::string program = program_path.string();
  std::vector<std::string> argv_text{program};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& arg : argv_text) argv.push_back(arg.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text(extra_env);
  std::vector<char*> envp;
  for (auto& entry : env_text) envp.push_back(entry.data());
  for (char** e = environ; *e; ++e) envp.push_back(*e);
  envp.push_back(nullptr);

  const fs::path out_file = dir / "cli.stdout";
  const fs::path err_file = dir / "cli.stderr";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  constexpr int kFlags = O_WRONLY | O_CREAT | O_TRUNC;
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_file.c_str(), kFlags, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(), kFlags, 0644);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    ADD_FAILURE() << "cannot start " << program;
    return {};
  }
  int status = 0;
  waitpid(pid, &status, 0);
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = readText(out_file);
  result.err = readText(err_file);
  return result;
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The stderr of a failure: exactly one line, naming `file`.
void expectOneLineNaming(const CliResult& result, const std::string& file) {
  const auto lines = linesOf(result.err);
  ASSERT_EQ(lines.size(), 1u) << "stderr:\n" << result.err;
  EXPECT_TRUE(lines[0].starts_with("radiosity")) << lines[0];
  EXPECT_TRUE(contains(lines[0], file)) << lines[0];
}

// ---- small glTF files, written by the tests -------------------------------------------------

std::string base64(const std::vector<uint8_t>& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = bytes[i];
    const uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(triple >> 18) & 63];
    out += kAlphabet[(triple >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(triple >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[triple & 63] : '=';
  }
  return out;
}

template <class T>
void append(std::vector<uint8_t>& bytes, const T& value) {
  const auto* raw = reinterpret_cast<const uint8_t*>(&value);
  bytes.insert(bytes.end(), raw, raw + sizeof(T));
}

// A 1 m × 1 m floor facing +Y and a 1 m × 1 m wall facing +Z, white, no emission, no lights.
// `node_extra` is merged into the node (e.g. a translation).
std::string unlitQuadsGltf(const std::string& node_extra = "") {
  const std::vector<float> positions{0, 0, 0, 0, 0, -1, 1, 0, -1, 1, 0, 0,    // floor
                                     0, 0, -1, 1, 0, -1, 1, 1, -1, 0, 1, -1};  // wall
  const std::vector<uint16_t> indices{0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
  std::vector<uint8_t> bytes;
  for (const float p : positions) append(bytes, p);
  for (const uint16_t i : indices) append(bytes, i);
  const size_t position_bytes = positions.size() * sizeof(float);
  const size_t index_bytes = indices.size() * sizeof(uint16_t);
  std::ostringstream gltf;
  gltf << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)"
       << R"("nodes":[{"mesh":0)" << node_extra << "}],"
       << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"material":0}]}],)"
       << R"("materials":[{"pbrMetallicRoughness":)"
       << R"({"baseColorFactor":[0.8,0.8,0.8,1],"metallicFactor":0}}],)"
       << R"("accessors":[)"
       << R"({"bufferView":0,"componentType":5126,"count":8,"type":"VEC3",)"
       << R"("min":[0,0,-1],"max":[1,1,0]},)"
       << R"({"bufferView":1,"componentType":5123,"count":12,"type":"SCALAR"}],)"
       << R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)" << position_bytes
       << R"(,"target":34962},{"buffer":0,"byteOffset":)" << position_bytes
       << R"(,"byteLength":)" << index_bytes << R"(,"target":34963}],)"
       << R"("buffers":[{"byteLength":)" << bytes.size()
       << R"(,"uri":"data:application/octet-stream;base64,)" << base64(bytes) << R"("}]})";
  return gltf.str();
}

fs::path writeFile(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// ---- usage ----------------------------------------------------------------------------------

TEST(Cli, HelpExitsZeroOnProgramAndSubcommands) {
  const fs::path dir = test::freshTempDir("cli_help");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--help"}, {"bake", "--help"}, {"illuminance", "--help"}, {"photometry", "--help"}}) {
    const CliResult result = runCli(args, dir);
    EXPECT_EQ(result.exit_code, 0) << args[0];
    EXPECT_TRUE(contains(result.out, "usage: radiosity")) << result.out;
    EXPECT_TRUE(result.err.empty()) << result.err;
  }
  EXPECT_TRUE(contains(runCli({"bake", "--help"}, dir).out, "--texel-size"));
}

// ---- photometry -----------------------------------------------------------------------------

// The rotational table of the LM-63 test file, integrated here: 2π ∫ I(γ) sin γ dγ with I
// linear between the file's 37 values every 2.5° (midpoint rule, 0.01° steps).
double referenceLumensOfTheLm63TestTable(double multiplier) {
  const double cd[] = {2200.0, 2000.2, 1950.0, 1700.1, 1328.4, 1115.1, 900.5, 700.4, 600.3, 501.2, 400.1, 398.3, 380.9,
                       400.2,  390.5,  320.0,  185.0,  100.6,  40.1,   20.0,   15.2,  15.0,  14.0,  11.0,  10.8,  10.8,
                       10.0,   7.0,    4.0,    1.2,    0.0,    0.0,    0.0,    0.0,   0.0,   1.0,   0.0};
  double sum = 0.0;
  const double step = 0.01;
  for (double g = 0.5 * step; g < 90.0; g += step) {
    const int k = static_cast<int>(g / 2.5);
    const double t = g / 2.5 - k;
    sum += (cd[k] + t * (cd[k + 1] - cd[k])) * std::sin(g * M_PI / 180.0) * step * M_PI / 180.0;
  }
  return 2.0 * M_PI * sum * multiplier;
}

TEST(Cli, PhotometryPrintsHeaderLumensAndTheIntegral) {
  const fs::path dir = test::freshTempDir("cli_photometry");
  const fs::path file = test::testData() / "photometry/ies/lm63-1995_relative_photometry_with_multiplier.ies";
  const CliResult text = runCli({"photometry", file.string()}, dir);
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_TRUE(contains(text.out, "IES LM-63-1995")) << text.out;
  EXPECT_TRUE(contains(text.out, "header lumens      750.0")) << text.out;  // 1 lamp × 500 lm × 1.5
  EXPECT_TRUE(contains(text.out, "LAMPCAT: LED Module")) << text.out;

  const CliResult json = runCli({"photometry", file.string(), "--json"}, dir);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["photometric_type"], "C");
  EXPECT_EQ(j["symmetry"], "rotational (one plane for every C)");
  EXPECT_DOUBLE_EQ(j["header_lumens"].get<double>(), 750.0);
  EXPECT_DOUBLE_EQ(j["max_intensity_cd"].get<double>(), 2200.0 * 1.5);
  EXPECT_NEAR(j["integrated_lumens"].get<double>() / referenceLumensOfTheLm63TestTable(1.5), 1.0, 1e-3);
  // Half of 2200 cd lies between 12.5° (1115.1) and 15° (900.5): γ = 12.5 + 2.5 · 15.1/214.6.
  EXPECT_NEAR(j["beam_angle_deg"]["plane_0_180"].get<double>(), 2.0 * (12.5 + 2.5 * 15.1 / 214.6), 0.02);

  const CliResult ldt = runCli({"photometry", (test::testData() / "photometry/ldt/multiple_lamp_sets.ldt").string(), "--json"}, dir);
  ASSERT_EQ(ldt.exit_code, 0) << ldt.err;
  EXPECT_EQ(nlohmann::json::parse(ldt.out)["format"], "EULUMDAT");
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(ldt.out)["lamp_lumens"].get<double>(), 2200.0);
}

std::string blackQuadsWithALampNode();

// Manufacturers' files are often Latin-1 or CP1252: the header comes out as UTF-8 on every
// output, and a bake with the file writes a report.json that parses (JSON is UTF-8 only).
TEST(Cli, PhotometryOfALatin1FileIsUtf8InEveryOutput) {
  const fs::path dir = test::freshTempDir("cli_photometry_latin1");
  std::string ies = readText(test::testData() / "photometry/ies/lm63-1995_relative_photometry_with_multiplier.ies");
  const std::string line = "[TEST] Photometry test file";
  ASSERT_NE(ies.find(line), std::string::npos);
  ies.replace(ies.find(line), line.size(), "[TEST] Lumi\xE8re 50\xB0 \x80 \x96 na\xEFve");
  const fs::path file = writeFile(dir / "latin1.ies", ies);
  const std::string utf8 = "Lumi\xC3\xA8re 50\xC2\xB0 \xE2\x82\xAC \xE2\x80\x93 na\xC3\xAFve";

  const CliResult json = runCli({"photometry", file.string(), "--json"}, dir);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  ASSERT_GT(j["header"].size(), 0u);
  EXPECT_EQ(j["header"][0]["key"], "TEST");
  EXPECT_EQ(j["header"][0]["value"], utf8);
  const CliResult text = runCli({"photometry", file.string()}, dir);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_TRUE(contains(text.out, "TEST: " + utf8)) << text.out;

  std::string ldt = readText(test::testData() / "photometry/ldt/multiple_lamp_sets.ldt");
  ldt = "Soci\xE9t\xE9 \xC9" "clairage" + ldt.substr(ldt.find('\n'));
  const CliResult ldt_json = runCli({"photometry", writeFile(dir / "latin1.ldt", ldt).string(), "--json"}, dir);
  ASSERT_EQ(ldt_json.exit_code, 0) << ldt_json.err;
  EXPECT_EQ(nlohmann::json::parse(ldt_json.out)["header"][0]["value"], "Soci\xC3\xA9t\xC3\xA9 \xC3\x89" "clairage");

  const fs::path scene = writeFile(dir / "scene.gltf", blackQuadsWithALampNode());
  const CliResult bake = runCli({"bake", scene.string(), "--out", (dir / "out").string(), "--light", "lamp=" + file.string()}, dir);
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  const nlohmann::json report = nlohmann::json::parse(readText(dir / "out" / "report.json"));
  EXPECT_EQ(report["scene"]["photometric_lights"], 1);
}

TEST(Cli, PhotometryRejectsBadUsageAndBadFiles) {
  const fs::path dir = test::freshTempDir("cli_photometry_bad");
  EXPECT_EQ(runCli({"photometry"}, dir).exit_code, 2);
  EXPECT_EQ(runCli({"photometry", "a.ies", "--colour"}, dir).exit_code, 2);
  const CliResult missing = runCli({"photometry", (dir / "missing.ies").string()}, dir);
  EXPECT_EQ(missing.exit_code, 1);
  expectOneLineNaming(missing, "missing.ies");
  const fs::path bad = writeFile(dir / "bad.ies", "IESNA:LM-63-2002\nTILT=NONE\n1 1000 1 5 1 1 2 0 0 0 1 1 0\n0 1\n");
  const CliResult broken = runCli({"photometry", bad.string()}, dir);
  EXPECT_EQ(broken.exit_code, 1);
  expectOneLineNaming(broken, "bad.ies");
}

// The two unlit quads made black, with an empty node "lamp" 2 m above the floor's centre whose
// −Z looks down (−90° about X).
std::string blackQuadsWithALampNode() {
  nlohmann::json doc = nlohmann::json::parse(unlitQuadsGltf());
  doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {0, 0, 0, 1};
  const double h = std::sqrt(0.5);
  doc["nodes"].push_back({{"name", "lamp"}, {"translation", {0.5, 2.0, -0.5}}, {"rotation", {-h, 0, 0, h}}});
  doc["scenes"][0]["nodes"].push_back(1);
  return doc.dump();
}

std::string isotropicIes(double cd) {
  std::ostringstream ies;
  ies << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 1 1 2 0 0 0\n1 1 10\n0 90 180\n0\n" << cd << " " << cd << " " << cd << "\n";
  return ies.str();
}

// 0.5 m under the lamp, facing it, above the wall (so the whole sky is in view): E = I/0.5² plus
// the overcast sky's horizontal illuminance. The lights and sky come back with `illuminance`.
TEST(Cli, BakesLuminairesFromTheSpecAndTheCommandLineAndTheSky) {
  const fs::path dir = test::freshTempDir("cli_luminaires");
  const fs::path scene = writeFile(dir / "scene.gltf", blackQuadsWithALampNode());
  writeFile(dir / "iso100.ies", isotropicIes(100.0));
  writeFile(dir / "iso200.ies", isotropicIes(200.0));
  const fs::path spec = writeFile(dir / "job.json",
      R"({"lights": {"lamp": "iso100.ies"}, "sky": {"type": "cie_overcast", "horizontal_illuminance_lux": 1000}})");
  const fs::path points = writeFile(dir / "p.csv", "x,y,z,nx,ny,nz\n0.5,1.5,-0.5,0,1,0\n");
  const CliResult spec_bake = runCli({"bake", scene.string(), "--out", (dir / "a").string(), "--config", spec.string()}, dir);
  ASSERT_EQ(spec_bake.exit_code, 0) << spec_bake.err;
  const CliResult a = runCli({"illuminance", (dir / "a").string(), "--points", points.string()}, dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NEAR(std::stod(linesOf(a.out).at(1).substr(linesOf(a.out)[1].rfind(',') + 1)) / (400.0 + 1000.0), 1.0, 0.01) << a.out;
  const nlohmann::json report = nlohmann::json::parse(readText(dir / "a" / "report.json"));
  EXPECT_EQ(report["scene"]["photometric_lights"], 1);
  EXPECT_TRUE(report["plan"]["chosen"].contains("sky")) << report["plan"].dump();

  const CliResult cli_bake = runCli({"bake", scene.string(), "--out", (dir / "b").string(), "--config", spec.string(),
                                     "--light", "lamp=" + (dir / "iso200.ies").string()}, dir);
  ASSERT_EQ(cli_bake.exit_code, 0) << cli_bake.err;
  const CliResult b = runCli({"illuminance", (dir / "b").string(), "--points", points.string()}, dir);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NEAR(std::stod(linesOf(b.out).at(1).substr(linesOf(b.out)[1].rfind(',') + 1)) / (800.0 + 1000.0), 1.0, 0.01) << b.out;
}

// The same lamp and sky as two light groups: each group's illuminance, any mix of them, and the
// daylight factor that only the sky's group can have; bad --group/--mix usage is refused.
TEST(Cli, LightGroupsAnswerAloneAndMixed) {
  const fs::path dir = test::freshTempDir("cli_light_groups");
  const fs::path scene = writeFile(dir / "scene.gltf", blackQuadsWithALampNode());
  writeFile(dir / "iso100.ies", isotropicIes(100.0));
  const fs::path spec = writeFile(dir / "job.json", R"({"lights": {"lamp": "iso100.ies"},
      "sky": {"type": "cie_overcast", "horizontal_illuminance_lux": 1000},
      "light_groups": {"desk": ["lamp"], "daylight": ["sky"]},
      "light_scenes": {"dusk": {"desk": 1, "daylight": 0.1}}})");
  const fs::path points = writeFile(dir / "p.csv", "x,y,z,nx,ny,nz\n0.5,1.5,-0.5,0,1,0\n");
  const fs::path out = dir / "a";
  const CliResult bake = runCli({"bake", scene.string(), "--out", out.string(), "--config", spec.string()}, dir);
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  const auto luxOf = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args{"illuminance", out.string(), "--points", points.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliResult r = runCli(args, dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string row = linesOf(r.out).at(1);
    return std::stod(row.substr(row.rfind(',') + 1));
  };
  EXPECT_NEAR(luxOf({}) / 1400.0, 1.0, 0.01);
  EXPECT_NEAR(luxOf({"--group", "desk"}) / 400.0, 1.0, 0.01);
  EXPECT_NEAR(luxOf({"--group", "daylight"}) / 1000.0, 1.0, 0.01);
  EXPECT_NEAR(luxOf({"--mix", "desk=0.5,daylight=1"}) / 1200.0, 1.0, 0.01);
  const nlohmann::json report = nlohmann::json::parse(readText(out / "report.json"));
  ASSERT_EQ(report["light_groups"].size(), 2u);
  for (const auto& g : report["light_groups"]) {
    EXPECT_EQ(g["sky"], g["name"] == "daylight") << g.dump();
    EXPECT_EQ(g["lights"], g["name"] == "desk" ? 1 : 0) << g.dump();
    EXPECT_TRUE(g["lighting"]["daylight"] == (g["name"] == "daylight")) << "a daylight factor for the sky's group only";
    EXPECT_TRUE(fs::exists(out / g["store"].get<std::string>()));
  }
  EXPECT_EQ(report["light_scenes"][0]["name"], "dusk");

  // One group that holds every source answers as the all-on bake, from its own solve's record.
  const fs::path one_spec = writeFile(dir / "one.json", R"({"lights": {"lamp": "iso100.ies"},
      "sky": {"type": "cie_overcast", "horizontal_illuminance_lux": 1000}, "light_groups": {"all": ["lamp", "sky"]}})");
  const fs::path one = dir / "one";
  ASSERT_EQ(runCli({"bake", scene.string(), "--out", one.string(), "--config", one_spec.string()}, dir).exit_code, 0);
  const auto oneLux = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args{"illuminance", one.string(), "--points", points.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return linesOf(runCli(args, dir).out).at(1);
  };
  EXPECT_EQ(oneLux({"--group", "all"}), oneLux({}));
  const nlohmann::json one_report = nlohmann::json::parse(readText(one / "report.json"));
  ASSERT_EQ(one_report["light_groups"].size(), 1u);
  EXPECT_EQ(one_report["light_groups"][0]["shots"], one_report["result"]["shots"]);

  EXPECT_EQ(runCli({"illuminance", out.string(), "--points", points.string(), "--group", "desk", "--mix", "desk=1"}, dir).exit_code, 2);
  EXPECT_EQ(runCli({"illuminance", out.string(), "--points", points.string(), "--mix", "desk"}, dir).exit_code, 2);
  EXPECT_EQ(runCli({"illuminance", out.string(), "--points", points.string(), "--mix", "desk=x"}, dir).exit_code, 2);
  EXPECT_EQ(runCli({"illuminance", out.string(), "--points", points.string(), "--mix", "desk=1,desk=2"}, dir).exit_code, 2);
  const CliResult unknown = runCli({"illuminance", out.string(), "--points", points.string(), "--group", "hall"}, dir);
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_TRUE(contains(unknown.err, "no light group 'hall' (the bake's groups: daylight, desk)")) << unknown.err;
  const fs::path bad_spec = writeFile(dir / "bad.json", R"({"lights": {"lamp": "iso100.ies"}, "light_groups": {"desk": ["lamp", "hall"]}})");
  const CliResult refused = runCli({"bake", scene.string(), "--out", (dir / "b").string(), "--config", bad_spec.string()}, dir);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_TRUE(contains(refused.err, "scene.gltf: light_groups.desk: 'hall' names no light, light node or emissive material of the scene"))
      << refused.err;
}

TEST(Cli, BadLightFlagsAreRefused) {
  const fs::path dir = test::freshTempDir("cli_light_flags");
  const fs::path scene = writeFile(dir / "scene.gltf", blackQuadsWithALampNode());
  writeFile(dir / "iso.ies", isotropicIes(100.0));
  for (const std::string bad : {"lamp", "lamp=", "lamp=a.txt"}) {
    const CliResult r = runCli({"bake", scene.string(), "--out", (dir / "o").string(), "--light", bad}, dir);
    EXPECT_EQ(r.exit_code, 2) << bad;
    expectOneLineNaming(r, "--light");
  }
  const CliResult no_node = runCli({"bake", scene.string(), "--out", (dir / "o").string(), "--light",
                                    "ghost=" + (dir / "iso.ies").string()}, dir);
  EXPECT_EQ(no_node.exit_code, 1);
  expectOneLineNaming(no_node, "ghost");
}

TEST(Cli, VersionExitsZero) {
  const CliResult result = runCli({"--version"}, test::freshTempDir("cli_version"));
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_TRUE(result.out.starts_with("radiosity ")) << result.out;
}

TEST(Cli, NoArgumentsIsBadUsage) {
  EXPECT_EQ(runCli({}, test::freshTempDir("cli_no_args")).exit_code, 2);
}

TEST(Cli, UnknownSubcommandIsBadUsage) {
  const CliResult result = runCli({"frobnicate"}, test::freshTempDir("cli_unknown_command"));
  EXPECT_EQ(result.exit_code, 2);
  expectOneLineNaming(result, "frobnicate");
}

TEST(Cli, UnknownOptionIsBadUsage) {
  const fs::path dir = test::freshTempDir("cli_unknown_option");
  const CliResult result = runCli({"bake", "scene.gltf", "--out", "o", "--colour", "red"}, dir);
  EXPECT_EQ(result.exit_code, 2);
  expectOneLineNaming(result, "--colour");
}

TEST(Cli, UnavailableBasisIsBadUsageListingTheAvailableOnes) {
  const fs::path dir = test::freshTempDir("cli_basis");
  const CliResult result =
      runCli({"bake", (dir / "missing.gltf").string(), "--out", "o", "--basis", "cubic"}, dir);
  EXPECT_EQ(result.exit_code, 2) << "usage is checked before the scene is read";
  ASSERT_EQ(linesOf(result.err).size(), 1u) << result.err;
  EXPECT_EQ(linesOf(result.err)[0],
            "radiosity bake: --basis: 'cubic' is not available (available: haar, linear, quadratic, m1, m2, m3)");
}

TEST(Cli, UnavailableVisibilityListsTheComponents) {
  const fs::path dir = test::freshTempDir("cli_visibility");
  const CliResult result =
      runCli({"bake", (dir / "missing.gltf").string(), "--out", "o", "--visibility", "zbuffer"}, dir);
  EXPECT_EQ(result.exit_code, 2);
  ASSERT_EQ(linesOf(result.err).size(), 1u) << result.err;
  EXPECT_EQ(linesOf(result.err)[0],
            "radiosity bake: --visibility: 'zbuffer' is not available (available: embree, voxel, hybrid)");
}

TEST(Cli, BadNumbersAreBadUsage) {
  const fs::path dir = test::freshTempDir("cli_numbers");
  const std::vector<std::vector<std::string>> bad{
      {"--residual", "abc"}, {"--residual", "-0.1"}, {"--time-limit", "nan"},
      {"--time-limit", "0"}, {"--threads", "1.5"},   {"--texel-size", "inf"},
      {"--texel-size", "-1"}, {"--voxel-size", "-0.1"}};
  for (const auto& flag : bad) {
    const CliResult result =
        runCli({"bake", "scene.gltf", "--out", (dir / "o").string(), flag[0], flag[1]}, dir);
    EXPECT_EQ(result.exit_code, 2) << flag[0] << " " << flag[1];
    expectOneLineNaming(result, flag[0]);
  }
}

TEST(Cli, MissingOutIsBadUsage) {
  const CliResult result = runCli({"bake", "scene.gltf"}, test::freshTempDir("cli_missing_out"));
  EXPECT_EQ(result.exit_code, 2);
  expectOneLineNaming(result, "--out");
}

TEST(Cli, IlluminanceWithoutPointsIsBadUsage) {
  const fs::path dir = test::freshTempDir("cli_illuminance_usage");
  EXPECT_EQ(runCli({"illuminance", dir.string()}, dir).exit_code, 2);
}

// ---- bad input: exit 1, one line naming the file --------------------------------------------

TEST(Cli, MissingSceneFails) {
  const fs::path dir = test::freshTempDir("cli_missing_scene");
  const fs::path scene = dir / "no_such_scene.gltf";
  const CliResult result = runCli({"bake", scene.string(), "--out", (dir / "out").string()}, dir);
  EXPECT_EQ(result.exit_code, 1);
  expectOneLineNaming(result, scene.string());
}

TEST(Cli, BadConfigFailsNamingTheFileAndKey) {
  const fs::path dir = test::freshTempDir("cli_bad_config");
  const fs::path scene = writeFile(dir / "quads.gltf", unlitQuadsGltf());
  const fs::path config = writeFile(dir / "job.json", R"({"residual": 0.1, "colour": "red"})");
  const CliResult result = runCli(
      {"bake", scene.string(), "--out", (dir / "out").string(), "--config", config.string()}, dir);
  EXPECT_EQ(result.exit_code, 1);
  expectOneLineNaming(result, config.string());
  EXPECT_TRUE(contains(result.err, "colour: unknown key")) << result.err;
}

TEST(Cli, ConfigComponentsWithParametersReachTheBakeAndUnknownOnesAreRefused) {
  const fs::path dir = test::freshTempDir("cli_config_components");
  const fs::path scene = writeFile(dir / "scene.gltf", blackQuadsWithALampNode());
  writeFile(dir / "iso100.ies", isotropicIes(100.0));
  const fs::path spec = writeFile(dir / "job.json", R"({"lights": {"lamp": "iso100.ies"},
      "solver": {"type": "shooting", "residual": 0.05, "passes": 2},
      "oracle": {"tolerance": 1e-3, "min_element_size": 0.05}})");
  const CliResult ok = runCli({"bake", scene.string(), "--out", (dir / "a").string(), "--config", spec.string()}, dir);
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const nlohmann::json report = nlohmann::json::parse(readText(dir / "a" / "report.json"));
  EXPECT_DOUBLE_EQ(report["options"]["residual"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(report["options"]["oracle_tolerance"].get<double>(), 1e-3);
  EXPECT_DOUBLE_EQ(report["plan"]["chosen"]["oracle"]["parameters"]["min_element_size"].get<double>(), 0.05);

  const fs::path bad = writeFile(dir / "bad.json", R"({"visibility": {"type": "embree", "voxelsize": 0.05}})");
  const CliResult refused = runCli({"bake", scene.string(), "--out", (dir / "b").string(), "--config", bad.string()}, dir);
  EXPECT_EQ(refused.exit_code, 1);
  expectOneLineNaming(refused, bad.string());
  EXPECT_TRUE(contains(refused.err, "visibility: unknown parameter 'voxelsize' (valid: none")) << refused.err;
}

TEST(Cli, BadPointsFileFailsBeforeBaking) {
  const fs::path dir = test::freshTempDir("cli_bad_points");
  const fs::path scene = writeFile(dir / "quads.gltf", unlitQuadsGltf());
  const fs::path points = writeFile(dir / "points.csv", "x,y,z\n1,2,3\n");
  const fs::path out = dir / "out";
  const CliResult result =
      runCli({"bake", scene.string(), "--out", out.string(), "--points", points.string()}, dir);
  EXPECT_EQ(result.exit_code, 1);
  expectOneLineNaming(result, points.string());
  EXPECT_FALSE(fs::exists(out / "report.json")) << "nothing is baked for a bad points file";
}

TEST(Cli, NonGltfFileFails) {
  const fs::path dir = test::freshTempDir("cli_noise");
  std::mt19937 random(1234);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(random() & 0xFF);
  const fs::path scene = writeFile(dir / "noise.glb", noise);
  const CliResult result = runCli({"bake", scene.string(), "--out", (dir / "out").string()}, dir);
  EXPECT_EQ(result.exit_code, 1);
  expectOneLineNaming(result, scene.string());
}

TEST(Cli, GltfWithoutGeometryFails) {
  const fs::path dir = test::freshTempDir("cli_no_geometry");
  const fs::path scene = writeFile(
      dir / "empty.gltf",
      R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)"
      R"("nodes":[{"name":"nothing"}]})");
  const CliResult result = runCli({"bake", scene.string(), "--out", (dir / "out").string()}, dir);
  EXPECT_EQ(result.exit_code, 1);
  expectOneLineNaming(result, scene.string());
}

TEST(Cli, NanInNodeTranslationFails) {
  const fs::path dir = test::freshTempDir("cli_nan_translation");
  const fs::path scene =
      writeFile(dir / "nan.gltf", unlitQuadsGltf(R"(,"translation":[NaN,0,0])"));
  const CliResult result = runCli({"bake", scene.string(), "--out", (dir / "out").string()}, dir);
  EXPECT_EQ(result.exit_code, 1);
  expectOneLineNaming(result, scene.string());
}

TEST(Cli, SceneWithoutLightWarnsWritesOutputsAndFails) {
  const fs::path dir = test::freshTempDir("cli_no_light");
  const fs::path scene = writeFile(dir / "unlit.gltf", unlitQuadsGltf());
  const fs::path out = dir / "out";
  const CliResult result =
      runCli({"bake", scene.string(), "--out", out.string(), "--texel-size", "0.1"}, dir);
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.exit_code, 2) << "not a usage error";
  EXPECT_TRUE(contains(result.err, "warning: no light")) << result.err;
  EXPECT_TRUE(fs::exists(out / "scene.glb"));
  EXPECT_TRUE(fs::exists(out / "report.json"));
  EXPECT_TRUE(fs::exists(out / "lightmaps" / "page_000.exr"));
}

// ---- the Cornell box, end to end ------------------------------------------------------------

TEST(Cli, BakesTheCornellBoxAndAnswersIlluminance) {
  const fs::path dir = test::freshTempDir("cli_cornell_box");
  const fs::path out = dir / "out";
  const fs::path scene = test::sourceDir() / "examples" / "cornell_box.gltf";
  const CliResult baked =
      runCli({"bake", scene.string(), "--out", out.string(), "--texel-size", "0.02"}, dir);
  ASSERT_EQ(baked.exit_code, 0) << baked.err;
  EXPECT_TRUE(contains(baked.out, "elements")) << "summary on stdout:\n" << baked.out;
  for (const char* file :
       {"scene.glb", "lightmaps/page_000.exr", "report.json", "convergence.svg", "preview.png"})
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  const auto report = nlohmann::json::parse(readText(out / "report.json"));
  EXPECT_TRUE(report.is_object()) << "report.json holds an object";

  const fs::path points =
      writeFile(dir / "floor_centre.csv", "x,y,z,nx,ny,nz\n0.278,0.001,0.28,0,1,0\n");
  const CliResult lit = runCli({"illuminance", out.string(), "--points", points.string()}, dir);
  ASSERT_EQ(lit.exit_code, 0) << lit.err;
  const auto lines = linesOf(lit.out);
  ASSERT_EQ(lines.size(), 2u) << lit.out;
  EXPECT_EQ(lines[0], "x,y,z,nx,ny,nz,lux");
  const std::string lux_text = lines[1].substr(lines[1].rfind(',') + 1);
  const double lux = std::stod(lux_text);
  EXPECT_TRUE(std::isfinite(lux)) << lines[1];
  EXPECT_GT(lux, 0.0) << lines[1];
}

// A point of the floor in the open, clear of the blocks and their shadow edges (the centre is
// next to the tall block, where the two solvers' meshes resolve the shadow differently).
double openFloorLux(const fs::path& bake_dir, const fs::path& dir) {
  const fs::path points = writeFile(dir / "open_floor.csv", "x,y,z,nx,ny,nz\n0.1,0.001,0.45,0,1,0\n");
  const CliResult lit = runCli({"illuminance", bake_dir.string(), "--points", points.string()}, dir);
  EXPECT_EQ(lit.exit_code, 0) << lit.err;
  const auto lines = linesOf(lit.out);
  return lines.size() == 2 ? std::stod(lines[1].substr(lines[1].rfind(',') + 1)) : -1.0;
}

// OpenVDB costs ~27 MiB of resident memory once loaded: only the visibility that reads the voxel
// grid loads it. The dynamic linker's own record (LD_DEBUG=files) is the witness.
TEST(Cli, OpenVdbIsLoadedOnlyByTheVisibilityThatReadsTheVoxelGrid) {
  const fs::path dir = test::freshTempDir("cli_openvdb_module");
  const fs::path scene = test::sourceDir() / "examples" / "cornell_box.gltf";
  for (const std::string visibility : {"embree", "voxel"}) {
    SCOPED_TRACE(visibility);
    const fs::path out = dir / visibility;
    const CliResult baked = runCli({"bake", scene.string(), "--out", out.string(), "--visibility", visibility,
                                    "--residual", "0.05", "--texel-size", "0.05"},
                                   dir, {"LD_DEBUG=files"});
    ASSERT_EQ(baked.exit_code, 0) << baked.err;
    ASSERT_TRUE(contains(baked.err, "file=libtbb.so")) << "LD_DEBUG=files took no effect:\n" << baked.err;
    const bool reads_grid = visibility == "voxel";
    EXPECT_EQ(contains(baked.err, "file=libopenvdb.so"), reads_grid);
    EXPECT_EQ(contains(baked.err, "libradiosity_openvdb.so"), reads_grid);
    EXPECT_FALSE(contains(baked.err, "file=libcpp-httplib.so")) << "a bake needs no HTTP";
    EXPECT_FALSE(contains(baked.err, "file=libssl.so")) << "a bake needs no TLS";
    const auto report = nlohmann::json::parse(readText(out / "report.json"));
    bool left_out = false;
    for (const auto& entry : report["plan"]["left_out"]) left_out = left_out || entry["what"] == "voxel grid";
    EXPECT_EQ(left_out, !reads_grid);
    EXPECT_GT(openFloorLux(out, dir), 0.0);
  }
}

// The server and its client are in radiosity-http (cpp-httplib and OpenSSL, ~3.5 MiB resident):
// radiosity becomes it for those commands, so they work as before, and a radiosity without it
// says in one line what is missing.
TEST(Cli, TheHttpCommandsRunInRadiosityHttpAndABakeLoadsNeither) {
  const fs::path dir = test::freshTempDir("cli_http_program");
  const CliResult usage = runCli({"status", "--help"}, dir, {"LD_DEBUG=files"});
  ASSERT_EQ(usage.exit_code, 0) << usage.err;
  EXPECT_TRUE(contains(usage.out, "--server")) << usage.out;
  EXPECT_TRUE(contains(usage.err, "file=libcpp-httplib.so")) << "the client runs in radiosity-http";
  const CliResult refused = runCli({"status", "abc", "--server", "http://127.0.0.1:1"}, dir);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_TRUE(contains(refused.err, "127.0.0.1:1")) << refused.err;

  const CliResult help = runCli({"--help"}, dir, {"LD_DEBUG=files"});
  ASSERT_EQ(help.exit_code, 0) << help.err;
  ASSERT_TRUE(contains(help.err, "file=libtbb.so")) << "LD_DEBUG=files took no effect:\n" << help.err;
  EXPECT_FALSE(contains(help.err, "file=libssl.so"));

  const fs::path alone = dir / "bin" / "radiosity";
  fs::create_directories(alone.parent_path());
  fs::copy_file(test::cliPath(), alone);
  const CliResult missing = runCli({"serve", "--data", (dir / "data").string()}, dir, {}, alone);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(linesOf(missing.err).size(), 1u) << missing.err;
  EXPECT_TRUE(contains(missing.err, (dir / "bin" / "radiosity-http").string())) << missing.err;
  EXPECT_FALSE(fs::exists(dir / "data")) << "nothing was started";
}

// The solver and link policy chosen in the spec and on the command line are named in the plan
// with their numbers, and agree on the Cornell box's floor.
TEST(Cli, GatheringAndLinkPoliciesAreNamedInThePlanAndAgree) {
  const fs::path dir = test::freshTempDir("cli_solvers");
  const fs::path scene = test::sourceDir() / "examples" / "cornell_box.gltf";
  const fs::path spec = writeFile(dir / "job.json", R"({"solver": "gathering", "residual": 0.002})");
  const CliResult gathered =
      runCli({"bake", scene.string(), "--out", (dir / "g").string(), "--config", spec.string(), "--texel-size", "0.05"}, dir);
  ASSERT_EQ(gathered.exit_code, 0) << gathered.err;
  const auto g = nlohmann::json::parse(readText(dir / "g" / "report.json"));
  EXPECT_EQ(g["plan"]["chosen"]["solver"]["type"], "gathering");
  EXPECT_GT(g["plan"]["chosen"]["solver"]["iterations"].get<int>(), 1);
  EXPECT_EQ(g["plan"]["chosen"]["links"]["type"], "all");
  EXPECT_GT(g["result"]["stored_links"].get<size_t>(), 0u);
  EXPECT_GE(g["result"]["stored_link_bytes"].get<size_t>(), 16 * g["result"]["stored_links"].get<size_t>());
  EXPECT_EQ(g["result"]["solver"], "gathering");

  const CliResult kept = runCli({"bake", scene.string(), "--out", (dir / "a").string(), "--links", "all",
                                 "--residual", "0.002", "--texel-size", "0.05"}, dir);
  ASSERT_EQ(kept.exit_code, 0) << kept.err;
  const auto a = nlohmann::json::parse(readText(dir / "a" / "report.json"));
  EXPECT_EQ(a["plan"]["chosen"]["solver"]["type"], "shooting");
  EXPECT_EQ(a["plan"]["chosen"]["links"]["type"], "all");
  EXPECT_GT(a["result"]["reused_shots"].get<size_t>(), 0u);
  EXPECT_TRUE(contains(kept.out, "stored links")) << kept.out;

  const double lux_g = openFloorLux(dir / "g", dir);
  const double lux_a = openFloorLux(dir / "a", dir);
  EXPECT_GT(lux_g, 0.0);
  EXPECT_NEAR(lux_a / lux_g, 1.0, 0.01);
}

TEST(Cli, GatheringRefusesASpectralBakeInOneLine) {
  const fs::path dir = test::freshTempDir("cli_gathering_spectral");
  const fs::path scene = test::sourceDir() / "examples" / "cornell_box.gltf";
  const CliResult r = runCli({"bake", scene.string(), "--out", (dir / "out").string(), "--solver", "gathering",
                              "--spectral", "four_sample"}, dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "cornell_box.gltf: the gathering solver carries RGB only")) << r.err;
  EXPECT_EQ(linesOf(r.err).size(), 1u) << r.err;
}

TEST(Cli, MeshCacheWithoutTheSqliteStoreOrWithThePointSeriesIsRefusedInOneLine) {
  const fs::path dir = test::freshTempDir("cli_mesh_cache");
  const fs::path scene = test::sourceDir() / "examples" / "cornell_box.gltf";
  const CliResult off = runCli({"bake", scene.string(), "--out", (dir / "a").string(), "--mesh-cache", "1MiB",
                                "--checkpoint-interval", "0"}, dir);
  EXPECT_EQ(off.exit_code, 1) << off.err;
  EXPECT_TRUE(contains(off.err, "cornell_box.gltf: mesh_cache_mib pages hierarchies out to the SQLite element store"))
      << off.err;
  EXPECT_EQ(linesOf(off.err).size(), 1u) << off.err;
  std::ofstream(dir / "points.csv") << "x,y,z,nx,ny,nz\n0.278,0.001,0.28,0,1,0\n";
  const CliResult series = runCli({"bake", scene.string(), "--out", (dir / "b").string(), "--mesh-cache", "1MiB",
                                   "--points", (dir / "points.csv").string(), "--points-series"}, dir);
  EXPECT_EQ(series.exit_code, 1) << series.err;
  EXPECT_TRUE(contains(series.err, "points_series reads every hierarchy")) << series.err;
  EXPECT_EQ(linesOf(series.err).size(), 1u) << series.err;
  const CliResult bad = runCli({"bake", scene.string(), "--out", (dir / "c").string(), "--mesh-cache", "lots"}, dir);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

// ---- spectra --------------------------------------------------------------------------------

TEST(Cli, MalformedSpectrumFlagIsBadUsage) {
  const fs::path dir = test::freshTempDir("cli_spectrum_usage");
  const CliResult result = runCli({"bake", "scene.gltf", "--out", "o", "--spectrum", "paint.csv"}, dir);
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_TRUE(contains(result.err, "radiosity bake: --spectrum: expected material:NAME=FILE.csv or light:NAME=FILE.csv"))
      << result.err;
  for (const char* bad : {"sky:sun=a.csv", "wall=a.csv"}) {
    const CliResult target = runCli({"bake", "scene.gltf", "--out", "o", "--spectrum", bad}, dir);
    EXPECT_EQ(target.exit_code, 2);
    EXPECT_TRUE(contains(target.err, "expected material:NAME or light:NAME")) << target.err;
  }
  EXPECT_EQ(runCli({"bake", "scene.gltf", "--out", "o", "--spectral", "many"}, dir).exit_code, 2);
}

TEST(Cli, SpectrumForAnUnknownMaterialFailsListingTheMaterials) {
  const fs::path dir = test::freshTempDir("cli_spectrum_unknown");
  const fs::path scene = test::sourceDir() / "examples" / "cornell_box.gltf";
  const fs::path lamp = test::testData() / "spectra" / "lamp_incandescent.csv";
  const CliResult result = runCli(
      {"bake", scene.string(), "--out", (dir / "out").string(), "--spectrum", "material:floor=" + lamp.string()}, dir);
  EXPECT_EQ(result.exit_code, 1);
  expectOneLineNaming(result, "material:floor");
  EXPECT_TRUE(contains(result.err, "(there are: green, light, red, white)")) << result.err;
}

TEST(Cli, BadSpectrumFileFailsNamingTheLine) {
  const fs::path dir = test::freshTempDir("cli_spectrum_bad_file");
  const fs::path scene = test::sourceDir() / "examples" / "cornell_box.gltf";
  const fs::path csv = writeFile(dir / "paint.csv", "# paint\nwavelength_nm,value\n400,0.5\n450,nan\n");
  const CliResult result = runCli(
      {"bake", scene.string(), "--out", (dir / "out").string(), "--spectrum", "material:red=" + csv.string()}, dir);
  EXPECT_EQ(result.exit_code, 1);
  expectOneLineNaming(result, csv.string() + ":4: 'value': 'nan' is not finite");
}

// A sodium lamp in the Cornell box: the plan must run bands and say why, and the bake answers
// illuminance queries (the physics is the enclosure test's, tests/engine/spectral/spectral_enclosure_test.cpp).
TEST(Cli, SodiumLampBakesInBandsAndTheReportSaysWhy) {
  const fs::path dir = test::freshTempDir("cli_spectrum_sodium");
  const fs::path out = dir / "out";
  const fs::path scene = test::sourceDir() / "examples" / "cornell_box.gltf";
  const fs::path lamp = test::testData() / "spectra" / "lamp_low_pressure_sodium.csv";
  const fs::path spec = writeFile(dir / "job.json", R"({"spectra": {"light:light": ")" + lamp.string() + R"("}, "residual": 0.1})");
  const CliResult baked =
      runCli({"bake", scene.string(), "--out", out.string(), "--config", spec.string(), "--texel-size", "0.05"}, dir);
  ASSERT_EQ(baked.exit_code, 0) << baked.err;
  const auto report = nlohmann::json::parse(readText(out / "report.json"));
  const auto& spectral = report["plan"]["chosen"]["spectral"];
  EXPECT_EQ(spectral["representation"], "bands");
  EXPECT_EQ(spectral["channels"], 81);
  EXPECT_TRUE(contains(spectral["reason"].get<std::string>(), "lamp_low_pressure_sodium.csv (light:light) loses 100% of its luminance in four_sample"))
      << spectral["reason"];
  EXPECT_GE(spectral["solves"]["channel_group_solves"].get<int>(), 1);
  EXPECT_LE(spectral["solves"]["channel_group_solves"].get<int>(), 3) << "only the bands around 589 nm carry light";
  const fs::path points = writeFile(dir / "floor_centre.csv", "x,y,z,nx,ny,nz\n0.278,0.001,0.28,0,1,0\n");
  const CliResult lit = runCli({"illuminance", out.string(), "--points", points.string()}, dir);
  ASSERT_EQ(lit.exit_code, 0) << lit.err;
  const auto lines = linesOf(lit.out);
  ASSERT_EQ(lines.size(), 2u) << lit.out;
  const double lux = std::stod(lines[1].substr(lines[1].rfind(',') + 1));
  EXPECT_TRUE(std::isfinite(lux) && lux > 0.0) << lines[1];
}

TEST(Cli, IlluminanceOfAMissingBakeFails) {
  const fs::path dir = test::freshTempDir("cli_illuminance_missing");
  const fs::path points = writeFile(dir / "p.csv", "x,y,z,nx,ny,nz\n0,0,0,0,1,0\n");
  const fs::path missing = dir / "no_bake_here";
  const CliResult result =
      runCli({"illuminance", missing.string(), "--points", points.string()}, dir);
  EXPECT_EQ(result.exit_code, 1);
  expectOneLineNaming(result, missing.string());
}

}  // namespace
}  // namespace rad
