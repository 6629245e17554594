#pragma once
// The ElementStore: records of bytes keyed by (kind, id). It knows element ids, sizes and
// bytes, never wavelets; the solver is written against this interface so the in-memory
// store of the tests and the out-of-core store at scale share one code path above it.
#include <cstddef>
#include <cstdint>
#include <functional>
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

// A record as consecutive pieces (a header and the arrays it describes), so that a caller
// need not join them into one buffer before a put.
using RecordPieces = std::span<const std::span<const std::byte>>;
// Where a record read by getInto goes: given the record's size and its first bytes (at least
// the `head_bytes` asked for, when the record has them), the buffers, in order, that take the
// whole record; their sizes must add up to the record's. Throws to refuse the record.
using RecordLayout = std::function<std::vector<std::span<std::byte>>(size_t size, std::span<const std::byte> head)>;

class ElementStore {
 public:
  virtual ~ElementStore() = default;
  virtual void put(RecordKey key, std::span<const std::byte> bytes) = 0;
  virtual std::optional<std::vector<std::byte>> get(RecordKey key) const = 0;
  // put() of the pieces joined; a store may write them without joining them (SqliteStore).
  virtual void putPieces(RecordKey key, RecordPieces pieces);
  // get() into the caller's buffers: false when there is no such record. A store may fill them
  // without holding the record whole (SqliteStore), so that a large record is never in memory
  // twice over.
  virtual bool getInto(RecordKey key, size_t head_bytes, const RecordLayout& layout) const;
  virtual bool contains(RecordKey key) const = 0;
  // Every key, sorted by (kind, id).
  virtual std::vector<RecordKey> keys() const = 0;
  virtual size_t recordCount() const = 0;
  virtual size_t byteCount() const = 0;
  // Makes everything put so far durable and consistent; a no-op in memory.
  virtual void checkpoint() = 0;
};

// Fills a layout's buffers one after another with a record's bytes as they come (whole, or
// a part at a time).
class LayoutFiller {
 public:
  explicit LayoutFiller(std::vector<std::span<std::byte>> buffers);
  size_t size() const { return size_; }  // the buffers' total
  // Throws std::runtime_error when the bytes go past the buffers' end.
  void append(std::span<const std::byte> bytes);

 private:
  std::vector<std::span<std::byte>> buffers_;
  size_t size_ = 0, buffer_ = 0, filled_ = 0;
};

// Copies a whole record into the buffers `layout` gives for it (what getInto does by default).
void copyIntoLayout(std::span<const std::byte> bytes, const RecordLayout& layout, size_t head_bytes);

}  // namespace rad::storage
