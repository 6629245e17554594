#pragma once
// Options that each make sense alone but not together, refused before anything is solved.
#include "engine/options.h"

#include <string>

namespace rad {

// Throws InputError naming `scene_name` when the options ask for what the bake cannot do:
// spectral channels with the gathering solver or with the sky, or a mesh cache without the SQLite
// store or beside the points series. `spectral_solve`: the spectral plan chose channels beyond RGB.
void checkOptionCombinations(const BakeOptions& options, bool spectral_solve, bool has_sky,
                             const std::string& scene_name);

}  // namespace rad
