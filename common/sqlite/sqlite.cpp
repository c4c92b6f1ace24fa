#include "sqlite/sqlite.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "base/status_macros.hpp"

namespace ldst::sqlite {
namespace {

Status Error(sqlite3* db, int code, std::string_view what) {
  const char* message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(code);
  const StatusCode status = code == SQLITE_BUSY || code == SQLITE_LOCKED ? StatusCode::kUnavailable
                            : code == SQLITE_CONSTRAINT ? StatusCode::kFailedPrecondition
                                                        : StatusCode::kIoError;
  return {status, "sqlite: " + std::string(what) + ": " + message};
}

// Keeps the first failure since the connection's ClearFailure() (Database::first_failure).
void NoteFailure(int* first_failure, int rc) {
  if (first_failure != nullptr && *first_failure == SQLITE_OK) *first_failure = rc & 0xff;
}

}  // namespace

Statement::Statement(Statement&& other) noexcept
    : stmt_(std::exchange(other.stmt_, nullptr)),
      db_(other.db_),
      first_failure_(other.first_failure_),
      sql_(std::move(other.sql_)),
      bind_error_(other.bind_error_) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    if (stmt_ != nullptr) sqlite3_finalize(stmt_);
    stmt_ = std::exchange(other.stmt_, nullptr);
    db_ = other.db_;
    first_failure_ = other.first_failure_;
    sql_ = std::move(other.sql_);
    bind_error_ = other.bind_error_;
  }
  return *this;
}

Statement::~Statement() {
  if (stmt_ != nullptr) sqlite3_finalize(stmt_);
}

Statement& Statement::Bind(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(stmt_, index, value);
  if (rc != SQLITE_OK && bind_error_ == SQLITE_OK) bind_error_ = rc;
  return *this;
}

Statement& Statement::Bind(int index, double value) {
  const int rc = sqlite3_bind_double(stmt_, index, value);
  if (rc != SQLITE_OK && bind_error_ == SQLITE_OK) bind_error_ = rc;
  return *this;
}

Statement& Statement::Bind(int index, std::string_view text) {
  const int rc =
      sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
  if (rc != SQLITE_OK && bind_error_ == SQLITE_OK) bind_error_ = rc;
  return *this;
}

Statement& Statement::BindBlob(int index, const void* data, std::size_t size) {
  const int rc = sqlite3_bind_blob(stmt_, index, data, static_cast<int>(size), SQLITE_TRANSIENT);
  if (rc != SQLITE_OK && bind_error_ == SQLITE_OK) bind_error_ = rc;
  return *this;
}

Statement& Statement::BindNull(int index) {
  const int rc = sqlite3_bind_null(stmt_, index);
  if (rc != SQLITE_OK && bind_error_ == SQLITE_OK) bind_error_ = rc;
  return *this;
}

Result<bool> Statement::Step() {
  const int rc = bind_error_ != SQLITE_OK ? bind_error_ : sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  NoteFailure(first_failure_, rc);
  return Error(db_, rc, bind_error_ != SQLITE_OK ? "bind in " + sql_ : sql_);
}

Status Statement::Run() {
  Result<bool> step = Step();
  while (step.ok() && *step) step = Step();
  Reset();
  return step.status();
}

void Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  bind_error_ = SQLITE_OK;
}

std::int64_t Statement::ColumnInt(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::ColumnDouble(int column) const { return sqlite3_column_double(stmt_, column); }
std::string Statement::ColumnText(int column) const {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
  return text != nullptr
             ? std::string(text, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)))
             : std::string();
}
std::string Statement::ColumnBlob(int column) const {
  const auto* data = static_cast<const char*>(sqlite3_column_blob(stmt_, column));
  return data != nullptr
             ? std::string(data, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)))
             : std::string();
}
bool Statement::ColumnIsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

Result<Database> Database::Open(const std::string& path, bool durable, std::int64_t max_pages) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(
      path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    Status error = Error(db, rc, "open " + path);
    sqlite3_close(db);
    return error;
  }
  Database database(db, path);
  sqlite3_busy_timeout(db, 5000);
  LDST_RETURN_IF_ERROR(
      database.Exec(std::string("PRAGMA journal_mode=WAL; PRAGMA foreign_keys=ON; PRAGMA "
                                "synchronous=") +
                    (durable ? "FULL;" : "NORMAL;")));
  if (max_pages > 0)
    LDST_RETURN_IF_ERROR(database.Exec("PRAGMA max_page_count = " + std::to_string(max_pages)));
  return database;
}

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)),
      path_(std::move(other.path_)),
      first_failure_(std::move(other.first_failure_)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    if (db_ != nullptr) sqlite3_close(db_);
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
    first_failure_ = std::move(other.first_failure_);
  }
  return *this;
}

Database::~Database() {
  if (db_ != nullptr) sqlite3_close(db_);
}

Status Database::Exec(const std::string& sql) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
  if (rc == SQLITE_OK) return Status::Ok();
  NoteFailure(first_failure_.get(), rc);
  Status error{rc == SQLITE_BUSY ? StatusCode::kUnavailable : StatusCode::kIoError,
               "sqlite: " + sql.substr(0, 80) + ": " + (message ? message : sqlite3_errstr(rc))};
  sqlite3_free(message);
  return error;
}

Result<Statement> Database::Prepare(const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &stmt, nullptr);
  if (rc != SQLITE_OK) {
    NoteFailure(first_failure_.get(), rc);
    return Error(db_, rc, "prepare " + sql);
  }
  return Statement(stmt, db_, first_failure_.get(), sql);
}

