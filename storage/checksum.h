#pragma once
// FNV-1a, 64 bit: detects truncation and accidental change of stored bytes, not tampering.
#include <cstddef>
#include <cstdint>

namespace rad::storage {

struct Checksum {
  uint64_t value = 1469598103934665603ull;
  void add(const void* data, size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) value = (value ^ bytes[i]) * 1099511628211ull;
  }
};

inline uint64_t checksumOf(const void* data, size_t size) {
  Checksum sum;
  sum.add(data, size);
  return sum.value;
}

}  // namespace rad::storage
