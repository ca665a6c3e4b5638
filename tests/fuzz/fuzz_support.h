// Shared by the libFuzzer targets (tests/fuzz/README.md): the error policy a
// target enforces and a scratch folder for the parsers that read files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "survey/util/error.h"

namespace survey::fuzz {

// Aborts with `what` (a broken invariant: libFuzzer keeps the input).
[[noreturn]] void Finding(const std::string& what);

// Runs `parse`. The library's documented failures for bad input
// (survey::Error: InputError, IncompatibleError, OptionError, OutputError)
// are expected outcomes. A CheckError (an internal check reached by input,
// printed as a source-file line), any other exception or a crash is a
// finding.
template <typename Parse>
void ExpectOnlyInputErrors(Parse&& parse) {
  try {
    parse();
  } catch (const CheckError& e) {
    Finding(std::string("internal check reached by input: ") + e.what());
  } catch (const Error&) {
    // Documented: one line naming the file, a documented exit code.
  } catch (const std::exception& e) {
    Finding(std::string("exception other than survey::Error: ") + e.what());
  } catch (...) {
    Finding("exception of unknown type");
  }
}

// This process's scratch folder (made on first use under $TMPDIR or /tmp,
// removed at a normal exit).
const std::string& ScratchDir();
// Writes the bytes to ScratchDir()/name and returns its path.
std::string WriteScratchFile(const std::string& name, const uint8_t* data, size_t size);
std::string WriteScratchFile(const std::string& name, const std::string& text);

}  // namespace survey::fuzz
