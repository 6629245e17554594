// engine/scene/gltf_import.cpp against every conformance asset in tests/data: the
// Khronos glTF-Validator's test files (with the validator's verdict beside each) and
// tinygltf's bounds-checking models. Each must load or be refused with an InputError that
// names the file; none may crash or hang (CI runs this under ASan/UBSan).
#include "engine/scene/gltf_import.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <future>
#include <iostream>
#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <thread>

namespace rad {
namespace {

namespace fs = std::filesystem;

struct Verdict {
  int errors = -1;  // the validator's numErrors; -1 without a report
  std::set<std::string> codes;
};

Verdict validatorVerdict(const fs::path& asset) {
  std::ifstream in(asset.string() + ".report.json");
  Verdict v;
  if (!in) return v;
  const nlohmann::json report = nlohmann::json::parse(in, nullptr, false);
  if (!report.is_object() || !report.contains("issues")) return v;
  v.errors = report["issues"].value("numErrors", -1);
  for (const auto& m : report["issues"].value("messages", nlohmann::json::array()))
    if (m.value("severity", 3) == 0) v.codes.insert(m.value("code", ""));
  return v;
}

struct Outcome {
  bool loaded = false;
  std::string message;  // the refusal
  size_t triangles = 0;
};

// Loads on a worker thread so that a hang fails the test instead of stalling CI; a worker
// that overruns is left behind (detached) and the test reports the file.
std::optional<Outcome> loadWithTimeout(const fs::path& path, std::chrono::seconds limit) {
  auto task = std::make_shared<std::packaged_task<Outcome()>>([path] {
    Outcome o;
    try {
      o.triangles = loadGltf(path).triangles.size();
      o.loaded = true;
    } catch (const InputError& e) {
      o.message = e.what();
    }
    return o;
  });
  std::future<Outcome> result = task->get_future();
  std::thread([task] { (*task)(); }).detach();
  if (result.wait_for(limit) != std::future_status::ready) return std::nullopt;
  return result.get();
}

std::vector<fs::path> conformanceAssets() {
  std::vector<fs::path> assets;
  for (const auto& entry : fs::recursive_directory_iterator(test::testData() / "gltf_conformance")) {
    const auto ext = entry.path().extension();
    if (entry.is_regular_file() && (ext == ".gltf" || ext == ".glb")) assets.push_back(entry.path());
  }
  std::sort(assets.begin(), assets.end());
  return assets;
}

// Validator errors that would make us read the wrong bytes, the wrong vertices or the
// wrong numbers: such files must be refused.
const std::set<std::string> kHarmfulCodes = {
    "ACCESSOR_INDEX_OOB", "ACCESSOR_TOO_LONG", "BUFFER_VIEW_TOO_LONG", "ACCESSOR_INVALID_FLOAT",
    "ACCESSOR_SMALL_BYTESTRIDE", "NODE_LOOP", "NODE_PARENT_OVERRIDE", "INVALID_JSON",
    "BUFFER_BYTE_LENGTH_MISMATCH", "MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT", "KHR_LIGHTS_PUNCTUAL_LIGHT_SPOT_ANGLES",
    "GLB_INVALID_MAGIC", "GLB_INVALID_VERSION", "GLB_LENGTH_TOO_SMALL", "GLB_CHUNK_TOO_BIG",
    "GLB_UNEXPECTED_END_OF_CHUNK_DATA", "GLB_UNEXPECTED_END_OF_CHUNK_HEADER", "GLB_UNEXPECTED_END_OF_HEADER"};

TEST(Conformance, EveryAssetLoadsOrIsRefusedCleanly) {
  const auto assets = conformanceAssets();
  ASSERT_GT(assets.size(), 200u) << "conformance data missing";
  int loaded = 0, refused = 0, badLoaded = 0;
  std::map<std::string, Outcome> outcomes;
  for (const fs::path& asset : assets) {
    SCOPED_TRACE(asset.string());
    const auto outcome = loadWithTimeout(asset, std::chrono::seconds(30));
    ASSERT_TRUE(outcome.has_value()) << "hung: " << asset;
    if (outcome->loaded) {
      ++loaded;
      EXPECT_GT(outcome->triangles, 0u);
    } else {
      ++refused;
      EXPECT_NE(outcome->message.find(asset.filename().string()), std::string::npos) << outcome->message;
      EXPECT_EQ(outcome->message.find('\n'), std::string::npos) << outcome->message;
    }
    const Verdict verdict = validatorVerdict(asset);
    if (outcome->loaded && verdict.errors > 0) {
      std::cout << "[ conformance ] loaded despite " << verdict.errors << " validator errors: " << asset.filename();
      for (const auto& code : verdict.codes) std::cout << " " << code;
      std::cout << "\n";
    }
    for (const auto& code : verdict.codes)
      if (outcome->loaded && kHarmfulCodes.count(code)) {
        ++badLoaded;
        ADD_FAILURE() << asset << " loaded despite validator error " << code;
      }
    outcomes[fs::relative(asset, test::testData() / "gltf_conformance").string()] = *outcome;
  }
  std::cout << "[ conformance ] " << assets.size() << " assets: " << loaded << " loaded, " << refused
            << " refused, " << badLoaded << " loaded despite a harmful validator error\n";

  for (const char* bad : {"tinygltf/integer-out-of-bounds.gltf", "tinygltf/invalid-buffer-index.gltf",
                          "tinygltf/invalid-buffer-view-index.gltf", "tinygltf/invalid-primitive-indices.gltf"}) {
    ASSERT_EQ(outcomes.count(bad), 1u) << bad;
    EXPECT_FALSE(outcomes[bad].loaded) << bad << " must be refused";
  }
}

// Most validator assets have no mesh, so loadGltf refuses them for "no geometry" before
// their real fault is reached. Grafting one valid triangle into each JSON asset lets the
// importer meet the fault: valid assets must then load, harmful ones must still be refused.
std::optional<nlohmann::json> withGraftedTriangle(nlohmann::json doc) {
  if (!doc.is_object()) return std::nullopt;
  for (const char* key : {"buffers", "bufferViews", "accessors", "meshes", "nodes"}) {
    if (!doc.contains(key)) doc[key] = nlohmann::json::array();
    if (!doc[key].is_array()) return std::nullopt;
  }
  const auto index = [&](const char* key) { return doc[key].size(); };
  // Instantiate every mesh and light too, so that faults inside them are reached.
  std::vector<nlohmann::json> extraNodes;
  for (size_t m = 0; m < index("meshes"); ++m) extraNodes.push_back({{"mesh", m}});
  if (doc.contains("extensions") && doc["extensions"].is_object() && doc["extensions"].contains("KHR_lights_punctual") &&
      doc["extensions"]["KHR_lights_punctual"].is_object()) {
    const auto& lights = doc["extensions"]["KHR_lights_punctual"].value("lights", nlohmann::json::array());
    for (size_t l = 0; lights.is_array() && l < lights.size(); ++l)
      extraNodes.push_back({{"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}});
  }
  doc["buffers"].push_back({{"byteLength", 36},
                            {"uri", "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}});
  doc["bufferViews"].push_back({{"buffer", index("buffers") - 1}, {"byteLength", 36}});
  doc["accessors"].push_back({{"bufferView", index("bufferViews") - 1}, {"componentType", 5126}, {"count", 3},
                              {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
  doc["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", index("accessors") - 1}}}}}}});
  extraNodes.push_back({{"mesh", index("meshes") - 1}});
  const size_t first = index("nodes");
  for (auto& n : extraNodes) doc["nodes"].push_back(std::move(n));
  if (doc.contains("scenes")) {
    if (!doc["scenes"].is_array() || doc["scenes"].empty()) return std::nullopt;
    const size_t chosen = doc.contains("scene") && doc["scene"].is_number_unsigned() ? doc["scene"].get<size_t>() : 0;
    if (chosen >= doc["scenes"].size() || !doc["scenes"][chosen].is_object()) return std::nullopt;
    auto& scene = doc["scenes"][chosen];
    if (!scene.contains("nodes")) scene["nodes"] = nlohmann::json::array();
    if (!scene["nodes"].is_array()) return std::nullopt;
    for (size_t n = first; n < index("nodes"); ++n) scene["nodes"].push_back(n);
  }
  return doc;
}

// Valid glTF we refuse on purpose or because tinygltf 2.7 cannot read it.
const char* const kKnownLimitations[] = {
    "'uri' is missing from non binary glTF file buffer",  // tinygltf: a uri-less buffer in .gltf
    "invalid bufferView",                                 // tinygltf: an accessor without bufferView
    "is a URL",                                           // ours: only files beside the scene are read
    "Unsupported `type` for accessor",                    // tinygltf: accessor types from extensions
};

TEST(Conformance, GraftedValidatorAssetsMeetTheirFault) {
  const fs::path validator = test::testData() / "gltf_conformance" / "validator";
  const fs::path work = test::freshTempDir("gltf_conformance_grafted");
  int grafted = 0, validLoaded = 0, harmfulRefused = 0;
  for (const auto& entry : fs::recursive_directory_iterator(validator)) {
    const fs::path& asset = entry.path();
    if (asset.extension() != ".gltf") continue;
    std::ifstream in(asset);
    const auto doc = withGraftedTriangle(nlohmann::json::parse(in, nullptr, false));
    if (!doc) continue;
    // Beside copies of the asset's neighbours, so that its relative uris still resolve.
    const fs::path dir = work / std::to_string(grafted++);
    fs::create_directories(dir);
    for (const auto& sibling : fs::directory_iterator(asset.parent_path()))
      if (sibling.is_regular_file() && sibling.path().extension() != ".gltf" && sibling.path().extension() != ".json")
        fs::copy_file(sibling.path(), dir / sibling.path().filename());
    const fs::path copy = dir / asset.filename();
    std::ofstream(copy) << doc->dump();

    SCOPED_TRACE(asset.string());
    const auto outcome = loadWithTimeout(copy, std::chrono::seconds(30));
    ASSERT_TRUE(outcome.has_value()) << "hung";
    const Verdict verdict = validatorVerdict(asset);
    // Re-serialising repairs the JSON itself (a BOM); a loop of nodes that no root reaches
    // is never traversed, and a non-finite float in an accessor nothing uses is never read.
    const bool harmful = std::any_of(verdict.codes.begin(), verdict.codes.end(), [](const std::string& c) {
      return kHarmfulCodes.count(c) > 0 && c != "INVALID_JSON" && c != "NODE_LOOP" && c != "ACCESSOR_INVALID_FLOAT";
    });
    if (verdict.errors == 0) {
      const bool knownLimitation = std::any_of(
          std::begin(kKnownLimitations), std::end(kKnownLimitations),
          [&](const char* m) { return outcome->message.find(m) != std::string::npos; });
      EXPECT_TRUE(outcome->loaded || knownLimitation) << outcome->message;
      if (!outcome->loaded) std::cout << "[ conformance ] valid but refused (known limitation): " << outcome->message << "\n";
      validLoaded += outcome->loaded;
    }
    if (harmful) {
      EXPECT_FALSE(outcome->loaded) << "loaded despite a harmful validator error";
      harmfulRefused += !outcome->loaded;
    }
    if (!outcome->loaded) {
      EXPECT_NE(outcome->message.find(copy.filename().string()), std::string::npos) << outcome->message;
    }
  }
  std::cout << "[ conformance ] grafted " << grafted << " validator assets: " << validLoaded
            << " valid ones loaded, " << harmfulRefused << " harmful ones refused\n";
  EXPECT_GT(grafted, 100);
}

TEST(Conformance, ValidLightAndEmissionExtensionsAreImported) {
  const fs::path ext = test::testData() / "gltf_conformance" / "validator" / "ext";
  const fs::path dir = test::freshTempDir("gltf_conformance_ext");
  const auto graftedCopy = [&](const char* relative, const char* name) {
    std::ifstream in(ext / relative);
    const auto doc = withGraftedTriangle(nlohmann::json::parse(in, nullptr, false));
    EXPECT_TRUE(doc.has_value());
    std::ofstream(dir / name) << (doc ? doc->dump() : std::string("{}"));
    return dir / name;
  };
  const Scene lights = loadGltf(graftedCopy("KHR_lights_punctual/data/node/valid.gltf", "lights.gltf"));
  // The asset's own light node, and the node the graft adds for the same light.
  ASSERT_EQ(lights.lights.size(), 2u);
  for (const PunctualLight& l : lights.lights) {
    EXPECT_EQ(l.type, LightType::point);
    EXPECT_EQ(l.intensity, Rgb(1.0));  // spec defaults: white, 1 cd
  }

  const Scene emissive = loadGltf(graftedCopy("KHR_materials_emissive_strength/data/material/valid.gltf", "emissive.gltf"));
  ASSERT_EQ(emissive.materials.size(), 4u);  // the three, and the default for the grafted triangle
  EXPECT_EQ(emissive.materials[0].luminance, Rgb(2, 0, 0));
  EXPECT_EQ(emissive.materials[1].luminance, Rgb(0, 1, 0));  // strength defaults to 1
  EXPECT_EQ(emissive.materials[2].luminance, Rgb(0, 0, 0));
}

}  // namespace
}  // namespace rad
