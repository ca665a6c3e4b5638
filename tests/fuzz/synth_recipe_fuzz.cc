// `survey synth --recipe FILE` (tools/synth_command.cc): the recipe (TOML's
// flat subset) applied to the synth command's flags, then the scene options
// checked as RunSynth checks them before generating anything. CLI11's own
// parse errors (a bad value for a flag) are expected outcomes as well.
#include <CLI/CLI.hpp>

#include "commands.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string recipe = survey::fuzz::WriteScratchFile("fuzz.toml", data, size);
  survey::fuzz::ExpectOnlyInputErrors([&] {
    CLI::App app("survey");
    survey::tools::SynthOptions options;
    survey::tools::AddSynthCommand(app, &options);
    try {
      // CLI11 takes the arguments last first.
      std::vector<std::string> args{"out", "-o", recipe, "--recipe", "synth"};
      app.parse(args);
    } catch (const CLI::ParseError&) {
      return;  // CLI11's message, mapped to exit 2 by main
    }
    options.scene.Check();
  });
  return 0;
}
