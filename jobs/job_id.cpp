#include "jobs/job_id.h"

#include <algorithm>
#include <cstdint>
#include <random>

namespace rad::jobs {

std::string newJobId() {
  std::random_device device;
  constexpr char kHex[] = "0123456789abcdef";
  std::string id;
  for (int i = 0; i < 4; ++i) {
    uint32_t word = device();
    for (int j = 0; j < 8; ++j, word >>= 4) id += kHex[word & 15u];
  }
  return id;
}

bool isJobId(std::string_view id) {
  return id.size() == 32 &&
         std::all_of(id.begin(), id.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

}  // namespace rad::jobs
