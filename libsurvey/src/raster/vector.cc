#include "survey/raster/vector.h"

#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <filesystem>

#include "survey/raster/gdal.h"
#include "survey/util/error.h"

namespace survey::raster {

void GdalDatasetCloser::operator()(GDALDataset* dataset) const { GDALClose(dataset); }

VectorDataset OpenVectorFile(const std::string& path) {
  EnsureGdalRegistered();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(StrCat(path, ": no such file"));
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(StrCat(path, ": is a folder, not a vector file"));
  }
  CPLErrorReset();
  GDALDataset* ds = static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (ds == nullptr) {
    throw InputError(StrCat(path, ": not a vector file OGR can read", LastGdalError()));
  }
  return VectorDataset(ds);
}

std::unique_ptr<CrsTransform> TransformFromLayer(OGRLayer& layer, const std::string& target_wkt) {
  const OGRSpatialReference* srs = layer.GetSpatialRef();
  if (srs == nullptr) return nullptr;
  char* wkt = nullptr;
  srs->exportToWkt(&wkt);
  const std::string layer_wkt = wkt ? wkt : "";
  CPLFree(wkt);
  return std::make_unique<CrsTransform>(layer_wkt, target_wkt);
}

}  // namespace survey::raster
