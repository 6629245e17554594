#pragma once
// The process-wide settings a bake asks for, held by one scoped object that puts them back when
// it goes: under a memory budget, glibc's allocator returning freed blocks to the system; with
// options.threads above 0, TBB's worker limit.
//
// They belong to the whole process, so the program's entry holds one around the bake it runs
// (service/cli.cpp: bake and resume). bake() itself takes the thread limit alone when its caller
// holds none: callers in-process (the tests, which compare one thread against two, and the
// benchmarks) set options.threads and rely on bake() honouring it. The allocator's thresholds are
// the entry's only: they outlive any one bake's scope in effect, and no in-process caller bakes
// under a budget.
#include "engine/options.h"

#include <tbb/global_control.h>

#include <optional>

namespace rad {

class ProcessSettings {
 public:
  enum class Scope {
    process,      // the allocator's thresholds and the thread limit: the program's entry
    threads_only  // the thread limit: what bake() takes when no caller holds any
  };
  explicit ProcessSettings(const BakeOptions& options, Scope scope = Scope::process);
  ~ProcessSettings();
  ProcessSettings(const ProcessSettings&) = delete;
  ProcessSettings& operator=(const ProcessSettings&) = delete;

  // Whether a ProcessSettings of either scope is alive in this process.
  static bool held();

 private:
  bool allocator_set_ = false;
  std::optional<tbb::global_control> threads_;
};

}  // namespace rad
