#include "survey/raster/diagnostics.h"

#include <cpl_error.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <atomic>
#include <cstdio>

namespace survey::raster {
namespace {

std::atomic<bool> to_stderr{false};

const char* GdalLevel(CPLErr level) {
  switch (level) {
    case CE_Debug:
      return "debug";
    case CE_Warning:
      return "warning";
    case CE_Failure:
      return "error";
    case CE_Fatal:
      return "fatal";
    default:
      return "note";
  }
}

// CPLError stores the message for CPLGetLastErrorMsg() before it calls this.
void OnGdalMessage(CPLErr level, CPLErrorNum /*number*/, const char* message) {
  if (to_stderr) std::fprintf(stderr, "survey: gdal: %s: %s\n", GdalLevel(level), message);
}

// cv::error calls this, then throws the cv::Exception that carries the text.
int OnOpenCvError(int /*status*/,
                  const char* function,
                  const char* message,
                  const char* file,
                  int line,
                  void* /*userdata*/) {
  if (to_stderr) {
    std::fprintf(stderr, "survey: opencv: error: %s (%s, %s:%d)\n", message, function, file, line);
  }
  return 0;
}

}  // namespace

void RouteLibraryDiagnostics(LibraryDiagnostics mode) {
  to_stderr = mode == LibraryDiagnostics::kStderr;
  CPLSetErrorHandler(OnGdalMessage);
  cv::redirectError(OnOpenCvError);
  cv::utils::logging::setLogLevel(to_stderr ? cv::utils::logging::LOG_LEVEL_WARNING
                                            : cv::utils::logging::LOG_LEVEL_SILENT);
}

}  // namespace survey::raster
