// Uploaded glTF checked before anything is read into memory: references stay in the upload,
// declared sizes fit the data. And the names an upload may use.
#include "engine/core/types.h"
#include "jobs/upload_check.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A one-triangle glTF with its buffer in "tri.bin" (36 bytes of positions).
json triangleGltf() {
  return json::parse(R"({
    "asset": {"version": "2.0"},
    "buffers": [{"uri": "tri.bin", "byteLength": 36}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0,0,0], "max": [1,1,0]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})");
}

fs::path writeUpload(const std::string& name, const json& gltf) {
  const fs::path dir = test::freshTempDir(name);
  std::ofstream(dir / "scene.gltf") << gltf.dump();
  std::ofstream(dir / "tri.bin", std::ios::binary) << std::string(36, '\0');
  return dir;
}

std::string failure(const fs::path& dir, const UploadLimits& limits = {}) {
  try {
    checkGltfUpload(dir / "scene.gltf", dir, limits);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(UploadCheck, AcceptsAConsistentUploadAndTheBundledScenes) {
  const fs::path dir = writeUpload("upload_ok", triangleGltf());
  EXPECT_EQ(failure(dir), "");
  const fs::path cornell = test::testData() / "scenes" / "cornell_box.gltf";
  EXPECT_NO_THROW(checkGltfUpload(cornell, cornell.parent_path()));
  const fs::path classroom = test::testData() / "scenes" / "classroom.glb";
  EXPECT_NO_THROW(checkGltfUpload(classroom, classroom.parent_path()));
}

TEST(UploadCheck, BoundsAccessorsWithoutABufferViewAndSparseOnes) {
  json gltf = triangleGltf();
  gltf["accessors"].push_back({{"componentType", 5126}, {"count", 100000000}, {"type", "VEC3"}});
  std::string what = failure(writeUpload("upload_zeros_limit", gltf));
  EXPECT_NE(what.find("accessors[1].count: 100000000 elements, more than the server's limit"), std::string::npos) << what;
  gltf["accessors"][1]["count"] = 10000000;  // under the element limit, but 120 MB of zeros from 36 bytes
  what = failure(writeUpload("upload_zeros", gltf));
  EXPECT_NE(what.find("accessors[1]: 10000000 elements without a buffer view stand for 120000000 bytes"),
            std::string::npos) << what;

  gltf = triangleGltf();
  gltf["accessors"][0]["count"] = 1000;
  what = failure(writeUpload("upload_element_limit", gltf), {8ull << 20, 100});
  EXPECT_NE(what.find("accessors[0].count: 1000 elements, more than the server's limit of 100"), std::string::npos)
      << what;

  // Sparse: 3 indices (unsigned bytes) and 3 values: 3 + 36 bytes, in a 36-byte view.
  gltf = triangleGltf();
  gltf["accessors"].push_back({{"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                               {"sparse", {{"count", 3}, {"indices", {{"bufferView", 0}, {"componentType", 5121}}},
                                           {"values", {{"bufferView", 0}, {"byteOffset", 4}}}}}});
  what = failure(writeUpload("upload_sparse", gltf));
  EXPECT_NE(what.find("accessors[1].sparse.values: 3 elements need 40 bytes"), std::string::npos) << what;
  gltf["accessors"][1]["sparse"]["values"]["byteOffset"] = 0;
  EXPECT_EQ(failure(writeUpload("upload_sparse_ok", gltf)), "");
  gltf["accessors"][1]["sparse"]["count"] = 4;
  what = failure(writeUpload("upload_sparse_count", gltf));
  EXPECT_NE(what.find("accessors[1].sparse.count: 4 sparse elements in an accessor of 3"), std::string::npos) << what;
}

TEST(UploadCheck, RefusesDeepNestingBadUtf8AndOversizedJsonBeforeParsing) {
  const fs::path dir = test::freshTempDir("upload_json_text");
  std::ofstream(dir / "tri.bin", std::ios::binary) << std::string(36, '\0');
  const std::string text = triangleGltf().dump();
  // 100,000 levels in extras: what crashed the bake's glTF library.
  std::ofstream(dir / "scene.gltf") << text.substr(0, text.size() - 1) << R"(,"extras":)" << std::string(100000, '[')
                                    << std::string(100000, ']') << "}";
  std::string what = failure(dir);
  EXPECT_NE(what.find("scene.gltf: nested deeper than 64 levels"), std::string::npos) << what;

  std::ofstream(dir / "scene.gltf") << text.substr(0, text.size() - 1) << ",\"extras\":\"caf\xC3(\"}";  // a lead byte without its continuation
  what = failure(dir);
  EXPECT_NE(what.find("scene.gltf: not valid UTF-8 (byte"), std::string::npos) << what;

  std::ofstream(dir / "scene.gltf") << text;
  EXPECT_EQ(failure(dir), "");
  what = failure(dir, {100, 1ull << 25});
  EXPECT_NE(what.find("its JSON is " + std::to_string(text.size()) + " bytes, more than the server's limit of 100"),
            std::string::npos) << what;
}

TEST(UploadCheck, RefusesAFourTerabyteBuffer) {
  json gltf = triangleGltf();
  gltf["buffers"][0]["byteLength"] = 4398046511104;  // 4 TiB declared, 36 bytes uploaded
  const std::string what = failure(writeUpload("upload_4tb", gltf));
  EXPECT_NE(what.find("buffers[0].byteLength"), std::string::npos) << what;
  EXPECT_NE(what.find("4398046511104"), std::string::npos) << what;
}

TEST(UploadCheck, RefusesUrisThatLeaveTheUpload) {
  for (const std::string uri : {"../tri.bin", "/etc/passwd", "sub/../../tri.bin", "file:///etc/passwd", "%2e%2e/tri.bin"}) {
    json gltf = triangleGltf();
    gltf["buffers"][0]["uri"] = uri;
    const std::string what = failure(writeUpload("upload_escape", gltf));
    EXPECT_NE(what.find("buffers[0].uri"), std::string::npos) << uri << ": " << what;
  }
  json gltf = triangleGltf();
  gltf["images"] = json::array({{{"uri", "../../secret.png"}}});
  const std::string what = failure(writeUpload("upload_image_escape", gltf));
  EXPECT_NE(what.find("images[0].uri"), std::string::npos) << what;
}

TEST(UploadCheck, RefusesASymbolicLinkOutOfTheUpload) {
  json gltf = triangleGltf();
  gltf["buffers"][0]["uri"] = "link.bin";
  const fs::path dir = writeUpload("upload_symlink", gltf);
  fs::create_symlink("/etc/hostname", dir / "link.bin");
  EXPECT_NE(failure(dir).find("outside"), std::string::npos) << failure(dir);
}

TEST(UploadCheck, RefusesViewsAndAccessorsBeyondTheirData) {
  json views = triangleGltf();
  views["bufferViews"][0]["byteOffset"] = 8;
  EXPECT_NE(failure(writeUpload("upload_view", views)).find("bufferViews[0]"), std::string::npos);
  json accessors = triangleGltf();
  accessors["accessors"][0]["count"] = 1000000;
  EXPECT_NE(failure(writeUpload("upload_accessor", accessors)).find("accessors[0]"), std::string::npos);
  json missing = triangleGltf();
  missing["buffers"][0]["uri"] = "other.bin";
  EXPECT_NE(failure(writeUpload("upload_missing", missing)).find("not among the uploaded files"), std::string::npos);
}

TEST(UploadCheck, RefusesGarbageAndTruncatedGlb) {
  const fs::path dir = test::freshTempDir("upload_garbage");
  std::ofstream(dir / "scene.gltf") << "\x89garbage\x01\x02";
  EXPECT_NE(failure(dir).find("not valid UTF-8 (byte 0)"), std::string::npos);
  std::ofstream(dir / "scene.gltf") << "{garbage";
  EXPECT_NE(failure(dir).find("not valid JSON"), std::string::npos);
  std::ofstream(dir / "x.glb", std::ios::binary) << std::string("glTF\x02\0\0\0\xff\xff\xff\x7f", 12) << "short";
  EXPECT_THROW(checkGltfUpload(dir / "x.glb", dir), InputError);
}

TEST(UploadCheck, ListsTheExternalReferencesOnce) {
  json gltf = triangleGltf();
  gltf["images"] = json::array({{{"uri", "wood%20grain.png"}}, {{"uri", "data:image/png;base64,AAAA"}}, {{"uri", "tri.bin"}}});
  const fs::path dir = writeUpload("upload_refs", gltf);
  EXPECT_EQ(externalReferences(dir / "scene.gltf"), (std::vector<std::string>{"tri.bin", "wood grain.png"}));
}

TEST(UploadCheck, SafeNames) {
  EXPECT_TRUE(safeUploadName("scene.gltf"));
  EXPECT_TRUE(safeUploadName("textures/wood-1_a+b.png"));
  for (const std::string bad : {"", "..", "../x", "/etc/passwd", ".hidden", "a//b", "a/../b", "a b", "a\\b", "x\n"})
    EXPECT_FALSE(safeUploadName(bad)) << bad;
  EXPECT_FALSE(safeUploadName(std::string(300, 'a')));
}

}  // namespace
}  // namespace rad::jobs
