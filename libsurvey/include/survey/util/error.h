// Error policy (see README "Errors and exit codes").
//
//  1. Programmer error: SURVEY_CHECK(cond) << "context" throws CheckError with
//     file:line. Never aborts.
//  2. Bad user configuration: Options::Check() throws OptionError naming the
//     option and its allowed range.
//  3. Bad data or environment: InputError (unreadable or invalid input),
//     IncompatibleError (a model or store that does not fit the input),
//     OutputError (cannot write a result).
//  4. Expected outcomes on hot paths are result structs, never exceptions.
//
// Every exception derives from survey::Error and carries the process exit code
// the `survey` tool maps it to.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace survey {

// Exit codes of the `survey` tool, one per kind of failure.
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,      // programmer error or unexpected exception
  kExitUsage = 2,         // bad command line or option value
  kExitInput = 3,         // missing, unreadable or invalid input data
  kExitIncompatible = 4,  // model/store does not fit the input
  kExitOutput = 5,        // cannot write an output
};

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
  virtual int exit_code() const { return kExitInternal; }
};

class OptionError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return kExitUsage; }
};

class InputError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return kExitInput; }
};

class IncompatibleError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return kExitIncompatible; }
};

class OutputError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return kExitOutput; }
};

class CheckError : public Error {
 public:
  using Error::Error;
};

namespace internal {

// Collects a message with operator<< and throws E when destroyed.
template <typename E>
class Thrower {
 public:
  Thrower(const char* file, int line, const char* expr) {
    if (file != nullptr) {
      stream_ << file << ":" << line << ": check failed: " << expr << " ";
    }
  }
  ~Thrower() noexcept(false) { throw E(stream_.str()); }
  template <typename T>
  Thrower& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  std::ostringstream stream_;
};

}  // namespace internal
}  // namespace survey

// Programmer-error check: throws survey::CheckError with file:line.
#define SURVEY_CHECK(cond) \
  if (cond) {              \
  } else /* NOLINT */      \
    ::survey::internal::Thrower<::survey::CheckError>(__FILE__, __LINE__, #cond)

namespace survey {

// Concatenates the streamed form of its arguments:
//   throw InputError(StrCat(path, ": not a raster"));
template <typename... Args>
std::string StrCat(const Args&... args) {
  std::ostringstream stream;
  (stream << ... << args);
  return stream.str();
}

}  // namespace survey
