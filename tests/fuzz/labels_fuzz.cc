// Vector training labels (classify/labels.h): a GeoJSON file rasterised onto
// a 64 x 64 UTM grid at 0.5 m, as `survey train --labels` reads it.
#include <cpl_error.h>
#include <gdal.h>

#include <string>

#include "survey/classify/labels.h"

#include "fuzz_support.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  GDALAllRegister();
  CPLSetErrorHandler(CPLQuietErrorHandler);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const survey::raster::GeoRef georef =
      survey::raster::GeoRef::FromEpsg(32615, 362000.0, 4105000.0, 0.5);
  const std::string path = survey::fuzz::WriteScratchFile("fuzz.geojson", data, size);
  survey::fuzz::ExpectOnlyInputErrors([&] {
    const cv::Mat labels = survey::classify::RasterizeVectorLabels(
        path, georef, {64, 64}, 0.5, survey::classify::VectorLabelOptions{});
    if (labels.rows != 64 || labels.cols != 64 || labels.type() != CV_8UC1) {
      survey::fuzz::Finding("label raster of the wrong size or type");
    }
  });
  return 0;
}
