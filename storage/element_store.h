#pragma once
// The ElementStore: records of bytes keyed by (kind, id). It knows element ids, sizes and
// bytes, never wavelets; the solver is written against this interface so the in-memory
// store of the tests and the out-of-core store at scale share one code path above it.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace rad::storage {

enum class RecordKind : uint8_t {
  hierarchy = 1,  // one surface's element hierarchy
  links = 2,      // one surface's top-level link list
  meta = 3,       // solver state (shot counters, convergence series)
};

struct RecordKey {
  RecordKind kind;
  uint64_t id;
  friend bool operator==(const RecordKey&, const RecordKey&) = default;
};

class ElementStore {
 public:
  virtual ~ElementStore() = default;
  virtual void put(RecordKey key, std::span<const std::byte> bytes) = 0;
  virtual std::optional<std::vector<std::byte>> get(RecordKey key) const = 0;
  virtual bool contains(RecordKey key) const = 0;
  // Every key, sorted by (kind, id).
  virtual std::vector<RecordKey> keys() const = 0;
  virtual size_t recordCount() const = 0;
  virtual size_t byteCount() const = 0;
  // Makes everything put so far durable and consistent; a no-op in memory.
  virtual void checkpoint() = 0;
};

}  // namespace rad::storage
