#include "engine/mesh/hierarchy_pager.h"

#include "engine/mesh/hierarchy.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rad {

size_t hierarchyBytes(const SurfaceHierarchy& h) {
  const size_t n = static_cast<size_t>(basisSize(h.basis));
  return 2 * h.elements.size() * (sizeof(Element) + (n - 1) * kFieldCount * sizeof(Rgb) + (n > 1 ? n * sizeof(double) : 0));
}

SurfaceHierarchy readStoredHierarchy(const storage::ElementStore& store, uint32_t s, BasisKind basis) {
  const std::string what = "element store: surface " + std::to_string(s);
  std::optional<SurfaceHierarchy> h = getHierarchy(store, {storage::RecordKind::hierarchy, s}, basis, what);
  if (!h) throw std::runtime_error(what + " has no valid hierarchy");
  const auto count = static_cast<int32_t>(h->elements.size());
  for (const Element& e : h->elements)
    if (e.first_child >= count || e.first_child + e.child_count > count)
      throw std::runtime_error(what + " has a broken hierarchy");
  return std::move(*h);
}

HierarchyPager::HierarchyPager(Solution& solution, const std::vector<Polygon>& polygons, storage::ElementStore& store,
                               std::vector<char>& dirty, size_t limit_bytes)
    : solution_(solution), polygons_(polygons), store_(store), dirty_(dirty), limit_(limit_bytes) {
  adoptAll();
}

void HierarchyPager::adoptAll() {
  state_.assign(solution_.hierarchies.size(), State{});
  pinned_.clear();
  unpinned_.clear();
  resident_bytes_ = 0;
  if (!enabled()) return;
  for (uint32_t s = 0; s < state_.size(); ++s) {
    state_[s].bytes = hierarchyBytes(solution_.hierarchies[s]);
    resident_bytes_ += state_[s].bytes;
    unpinned_.insert({0, s});
  }
  counters_.peak_resident_bytes = std::max(counters_.peak_resident_bytes, resident_bytes_);
}

void HierarchyPager::setLimit(size_t limit_bytes) {
  const bool was_enabled = enabled();
  limit_ = limit_bytes;
  if (!was_enabled) adoptAll();
  evictOverLimit();
}

void HierarchyPager::pin(uint32_t s) { pinAs(s, true); }

void HierarchyPager::pinAs(uint32_t s, bool counted) {
  if (!enabled()) return;
  State& st = state_[s];
  if (st.pinned) return;
  if (st.resident) {
    counters_.hits += counted ? 1 : 0;
    unpinned_.erase({st.last_use, s});
  } else {
    counters_.misses += counted ? 1 : 0;
    // Room first: what the next release would evict for this surface goes before it is read.
    evictDownTo(limit_ > st.bytes ? limit_ - st.bytes : 0);
    solution_.hierarchies[s] = readStoredHierarchy(store_, s, solution_.surfaces[s].basis);
    st.resident = true;
    st.bytes = hierarchyBytes(solution_.hierarchies[s]);
    resident_bytes_ += st.bytes;
  }
  st.pinned = true;
  pinned_.push_back(s);
}

void HierarchyPager::release() { releaseAllBut(static_cast<uint32_t>(state_.size())); }

void HierarchyPager::releaseAllBut(uint32_t keep) {
  if (!enabled()) return;
  const bool keeping = keep < state_.size() && state_[keep].pinned;
  for (const uint32_t s : pinned_) {
    if (s == keep) continue;
    State& st = state_[s];
    // A shot refines its receivers: their size is measured again.
    resident_bytes_ -= st.bytes;
    st.bytes = hierarchyBytes(solution_.hierarchies[s]);
    resident_bytes_ += st.bytes;
    st.pinned = false;
    st.last_use = ++clock_;
    unpinned_.insert({st.last_use, s});
  }
  pinned_.clear();
  if (keeping) pinned_.push_back(keep);
  resident_at_last_release_ = resident_bytes_;
  counters_.peak_resident_bytes = std::max(counters_.peak_resident_bytes, resident_bytes_);
  evictOverLimit();
}

template <class SurfaceAt>
size_t HierarchyPager::blockEndOf(SurfaceAt surfaceAt, size_t begin, size_t cap) const {
  if (!enabled()) return cap;
  size_t bytes = 0;
  for (const uint32_t s : pinned_) bytes += state_[s].bytes;
  size_t end = begin;
  for (; end < cap; ++end) {
    const State& st = state_[surfaceAt(end)];
    const size_t more = st.pinned ? 0 : st.bytes;
    if (end > begin && bytes + more > limit_) break;
    bytes += more;
  }
  return end;
}

size_t HierarchyPager::blockEnd(const std::vector<uint32_t>& surfaces, size_t begin) const {
  return blockEndOf([&](size_t i) { return surfaces[i]; }, begin, surfaces.size());
}

size_t HierarchyPager::blockEndOfRange(uint32_t begin, uint32_t cap) const {
  return blockEndOf([](size_t i) { return static_cast<uint32_t>(i); }, begin, cap);
}

void HierarchyPager::makeAllResident() {
  if (!enabled()) return;
  // Pinned until the next release(), which measures them again.
  for (uint32_t s = 0; s < state_.size(); ++s) pinAs(s, false);
}

