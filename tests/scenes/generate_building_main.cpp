// generate_building --seed N --target-triangles T --out FILE.glb [--ies FILE.ies] [--points FILE.csv]
// Exit 0 on success, 2 on bad usage, 1 on failure; one line on stderr says what is wrong.
#include "tests/scenes/building_generator.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>

namespace {

constexpr const char* kUsage =
    "usage: generate_building --seed N --target-triangles T --out FILE.glb [--ies FILE.ies] "
    "[--points FILE.csv]\n"
    "  Writes a deterministic office building (same seed and options: same bytes) as one glb with\n"
    "  the IES profile embedded (EXT_lights_ies); --points writes the work-plane centre of each\n"
    "  lit room to FILE.csv and of each sealed room to FILE_sealed.csv.\n";

struct Args {
  rad::scenes::BuildingSpec spec;
  std::filesystem::path out, points;
};

struct UsageError {
  std::string what;
};

uint64_t wholeNumber(std::string_view flag, const std::string& text) {
  size_t used = 0;
  unsigned long long value = 0;
  try {
    value = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || text[0] == '-')
    throw UsageError{std::string(flag) + ": expected a whole number, got '" + text + "'"};
  return value;
}

Args parse(int argc, char** argv) {
  Args a;
  bool seed = false, target = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::cout << kUsage;
      std::exit(0);
    }
    if (i + 1 >= argc) throw UsageError{std::string(flag) + ": needs a value"};
    const std::string value = argv[++i];
    if (flag == "--seed") a.spec.seed = wholeNumber(flag, value), seed = true;
    else if (flag == "--target-triangles") a.spec.target_triangles = wholeNumber(flag, value), target = true;
    else if (flag == "--out") a.out = value;
    else if (flag == "--ies") a.spec.ies = value;
    else if (flag == "--points") a.points = value;
    else throw UsageError{std::string(flag) + ": unknown option"};
  }
  if (!seed || !target || a.out.empty()) throw UsageError{"--seed, --target-triangles and --out are required"};
  if (a.spec.target_triangles < 500) throw UsageError{"--target-triangles: at least 500"};
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  try {
    args = parse(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "generate_building: " << e.what << "\n" << kUsage;
    return 2;
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    const rad::scenes::Building b = rad::scenes::planBuilding(args.spec);
    rad::scenes::writeBuildingGlb(b, args.out);
    if (!args.points.empty()) rad::scenes::writeCalculationPoints(b, args.points);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %zu triangles, %d floors × %d × %d rooms (%zu sealed), %zu luminaires, %zu doors, "
                "%zu windows, %zu workstations, %ju bytes, %.2f s\n",
                args.out.string().c_str(), b.triangles, b.floors, b.rooms_x, b.rooms_z, b.sealed_rooms,
                b.luminaires, b.doors, b.windows, b.workstations,
                static_cast<uintmax_t>(std::filesystem::file_size(args.out)), seconds);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "generate_building: " << e.what() << "\n";
    return 1;
  }
}
