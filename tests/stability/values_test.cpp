// Extreme and bad values: emission over fifteen decades (the answer is linear in it), a
// reflectance above 1 (clamped, with a warning that names the material), and numbers that are
// not finite in the input (refused, with one line naming the file and the element).
#include "engine/scene/gltf_import.h"
#include "tests/stability/room_gltf.h"
#include "tests/stability/stability_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace rad {
namespace {

using test::addClosedBox;
using test::addMaterial;

constexpr double kRho = 0.5;

// Radiosity is linear in the emission: the furnace box at luminance `le` reads π·Le/(1 − ρ), and
// E / Le may not depend on Le at all (an absolute cut-off anywhere in the solver would show here).
std::vector<double> furnaceLuxPerLuminance(double le) {
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, addMaterial(scene, kRho, le));
  BakeOptions options;
  options.residual = 1e-4;
  const auto s = test::solveScene(std::move(scene), options);
  EXPECT_TRUE(s->stats.converged) << "Le " << le;
  test::expectFiniteSolution(s->solver->solution());
  test::expectEnergyKept(s->stats);
  std::vector<double> ratios;
  for (const auto& [x, n] : {std::pair{Vec3(0.5, 0, 0.5), Vec3(0, 1, 0)}, std::pair{Vec3(0.001, 0.3, 0.999), Vec3(1, 0, 0)},
                             std::pair{Vec3(0.4, 0.5, 0.6), Vec3(0, 0.6, 0.8)}})
    ratios.push_back(s->luxAt(x, n) / le);
  ratios.push_back(test::meanLeafLux(s->solver->solution(), s->polygons) / le);
  return ratios;
}

constexpr double kLuminances[] = {1e-6, 1e-3, 1e3, 1e6, 1e9};

// The balance: the leaves' mean over Le is the same number at every Le (index 3 of the values),
// and the points hold the closed form at every Le.
TEST(Values, IlluminanceIsLinearInLuminanceFrom1eMinus6To1e9) {
  const std::vector<double> reference = furnaceLuxPerLuminance(1.0);
  const double closed = test::furnaceLux(1.0, kRho);
  for (const double r : reference) EXPECT_NEAR(r / closed, 1.0, 0.01);
  for (const double le : kLuminances) {
    const std::vector<double> ratios = furnaceLuxPerLuminance(le);
    for (const double r : ratios) {
      ASSERT_TRUE(std::isfinite(r)) << "Le " << le;
      EXPECT_NEAR(r / closed, 1.0, 0.01) << "Le " << le;
    }
    EXPECT_NEAR(ratios.back() / reference.back(), 1.0, 1e-6) << "Le " << le;
    test::reportMeasured("furnace mean E/Le at Le " + std::to_string(le), ratios.back(), reference.back());
    for (size_t i = 0; i + 1 < ratios.size(); ++i)
      test::reportMeasured("furnace point " + std::to_string(i) + " E/Le at Le " + std::to_string(le), ratios[i],
                           reference[i]);
  }
}

// Point by point, not only in the mean: the six equal walls tie for the most unshot power, and
// before ties within 1e-9 were broken by index the rounding at another Le picked another wall
// and the oracle refined another mesh (3.3e-4 at a point a millimetre from the corner).
TEST(Values, PointIlluminanceIsLinearInLuminanceTo1eMinus6) {
  const std::vector<double> reference = furnaceLuxPerLuminance(1.0);
  for (const double le : kLuminances) {
    const std::vector<double> ratios = furnaceLuxPerLuminance(le);
    for (size_t i = 0; i < ratios.size(); ++i)
      EXPECT_NEAR(ratios[i] / reference[i], 1.0, 1e-6) << "Le " << le << ", value " << i;
  }
}

// A unit box room with one point light, as a glTF document to edit.
Scene litRoom() {
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, addMaterial(scene, 0.5));
  scene.materials[0].name = "plaster";
  scene.lights.push_back(test::pointLight({0.5, 0.5, 0.5}, 100.0));
  return scene;
}

