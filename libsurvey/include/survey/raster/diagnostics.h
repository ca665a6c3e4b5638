// The libraries' own diagnostics: GDAL's (CPLError), PROJ's (which GDAL's
// OSR passes on as CPLError "PROJ: ..." messages) and OpenCV's (cv::error
// and its logger). A process-wide setting that only a program's main() (or
// a test runner's) changes, as util/process.h: the library never calls it.
#pragma once

namespace survey::raster {

enum class LibraryDiagnostics {
  // None reaches stderr: survey reports each failure itself in one line,
  // with the library's message taken from LastGdalError() or the exception.
  kQuiet,
  // Each one printed as one "survey: gdal|opencv: <level>: <message>" line
  // (for debugging; OpenCV's logger keeps its own format).
  kStderr,
};

// Installs the one handler for all three (CPLSetErrorHandler,
// cv::redirectError, cv::utils::logging::setLogLevel). GDAL still records
// the last message for LastGdalError(). Idempotent; call it first thing.
void RouteLibraryDiagnostics(LibraryDiagnostics mode);

}  // namespace survey::raster
