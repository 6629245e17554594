#pragma once
// IES LM-63 photometric files: the 1986 format (no identifier line), 1991 (IESNA91),
// 1995 (IESNA:LM-63-1995, also the IESNA95 some tools write), 2002 and 2019.
#include "engine/photometry/distribution.h"

#include <filesystem>
#include <string_view>

namespace rad::photometry {

// Parses the text of an .ies file. `file` names it in messages and locates a TILT=<file>,
// which is read only from the IES file's own folder (no absolute path, no `..`, no symlink
// out). Any bytes are safe: bad input throws InputError "<file>:<line>: <field>: <what>".
PhotometricDistribution parseIes(std::string_view text, const std::filesystem::path& file);

}  // namespace rad::photometry
