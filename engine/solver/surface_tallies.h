#pragma once
// Every surface's unshot flux and element count, kept while a shooting loop runs and recounted
// only for the surfaces marked changed since: choosing a shooter then reads one array rather
// than every hierarchy's root, scattered in memory.
#include "engine/mesh/hierarchy_pager.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rad {

class SurfaceTallies {
 public:
  explicit SurfaceTallies(const HierarchyPager& pager) : pager_(pager) {}

  // Counts every surface afresh and keeps the counts from now on.
  void start(size_t surfaces);
  bool live() const { return live_; }
  void markChanged(uint32_t surface) { changed_[surface] = 1; }
  void resize(size_t surfaces) { changed_.assign(surfaces, 0); }
  // With every changed surface counted again.
  const std::vector<double>& unshotLumens() const { return current().unshot_lm; }
  size_t elementTotal() const { return current().element_total; }
  // Checks every tally against the hierarchies (a change not marked would have let the loop
  // choose from stale fluxes) when `check`, and stops keeping them.
  void stop(bool check);

 private:
  struct Counts {
    std::vector<double> unshot_lm;
    std::vector<size_t> elements;
    size_t element_total = 0;
  };
  // A cache of the hierarchies: refreshed on read.
  const Counts& current() const;

  const HierarchyPager& pager_;
  bool live_ = false;
  mutable Counts counts_;
  mutable std::vector<char> changed_;  // per surface: marked since it was counted
};

}  // namespace rad
