#include "engine/core/process_settings.h"

#include <malloc.h>

#include <atomic>

namespace rad {
namespace {

std::atomic<int> g_live{0};

// Under a budget the allocator gives freed blocks back: by default it raises its mmap threshold to
// the largest block freed so far (up to 32 MiB), after which the paged solve's hierarchies (megabytes
// each, read and dropped shot after shot) come from the heap, which keeps their freed pages.
void returnFreedBlocksToTheSystem() {
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024);
}

// mallopt has no getter, so the thresholds go back to glibc's documented defaults (mallopt(3):
// 128 KiB each). The dynamic mmap threshold, which setting either one turned off, stays off.
void restoreAllocatorDefaults() {
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  mallopt(M_TRIM_THRESHOLD, 128 * 1024);
}

}  // namespace

ProcessSettings::ProcessSettings(const BakeOptions& options, Scope scope) {
  ++g_live;
  const size_t budget_bytes = static_cast<size_t>(options.memory_budget_mib * double(size_t{1} << 20));
  if (scope == Scope::process && budget_bytes > 0) {
    returnFreedBlocksToTheSystem();
    allocator_set_ = true;
  }
  if (options.threads > 0)
    threads_.emplace(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(options.threads));
}

ProcessSettings::~ProcessSettings() {
  if (allocator_set_) restoreAllocatorDefaults();
  --g_live;
}

bool ProcessSettings::held() { return g_live.load() > 0; }

}  // namespace rad
