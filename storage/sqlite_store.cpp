#include "storage/sqlite_store.h"

#include "storage/checksum.h"

#include <sqlite3.h>

#include <algorithm>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

namespace rad::storage {
namespace {

// 'RADS' in PRAGMA application_id: what makes a SQLite file an element store.
constexpr int64_t kApplicationId = 0x52414453;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS records (
  kind INTEGER NOT NULL,
  id INTEGER NOT NULL,
  part INTEGER NOT NULL,      -- a record is parts 0, 1, ... of at most kRecordPartBytes
  size INTEGER NOT NULL,      -- the whole record's bytes, in each part
  checksum INTEGER NOT NULL,  -- of the part's number, the size and the part's bytes
  bytes BLOB NOT NULL,
  PRIMARY KEY (kind, id, part)
) WITHOUT ROWID;
)sql";

std::string kindName(RecordKind kind) {
  switch (kind) {
    case RecordKind::hierarchy: return "hierarchy";
    case RecordKind::links: return "links";
    case RecordKind::meta: return "meta";
  }
  return "kind " + std::to_string(static_cast<int>(kind));
}

std::string recordName(RecordKey key) { return kindName(key.kind) + " " + std::to_string(key.id); }

// SQLite stores integers signed; the checksum's bits go through unchanged.
int64_t asStored(uint64_t v) { return static_cast<int64_t>(v); }

int64_t partChecksum(int64_t part, size_t size, std::span<const std::byte> bytes) {
  Checksum sum;
  const uint64_t header[2] = {static_cast<uint64_t>(part), static_cast<uint64_t>(size)};
  sum.add(header, sizeof(header));
  sum.add(bytes.data(), bytes.size());
  return asStored(sum.value);
}

}  // namespace

SqliteStore::SqliteStore(const std::filesystem::path& path, SqliteStoreOptions options)
    : path_(path), label_(path.string() + ": element store"), options_(options),
      db_(openSqlite(path, "element store")) {
  openChecked();
}

void SqliteStore::openChecked() {
  sqlite3* db = db_.get();
  try {
    // The first read of a file that is not SQLite fails here ("file is not a database").
    const bool empty = sqliteInteger(db, label_, "SELECT count(*) FROM sqlite_master") == 0;
    const int64_t application = sqliteInteger(db, label_, "PRAGMA application_id");
    const int64_t version = sqliteInteger(db, label_, "PRAGMA user_version");
    if (!empty && application != kApplicationId)
      throw std::runtime_error("not a radiosity element store (a SQLite database of another program)");
    if (!empty && version != kStoreFormatVersion)
      throw std::runtime_error("element store format version " + std::to_string(version) +
                               ", this program reads version " + std::to_string(kStoreFormatVersion));
    sqliteExec(db, label_, "PRAGMA journal_mode=WAL");
    // NORMAL in WAL mode: a commit survives a killed process (the case we promise); only a
    // power loss can take back the last commits, never leave the file inconsistent.
    sqliteExec(db, label_, "PRAGMA synchronous=NORMAL");
    sqliteExec(db, label_, "PRAGMA mmap_size=" + std::to_string(options_.mmap_bytes));
    if (empty) {
      sqliteExec(db, label_, kSchema);
      sqliteExec(db, label_, "PRAGMA application_id=" + std::to_string(kApplicationId));
      sqliteExec(db, label_, "PRAGMA user_version=" + std::to_string(kStoreFormatVersion));
    }
    select_ = std::make_unique<SqliteStatement>(
        db, label_, "SELECT part, size, checksum, bytes FROM records WHERE kind = ? AND id = ? ORDER BY part");
    insert_ = std::make_unique<SqliteStatement>(
        db, label_, "INSERT OR REPLACE INTO records (kind, id, part, size, checksum, bytes) VALUES (?, ?, ?, ?, ?, ?)");
    trim_ = std::make_unique<SqliteStatement>(db, label_, "DELETE FROM records WHERE kind = ? AND id = ? AND part >= ?");
    exists_ = std::make_unique<SqliteStatement>(db, label_, "SELECT 1 FROM records WHERE kind = ? AND id = ? AND part = 0");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    throw std::runtime_error(what.starts_with(label_) ? what : path_.string() + ": " + what);
  }
}

