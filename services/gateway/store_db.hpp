#pragma once
// The gateway store's two SQLite connections (store.hpp): one that writes, guarded by a mutex,
// and one that reads, so that a query never waits for a position batch. Every write of the
// store goes through Write(), which keeps disk_full() true to what store.hpp promises.

#include <atomic>
#include <mutex>
#include <type_traits>
#include <utility>

#include "base/result.hpp"
#include "messages/row_major.hpp"
#include "sqlite/sqlite.hpp"

namespace ldst::gateway {

class StoreDb {
 public:
  StoreDb(sqlite::Database writer, sqlite::Database reader)
      : writer_(std::move(writer)), reader_(std::move(reader)) {}

  /// Runs write(writer) under the write lock, the one way the store writes, and returns what it
  /// returned (a Status or a Result). Afterwards disk_full() says whether it failed because the
  /// disk (or the file-size limit) is full: set when its first failing SQLite call was
  /// SQLITE_FULL, cleared when it succeeded, and cleared too when it failed otherwise.
  template <typename WriteFn>
  auto Write(WriteFn&& write) -> std::invoke_result_t<WriteFn, sqlite::Database&> {
    std::lock_guard<std::mutex> lock(write_mutex_);
    writer_.ClearFailure();
    auto result = std::forward<WriteFn>(write)(writer_);
    disk_full_.store(!StatusOf(result).ok() && writer_.FailedOnFullDisk());
    return result;
  }

  /// Runs read(reader) under the read lock and returns what it returned.
  template <typename ReadFn>
  auto Read(ReadFn&& read) -> std::invoke_result_t<ReadFn, sqlite::Database&> {
    std::lock_guard<std::mutex> lock(read_mutex_);
    return std::forward<ReadFn>(read)(reader_);
  }

  /// Whether the last Write() failed on a full disk.
  bool disk_full() const { return disk_full_.load(); }

 private:
  static const Status& StatusOf(const Status& status) { return status; }
  template <typename T>
  static Status StatusOf(const Result<T>& result) {
    return result.status();
  }

  std::mutex write_mutex_;  // guards writer_ and the statements prepared on it
  sqlite::Database writer_;
  std::mutex read_mutex_;  // guards reader_
  sqlite::Database reader_;
  std::atomic<bool> disk_full_{false};
};

/// A stored square matrix (a row-major BLOB of doubles) into `m`; zeros when the BLOB has
/// another size.
template <typename Matrix>
void ColumnMatrix(const sqlite::Statement& s, int column, Matrix* m) {
  double flat[Matrix::SizeAtCompileTime];
  if (s.ColumnDoubles(column, flat, Matrix::SizeAtCompileTime))
    msg::FromRowMajor(flat, m);
  else
    m->setZero();
}

}  // namespace ldst::gateway
