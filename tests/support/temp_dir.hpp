#pragma once
// The one temporary directory of the tests and benchmarks: a fresh folder
// "$TMPDIR/ldst-<test name>-XXXXXX" (mkdtemp), removed with its files by the destructor, unless
// the running test failed: then it is kept (the logs of its processes are in it) and its path
// is printed on stderr.

#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

#include <gtest/gtest.h>

namespace ldst::testing {

class TempDir {
 public:
  TempDir() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "ldst-";
    if (info != nullptr) name += std::string(info->test_suite_name()) + "." + info->name() + "-";
    for (char& c : name)
      if (c == '/') c = '_';  // parameterised tests: "Suite/Param.Name/0"
    std::string pattern = (std::filesystem::temp_directory_path() / (name + "XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("mkdtemp " + pattern + ": " + std::strerror(errno));
    path_ = pattern;
  }
  ~TempDir() {
    if (::testing::Test::HasFailure()) {
      std::cerr << "test files kept in " << path_.string() << "\n";
      return;
    }
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// Full path of `name` inside the directory.
  std::filesystem::path operator/(std::string_view name) const { return path_ / name; }
  /// Full path of `name` inside the directory, as text.
  std::string File(std::string_view name) const { return (path_ / name).string(); }
  /// Writes `contents` to `name` and returns its full path.
  std::string Write(std::string_view name, std::string_view contents) const {
    const std::string file = File(name);
    std::ofstream out(file, std::ios::binary);
    out << contents;
    return file;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace ldst::testing
