#pragma once
// The out-of-core element store: every record in one SQLite database (WAL journal,
// memory-mapped reads) and a bounded write-back cache in front of it. put() lands in the
// cache; a record leaves the cache (least recently used first) when the cache passes its
// budget, written into the open transaction when it changed. checkpoint() writes what is
// left and commits: the file then holds exactly the state of that moment, and a process
// killed at any later point reopens to it (SQLite's atomic commit), never to a mixture.
//
// The file says what it is: PRAGMA application_id 'RADS' and user_version = the format
// version; a foreign file, a newer format or a record whose checksum does not match is
// refused with a message naming the file (and the record).
#include "storage/element_store.h"
#include "storage/sqlite.h"

#include <filesystem>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

namespace rad::storage {

// 2: a record is kept in parts of at most kRecordPartBytes (version 1 kept it whole, and SQLite
// built each row whole in memory: a paged solve's largest hierarchies were there twice more).
constexpr int kStoreFormatVersion = 2;
constexpr size_t kRecordPartBytes = size_t{256} << 10;

struct SqliteStoreOptions {
  size_t cache_bytes = size_t{256} << 20;  // record bytes kept in memory
  size_t mmap_bytes = size_t{1} << 30;     // SQLite's memory-mapped read window
};

struct StoreCounters {
  uint64_t hits = 0;        // get/contains answered from the cache
  uint64_t misses = 0;      // ... that had to read the database
  uint64_t reads = 0;       // records read from the database
  uint64_t writes = 0;      // records written to the database
  uint64_t evictions = 0;   // records dropped from the cache
  uint64_t checkpoints = 0;
  uint64_t bytes_read = 0;
  uint64_t bytes_written = 0;
  double hitRate() const { return hits + misses > 0 ? static_cast<double>(hits) / static_cast<double>(hits + misses) : 0.0; }
};

class SqliteStore final : public ElementStore {
 public:
  // Opens the store at `path`, creating it when missing. Throws std::runtime_error naming the
  // file when it is not a radiosity element store or is of another format version.
  explicit SqliteStore(const std::filesystem::path& path, SqliteStoreOptions options = {});
  // Changes since the last checkpoint are rolled back, as if the process had been killed.
  ~SqliteStore() override;

  void put(RecordKey key, std::span<const std::byte> bytes) override;
  std::optional<std::vector<std::byte>> get(RecordKey key) const override;
  // A record larger than the cache goes from the pieces to the file a part at a time, and
  // comes back from it the same way: memory never holds it whole besides the caller's arrays.
  void putPieces(RecordKey key, RecordPieces pieces) override;
  bool getInto(RecordKey key, size_t head_bytes, const RecordLayout& layout) const override;
  bool contains(RecordKey key) const override;
  std::vector<RecordKey> keys() const override;
  size_t recordCount() const override;
  size_t byteCount() const override;
  void checkpoint() override;

  StoreCounters counters() const;
  size_t cachedBytes() const;
  const std::filesystem::path& path() const { return path_; }
  // Reads every record and checks the database's structure (PRAGMA quick_check); throws on
  // the first problem. O(size of the store).
  void verify() const;

 private:
  struct Entry {
    RecordKey key;
    std::vector<std::byte> bytes;
    bool dirty = false;
  };
  struct KeyHash {
    size_t operator()(const RecordKey& k) const { return std::hash<uint64_t>{}(k.id * 8 + static_cast<uint64_t>(k.kind)); }
  };
  using Lru = std::list<Entry>;

  void openChecked();
  void beginWrite() const;
  void writeRecord(RecordKey key, RecordPieces pieces) const;
  void writeRecord(RecordKey key, std::span<const std::byte> bytes) const;
  void writePart(RecordKey key, int64_t part, size_t size, std::span<const std::byte> bytes) const;
  void dropCached(RecordKey key) const;
  // Reads the parts of `key` in order, each checked: `part(size, offset, bytes)`; false when
  // there is no record.
  bool readParts(RecordKey key,
                 const std::function<void(size_t size, size_t offset, std::span<const std::byte> bytes)>& part) const;
  void flushDirty() const;
  void insertCached(Entry entry) const;
  void evictOverBudget() const;
  std::optional<std::vector<std::byte>> readRecord(RecordKey key) const;

  std::filesystem::path path_;
  std::string label_;
  SqliteStoreOptions options_;
  SqliteHandle db_;
  // The cache is logically const: get() fills it and may write dirty records out.
  mutable std::mutex mutex_;
  mutable Lru lru_;  // front: most recently used
  mutable std::unordered_map<RecordKey, Lru::iterator, KeyHash> index_;
  mutable size_t cached_bytes_ = 0;
  mutable bool in_write_ = false;
  mutable StoreCounters counters_;
  // Prepared once: preparing costs more than the lookup itself.
  std::unique_ptr<SqliteStatement> select_, insert_, trim_, exists_;
};

}  // namespace rad::storage
