// libFuzzer target: the IES LM-63 parser and the distribution built from it. Any input must
// give a distribution or an InputError; a distribution must answer finite, non-negative
// intensities and a finite integral.
#include "engine/core/types.h"
#include "engine/photometry/ies.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto d = rad::photometry::parseIes(text, "/nonexistent-fuzz-folder/fuzz.ies");
    const double lumens = d.integratedLumens();
    if (!std::isfinite(lumens) || lumens < 0.0) std::abort();
    for (const rad::Vec3 dir : {rad::Vec3(0, 0, -1), rad::Vec3(0.6, 0, -0.8), rad::Vec3(0, 1, 0), rad::Vec3(0, 0, 1)}) {
      const double i = d.intensity(dir);
      if (!std::isfinite(i) || i < 0.0) std::abort();
    }
  } catch (const rad::InputError&) {
  }
  return 0;
}
