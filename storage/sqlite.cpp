#include "storage/sqlite.h"

#include <sqlite3.h>

#include <cstring>
#include <stdexcept>

namespace rad::storage {
namespace {

[[noreturn]] void fail(std::string_view label, const std::string& what) {
  throw std::runtime_error(std::string(label) + ": " + what);
}

}  // namespace

void SqliteClose::operator()(sqlite3* db) const { sqlite3_close_v2(db); }

SqliteHandle openSqlite(const std::filesystem::path& path, std::string_view label, bool create) {
  sqlite3* db = nullptr;
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_FULLMUTEX | (create ? SQLITE_OPEN_CREATE : 0);
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  SqliteHandle handle(db);
  if (rc != SQLITE_OK)
    throw std::runtime_error(path.string() + ": cannot open the " + std::string(label) + ": " +
                             (db ? sqlite3_errmsg(db) : "out of memory"));
  sqlite3_busy_timeout(db, 5000);
  return handle;
}

void sqliteExec(sqlite3* db, std::string_view label, const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string what = error ? error : sqlite3_errmsg(db);
    sqlite3_free(error);
    fail(label, what);
  }
}

int64_t sqliteInteger(sqlite3* db, std::string_view label, const std::string& sql) {
  SqliteStatement s(db, label, sql);
  return s.step() ? s.integer(0) : 0;
}

SqliteStatement::SqliteStatement(sqlite3* db, std::string_view label, const std::string& sql)
    : db_(db), label_(label) {
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) fail(label_, sqlite3_errmsg(db));
}

SqliteStatement::~SqliteStatement() { sqlite3_finalize(stmt_); }

SqliteStatement& SqliteStatement::bind(int index, std::string_view text) {
  check(sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT));
  return *this;
}
SqliteStatement& SqliteStatement::bind(int index, int64_t value) {
  check(sqlite3_bind_int64(stmt_, index, value));
  return *this;
}
SqliteStatement& SqliteStatement::bind(int index, double value) {
  check(sqlite3_bind_double(stmt_, index, value));
  return *this;
}
SqliteStatement& SqliteStatement::bind(int index, std::span<const std::byte> blob) {
  // A zero-length blob still binds a blob (not NULL): an empty record is a record.
  check(sqlite3_bind_blob64(stmt_, index, blob.empty() ? "" : static_cast<const void*>(blob.data()),
                            blob.size(), SQLITE_STATIC));
  return *this;
}
SqliteStatement& SqliteStatement::bindNull(int index) {
  check(sqlite3_bind_null(stmt_, index));
  return *this;
}

bool SqliteStatement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(label_, sqlite3_errmsg(db_));
}

void SqliteStatement::run() {
  while (step()) {
  }
}

void SqliteStatement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::string SqliteStatement::text(int column) const {
  const auto* p = sqlite3_column_text(stmt_, column);
  return p == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(p));
}
int64_t SqliteStatement::integer(int column) const { return sqlite3_column_int64(stmt_, column); }
double SqliteStatement::real(int column) const { return sqlite3_column_double(stmt_, column); }

std::vector<std::byte> SqliteStatement::blob(int column) const {
  const void* data = sqlite3_column_blob(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  std::vector<std::byte> bytes(static_cast<size_t>(size));
  if (size > 0) std::memcpy(bytes.data(), data, bytes.size());
  return bytes;
}

std::span<const std::byte> SqliteStatement::blobView(int column) const {
  const auto* data = static_cast<const std::byte*>(sqlite3_column_blob(stmt_, column));
  const int size = sqlite3_column_bytes(stmt_, column);
  return size > 0 ? std::span<const std::byte>(data, static_cast<size_t>(size)) : std::span<const std::byte>();
}

void SqliteStatement::check(int rc) const {
  if (rc != SQLITE_OK) fail(label_, sqlite3_errmsg(db_));
}

SqliteTransaction::SqliteTransaction(sqlite3* db, std::string_view label) : db_(db), label_(label) {
  sqliteExec(db_, label_, "BEGIN IMMEDIATE");
}

SqliteTransaction::~SqliteTransaction() {
  if (!committed_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

void SqliteTransaction::commit() {
  sqliteExec(db_, label_, "COMMIT");
  committed_ = true;
}

}  // namespace rad::storage
