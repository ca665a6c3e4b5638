// A ship file's manifest (store/ship_file.h, FILE.manifest.json), read by
// `survey fly` and the matcher before the file is trusted.
#include "survey/store/ship_file.h"

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = survey::fuzz::WriteScratchFile("fuzz.ship.manifest.json", data, size);
  survey::fuzz::ExpectOnlyInputErrors([&] { survey::store::ReadShipManifest(path); });
  return 0;
}
