#include <gdal.h>
#include <gtest/gtest.h>

#include "survey/raster/diagnostics.h"

int main(int argc, char** argv) {
  GDALAllRegister();
  // As the survey tool: the libraries' diagnostics stay off stderr.
  survey::raster::RouteLibraryDiagnostics(survey::raster::LibraryDiagnostics::kQuiet);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
