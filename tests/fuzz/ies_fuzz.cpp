// libFuzzer target: the IES LM-63 parser and the distribution built from it (a TILT=<file> names
// a folder that does not exist, so it is refused like any missing file).
#include "engine/photometry/ies.h"
#include "tests/fuzz/photometry_fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rad::fuzz::checkPhotometry(data, size, rad::photometry::parseIes, "/nonexistent-fuzz-folder/fuzz.ies");
}
