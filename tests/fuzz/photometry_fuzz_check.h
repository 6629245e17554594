#pragma once
// The body of the IES and EULUMDAT fuzz targets: any input must give a distribution or an
// InputError, and a distribution must answer finite, non-negative intensities and integral and
// carry its header as UTF-8.
#include "engine/core/types.h"
#include "engine/photometry/distribution.h"
#include "engine/photometry/header_text.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string_view>

namespace rad::fuzz {

template <class Parse>
int checkPhotometry(const uint8_t* data, size_t size, Parse parse, const std::filesystem::path& name) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const photometry::PhotometricDistribution d = parse(text, name);
    // Header text reaches JSON outputs, which take UTF-8 only.
    for (const auto& [key, value] : d.data().header)
      if (!photometry::isValidUtf8(key) || !photometry::isValidUtf8(value)) std::abort();
    if (d.data().tilt && !photometry::isValidUtf8(d.data().tilt->source)) std::abort();
    const double lumens = d.integratedLumens();
    if (!std::isfinite(lumens) || lumens < 0.0) std::abort();
    for (const Vec3 dir : {Vec3(0, 0, -1), Vec3(0.6, 0, -0.8), Vec3(0, 1, 0), Vec3(0, 0, 1)}) {
      const double i = d.intensity(dir);
      if (!std::isfinite(i) || i < 0.0) std::abort();
    }
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace rad::fuzz
