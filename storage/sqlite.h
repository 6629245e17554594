#pragma once
// A thin RAII layer over SQLite's C API shared by the job database (jobs/job_queue) and the
// element store (storage/sqlite_store): one open connection, prepared statements, and
// transactions that roll back when their scope is left by an exception. Every error is a
// std::runtime_error that starts with the database's label ("job database: ...").
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace rad::storage {

struct SqliteClose {
  void operator()(sqlite3* db) const;
};
using SqliteHandle = std::unique_ptr<sqlite3, SqliteClose>;

// Opens (creating when asked) the database at `path`, with a busy timeout. `label` names it in
// errors.
SqliteHandle openSqlite(const std::filesystem::path& path, std::string_view label, bool create = true);

// Runs one or more statements that return no rows.
void sqliteExec(sqlite3* db, std::string_view label, const std::string& sql);
// The first column of the first row of a query, as an integer (0 when there is no row).
int64_t sqliteInteger(sqlite3* db, std::string_view label, const std::string& sql);

class SqliteStatement {
 public:
  SqliteStatement(sqlite3* db, std::string_view label, const std::string& sql);
  ~SqliteStatement();
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;

  SqliteStatement& bind(int index, std::string_view text);
  SqliteStatement& bind(int index, int64_t value);
  SqliteStatement& bind(int index, double value);
  // Not copied (SQLITE_STATIC): `blob` must outlive the run; a large record is not held twice.
  SqliteStatement& bind(int index, std::span<const std::byte> blob);
  SqliteStatement& bindNull(int index);
  // True while there is a row to read.
  bool step();
  void run();
  // Clears the bindings and rewinds, so the statement runs again.
  void reset();
  std::string text(int column) const;
  int64_t integer(int column) const;
  double real(int column) const;
  std::vector<std::byte> blob(int column) const;
  // The blob without a copy: valid until the next step() or reset().
  std::span<const std::byte> blobView(int column) const;

 private:
  void check(int rc) const;
  sqlite3* db_;
  std::string label_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE … COMMIT, rolled back when the scope is left without commit().
class SqliteTransaction {
 public:
  SqliteTransaction(sqlite3* db, std::string_view label);
  ~SqliteTransaction();
  SqliteTransaction(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(const SqliteTransaction&) = delete;
  void commit();

 private:
  sqlite3* db_;
  std::string label_;
  bool committed_ = false;
};

}  // namespace rad::storage
