// libFuzzer target: the EULUMDAT parser and the distribution built from it.
#include "engine/photometry/eulumdat.h"
#include "tests/fuzz/photometry_fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rad::fuzz::checkPhotometry(data, size, rad::photometry::parseEulumdat, "/nonexistent-fuzz-folder/fuzz.ldt");
}
