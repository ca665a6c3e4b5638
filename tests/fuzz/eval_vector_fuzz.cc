// Evaluation inputs (eval/vector_io.h): a GeoJSON file of centrelines and
// junctions through OGR and the library's own reading of its properties, and
// the number-list parser of branch_azimuths_deg on the same bytes.
#include <cpl_error.h>
#include <gdal.h>

#include <string>

#include "survey/eval/vector_io.h"

#include "fuzz_support.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  GDALAllRegister();
  CPLSetErrorHandler(CPLQuietErrorHandler);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = survey::fuzz::WriteScratchFile("fuzz.geojson", data, size);
  survey::fuzz::ExpectOnlyInputErrors([&] { survey::eval::ReadVectorFeatures(path); });
  const std::string text(reinterpret_cast<const char*>(data), size);
  survey::fuzz::ExpectOnlyInputErrors([&] { survey::eval::ParseNumberList(text); });
  return 0;
}
