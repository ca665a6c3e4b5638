// raster/diagnostics.h: GDAL's, PROJ's (through GDAL's OSR) and OpenCV's own
// diagnostics go through one handler: none on stderr when quiet (survey's
// one error line says it), one line each when shown.
#include "survey/raster/diagnostics.h"

#include <cpl_error.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <string>

#include "survey/raster/gdal.h"

namespace survey::raster {
namespace {

// One diagnostic of each library: a GDAL error, an unknown EPSG code (PROJ
// says "crs not found"), a failed OpenCV assertion and an OpenCV warning.
void SayOneOfEach() {
  EnsureGdalRegistered();  // must not take the messages back from the handler
  CPLError(CE_Failure, CPLE_AppDefined, "a GDAL failure");
  OGRSpatialReference srs;
  EXPECT_NE(srs.importFromEPSG(999999), OGRERR_NONE);
  try {
    CV_Assert(1 == 2);
  } catch (const cv::Exception&) {
  }
  CV_LOG_WARNING(nullptr, "an OpenCV warning");
}

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(Diagnostics, QuietSaysNothingOnStderrAndKeepsGdalsLastMessage) {
  RouteLibraryDiagnostics(LibraryDiagnostics::kQuiet);
  ::testing::internal::CaptureStderr();
  SayOneOfEach();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "");
  EXPECT_NE(std::string(CPLGetLastErrorMsg()).find("crs not found"), std::string::npos)
      << CPLGetLastErrorMsg();
}

TEST(Diagnostics, StderrPrintsOneLineEach) {
  RouteLibraryDiagnostics(LibraryDiagnostics::kStderr);
  ::testing::internal::CaptureStderr();
  SayOneOfEach();
  const std::string err = ::testing::internal::GetCapturedStderr();
  RouteLibraryDiagnostics(LibraryDiagnostics::kQuiet);  // as test_main.cc set it
  EXPECT_NE(err.find("survey: gdal: error: a GDAL failure\n"), std::string::npos) << err;
  EXPECT_NE(err.find("survey: gdal: error: PROJ: "), std::string::npos) << err;
  EXPECT_NE(err.find("survey: opencv: error: "), std::string::npos) << err;
  EXPECT_NE(err.find("an OpenCV warning"), std::string::npos) << err;
  EXPECT_EQ(Lines(err), 4) << err;
}

}  // namespace
}  // namespace survey::raster
