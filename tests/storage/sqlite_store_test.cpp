// storage/sqlite_store: the out-of-core element store on disk (a real SQLite file in a
// temporary folder), its bounded cache, its crash consistency and its refusals.
#include "storage/sqlite_store.h"

#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <numeric>
#include <string>

namespace rad::storage {
namespace {

namespace fs = std::filesystem;

std::vector<std::byte> bytesOf(uint64_t seed, size_t size) {
  std::vector<std::byte> b(size);
  for (size_t i = 0; i < size; ++i) b[i] = static_cast<std::byte>((seed * 131 + i * 7) & 0xff);
  return b;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

void sqlite(const fs::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string what = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << what;
}

TEST(SqliteStore, RecordsSurviveClosingAndReopening) {
  const fs::path file = test::freshTempDir("sqlite_store_reopen") / "store.sqlite";
  {
    SqliteStore store(file);
    for (uint64_t id = 0; id < 50; ++id) store.put({RecordKind::hierarchy, id}, bytesOf(id, 100 + id));
    store.put({RecordKind::links, 7}, bytesOf(99, 0));  // an empty record is still a record
    store.put({RecordKind::meta, 1}, bytesOf(5, 16));
    store.checkpoint();
  }
  const SqliteStore store(file);
  EXPECT_EQ(store.recordCount(), 52u);
  size_t expected_bytes = 16;
  for (uint64_t id = 0; id < 50; ++id) expected_bytes += 100 + id;
  EXPECT_EQ(store.byteCount(), expected_bytes);
  for (uint64_t id = 0; id < 50; ++id) EXPECT_EQ(store.get({RecordKind::hierarchy, id}), bytesOf(id, 100 + id));
  ASSERT_TRUE(store.get({RecordKind::links, 7}).has_value());
  EXPECT_TRUE(store.get({RecordKind::links, 7})->empty());
  EXPECT_FALSE(store.get({RecordKind::links, 8}).has_value());
  EXPECT_FALSE(store.contains({RecordKind::meta, 2}));
  const auto keys = store.keys();
  ASSERT_EQ(keys.size(), 52u);
  EXPECT_EQ(keys.front(), (RecordKey{RecordKind::hierarchy, 0}));
  EXPECT_EQ(keys.back(), (RecordKey{RecordKind::meta, 1}));
  EXPECT_NO_THROW(store.verify());
}

TEST(SqliteStore, WhatWasNotCheckpointedIsGoneAfterClosing) {
  const fs::path file = test::freshTempDir("sqlite_store_rollback") / "store.sqlite";
  {
    SqliteStore store(file);
    store.put({RecordKind::hierarchy, 1}, bytesOf(1, 64));
    store.checkpoint();
    store.put({RecordKind::hierarchy, 1}, bytesOf(2, 64));
    store.put({RecordKind::hierarchy, 2}, bytesOf(3, 64));
  }
  const SqliteStore store(file);
  EXPECT_EQ(store.get({RecordKind::hierarchy, 1}), bytesOf(1, 64));
  EXPECT_FALSE(store.contains({RecordKind::hierarchy, 2}));
}

// A child process writes, checkpoints, writes more (much of it evicted into the open
// transaction) and is killed with SIGKILL: the file reopens to the last checkpoint exactly.
TEST(SqliteStore, AKilledWriterLeavesTheLastCheckpoint) {
  const fs::path file = test::freshTempDir("sqlite_store_kill") / "store.sqlite";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    SqliteStoreOptions small;
    small.cache_bytes = 8 << 10;
    SqliteStore store(file, small);
    for (uint64_t id = 0; id < 200; ++id) store.put({RecordKind::hierarchy, id}, bytesOf(id, 1000));
    store.checkpoint();
    for (uint64_t id = 0; id < 400; ++id) store.put({RecordKind::hierarchy, id}, bytesOf(id + 1000, 1000));
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  const SqliteStore store(file);
  EXPECT_NO_THROW(store.verify());
  EXPECT_EQ(store.recordCount(), 200u);
  for (uint64_t id = 0; id < 200; ++id) ASSERT_EQ(store.get({RecordKind::hierarchy, id}), bytesOf(id, 1000)) << id;
}

TEST(SqliteStore, TheCacheStaysWithinItsBudgetAndCountsHits) {
  const fs::path file = test::freshTempDir("sqlite_store_cache") / "store.sqlite";
  SqliteStoreOptions options;
  options.cache_bytes = 64 << 10;
  SqliteStore store(file, options);
  size_t peak = 0;
  for (uint64_t id = 0; id < 1000; ++id) {
    store.put({RecordKind::hierarchy, id}, bytesOf(id, 1024));
    peak = std::max(peak, store.cachedBytes());
  }
  EXPECT_LE(peak, options.cache_bytes);
  EXPECT_GT(store.counters().evictions, 900u);
  // Everything is readable, evicted or not; the last 32 records are still cached.
  const StoreCounters before = store.counters();
  for (uint64_t id = 968; id < 1000; ++id) ASSERT_EQ(store.get({RecordKind::hierarchy, id}), bytesOf(id, 1024));
  EXPECT_EQ(store.counters().hits - before.hits, 32u);
  for (uint64_t id = 0; id < 32; ++id) ASSERT_EQ(store.get({RecordKind::hierarchy, id}), bytesOf(id, 1024));
  const StoreCounters after = store.counters();
  EXPECT_EQ(after.misses - before.misses, 32u);
  EXPECT_DOUBLE_EQ(after.hitRate(), 0.5);
  EXPECT_LE(store.cachedBytes(), options.cache_bytes);
  EXPECT_EQ(store.recordCount(), 1000u);
}

// A record larger than the whole cache is written through and read without being cached: the
// store never holds a copy of it beside the caller's, and it is still exact after reopening.
TEST(SqliteStore, ARecordLargerThanTheCacheIsNeverKeptInMemory) {
  const fs::path file = test::freshTempDir("sqlite_store_large") / "store.sqlite";
  SqliteStoreOptions options;
  options.cache_bytes = 4 << 10;
  {
    SqliteStore store(file, options);
    store.put({RecordKind::hierarchy, 1}, bytesOf(1, 1024));
    store.put({RecordKind::hierarchy, 2}, bytesOf(2, 64 << 10));
    EXPECT_EQ(store.cachedBytes(), 1024u) << "the small record only";
    for (int read = 0; read < 2; ++read) ASSERT_EQ(store.get({RecordKind::hierarchy, 2}), bytesOf(2, 64 << 10));
    EXPECT_EQ(store.counters().misses, 2u) << "read from the file each time";
    EXPECT_EQ(store.cachedBytes(), 1024u);
    // Put again, small: cached again; large once more: the cached copy goes.
    store.put({RecordKind::hierarchy, 2}, bytesOf(3, 512));
    EXPECT_EQ(store.cachedBytes(), 1536u);
    store.put({RecordKind::hierarchy, 2}, bytesOf(4, 64 << 10));
    EXPECT_EQ(store.cachedBytes(), 1024u);
    store.checkpoint();
  }
  SqliteStore reopened(file, options);
  EXPECT_EQ(reopened.get({RecordKind::hierarchy, 2}), bytesOf(4, 64 << 10));
  EXPECT_EQ(reopened.get({RecordKind::hierarchy, 1}), bytesOf(1, 1024));
}

TEST(SqliteStore, AFileOfAnotherKindIsRefusedByName) {
  const fs::path dir = test::freshTempDir("sqlite_store_foreign");
  const fs::path text = dir / "notes.sqlite";
  std::ofstream(text) << "this is not a database, it is a long enough line of plain text to fill a page header";
  const std::string e1 = errorOf([&] { SqliteStore store(text); });
  EXPECT_NE(e1.find(text.string()), std::string::npos) << e1;
  EXPECT_NE(e1.find("not a database"), std::string::npos) << e1;

  const fs::path other = dir / "other.sqlite";
  sqlite(other, "CREATE TABLE birds (name TEXT)");
  const std::string e2 = errorOf([&] { SqliteStore store(other); });
  EXPECT_NE(e2.find(other.string() + ": not a radiosity element store"), std::string::npos) << e2;

  const fs::path newer = dir / "newer.sqlite";
  { SqliteStore store(newer); store.checkpoint(); }
  sqlite(newer, "PRAGMA user_version=3");
  const std::string e3 = errorOf([&] { SqliteStore store(newer); });
  EXPECT_NE(e3.find("element store format version 3, this program reads version 2"), std::string::npos) << e3;

  // Version 1 kept each record in one row (no parts): refused, not misread.
  const fs::path older = dir / "older.sqlite";
  sqlite(older, "CREATE TABLE records (kind INTEGER NOT NULL, id INTEGER NOT NULL, checksum INTEGER NOT NULL, "
                "bytes BLOB NOT NULL, PRIMARY KEY (kind, id)) WITHOUT ROWID; PRAGMA application_id=1380009043; "
                "PRAGMA user_version=1");
  const std::string e4 = errorOf([&] { SqliteStore store(older); });
  EXPECT_NE(e4.find(older.string() + ": element store format version 1, this program reads version 2"),
            std::string::npos) << e4;
}

int64_t partsOf(const fs::path& file, uint64_t id) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  const std::string sql = "SELECT count(*) FROM records WHERE kind = 1 AND id = " + std::to_string(id);
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK);
  EXPECT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  const int64_t n = sqlite3_column_int64(stmt, 0);
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return n;
}

// A record larger than the cache goes to the file a part at a time from the caller's pieces,
// parts crossing the pieces' ends, and comes back into the caller's buffers; a shorter record
// put over it leaves none of its parts behind.
TEST(SqliteStore, ALargeRecordIsWrittenAndReadInPartsFromAndIntoTheCallersPieces) {
  const fs::path file = test::freshTempDir("sqlite_store_parts") / "store.sqlite";
  SqliteStoreOptions options;
  options.cache_bytes = 4 << 10;
  const std::vector<std::byte> whole = bytesOf(5, 3 * kRecordPartBytes + 1000);
  const std::span<const std::byte> all(whole);
  const std::span<const std::byte> pieces[] = {all.first(40), all.subspan(40, kRecordPartBytes + 7), {},
                                               all.subspan(kRecordPartBytes + 47)};
  {
    SqliteStore store(file, options);
    store.putPieces({RecordKind::hierarchy, 9}, pieces);
    EXPECT_EQ(store.cachedBytes(), 0u) << "written through";
    store.checkpoint();
  }
  EXPECT_EQ(partsOf(file, 9), 4);
  SqliteStore store(file, options);
  EXPECT_EQ(store.get({RecordKind::hierarchy, 9}), whole);
  std::vector<std::byte> head(16), rest;
  size_t seen_size = 0;
  std::vector<std::byte> seen_head;
  ASSERT_TRUE(store.getInto({RecordKind::hierarchy, 9}, 16, [&](size_t size, std::span<const std::byte> h) {
    seen_size = size;
    seen_head.assign(h.begin(), h.end());
    rest.resize(size - head.size());
    return std::vector<std::span<std::byte>>{head, rest};
  }));
  EXPECT_EQ(seen_size, whole.size());
  EXPECT_EQ(seen_head, std::vector<std::byte>(whole.begin(), whole.begin() + 16));
  head.insert(head.end(), rest.begin(), rest.end());
  EXPECT_EQ(head, whole);
  EXPECT_EQ(store.cachedBytes(), 0u) << "a large record read is not kept";
  EXPECT_FALSE(store.getInto({RecordKind::hierarchy, 10}, 16, [](size_t, std::span<const std::byte>) {
    return std::vector<std::span<std::byte>>{};
  }));
  std::vector<std::byte> too_small(10);
  const std::string wrong = errorOf([&] {
    (void)store.getInto({RecordKind::hierarchy, 9}, 16, [&](size_t, std::span<const std::byte>) {
      return std::vector<std::span<std::byte>>{too_small};
    });
  });
  EXPECT_NE(wrong.find("does not fit its layout"), std::string::npos) << wrong;

  store.putPieces({RecordKind::hierarchy, 9}, std::span(pieces).first(2));
  store.checkpoint();
  EXPECT_EQ(partsOf(file, 9), 2) << "the old record's third and fourth parts are gone";
  EXPECT_EQ(store.get({RecordKind::hierarchy, 9}),
            std::vector<std::byte>(whole.begin(), whole.begin() + 40 + kRecordPartBytes + 7));
  store.verify();
}

// A part missing in the middle or at the end, or a size that does not agree: refused by name.
TEST(SqliteStore, ARecordWithAPartMissingIsRefusedByName) {
  const fs::path file = test::freshTempDir("sqlite_store_part_missing") / "store.sqlite";
  {
    SqliteStore store(file, {.cache_bytes = 1024, .mmap_bytes = 0});
    for (uint64_t id = 1; id <= 3; ++id) store.put({RecordKind::hierarchy, id}, bytesOf(id, 3 * kRecordPartBytes));
    store.checkpoint();
  }
  sqlite(file, "DELETE FROM records WHERE kind = 1 AND id = 1 AND part = 1");
  sqlite(file, "DELETE FROM records WHERE kind = 1 AND id = 2 AND part = 2");
  sqlite(file, "UPDATE records SET size = size - 1 WHERE kind = 1 AND id = 3 AND part = 0");
  const SqliteStore store(file, {.cache_bytes = 1024, .mmap_bytes = 0});
  const auto error = [&](uint64_t id) { return errorOf([&] { (void)store.get({RecordKind::hierarchy, id}); }); };
  EXPECT_NE(error(1).find("record hierarchy 1 is damaged (part 1 is missing)"), std::string::npos) << error(1);
  EXPECT_NE(error(2).find("record hierarchy 2 is damaged (its last parts are missing)"), std::string::npos) << error(2);
  EXPECT_NE(error(3).find("record hierarchy 3 is damaged (its checksum does not match)"), std::string::npos) << error(3);
  EXPECT_NE(errorOf([&] { store.verify(); }).find("is damaged"), std::string::npos);
}

TEST(SqliteStore, ADamagedRecordIsRefusedByName) {
  const fs::path file = test::freshTempDir("sqlite_store_damaged") / "store.sqlite";
  {
    SqliteStore store(file);
    for (uint64_t id = 0; id < 5; ++id) store.put({RecordKind::hierarchy, id}, bytesOf(id, 256));
    store.checkpoint();
  }
  sqlite(file, "UPDATE records SET bytes = zeroblob(256) WHERE kind = 1 AND id = 3");
  const SqliteStore store(file);
  EXPECT_EQ(store.get({RecordKind::hierarchy, 2}), bytesOf(2, 256));
  const std::string e = errorOf([&] { (void)store.get({RecordKind::hierarchy, 3}); });
  EXPECT_NE(e.find(file.string()), std::string::npos) << e;
  EXPECT_NE(e.find("record hierarchy 3 is damaged"), std::string::npos) << e;
  EXPECT_NE(errorOf([&] { store.verify(); }).find("record hierarchy 3 is damaged"), std::string::npos);
}

}  // namespace
}  // namespace rad::storage
