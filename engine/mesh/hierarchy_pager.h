#pragma once
// The shooting solve's bounded working set: at most a byte limit of surfaces'
// hierarchies stay in memory, the others live in the element store and are read back when a
// shot needs them. A shot pins its shooter and receivers first (serially), so the parallel
// transfer only touches resident hierarchies; eviction runs between shots, least recently
// used first, putting a hierarchy's record when it changed since it was last put. An evicted
// hierarchy reads back bit for bit, so a paged solve gives the answer of an unpaged one.
#include "engine/scene/polygon.h"
#include "engine/mesh/solution.h"
#include "storage/element_store.h"

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

namespace rad {

struct PagerCounters {
  uint64_t hits = 0;       // pins of a surface that was resident
  uint64_t misses = 0;     // ... that had to be read from the store
  uint64_t evictions = 0;  // hierarchies dropped from memory
  uint64_t puts = 0;       // ... of which changed since last put, so written to the store
  size_t peak_resident_bytes = 0;  // modelled bytes (hierarchyBytes), measured after each shot
  double hitRate() const { return hits + misses > 0 ? double(hits) / double(hits + misses) : 0.0; }
};

// The modelled bytes of one hierarchy: its records and side arrays, twice over for the
// vectors' spare capacity (SolverMesh::meshBytes sums them).
size_t hierarchyBytes(const SurfaceHierarchy& h);

// Reads surface `s`'s hierarchy from `store` (straight into its arrays: getHierarchy); throws
// std::runtime_error naming the surface when the record is missing, of another basis or its
// child indices leave the array.
SurfaceHierarchy readStoredHierarchy(const storage::ElementStore& store, uint32_t s, BasisKind basis);

// What the outputs keep of a surface whose hierarchy is out of memory.
struct PagedOutSummary {
  Rgb mean_radiosity{0.0};
  size_t leaves = 0;
  size_t bytes = 0;  // hierarchyBytes: what reading it back will take
};

struct OutputCacheCounters {
  uint64_t hits = 0, misses = 0;
  size_t peak_bytes = 0;  // modelled bytes (hierarchyBytes) the cache held at most
};

// The outputs' read-only view of hierarchies put out to the store: the least recently used
// beyond `limit_bytes` are dropped (a reader still holding one keeps it alive), before a read
// as well as after it, so that a hierarchy larger than the limit (a floor) is not read while
// the last one is still kept. Reads of the store are serialised (each fills the hierarchy's
// arrays straight from the store).
class StoredHierarchyCache final : public PagedOutHierarchies {
 public:
  StoredHierarchyCache(const storage::ElementStore& store, std::vector<BasisKind> bases,
                       std::vector<PagedOutSummary> summaries, size_t limit_bytes);
  std::shared_ptr<const SurfaceHierarchy> read(uint32_t surface) const override;
  Rgb meanRadiosity(uint32_t surface) const override { return summaries_[surface].mean_radiosity; }
  size_t leafCount(uint32_t surface) const override { return summaries_[surface].leaves; }
  OutputCacheCounters counters() const;

 private:
  struct Entry {
    std::shared_ptr<const SurfaceHierarchy> hierarchy;
    size_t bytes = 0;
    uint64_t last_use = 0;
  };
  const storage::ElementStore& store_;
  const std::vector<BasisKind> bases_;
  const std::vector<PagedOutSummary> summaries_;
  const size_t limit_;
  mutable std::mutex store_mutex_;  // the store is read by one thread at a time
  mutable std::mutex mutex_;        // guards the members below
  mutable std::unordered_map<uint32_t, Entry> entries_;
  mutable std::set<std::pair<uint64_t, uint32_t>> by_use_;
  mutable uint64_t clock_ = 0;
  mutable size_t bytes_ = 0;
  mutable OutputCacheCounters counters_;
  // Drops the least recently used while more than `bytes` are kept (mutex_ held).
  void dropDownTo(size_t bytes) const;
};

class HierarchyPager {
 public:
  // `dirty` is the solver's per-surface flag: set when a hierarchy changed since it was put.
  // `limit_bytes` 0: everything stays resident and nothing is counted.
  HierarchyPager(Solution& solution, const std::vector<Polygon>& polygons, storage::ElementStore& store,
                 std::vector<char>& dirty, size_t limit_bytes);