SqliteStore::~SqliteStore() {
  // Statements are finalised before the connection closes.
  select_.reset();
  insert_.reset();
  trim_.reset();
  exists_.reset();
  if (in_write_) sqlite3_exec(db_.get(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void SqliteStore::beginWrite() const {
  if (in_write_) return;
  sqliteExec(db_.get(), label_, "BEGIN IMMEDIATE");
  in_write_ = true;
}

void SqliteStore::writePart(RecordKey key, int64_t part, size_t size, std::span<const std::byte> bytes) const {
  SqliteStatement& s = *insert_;
  s.reset();
  s.bind(1, static_cast<int64_t>(key.kind)).bind(2, static_cast<int64_t>(key.id)).bind(3, part);
  s.bind(4, static_cast<int64_t>(size)).bind(5, partChecksum(part, size, bytes)).bind(6, bytes);
  s.run();
  s.reset();  // lets go of `bytes`, bound without a copy
}

void SqliteStore::writeRecord(RecordKey key, RecordPieces pieces) const {
  beginWrite();
  size_t size = 0;
  for (const auto& piece : pieces) size += piece.size();
  // A part lying in one piece is bound where it lies; one across pieces is gathered here.
  std::vector<std::byte> gathered;
  size_t piece = 0, offset = 0;
  int64_t part = 0;
  for (size_t at = 0; at < size || part == 0; ++part) {
    const size_t n = std::min(kRecordPartBytes, size - at);
    while (piece < pieces.size() && offset == pieces[piece].size()) ++piece, offset = 0;
    std::span<const std::byte> bytes;
    if (n > 0 && pieces[piece].size() - offset >= n) {
      bytes = pieces[piece].subspan(offset, n);
      offset += n;
    } else if (n > 0) {
      gathered.clear();
      while (gathered.size() < n) {
        while (offset == pieces[piece].size()) ++piece, offset = 0;
        const size_t take = std::min(n - gathered.size(), pieces[piece].size() - offset);
        const auto from = pieces[piece].begin() + static_cast<std::ptrdiff_t>(offset);
        gathered.insert(gathered.end(), from, from + static_cast<std::ptrdiff_t>(take));
        offset += take;
      }
      bytes = gathered;
    }
    writePart(key, part, size, bytes);
    at += n;
  }
  SqliteStatement& trim = *trim_;  // the parts of a longer record this one replaces
  trim.reset();
  trim.bind(1, static_cast<int64_t>(key.kind)).bind(2, static_cast<int64_t>(key.id)).bind(3, part);
  trim.run();
  trim.reset();
  ++counters_.writes;
  counters_.bytes_written += size;
}

void SqliteStore::writeRecord(RecordKey key, std::span<const std::byte> bytes) const {
  const std::span<const std::byte> pieces[] = {bytes};
  writeRecord(key, pieces);
}

void SqliteStore::flushDirty() const {
  for (Entry& e : lru_)
    if (e.dirty) {
      writeRecord(e.key, e.bytes);
      e.dirty = false;
    }
}

void SqliteStore::insertCached(Entry entry) const {
  if (const auto it = index_.find(entry.key); it != index_.end()) {
    cached_bytes_ -= it->second->bytes.size();
    entry.dirty = entry.dirty || it->second->dirty;
    lru_.erase(it->second);
    index_.erase(it);
  }
  cached_bytes_ += entry.bytes.size();
  lru_.push_front(std::move(entry));
  index_[lru_.front().key] = lru_.begin();
  evictOverBudget();
}

void SqliteStore::evictOverBudget() const {
  // The newest record stays: it was just asked for (one larger than the whole budget never enters).
  while (cached_bytes_ > options_.cache_bytes && lru_.size() > 1) {
    const Entry& victim = lru_.back();
    if (victim.dirty) writeRecord(victim.key, victim.bytes);
    cached_bytes_ -= victim.bytes.size();
    index_.erase(victim.key);
    lru_.pop_back();
    ++counters_.evictions;
  }
}

bool SqliteStore::readParts(
    RecordKey key, const std::function<void(size_t size, size_t offset, std::span<const std::byte> bytes)>& part) const {
  SqliteStatement& s = *select_;
  s.reset();
  s.bind(1, static_cast<int64_t>(key.kind)).bind(2, static_cast<int64_t>(key.id));
  const auto damaged = [&](const std::string& why) {
    return std::runtime_error(label_ + ": record " + recordName(key) + " is damaged (" + why + ")");
  };
  size_t size = 0, offset = 0;
  int64_t expected = 0;
  try {
    for (; s.step(); ++expected) {
      const std::span<const std::byte> bytes = s.blobView(3);
      const int64_t number = s.integer(0), stored_size = s.integer(1);
      if (number != expected) throw damaged("part " + std::to_string(expected) + " is missing");
      if (stored_size < 0 || partChecksum(number, static_cast<size_t>(stored_size), bytes) != s.integer(2))
        throw damaged("its checksum does not match");
      if (expected == 0) size = static_cast<size_t>(stored_size);
      if (static_cast<size_t>(stored_size) != size || bytes.size() > size - offset)
        throw damaged("its parts disagree on its size");
      part(size, offset, bytes);
      offset += bytes.size();
    }
  } catch (...) {
    s.reset();
    throw;
  }
  s.reset();  // ends the read, so no statement holds the database open
  if (expected == 0) return false;
  if (offset != size) throw damaged("its last parts are missing");
  ++counters_.reads;
  counters_.bytes_read += size;
  return true;
}

std::optional<std::vector<std::byte>> SqliteStore::readRecord(RecordKey key) const {
  std::vector<std::byte> bytes;
  const bool found = readParts(key, [&](size_t size, size_t offset, std::span<const std::byte> part) {
    if (offset == 0) bytes.resize(size);
    std::copy(part.begin(), part.end(), bytes.begin() + static_cast<std::ptrdiff_t>(offset));
  });
  if (!found) return std::nullopt;
  return bytes;
}

void SqliteStore::dropCached(RecordKey key) const {
  if (const auto it = index_.find(key); it != index_.end()) {
    cached_bytes_ -= it->second->bytes.size();
    lru_.erase(it->second);
    index_.erase(it);
  }
}

void SqliteStore::put(RecordKey key, std::span<const std::byte> bytes) {
  const std::scoped_lock lock(mutex_);
  if (bytes.size() > options_.cache_bytes) {
    // Larger than the whole cache: written through, so that memory holds no copy of it beside
    // the caller's (a paged solve's largest hierarchies would otherwise stay twice).
    dropCached(key);
    writeRecord(key, bytes);
    return;
  }
  insertCached({key, std::vector<std::byte>(bytes.begin(), bytes.end()), true});
}

void SqliteStore::putPieces(RecordKey key, RecordPieces pieces) {
  size_t size = 0;
  for (const auto& piece : pieces) size += piece.size();
  if (size <= options_.cache_bytes) return ElementStore::putPieces(key, pieces);
  const std::scoped_lock lock(mutex_);
  dropCached(key);
  writeRecord(key, pieces);
}

bool SqliteStore::getInto(RecordKey key, size_t head_bytes, const RecordLayout& layout) const {
  const std::scoped_lock lock(mutex_);
  if (const auto it = index_.find(key); it != index_.end()) {
    ++counters_.hits;
    lru_.splice(lru_.begin(), lru_, it->second);
    copyIntoLayout(it->second->bytes, layout, head_bytes);
    return true;
  }
  ++counters_.misses;
  // The first part decides: a record the cache may keep is read whole and kept, as get() does;
  // a larger one goes a part at a time into the caller's buffers.
  std::vector<std::byte> small;
  std::optional<LayoutFiller> filler;
  bool large = false;
  const bool found = readParts(key, [&](size_t size, size_t offset, std::span<const std::byte> part) {
    if (offset == 0) large = size > options_.cache_bytes;
    if (!large) {
      if (offset == 0) small.resize(size);
      std::copy(part.begin(), part.end(), small.begin() + static_cast<std::ptrdiff_t>(offset));
      return;
    }
    if (offset == 0) {
      filler.emplace(layout(size, part.first(std::min(head_bytes, part.size()))));
      if (filler->size() != size) throw std::runtime_error(label_ + ": record " + recordName(key) + " does not fit its layout");
    }
    filler->append(part);
  });
  if (!found) return false;
  if (!large) {
    copyIntoLayout(small, layout, head_bytes);
    insertCached({key, std::move(small), false});
  }
  return true;
}

std::optional<std::vector<std::byte>> SqliteStore::get(RecordKey key) const {
  const std::scoped_lock lock(mutex_);
  if (const auto it = index_.find(key); it != index_.end()) {
    ++counters_.hits;
    lru_.splice(lru_.begin(), lru_, it->second);
    return it->second->bytes;
  }
  ++counters_.misses;
  auto bytes = readRecord(key);
  if (bytes && bytes->size() <= options_.cache_bytes) insertCached({key, *bytes, false});
  return bytes;
}

bool SqliteStore::contains(RecordKey key) const {
  const std::scoped_lock lock(mutex_);
  if (index_.contains(key)) {
    ++counters_.hits;
    return true;
  }
  ++counters_.misses;
  SqliteStatement& s = *exists_;
  s.reset();
  s.bind(1, static_cast<int64_t>(key.kind)).bind(2, static_cast<int64_t>(key.id));
  const bool found = s.step();
  s.reset();
  return found;
}

std::vector<RecordKey> SqliteStore::keys() const {
  const std::scoped_lock lock(mutex_);
  flushDirty();
  SqliteStatement s(db_.get(), label_, "SELECT kind, id FROM records WHERE part = 0 ORDER BY kind, id");
  std::vector<RecordKey> keys;
  while (s.step()) keys.push_back({static_cast<RecordKind>(s.integer(0)), static_cast<uint64_t>(s.integer(1))});
  return keys;
}

size_t SqliteStore::recordCount() const {
  const std::scoped_lock lock(mutex_);
  flushDirty();
  return static_cast<size_t>(sqliteInteger(db_.get(), label_, "SELECT count(*) FROM records WHERE part = 0"));
}

size_t SqliteStore::byteCount() const {
  const std::scoped_lock lock(mutex_);
  flushDirty();
  return static_cast<size_t>(sqliteInteger(db_.get(), label_, "SELECT coalesce(sum(length(bytes)), 0) FROM records"));
}

void SqliteStore::checkpoint() {
  const std::scoped_lock lock(mutex_);
  flushDirty();
  if (in_write_) {
    sqliteExec(db_.get(), label_, "COMMIT");
    in_write_ = false;
  }
  ++counters_.checkpoints;
}

StoreCounters SqliteStore::counters() const {
  const std::scoped_lock lock(mutex_);
  return counters_;
}

size_t SqliteStore::cachedBytes() const {
  const std::scoped_lock lock(mutex_);
  return cached_bytes_;
}

void SqliteStore::verify() const {
  const std::scoped_lock lock(mutex_);
  SqliteStatement check(db_.get(), label_, "PRAGMA quick_check");
  while (check.step())
    if (const std::string row = check.text(0); row != "ok") throw std::runtime_error(label_ + ": damaged: " + row);
  SqliteStatement all(db_.get(), label_, "SELECT DISTINCT kind, id FROM records ORDER BY kind, id");
  while (all.step()) {
    const RecordKey key{static_cast<RecordKind>(all.integer(0)), static_cast<uint64_t>(all.integer(1))};
    if (!readParts(key, [](size_t, size_t, std::span<const std::byte>) {}))
      throw std::runtime_error(label_ + ": record " + recordName(key) + " is damaged (part 0 is missing)");
  }
}

}  // namespace rad::storage