void HierarchyPager::reloadFromStore() {
  pinned_.clear();
  unpinned_.clear();
  resident_bytes_ = 0;
  for (uint32_t s = 0; s < state_.size(); ++s) {
    state_[s] = State{};
    state_[s].resident = false;
    solution_.hierarchies[s] = SurfaceHierarchy{};
    dirty_[s] = 0;  // the store's record is the hierarchy
  }
  for (uint32_t s = 0; s < state_.size(); ++s) {
    pinAs(s, false);
    release();  // one at a time: a hierarchy may be large
  }
}

void HierarchyPager::evictOverLimit() { evictDownTo(limit_); }

void HierarchyPager::evictDownTo(size_t bytes) {
  while (resident_bytes_ > bytes && !unpinned_.empty()) {
    const uint32_t s = unpinned_.begin()->second;
    unpinned_.erase(unpinned_.begin());
    evict(s);
  }
}

void HierarchyPager::evict(uint32_t s) {
  State& st = state_[s];
  SurfaceHierarchy& h = solution_.hierarchies[s];
  if (dirty_[s]) {
    putHierarchy(store_, {storage::RecordKind::hierarchy, s}, h);
    dirty_[s] = 0;
    ++counters_.puts;
  }
  st.elements = h.elements.size();
  st.unshot_lm = luminance(unshotFlux(h, polygons_[solution_.surfaces[s].polygon].frame));
  st.summary = {h.elements.empty() ? Rgb(0.0) : h.elements[0].radiosity, h.leafCount(), hierarchyBytes(h)};
  const BasisKind basis = h.basis;
  h = SurfaceHierarchy{};  // gives the memory back, where clear() would keep the capacity
  h.basis = basis;
  st.resident = false;
  resident_bytes_ -= st.bytes;
  ++counters_.evictions;
}

std::shared_ptr<StoredHierarchyCache> HierarchyPager::pageOutForReading(size_t cache_bytes) {
  release();
  for (uint32_t s = 0; s < state_.size(); ++s)
    if (state_[s].resident) {
      unpinned_.erase({state_[s].last_use, s});
      evict(s);
    }
  std::vector<BasisKind> bases;
  std::vector<PagedOutSummary> summaries;
  for (uint32_t s = 0; s < state_.size(); ++s) {
    bases.push_back(solution_.surfaces[s].basis);
    summaries.push_back(state_[s].summary);
  }
  return std::make_shared<StoredHierarchyCache>(store_, std::move(bases), std::move(summaries), cache_bytes);
}

StoredHierarchyCache::StoredHierarchyCache(const storage::ElementStore& store, std::vector<BasisKind> bases,
                                           std::vector<PagedOutSummary> summaries, size_t limit_bytes)
    : store_(store), bases_(std::move(bases)), summaries_(std::move(summaries)), limit_(limit_bytes) {}

std::shared_ptr<const SurfaceHierarchy> StoredHierarchyCache::read(uint32_t s) const {
  {
    const std::lock_guard lock(mutex_);
    if (const auto it = entries_.find(s); it != entries_.end()) {
      ++counters_.hits;
      by_use_.erase({it->second.last_use, s});
      it->second.last_use = ++clock_;
      by_use_.insert({it->second.last_use, s});
      return it->second.hierarchy;
    }
    ++counters_.misses;
    const size_t needed = summaries_[s].bytes;
    dropDownTo(limit_ > needed ? limit_ - needed : 0);
  }
  std::shared_ptr<const SurfaceHierarchy> h;
  {
    const std::lock_guard lock(store_mutex_);
    h = std::make_shared<const SurfaceHierarchy>(readStoredHierarchy(store_, s, bases_.at(s)));
  }
  const std::lock_guard lock(mutex_);
  // Another reader may have read it meanwhile: one copy is kept.
  const auto [it, inserted] = entries_.try_emplace(s, Entry{h, hierarchyBytes(*h), 0});
  if (!inserted) by_use_.erase({it->second.last_use, s});
  else bytes_ += it->second.bytes;
  counters_.peak_bytes = std::max(counters_.peak_bytes, bytes_);
  // The one just read stays, over the limit if need be: its reader asks for it next.
  dropDownTo(limit_);
  it->second.last_use = ++clock_;
  by_use_.insert({it->second.last_use, s});
  return it->second.hierarchy;
}

void StoredHierarchyCache::dropDownTo(size_t bytes) const {
  while (bytes_ > bytes && !by_use_.empty()) {
    const uint32_t oldest = by_use_.begin()->second;
    by_use_.erase(by_use_.begin());
    bytes_ -= entries_.at(oldest).bytes;
    entries_.erase(oldest);
  }
}

OutputCacheCounters StoredHierarchyCache::counters() const {
  const std::lock_guard lock(mutex_);
  return counters_;
}

double HierarchyPager::unshotLumens(uint32_t s) const {
  if (enabled() && !state_[s].resident) return state_[s].unshot_lm;
  return luminance(unshotFlux(solution_.hierarchies[s], polygons_[solution_.surfaces[s].polygon].frame));
}

size_t HierarchyPager::elementCount(uint32_t s) const {
  return enabled() && !state_[s].resident ? state_[s].elements : solution_.hierarchies[s].elements.size();
}

size_t HierarchyPager::modelledBytes(uint32_t s) const {
  return enabled() && !state_[s].resident ? state_[s].bytes : hierarchyBytes(solution_.hierarchies[s]);
}

}  // namespace rad
