// libFuzzer target: the job spec parser. Any input must give a spec or an InputError; every
// other exception, a crash or a sanitizer report is a bug.
#include "engine/core/types.h"
#include "jobs/job_spec.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    rad::jobs::parseJobSpec(text, "fuzz/spec.json", {}, rad::jobs::SpecPaths::confined);
  } catch (const rad::InputError&) {
  }
  return 0;
}
