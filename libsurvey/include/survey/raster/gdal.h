// GDAL set-up shared by every module that opens rasters or vectors.
#pragma once

#include <string>

namespace survey::raster {

// Registers GDAL's drivers once per process. Thread-safe. Where GDAL's own
// messages go is the program's choice: raster/diagnostics.h.
void EnsureGdalRegistered();

// ": <GDAL's last error message>", or "" when there is none; for appending
// to an error message.
std::string LastGdalError();

}  // namespace survey::raster
