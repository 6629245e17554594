#pragma once
// Points files (input of `illuminance` and `bake --points`) and the illuminance CSV written
// back: x,y,z,nx,ny,nz in, x,y,z,nx,ny,nz,lux out.
#include "engine/core/types.h"

#include <filesystem>
#include <ostream>
#include <vector>

namespace rad {

// A point where illuminance is asked for: world position and the normal of the receiving side.
struct IlluminancePoint {
  Vec3 position{0.0};
  Vec3 normal{0.0, 1.0, 0.0};
};

// Reads a points CSV with the header x,y,z,nx,ny,nz. Throws InputError naming the file,
// the line and the problem.
std::vector<IlluminancePoint> readPointsCsv(const std::filesystem::path& path);
// Writes x,y,z,nx,ny,nz,lux rows.
void writeIlluminanceCsv(std::ostream& out, const std::vector<IlluminancePoint>& points,
                         const std::vector<double>& lux);

}  // namespace rad
