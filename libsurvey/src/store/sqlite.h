// Internal to store: a thin RAII layer over the SQLite C API. Every return
// code goes through Database::Check, which maps it to the project's error
// kinds (see store.h).
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace survey::store::internal {

// How long a connection waits on another's lock before SQLITE_BUSY.
constexpr int kBusyTimeoutMs = 10000;

class Database {
 public:
  // Opens `filename` (the path, or a file: URI of it) with sqlite3_open_v2
  // `flags`; messages name `path`. Throws as Check.
  Database(const std::string& path, const std::string& filename, int flags);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Throws unless rc is SQLITE_OK, SQLITE_ROW or SQLITE_DONE: InputError for
  // a file that is not a database or is corrupted, OutputError for a full
  // disk or a read-only file, OutputError (writable store) or InputError
  // (read-only store) for I/O errors, locks and open failures, CheckError
  // otherwise (constraint violations, SQL errors: bugs). `what` names the
  // operation in the message.
  void Check(int rc, const std::string& what) const;
  // Runs one or more statements without results.
  void Exec(const std::string& sql, const std::string& what);

  // Closes the connection and opens `filename` with `flags` instead.
  void Reopen(const std::string& filename, int flags);
  // PRAGMA query_only: the connection (opened read-write so that SQLite can
  // tidy a WAL store's -wal and -shm away when it closes) takes no writes.
  void SetQueryOnly();

  sqlite3* get() const { return db_; }
  const std::string& path() const { return path_; }
  // Opened read-only, or set query-only.
  bool read_only() const;

 private:
  void Open(const std::string& filename, int flags);

  sqlite3* db_ = nullptr;
  std::string path_;
  bool query_only_ = false;
};

// A statement prepared once (sqlite3_prepare_v3 with SQLITE_PREPARE_PERSISTENT).
class Statement {
 public:
  Statement(Database& db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Database& db() const { return *db_; }
  sqlite3_stmt* get() const { return stmt_; }

 private:
  Database* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// One execution of a Statement: starts from clean bindings and resets the
// statement when destroyed, so no read transaction outlives its use.
// Parameters and columns are 1-based and 0-based, as in SQLite.
class Cursor {
 public:
  explicit Cursor(Statement& statement);
  ~Cursor();
  Cursor(const Cursor&) = delete;
  Cursor& operator=(const Cursor&) = delete;

  Cursor& Bind(int param, int64_t value);
  Cursor& Bind(int param, double value);
  Cursor& Bind(int param, const std::string& value);
  Cursor& Bind(int param, const std::vector<uint8_t>& blob);  // empty: NULL
  Cursor& BindNull(int param);
  // sqlite3_bind_pointer: `pointer` must outlive the run (the cursor).
  Cursor& BindPointer(int param, const void* pointer, const char* type);

  // True with a row to read, false when done.
  bool Step();
  // Steps a statement that returns no rows.
  void Run();

  bool IsNull(int col) const;
  int64_t Int(int col) const;
  double Double(int col) const;
  std::string Text(int col) const;  // "" for NULL
  // Valid until the cursor steps or is destroyed; no copy.
  std::string_view TextView(int col) const;
  const uint8_t* Blob(int col, size_t* size) const;

 private:
  Statement& statement_;
  sqlite3_stmt* stmt_;
};

// BEGIN IMMEDIATE ... COMMIT; rolls back when destroyed uncommitted.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace survey::store::internal
