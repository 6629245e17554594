#include "storage/sqlite_store.h"

#include "storage/checksum.h"

#include <sqlite3.h>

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
  checksum INTEGER NOT NULL,
  bytes BLOB NOT NULL,
  PRIMARY KEY (kind, id)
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
    select_ = std::make_unique<SqliteStatement>(db, label_, "SELECT checksum, bytes FROM records WHERE kind = ? AND id = ?");
    insert_ = std::make_unique<SqliteStatement>(
        db, label_, "INSERT OR REPLACE INTO records (kind, id, checksum, bytes) VALUES (?, ?, ?, ?)");
    exists_ = std::make_unique<SqliteStatement>(db, label_, "SELECT 1 FROM records WHERE kind = ? AND id = ?");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    throw std::runtime_error(what.starts_with(label_) ? what : path_.string() + ": " + what);
  }
}

SqliteStore::~SqliteStore() {
  // Statements are finalised before the connection closes.
  select_.reset();
  insert_.reset();
  exists_.reset();
  if (in_write_) sqlite3_exec(db_.get(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void SqliteStore::beginWrite() const {
  if (in_write_) return;
  sqliteExec(db_.get(), label_, "BEGIN IMMEDIATE");
  in_write_ = true;
}

void SqliteStore::writeRecord(RecordKey key, std::span<const std::byte> bytes) const {
  beginWrite();
  SqliteStatement& s = *insert_;
  s.reset();
  s.bind(1, static_cast<int64_t>(key.kind)).bind(2, static_cast<int64_t>(key.id));
  s.bind(3, asStored(checksumOf(bytes.data(), bytes.size()))).bind(4, bytes);
  s.run();
  s.reset();  // lets go of `bytes`, bound without a copy
  ++counters_.writes;
  counters_.bytes_written += bytes.size();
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

std::optional<std::vector<std::byte>> SqliteStore::readRecord(RecordKey key) const {
  SqliteStatement& s = *select_;
  s.reset();
  s.bind(1, static_cast<int64_t>(key.kind)).bind(2, static_cast<int64_t>(key.id));
  if (!s.step()) return std::nullopt;
  std::vector<std::byte> bytes = s.blob(1);
  const int64_t stored = s.integer(0);
  s.reset();  // ends the read, so no statement holds the database open
  if (asStored(checksumOf(bytes.data(), bytes.size())) != stored)
    throw std::runtime_error(label_ + ": record " + recordName(key) + " is damaged (its checksum does not match)");
  ++counters_.reads;
  counters_.bytes_read += bytes.size();
  return bytes;
}

void SqliteStore::put(RecordKey key, std::span<const std::byte> bytes) {
  const std::scoped_lock lock(mutex_);
  if (bytes.size() > options_.cache_bytes) {
    // Larger than the whole cache: written through, so that memory holds no copy of it beside
    // the caller's (a paged solve's largest hierarchies would otherwise stay twice).
    if (const auto it = index_.find(key); it != index_.end()) {
      cached_bytes_ -= it->second->bytes.size();
      lru_.erase(it->second);
      index_.erase(it);
    }
    writeRecord(key, bytes);
    return;
  }
  insertCached({key, std::vector<std::byte>(bytes.begin(), bytes.end()), true});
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
  SqliteStatement s(db_.get(), label_, "SELECT kind, id FROM records ORDER BY kind, id");
  std::vector<RecordKey> keys;
  while (s.step()) keys.push_back({static_cast<RecordKind>(s.integer(0)), static_cast<uint64_t>(s.integer(1))});
  return keys;
}

size_t SqliteStore::recordCount() const {
  const std::scoped_lock lock(mutex_);
  flushDirty();
  return static_cast<size_t>(sqliteInteger(db_.get(), label_, "SELECT count(*) FROM records"));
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
  SqliteStatement all(db_.get(), label_, "SELECT kind, id, checksum, bytes FROM records");
  while (all.step()) {
    const std::vector<std::byte> bytes = all.blob(3);
    if (asStored(checksumOf(bytes.data(), bytes.size())) != all.integer(2))
      throw std::runtime_error(label_ + ": record " +
                               recordName({static_cast<RecordKind>(all.integer(0)), static_cast<uint64_t>(all.integer(1))}) +
                               " is damaged (its checksum does not match)");
  }
}

}  // namespace rad::storage