std::int64_t Database::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }
std::int64_t Database::Changes() const { return sqlite3_changes64(db_); }
Status Database::Begin() { return Exec("BEGIN IMMEDIATE"); }
Status Database::Commit() { return Exec("COMMIT"); }
Status Database::Rollback() { return Exec("ROLLBACK"); }

Result<Transaction> Transaction::Begin(Database& db) {
  LDST_RETURN_IF_ERROR(db.Begin());
  return Transaction(&db);
}

Transaction::~Transaction() {
  if (db_ != nullptr && db_->InTransaction()) (void)db_->Rollback();
}

Status Transaction::Commit() {
  Database* db = std::exchange(db_, nullptr);
  if (db == nullptr) return FailedPrecondition("transaction already finished");
  Status status = db->Commit();
  // A failed COMMIT (SQLITE_FULL, SQLITE_BUSY, ...) may leave the transaction open: end it, so
  // the connection's next BEGIN works (unless SQLite rolled it back already).
  if (!status.ok() && db->InTransaction()) (void)db->Rollback();
  return status;
}

bool Statement::ColumnDoubles(int column, double* out, std::size_t count) const {
  const std::string blob = ColumnBlob(column);
  if (blob.size() != count * sizeof(double)) return false;
  std::memcpy(out, blob.data(), blob.size());
  return true;
}

Status Database::ApplySchema(std::string_view schema, int version, std::int32_t application_id) {
  std::int64_t found = 0;
  {
    LDST_ASSIGN_OR_RETURN(Statement pragma, Prepare("PRAGMA user_version"));
    LDST_ASSIGN_OR_RETURN(const bool row, pragma.Step());
    if (row) found = pragma.ColumnInt(0);
  }
  if (found != 0 && found != version) {
    return FailedPrecondition(path_ + ": store schema version " + std::to_string(found) +
                              " is not this build's " + std::to_string(version) +
                              " (no migration exists)");
  }
  const std::string stamp = application_id == 0
                                ? std::string()
                                : ";PRAGMA application_id = " + std::to_string(application_id);
  return Exec("BEGIN IMMEDIATE;" + std::string(schema) + stamp +
              ";PRAGMA user_version = " + std::to_string(version) + "; COMMIT;");
}

namespace {

struct FileFacts {
  std::int64_t application_id = 0;
  std::int64_t user_version = 0;
  std::vector<std::string> tables;
};

Result<std::int64_t> Pragma(sqlite3* db, const char* sql) {
  sqlite3_stmt* stmt = nullptr;
  int rc = sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr);
  std::int64_t value = 0;
  if (rc == SQLITE_OK) rc = sqlite3_step(stmt);
  if (rc == SQLITE_ROW) value = sqlite3_column_int64(stmt, 0);
  sqlite3_finalize(stmt);
  if (rc != SQLITE_ROW) return Error(db, rc, sql);
  return value;
}

// Read-only: the connection is opened with SQLITE_OPEN_READONLY and only reads.
Result<FileFacts> ReadFacts(const std::string& path) {
  sqlite3* db = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    Status error = Error(db, rc, "open " + path);
    sqlite3_close(db);
    return error;
  }
  FileFacts facts;
  sqlite3_stmt* stmt = nullptr;
  rc = sqlite3_prepare_v2(db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name",
                          -1, &stmt, nullptr);
  if (rc == SQLITE_OK) {
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW)
      facts.tables.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)));
  }
  sqlite3_finalize(stmt);
  Status status = rc == SQLITE_DONE ? Status::Ok() : Error(db, rc, "read the schema");
  if (status.ok()) {
    Result<std::int64_t> id = Pragma(db, "PRAGMA application_id");
    Result<std::int64_t> version = Pragma(db, "PRAGMA user_version");
    status = !id.ok() ? id.status() : !version.ok() ? version.status() : Status::Ok();
    if (status.ok()) {
      facts.application_id = *id;
      facts.user_version = *version;
    }
  }
  sqlite3_close(db);
  if (!status.ok()) return status;
  return facts;
}

}  // namespace

Status CheckStoreFile(const std::string& path, const StoreIdentity& identity) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size == 0) return Status::Ok();  // missing (created) or empty (initialised)
  Result<FileFacts> facts = ReadFacts(path);
  if (!facts.ok()) {
    return FailedPrecondition(fmt::format(
        "not a usable SQLite database ({}); refusing to open it as the {} (the file is left as it "
        "is)",
        facts.status().message(), identity.what));
  }
  const bool empty = facts->tables.empty() && facts->user_version == 0;
  const bool version_ok = std::find(identity.versions.begin(), identity.versions.end(),
                                    facts->user_version) != identity.versions.end();
  const bool marked = std::find(facts->tables.begin(), facts->tables.end(),
                                identity.marker_table) != facts->tables.end();
  if (empty || (facts->application_id == identity.application_id && version_ok) ||
      (facts->application_id == 0 && version_ok && marked))
    return Status::Ok();
  if (facts->application_id == identity.application_id) {
    return FailedPrecondition(fmt::format(
        "{} schema version {} is not one this build reads ({}); refusing to open it (the file is "
        "left as it is)",
        identity.what, facts->user_version, fmt::join(identity.versions, ", ")));
  }
  return FailedPrecondition(fmt::format(
      "not a {} (application_id {}, user_version {}, tables [{}]; a {} has application_id {} and "
      "user_version {}); refusing to open it (the file is left as it is)",
      identity.what, facts->application_id, facts->user_version, fmt::join(facts->tables, ", "),
      identity.what, identity.application_id, fmt::join(identity.versions, " or ")));
}

}  // namespace ldst::sqlite
