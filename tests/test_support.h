// Helpers shared by the tests: locations of real data, temporary folders.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace survey::testing {

// The real imagery folder: $SURVEY_DATA_DIR, else the CMake setting
// SURVEY_DATA_DIR (default ../shared/data beside the source tree).
inline std::string DataDir() {
  if (const char* env = std::getenv("SURVEY_DATA_DIR")) return env;
  return SURVEY_DATA_DIR;
}

// Path of a file under DataDir(), or "" if it does not exist.
inline std::string DataFile(const std::string& relative) {
  std::filesystem::path p = std::filesystem::path(DataDir()) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

// A fresh temporary folder for one test, removed by the destructor.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The process id keeps concurrent runs (two build trees, ctest -j) apart.
    std::string name = std::string("survey_") + (info ? info->test_suite_name() : "t") + "_" +
                       (info ? info->name() : "x") + "_" + std::to_string(::getpid());
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    if (!std::getenv("SURVEY_KEEP_TEST_OUTPUT")) std::filesystem::remove_all(path_);
  }
  std::string Path(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Files beside `path` that are its temporaries (util/atomic_file.h names
// them `.<name>.*`) or its old-style `<path>.partial*`: what a failed or
// killed write may leave behind.
inline int TemporariesOf(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string hidden = "." + p.filename().string() + ".";
  const std::string partial = p.filename().string() + ".partial";
  int n = 0;
  std::error_code ec;
  const std::filesystem::path folder = p.has_parent_path() ? p.parent_path() : ".";
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    n += name.rfind(hidden, 0) == 0 || name.rfind(partial, 0) == 0;
  }
  return n;
}

}  // namespace survey::testing

// Skips the test with a message when a real-data file is missing.
#define SURVEY_REQUIRE_DATA(var, relative)                                                       \
  const std::string var = ::survey::testing::DataFile(relative);                                 \
  if (var.empty()) {                                                                             \
    GTEST_SKIP() << "real data not found: " << ::survey::testing::DataDir() << "/" << (relative) \
                 << " (set SURVEY_DATA_DIR)";                                                    \
  }
