#include "engine/solver/surface_tallies.h"

#include <stdexcept>
#include <string>

namespace rad {

void SurfaceTallies::start(size_t n) {
  counts_.unshot_lm.resize(n);
  counts_.elements.resize(n);
  counts_.element_total = 0;
  for (uint32_t s = 0; s < n; ++s) {
    counts_.unshot_lm[s] = pager_.unshotLumens(s);
    counts_.elements[s] = pager_.elementCount(s);
    counts_.element_total += counts_.elements[s];
  }
  changed_.assign(n, 0);
  live_ = true;
}

const SurfaceTallies::Counts& SurfaceTallies::current() const {
  for (uint32_t s = 0; s < changed_.size(); ++s) {
    if (!changed_[s]) continue;
    changed_[s] = 0;
    counts_.unshot_lm[s] = pager_.unshotLumens(s);
    counts_.element_total -= counts_.elements[s];
    counts_.elements[s] = pager_.elementCount(s);
    counts_.element_total += counts_.elements[s];
  }
  return counts_;
}

void SurfaceTallies::stop(bool check) {
  if (!live_) return;
  if (check) {
    const Counts& t = current();
    for (uint32_t s = 0; s < t.unshot_lm.size(); ++s)
      if (t.unshot_lm[s] != pager_.unshotLumens(s) || t.elements[s] != pager_.elementCount(s))
        throw std::logic_error("solver: surface " + std::to_string(s) +
                               " changed during the shots without being marked changed");
  }
  live_ = false;
}

}  // namespace rad
