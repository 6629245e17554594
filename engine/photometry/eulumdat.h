#pragma once
// EULUMDAT (.ldt) photometric files, every symmetry indicator Isym 0–4.
#include "engine/photometry/distribution.h"

#include <filesystem>
#include <string_view>

namespace rad::photometry {

// Parses the text of an .ldt file. Intensities (cd per 1000 lm) become cd with the total flux
// of all lamp sets (for absolute photometry, a negative lamp count, that field is the
// luminaire's flux) times the conversion factor CFLI. Any bytes are safe: bad input throws
// InputError "<file>:<line>: <field>: <what>"; `file` only names the file.
PhotometricDistribution parseEulumdat(std::string_view text, const std::filesystem::path& file);

}  // namespace rad::photometry
