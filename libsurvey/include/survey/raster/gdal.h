// GDAL set-up shared by every module that opens rasters or vectors.
#pragma once

#include <string>

namespace survey::raster {

// Registers GDAL's drivers once per process and silences GDAL's own stderr
// messages (survey reports errors itself). Thread-safe.
void EnsureGdalRegistered();

// ": <GDAL's last error message>", or "" when there is none; for appending
// to an error message.
std::string LastGdalError();

}  // namespace survey::raster
