#pragma once
// Event counters that threads add to without sharing a cache line (an atomic every thread wrote
// on each shadow ray cost the classroom bake 8% of its solve), read as their sums.
#include <tbb/cache_aligned_allocator.h>
#include <tbb/enumerable_thread_specific.h>

#include <array>
#include <cstddef>
#include <cstdint>

namespace rad {

template <size_t N>
class ThreadCounters {
 public:
  void add(size_t counter, uint64_t n = 1) const { counts_.local()[counter] += n; }
  uint64_t total(size_t counter) const {
    uint64_t sum = 0;
    for (const Counts& c : counts_) sum += c[counter];
    return sum;
  }

 private:
  using Counts = std::array<uint64_t, N>;
  mutable tbb::enumerable_thread_specific<Counts, tbb::cache_aligned_allocator<Counts>, tbb::ets_key_per_instance>
      counts_;
};

}  // namespace rad
