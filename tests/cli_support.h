// Running the real `survey` binary from tests: exit code, stdout, stderr.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "test_support.h"

namespace survey::testing {

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

// The bytes of a file, text or binary ("" if it cannot be read).
inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `survey ARGS` (SURVEY_BINARY), capturing stdout and stderr through
// files in `tmp`; `shell_prefix` runs first in the same shell (e.g. a ulimit).
inline CliResult RunSurvey(const std::string& args,
                           const TempDir& tmp,
                           const std::string& shell_prefix = "") {
  const std::string out = tmp.Path("stdout.txt"), err = tmp.Path("stderr.txt");
  const std::string cmd =
      shell_prefix + std::string(SURVEY_BINARY) + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

// Exactly one line on stderr, "survey: error: ...", containing `fragment`.
inline void ExpectOneErrorLine(const CliResult& r, const std::string& fragment) {
  EXPECT_EQ(r.err.rfind("survey: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << "missing '" << fragment << "' in " << r.err;
}

}  // namespace survey::testing
