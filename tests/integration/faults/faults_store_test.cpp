// Store faults of issue 11, with the real ldst-gateway and ldst-calibration processes:
// - a corrupt or foreign database file: each service started on it exits with a clear error
//   (exit code 1, the file named, "refusing to open it") and leaves the file as it was (same
//   bytes, no -wal/-shm beside it);
// - a full disk: the gateway's store on a 2 MiB tmpfs filled by a ballast file; API writes fail
//   (CreateReferencePoint and CreateCalibrationRun) with RESOURCE_EXHAUSTED and a
//   store_write_failed log line (disk_full true), reads keep working, and writing resumes when
//   the ballast is removed. Needs root (mount); skipped with the reason
//   otherwise.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include <sys/mount.h>

#include "base/exit_codes.hpp"
#include "gateway_test_support.hpp"
#include "sqlite/sqlite.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

bool StepsToRow(sqlite::Statement& s) {
  Result<bool> row = s.Step();
  return row.ok() && *row;
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteAll(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// An SQLite file made by `sql` (rollback journal, as another application would leave it).
void MakeDatabase(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
      << (error != nullptr ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

struct BadFile {
  std::string name;
  std::function<void(const fs::path&)> make;
};

std::vector<BadFile> BadFiles() {
  return {
      {"random-bytes",
       [](const fs::path& p) {
         std::mt19937 rng(7);
         std::string bytes(8192, '\0');
         for (char& c : bytes) c = static_cast<char>(rng());
         WriteAll(p, bytes);
       }},
      {"damaged-header",
       [](const fs::path& p) {
         MakeDatabase(p, "CREATE TABLE target_positions (x); PRAGMA user_version = 2;");
         std::string bytes = ReadAll(p);
         std::memset(bytes.data(), 'X', 16);  // "SQLite format 3\0" overwritten
         WriteAll(p, bytes);
       }},
      {"foreign-application",
       [](const fs::path& p) {
         MakeDatabase(p,
                      "CREATE TABLE photos (id INTEGER PRIMARY KEY, jpeg BLOB); INSERT INTO photos "
                      "(jpeg) VALUES (x'ffd8'); PRAGMA user_version = 3;");
       }},
      {"gateway-store",  // a real store, but not the calibration service's
       [](const fs::path& p) {
         MakeDatabase(p,
                      "CREATE TABLE target_positions (x); PRAGMA application_id = 1279546183; "
                      "PRAGMA user_version = 2;");
       }},
      {"calibration-store",  // and the other way round (schema 1, before application ids)
       [](const fs::path& p) {
         MakeDatabase(p, "CREATE TABLE reference_sightings (x); PRAGMA user_version = 1;");
       }},
  };
}

TEST(FaultsStore, EachServiceRefusesACorruptOrForeignDatabaseAndLeavesItUntouched) {
  TempDir dir;
  const int domain = RandomDomain();
  struct Service {
    std::string name;
    std::string binary;
    std::string own_kind;  // the bad file that is this service's own store kind (skipped)
  };
  for (const Service& service :
       {Service{"gateway", test_paths::kGateway, "gateway-store"},
        Service{"calibration", test_paths::kCalibration, "calibration-store"}}) {
    for (const BadFile& bad : BadFiles()) {
      if (bad.name == service.own_kind) continue;
      SCOPED_TRACE(service.name + " on " + bad.name);
      const fs::path db = dir / (service.name + "-" + bad.name + ".db");
      bad.make(db);
      const std::string before = ReadAll(db);
      std::vector<std::string> args = {"--db", db.string(), "--domain", std::to_string(domain)};
      if (service.name == "gateway") args.insert(args.end(), {"--listen", "127.0.0.1:0"});
      auto p =
          ChildProcess::Start(service.binary, args, dir / (service.name + "-" + bad.name), false);
      ASSERT_TRUE(p != nullptr);
      const int code = p->Wait(20s);
      const std::string err = p->Stderr();
      std::printf("faults_store: %s on %s: exit %d: %s", service.name.c_str(), bad.name.c_str(),
                  code, err.substr(0, 400).c_str());
      EXPECT_EQ(code, kExitFailed) << err;
      EXPECT_NE(err.find(db.string()), std::string::npos) << err;
      EXPECT_NE(err.find("refusing to open it"), std::string::npos) << err;
      EXPECT_EQ(ReadAll(db), before) << "the file was changed";
      EXPECT_FALSE(fs::exists(db.string() + "-wal"));
      EXPECT_FALSE(fs::exists(db.string() + "-shm"));
      EXPECT_FALSE(fs::exists(db.string() + "-journal"));
    }
  }
}

/// A tmpfs of `size` mounted at `path` for the test's lifetime.
class TmpfsMount {
 public:
  TmpfsMount(const fs::path& path, const std::string& size) : path_(path) {
    fs::create_directories(path_);
    const std::string options = "size=" + size + ",mode=0755";
    if (::mount("tmpfs", path_.c_str(), "tmpfs", 0, options.c_str()) == 0) {
      mounted_ = true;
    } else {
      error_ = std::strerror(errno);
    }
  }
  ~TmpfsMount() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
  }
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }

 private:
  fs::path path_;
  bool mounted_ = false;
  std::string error_;
};

/// Fills the file system of `path` with a file of that name; its size.
std::size_t Fill(const fs::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return 0;
  const std::string block(4096, 'b');
  std::size_t written = 0;
  while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) written += block.size();
  std::fclose(f);
  return written;
}

grpc::Status CreatePoint(GatewayHandle& g, int i) {
  v1::CreateReferencePointRequest request;
  request.set_reference_point_id("ref-" + std::to_string(i));
  request.mutable_reference_point()->set_lat_deg(45.0 + 1e-4 * i);
  request.mutable_reference_point()->set_lon_deg(7.0);
  request.mutable_reference_point()->set_height_m(300.0);
  request.mutable_reference_point()->set_sigma_m(0.02);
  v1::ReferencePoint created;
  return g.stub->CreateReferencePoint(Ctx().get(), request, &created);
}

/// A collect-mode run of tracker t1 (no calibration service takes it: it stays PENDING).
grpc::Status CreateRun(GatewayHandle& g) {
  v1::CreateCalibrationRunRequest request;
  request.set_parent("trackers/t1");
  request.mutable_calibration_run()->set_model(v1::ATTITUDE_MODEL_TILT);
  request.mutable_calibration_run()->mutable_collect()->set_count(50);
  request.mutable_calibration_run()->mutable_collect()->mutable_timeout()->set_seconds(60);
  v1::CalibrationRun run;
  return g.stub->CreateCalibrationRun(Ctx().get(), request, &run);
}

std::size_t ListRuns(GatewayHandle& g, grpc::Status* status) {
  v1::ListCalibrationRunsRequest request;
  request.set_parent("trackers/t1");
  request.set_page_size(100);
  v1::ListCalibrationRunsResponse response;
  *status = g.stub->ListCalibrationRuns(Ctx().get(), request, &response);
  return static_cast<std::size_t>(response.calibration_runs_size());
}

std::size_t ListPoints(GatewayHandle& g, grpc::Status* status) {
  v1::ListReferencePointsRequest request;
  request.set_page_size(1000);
  v1::ListReferencePointsResponse response;
  *status = g.stub->ListReferencePoints(Ctx().get(), request, &response);
  return static_cast<std::size_t>(response.reference_points_size());
}

TEST(FaultsStore, AFullDiskFailsWritesWithResourceExhaustedKeepsReadsAndRecovers) {
  TempDir dir;
  TmpfsMount disk(dir / "disk", "2m");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root): " << disk.error();
  GatewayHandle g = StartGateway(dir.path(), RandomDomain(), dir / "disk" / "gateway.db");
  ASSERT_NE(g.port, 0);
  int next = 0;
  for (; next < 5; ++next) ASSERT_TRUE(CreatePoint(g, next).ok());

  const std::size_t ballast = Fill(dir / "disk" / "ballast");
  ASSERT_GT(ballast, 0u);
  // Writes now fail, with RESOURCE_EXHAUSTED (SQLite may still fit one in a free page).
  grpc::Status write;
  int failed = 0, succeeded_full = 0;
  for (int tries = 0; tries < 50 && failed < 3; ++tries) {
    write = CreatePoint(g, next++);
    if (write.ok()) {
      ++succeeded_full;
      continue;
    }
    ++failed;
    EXPECT_EQ(write.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << write.error_message();
  }
  EXPECT_EQ(failed, 3) << "writes kept succeeding on a full disk";
  // Reads keep working, and show what was acknowledged.
  grpc::Status read;
  const std::size_t listed = ListPoints(g, &read);
  EXPECT_TRUE(read.ok()) << read.error_message();
  EXPECT_EQ(listed, static_cast<std::size_t>(5 + succeeded_full));
  // A calibration run cannot be committed either: refused the same way, nothing left reserved.
  const grpc::Status run = CreateRun(g);
  EXPECT_EQ(run.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << run.error_message();
  EXPECT_EQ(ListRuns(g, &read), 0u);
  EXPECT_TRUE(read.ok()) << read.error_message();
  // The log says why.
  EXPECT_TRUE(Eventually(
      [&] {
        const std::string err = g.process->Stderr();
        return err.find("store_write_failed") != std::string::npos &&
               err.find("\"disk_full\":true") != std::string::npos;
      },
      5s))
      << g.process->Stderr();

  // Space returns: writing resumes.
  fs::remove(dir / "disk" / "ballast");
  const auto freed = std::chrono::steady_clock::now();
  grpc::Status resumed;
  ASSERT_TRUE(Eventually([&] { return (resumed = CreatePoint(g, next++)).ok(); }, 10s))
      << resumed.error_message();
  const double resume_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - freed).count();
  EXPECT_EQ(ListPoints(g, &read), static_cast<std::size_t>(5 + succeeded_full + 1));
  // The tracker was not left reserved by the refused run: a run is accepted now.
  const grpc::Status run_after = CreateRun(g);
  EXPECT_TRUE(run_after.ok()) << run_after.error_message();
  EXPECT_EQ(ListRuns(g, &read), 1u);
  std::printf(
      "faults_disk: tmpfs 2 MiB, ballast %zu bytes; writes on the full disk: %d "
      "RESOURCE_EXHAUSTED, %d fitted; reads ok; first write after freeing space after "
      "%.0f ms\n",
      ballast, failed, succeeded_full, resume_ms);
  EXPECT_EQ(g.Stop(), 0) << g.process->Stderr();
  auto db = sqlite::Database::Open((dir / "disk" / "gateway.db").string());
  ASSERT_TRUE(db.ok());
  auto check = db->Prepare("PRAGMA integrity_check");
  ASSERT_TRUE(check.ok());
  ASSERT_TRUE(StepsToRow(*check));
  EXPECT_EQ(check->ColumnText(0), "ok");
}

}  // namespace
}  // namespace ldst::gateway_test
