// The flight module's JSON: a flight plan (flight/plan.h) and a camera
// (plan.json's "camera", camera.json), both from the same text.
#include <string>

#include "survey/flight/plan.h"

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  survey::fuzz::ExpectOnlyInputErrors(
      [&] { survey::flight::ParseFlightPlan(text, "fuzz_plan.json"); });
  survey::fuzz::ExpectOnlyInputErrors(
      [&] { survey::flight::ParseCamera(text, "fuzz_camera.json"); });
  return 0;
}
