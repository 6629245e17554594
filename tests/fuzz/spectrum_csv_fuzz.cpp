// libFuzzer target: the spectrum CSV reader. Any input must give a table or an InputError.
#include "engine/core/types.h"
#include "engine/spectral/spectrum_csv.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    rad::spectral::parseSpectrumCsv(text, "fuzz.csv");
  } catch (const rad::InputError&) {
  }
  return 0;
}
