#pragma once
// The fixture of the gateway::Store tests (gateway_store_test.cpp, gateway_store_schema_test.cpp):
// a store on a real SQLite file in a temp folder of its own, and the rows the tests write.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gateway/gaps.hpp"
#include "gateway/store.hpp"
#include "messages/messages.hpp"
#include "sqlite/sqlite.hpp"
#include "test_paths.hpp"

namespace ldst::gateway {

namespace fs = std::filesystem;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ldst_gateway_store_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    options_.path = (dir_ / "store.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::unique_ptr<Store> Open() {
    Result<std::unique_ptr<Store>> store = Store::Open(options_, &counters_, nullptr);
    EXPECT_TRUE(store.ok()) << store.status().ToString();
    return store.ok() ? std::move(store).value() : nullptr;
  }
  static PositionRecord P(const std::string& tracker, const std::string& target, std::int64_t stamp,
                          std::uint64_t seq) {
    PositionRecord p;
    p.tracker_id = tracker;
    p.target_id = target;
    p.stamp_ns = stamp;
    p.observation_sequence = seq;
    p.cov_enu_m2(1, 1) = 2.5;
    p.cov_enu_m2(0, 2) = 0.5;  // row-major: index 2 in the blob
    return p;
  }
  // Positions first..last of tracker "t" (targets A and B in turn, stamp = 1000 * seq), each
  // naming its predecessor as positioning does (the first names `previous`), noted by `gaps`,
  // its missing predecessors saved, then queued and committed: the gateway's DDS loop.
  static void QueueChain(Store& store, GapDetector& gaps, std::uint64_t first, std::uint64_t last,
                         std::uint64_t previous, GapDetector::Clock::time_point now) {
    std::vector<PositionRecord> batch;
    for (std::uint64_t seq = first; seq <= last; ++seq) {
      PositionRecord p = P("t", seq % 2 ? "A" : "B", static_cast<std::int64_t>(seq) * 1000, seq);
      p.previous_observation_sequence = seq == first ? previous : seq - 1;
      batch.push_back(p);
    }
    const std::uint64_t mark = store.enqueued();
    for (std::size_t i = 0; i < batch.size(); ++i) gaps.Note(batch[i], mark + i + 1, now);
    ASSERT_TRUE(gaps.Save(store).ok());
    store.EnqueuePositions(&batch);
    store.Flush();
  }
  // A file of schema 5 at options_.path, with what the store of schema 5 wrote
  // (tests/data/gateway/store_v5.sql), then `downgrade` (SQL) run on it.
  void WriteV5File(const std::string& downgrade = "") {
    std::ifstream in(std::string(test_paths::kSourceDir) + "/tests/data/gateway/store_v5.sql");
    ASSERT_TRUE(in.good());
    const std::string sql{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    Result<sqlite::Database> db = sqlite::Database::Open(options_.path);
    ASSERT_TRUE(db.ok()) << db.status().ToString();
    const Status loaded = db->Exec(sql + downgrade);
    ASSERT_TRUE(loaded.ok()) << loaded.ToString();
  }
  // One integer a query on the file at options_.path answers (a PRAGMA, a count).
  std::int64_t FileInt(const std::string& sql) {
    sqlite::Database db = sqlite::Database::Open(options_.path).value();
    sqlite::Statement s = db.Prepare(sql).value();
    EXPECT_TRUE(s.Step().value()) << sql;
    return s.ColumnInt(0);
  }
  // Every page of a query, following the keyset of the last row.
  static std::vector<PositionRow> All(Store& store, PositionQuery q, int page, int* pages) {
    std::vector<PositionRow> out;
    q.limit = page;
    *pages = 0;
    for (;;) {
      std::vector<PositionRow> rows = store.QueryPositions(q).value();
      ++*pages;
      out.insert(out.end(), rows.begin(), rows.end());
      if (static_cast<int>(rows.size()) < page) break;
      q.has_after = true;
      q.after_stamp_ns = rows.back().position.stamp_ns;
      q.after_id = rows.back().id;
    }
    return out;
  }

  fs::path dir_;
  StoreOptions options_;
  service::Counters counters_;
};

}  // namespace ldst::gateway