TEST(Values, ReflectanceAboveOneIsClampedWithAWarningNamingTheMaterial) {
  test::GltfBuilder b = test::gltfRoom(litRoom());
  b.doc()["materials"][0]["name"] = "overbright";
  b.doc()["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {1.5, 0.5, 1.0, 1.0};
  const auto path = b.write("stability_overbright");
  const Scene scene = loadGltf(path);
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_DOUBLE_EQ(scene.materials[0].reflectance.r, 0.999);  // the importer's ceiling: something is absorbed
  EXPECT_DOUBLE_EQ(scene.materials[0].reflectance.g, 0.5);
  EXPECT_DOUBLE_EQ(scene.materials[0].reflectance.b, 0.999);  // 1 is clamped too
  bool named = false;
  for (const std::string& w : scene.warnings) {
    std::printf("[ warning  ] %s\n", w.c_str());
    named = named || (w.find("scene.gltf") != std::string::npos && w.find("materials[0]") != std::string::npos &&
                      w.find("overbright") != std::string::npos && w.find("clamped") != std::string::npos);
  }
  EXPECT_TRUE(named) << "no warning names the file, materials[0] and \"overbright\"";
}

// The one-line InputError of loading `path`, checked to name the file and `element`.
void expectRefused(const std::filesystem::path& path, const std::string& element) {
  try {
    loadGltf(path);
    ADD_FAILURE() << "loaded " << path << " although " << element << " is not finite";
  } catch (const InputError& e) {
    const std::string message = e.what();
    std::printf("[ refused  ] %s\n", message.c_str());
    EXPECT_NE(message.find(path.filename().string()), std::string::npos) << "names the file: " << message;
    EXPECT_NE(message.find(element), std::string::npos) << "names " << element << ": " << message;
    EXPECT_NE(message.find("finite"), std::string::npos) << "says what is wrong: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
  }
}

TEST(Values, NonFiniteVertexPositionsAreRefused) {
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    Scene scene = litRoom();
    scene.triangles[3].p[1].y = bad;  // the 4th triangle's 2nd vertex: element 10 of the positions
    expectRefused(test::gltfRoom(scene).write("stability_bad_position"), "accessors[0]: element 10");
  }
}

// JSON has no NaN or infinity: the nearest a glTF file gets is a number that overflows (1e400),
// which tinygltf's JSON parser refuses before the importer sees any element, naming the file
// and the number but not the element (nlohmann's out_of_range.406 carries no position).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

void expectOverflowRefused(const std::filesystem::path& path, const std::string& number) {
  try {
    loadGltf(path);
    ADD_FAILURE() << "loaded " << path << " although it holds " << number;
  } catch (const InputError& e) {
    const std::string message = e.what();
    std::printf("[ refused  ] %s\n", message.c_str());
    EXPECT_NE(message.find(path.filename().string()), std::string::npos) << "names the file: " << message;
    EXPECT_NE(message.find(number), std::string::npos) << "names the number: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
  }
}

TEST(Values, OverflowingMaterialFactorsAreRefused) {
  {
    test::GltfBuilder b = test::gltfRoom(litRoom());
    b.doc()["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {0.25, 0.5, 0.5, 1.0};
    expectOverflowRefused(test::writeGltfText(replaced(b.text(), "[0.25,", "[1e400,"), "inf_base_colour"), "1e400");
  }
  {
    Scene scene = litRoom();
    scene.materials[0].luminance = Rgb(0.25);
    test::GltfBuilder b = test::gltfRoom(scene);
    expectOverflowRefused(
        test::writeGltfText(replaced(b.text(), "\"emissiveStrength\":0.25", "\"emissiveStrength\":1e400"),
                            "inf_emissive_strength"),
        "1e400");
  }
}

// Every number finite, their product not: the importer must see it and name the element.
TEST(Values, EmissionThatOverflowsIsRefused) {
  Scene scene = litRoom();
  scene.materials[0].luminance = Rgb(1.0);
  test::GltfBuilder b = test::gltfRoom(scene);
  b.doc()["materials"][0]["emissiveFactor"] = {1e300, 1.0, 1.0};
  b.doc()["materials"][0]["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = 1e300;
  expectRefused(b.write("stability_emission_overflow"), "materials[0]: emissiveFactor × emissiveStrength");
}

TEST(Values, NonFiniteLightIntensityIsRefused) {
  {
    test::GltfBuilder b = test::gltfRoom(litRoom());
    expectOverflowRefused(
        test::writeGltfText(replaced(b.text(), "\"intensity\":100.0", "\"intensity\":-1e400"), "inf_intensity"),
        "1e400");
  }
  {
    test::GltfBuilder b = test::gltfRoom(litRoom());
    b.doc()["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = 1e200;
    b.doc()["extensions"]["KHR_lights_punctual"]["lights"][0]["color"] = {1e200, 1.0, 1.0};
    expectRefused(b.write("stability_light_overflow"), "KHR_lights_punctual.lights[0]: color × intensity");
  }
}

}  // namespace
}  // namespace rad
