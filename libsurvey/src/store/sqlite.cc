#include "sqlite.h"

#include "survey/util/error.h"

namespace survey::store::internal {

Database::Database(const std::string& path, const std::string& filename, int flags) : path_(path) {
  Open(filename, flags);
}

void Database::Reopen(const std::string& filename, int flags) {
  sqlite3_close_v2(db_);
  db_ = nullptr;
  query_only_ = false;
  Open(filename, flags);
}

void Database::SetQueryOnly() {
  Exec("PRAGMA query_only = ON", "configuring the connection");
  query_only_ = true;
}

void Database::Open(const std::string& filename, int flags) {
  const int rc = sqlite3_open_v2(filename.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    // The handle is allocated even on failure; it carries the message.
    const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    const bool writing = (flags & SQLITE_OPEN_READWRITE) != 0;
    if (writing) throw OutputError(StrCat(path_, ": cannot open the store for writing: ", message));
    throw InputError(StrCat(path_, ": cannot open the store: ", message));
  }
  sqlite3_extended_result_codes(db_, 1);
  // Readers and writers of one store meet on SQLite's locks for moments (a
  // writer's commit or checkpoint, a reader's snapshot while a copy is
  // made): wait for them instead of failing with "database is locked" at
  // once. Long-running writers are kept apart by the writer lock
  // (writer_lock.h), not by this.
  sqlite3_busy_timeout(db_, kBusyTimeoutMs);
}

Database::~Database() { sqlite3_close_v2(db_); }

bool Database::read_only() const { return query_only_ || sqlite3_db_readonly(db_, "main") == 1; }

void Database::Check(int rc, const std::string& what) const {
  if (rc == SQLITE_OK || rc == SQLITE_ROW || rc == SQLITE_DONE) return;
  // The code's own text only when it adds to the message ("database or
  // disk is full" is both).
  const std::string detail = sqlite3_errmsg(db_), code = sqlite3_errstr(rc);
  // The statement's SQL ("running SELECT ...") helps with a bug, not with a
  // damaged file or a full disk: users get what was being done.
  const bool sql = what.rfind("running ", 0) == 0 || what.rfind("preparing ", 0) == 0;
  const bool bug = (rc & 0xff) == SQLITE_ERROR || (rc & 0xff) == SQLITE_CONSTRAINT ||
                   (rc & 0xff) == SQLITE_MISUSE || (rc & 0xff) == SQLITE_RANGE;
  const std::string message = StrCat(path_,
                                     ": ",
                                     sql && !bug ? "reading or writing the store" : what,
                                     ": ",
                                     detail,
                                     detail == code ? "" : StrCat(" (", code, ")"));
  switch (rc & 0xff) {
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
    case SQLITE_FORMAT:
      throw InputError(message);
    case SQLITE_FULL:
    case SQLITE_READONLY:
      throw OutputError(message);
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_PERM:
    case SQLITE_NOMEM:
      if (read_only()) throw InputError(message);
      throw OutputError(message);
    default:
      throw CheckError(message);
  }
}

void Database::Exec(const std::string& sql, const std::string& what) {
  Check(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr), what);
}

Statement::Statement(Database& db, const std::string& sql) : db_(&db) {
  db.Check(sqlite3_prepare_v3(db.get(),
                              sql.c_str(),
                              static_cast<int>(sql.size()),
                              SQLITE_PREPARE_PERSISTENT,
                              &stmt_,
                              nullptr),
           StrCat("preparing ", sql));
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Cursor::Cursor(Statement& statement) : statement_(statement), stmt_(statement.get()) {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

Cursor::~Cursor() { sqlite3_reset(stmt_); }

Cursor& Cursor::Bind(int param, int64_t value) {
  statement_.db().Check(sqlite3_bind_int64(stmt_, param, value), "binding");
  return *this;
}

Cursor& Cursor::Bind(int param, double value) {
  statement_.db().Check(sqlite3_bind_double(stmt_, param, value), "binding");
  return *this;
}

Cursor& Cursor::Bind(int param, const std::string& value) {
  statement_.db().Check(
      sqlite3_bind_text(
          stmt_, param, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT),
      "binding");
  return *this;
}

Cursor& Cursor::Bind(int param, const std::vector<uint8_t>& blob) {
  if (blob.empty()) return BindNull(param);
  statement_.db().Check(
      sqlite3_bind_blob(stmt_, param, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT),
      "binding");
  return *this;
}

Cursor& Cursor::BindPointer(int param, const void* pointer, const char* type) {
  statement_.db().Check(
      sqlite3_bind_pointer(stmt_, param, const_cast<void*>(pointer), type, nullptr), "binding");
  return *this;
}

Cursor& Cursor::BindNull(int param) {
  statement_.db().Check(sqlite3_bind_null(stmt_, param), "binding");
  return *this;
}

bool Cursor::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  statement_.db().Check(rc, StrCat("running ", sqlite3_sql(stmt_)));
  return false;
}

void Cursor::Run() {
  while (Step()) {
  }
}

bool Cursor::IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

int64_t Cursor::Int(int col) const { return sqlite3_column_int64(stmt_, col); }

double Cursor::Double(int col) const { return sqlite3_column_double(stmt_, col); }

std::string Cursor::Text(int col) const { return std::string(TextView(col)); }

std::string_view Cursor::TextView(int col) const {
  const auto* text = sqlite3_column_text(stmt_, col);
  if (text == nullptr) return {};
  return std::string_view(reinterpret_cast<const char*>(text),
                          static_cast<size_t>(sqlite3_column_bytes(stmt_, col)));
}

const uint8_t* Cursor::Blob(int col, size_t* size) const {
  const auto* data = static_cast<const uint8_t*>(sqlite3_column_blob(stmt_, col));
  *size = static_cast<size_t>(sqlite3_column_bytes(stmt_, col));
  return data;
}

Transaction::Transaction(Database& db) : db_(db) {
  db_.Exec("BEGIN IMMEDIATE", "starting a write transaction");
}

Transaction::~Transaction() {
  // SQLite rolls back by itself after some errors (SQLITE_FULL among them);
  // only an open transaction can be rolled back.
  if (!done_ && !sqlite3_get_autocommit(db_.get())) {
    sqlite3_exec(db_.get(), "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

void Transaction::Commit() {
  db_.Exec("COMMIT", "committing");
  done_ = true;
}

}  // namespace survey::store::internal