  bool enabled() const { return limit_ > 0; }
  size_t limit() const { return limit_; }
  // Pages from now on with `limit_bytes` (before the solve: a memory budget's mesh share).
  void setLimit(size_t limit_bytes);
  bool resident(uint32_t s) const { return state_[s].resident; }
  // Makes surface `s` resident and keeps it so until release(); counts a hit or a miss.
  void pin(uint32_t s);
  // Unpins every pinned surface, then evicts down to the limit.
  void release();
  // The same, but `keep` stays pinned (a shot's shooter, between blocks of its receivers).
  void releaseAllBut(uint32_t keep);
  // The modelled bytes in memory when the last release() had measured what it unpinned, before
  // it evicted down to the limit: what that block grew the working set to.
  size_t residentAtLastRelease() const { return resident_at_last_release_; }
  // Where the block of `surfaces` from `begin` ends so that, pinned beside what is pinned now,
  // it fits the limit by their last measured sizes: at least one surface; all when not paging.
  size_t blockEnd(const std::vector<uint32_t>& surfaces, size_t begin) const;
  // The same over the surfaces numbered begin, begin + 1, ..., and at most up to `cap`.
  size_t blockEndOfRange(uint32_t begin, uint32_t cap) const;
  // Every hierarchy back in memory and pinned (what the outputs, the gathering solver and the
  // spectral channel groups read) until the next release().
  void makeAllResident();
  // Every hierarchy read from the store once (a resumed or channel-group solve), evicting over
  // the limit as it goes, so each surface's counts are known.
  void reloadFromStore();
  // After the solver replaced every hierarchy in memory (a direct pass started again coarser).
  void adoptAll();
  // Puts every hierarchy out of memory (the changed ones into the store first) and returns
  // the outputs' view of them, which keeps at most `cache_bytes` in memory.
  std::shared_ptr<StoredHierarchyCache> pageOutForReading(size_t cache_bytes);

  // The unshot flux (lm, luminance) of surface `s`: computed when resident, else as it was
  // when evicted (an evicted hierarchy cannot change).
  double unshotLumens(uint32_t s) const;
  size_t elementCount(uint32_t s) const;
  size_t modelledBytes(uint32_t s) const;
  const PagerCounters& counters() const { return counters_; }

 private:
  size_t resident_at_last_release_ = 0;
  struct State {
    bool resident = true;
    bool pinned = false;
    uint64_t last_use = 0;
    size_t bytes = 0;     // modelled bytes when last measured (release or eviction)
    size_t elements = 0;  // when evicted
    double unshot_lm = 0.0;  // when evicted
    PagedOutSummary summary;  // when evicted
  };
  // pin(), counted in the hit rate or not (the outputs' and a resume's reads are not the solve's).
  void pinAs(uint32_t s, bool counted);
  // blockEnd over positions [begin, cap) whose surfaces `surfaceAt` names.
  template <class SurfaceAt>
  size_t blockEndOf(SurfaceAt surfaceAt, size_t begin, size_t cap) const;
  void evict(uint32_t s);
  // Evicts the least recently used unpinned hierarchies until at most `bytes` are resident.
  void evictDownTo(size_t bytes);
  void evictOverLimit();

  Solution& solution_;
  const std::vector<Polygon>& polygons_;
  storage::ElementStore& store_;
  std::vector<char>& dirty_;
  size_t limit_ = 0;
  std::vector<State> state_;
  std::vector<uint32_t> pinned_;
  std::set<std::pair<uint64_t, uint32_t>> unpinned_;  // resident and evictable, by last use
  uint64_t clock_ = 0;
  size_t resident_bytes_ = 0;
  PagerCounters counters_;
};

}  // namespace rad
