#pragma once
// A thin RAII layer over SQLite 3 for the services' embedded stores: errors as Status values
// that carry SQLite's message and the statement, WAL journal, prepared statements, transactions.
//
// Written here over the C API rather than taken from a C++ wrapper because the stores need only
// this much, and what they need must be exact: errors as Status (never exceptions across a
// service's boundary), doubles and double arrays stored bit-exact (BindDoubles/ColumnDoubles:
// a covariance read back equals the one written), and the schema version checked on open.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <sqlite3.h>

#include "base/result.hpp"

namespace ldst::sqlite {

class Statement {
 public:
  Statement() = default;
  Statement(Statement&&) noexcept;
  Statement& operator=(Statement&&) noexcept;
  ~Statement();

  // Bind by 1-based index. Return *this so binds chain; errors surface at Step().
  Statement& Bind(int index, std::int64_t value);
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view text);
  Statement& BindBlob(int index, const void* data, std::size_t size);
  Statement& BindNull(int index);
  /// Binds `count` doubles as one BLOB (native IEEE-754, the stores' layout for arrays).
  Statement& BindDoubles(int index, const double* values, std::size_t count) {
    return BindBlob(index, values, count * sizeof(double));
  }

  /// Runs one step: true when a row is ready, false when done.
  Result<bool> Step();
  /// Steps to completion (for INSERT/UPDATE/DELETE), then resets for reuse.
  Status Run();
  /// Resets bindings and state for reuse.
  void Reset();

  /// Steps through every remaining row, calling on_row(*this) for each; an on_row that returns
  /// a Status stops the walk at its first error, which is returned.
  template <typename OnRow>
  Status ForEachRow(OnRow&& on_row) {
    for (Result<bool> row = Step();; row = Step()) {
      if (!row.ok()) return row.status();
      if (!*row) return Status::Ok();
      if constexpr (std::is_same_v<std::invoke_result_t<OnRow, const Statement&>, Status>) {
        if (Status s = on_row(static_cast<const Statement&>(*this)); !s.ok()) return s;
      } else {
        on_row(static_cast<const Statement&>(*this));
      }
    }
  }
  /// Every remaining row, each made by row_of(*this); `expected_rows` reserves room.
  template <typename RowOf>
  auto Rows(RowOf&& row_of, std::size_t expected_rows = 0)
      -> Result<std::vector<std::invoke_result_t<RowOf, const Statement&>>> {
    std::vector<std::invoke_result_t<RowOf, const Statement&>> out;
    out.reserve(expected_rows);
    if (Status s = ForEachRow([&](const Statement& r) { out.push_back(row_of(r)); }); !s.ok())
      return s;
    return out;
  }

  std::int64_t ColumnInt(int column) const;
  double ColumnDouble(int column) const;
  std::string ColumnText(int column) const;
  std::string ColumnBlob(int column) const;
  bool ColumnIsNull(int column) const;
  /// Copies a BLOB column that holds exactly `count` doubles into `out`; false (and `out`
  /// untouched) when its size differs.
  bool ColumnDoubles(int column, double* out, std::size_t count) const;

 private:
  friend class Database;
  Statement(sqlite3_stmt* stmt, sqlite3* db, int* first_failure, std::string sql)
      : stmt_(stmt), db_(db), first_failure_(first_failure), sql_(std::move(sql)) {}
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
  int* first_failure_ = nullptr;  // the connection's (Database::first_failure_)
  std::string sql_;
  int bind_error_ = SQLITE_OK;
};

class Database {
 public:
  /// Opens (creating) the file with WAL journaling, synchronous=NORMAL (FULL when durable is
  /// true), foreign keys on and a busy timeout. ":memory:" is allowed for tests.
  /// `max_pages` > 0 caps the file (PRAGMA max_page_count): a write that would grow it beyond
  /// fails with SQLITE_FULL, as on a full disk.
  static Result<Database> Open(const std::string& path, bool durable = true,
                               std::int64_t max_pages = 0);

  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;
  ~Database();

  /// Runs one or more statements without results (schema, pragmas).
  Status Exec(const std::string& sql);
  Result<Statement> Prepare(const std::string& sql);
  std::int64_t LastInsertRowId() const;
  /// The primary result code (SQLITE_FULL, SQLITE_IOERR, ...) of the first call on this
  /// connection that failed (Exec, Prepare, Begin/Commit/Rollback, a Step or Run of one of its
  /// statements) since the open or ClearFailure(); SQLITE_OK when none did. What follows
  /// it (the ROLLBACK of the failed transaction, failing or not) leaves it as it is: it names
  /// the cause of a failed write.
  int first_failure() const { return *first_failure_; }
  void ClearFailure() { *first_failure_ = SQLITE_OK; }
  /// first_failure() is SQLITE_FULL: the disk (or the file-size limit, max_pages) is full.
  bool FailedOnFullDisk() const { return first_failure() == SQLITE_FULL; }
  /// A transaction is open (BEGIN without its COMMIT or ROLLBACK yet).
  bool InTransaction() const { return sqlite3_get_autocommit(db_) == 0; }
  std::int64_t Changes() const;

  /// Creates what `schema` (CREATE ... IF NOT EXISTS statements) describes and stamps the file
  /// with `version` (PRAGMA user_version) and, when not 0, `application_id` (PRAGMA
  /// application_id), in one transaction. A file stamped with another version is refused with
  /// FailedPrecondition naming both: a store migrates an older file before it calls this
  /// (gateway/store_schema.cpp does).
  Status ApplySchema(std::string_view schema, int version, std::int32_t application_id = 0);

  /// BEGIN IMMEDIATE / COMMIT / ROLLBACK.
  Status Begin();
  Status Commit();
  Status Rollback();

  const std::string& path() const { return path_; }

 private:
  Database(sqlite3* db, std::string path)
      : db_(db), path_(std::move(path)), first_failure_(std::make_unique<int>(SQLITE_OK)) {}
  sqlite3* db_ = nullptr;
  std::string path_;
  // On the heap: its statements point at it, and it stays where it is when the Database moves.
  std::unique_ptr<int> first_failure_;
};

/// What a store's file must look like to be opened as that store (CheckStoreFile).
struct StoreIdentity {
  std::string_view what;          ///< "gateway store", for messages
  std::int32_t application_id;    ///< PRAGMA application_id the store stamps its files with
  std::vector<int> versions;      ///< PRAGMA user_version values it opens (migrations incl.)
  std::string_view marker_table;  ///< a table only this store has (files from before the id)
};

/// Checks, without writing anything (read-only connection, no journal-mode change), that `path`
/// is missing, empty, an empty SQLite database, or a database of `identity`: its
/// application_id, or application_id 0 with an accepted user_version and the marker table.
/// Anything else (not SQLite, corrupt header, another application's or another store's
/// database) is FailedPrecondition saying what was found (callers add the path); file untouched.
/// Call it before Database::Open, which switches the file to WAL.
Status CheckStoreFile(const std::string& path, const StoreIdentity& identity);

/// A transaction that rolls back unless committed (a COMMIT that fails rolls back too).
class Transaction {
 public:
  static Result<Transaction> Begin(Database& db);
  Transaction(Transaction&& other) noexcept : db_(other.db_) { other.db_ = nullptr; }
  Transaction& operator=(Transaction&&) = delete;
  ~Transaction();
  Status Commit();

 private:
  explicit Transaction(Database* db) : db_(db) {}
  Database* db_;
};

}  // namespace ldst::sqlite
