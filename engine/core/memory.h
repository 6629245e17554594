#pragma once
#include <cstddef>

namespace rad {
// Resident set size now and at its peak, in bytes (Linux /proc and getrusage).
size_t currentRssBytes();
size_t peakRssBytes();
}  // namespace rad
