#include "engine/core/phase_clock.h"

#include <sys/resource.h>

namespace rad {
namespace {

double cpuSeconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

}  // namespace

void PhaseClock::start(std::string name) {
  name_ = std::move(name);
  if (on_start_) on_start_(name_);
  wall0_ = std::chrono::steady_clock::now();
  cpu0_ = cpuSeconds();
}

void PhaseClock::stop() {
  phases_.push_back({{"phase", name_},
                     {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count()},
                     {"cpu_s", cpuSeconds() - cpu0_}});
}

}  // namespace rad
