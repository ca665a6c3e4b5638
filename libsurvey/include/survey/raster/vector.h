// Vector input through OGR: opening a vector file and the transform from a
// layer's CRS, shared by the modules that read vector files (classify's
// vector labels, eval's inputs).
#pragma once

#include <memory>
#include <string>

#include "survey/raster/georef.h"

class GDALDataset;
class OGRLayer;

namespace survey::raster {

struct GdalDatasetCloser {
  void operator()(GDALDataset* dataset) const;
};
using VectorDataset = std::unique_ptr<GDALDataset, GdalDatasetCloser>;

// Opens `path` read-only as a vector file (GDAL registered first). Throws
// InputError naming the file if it does not exist, is a folder, or is not a
// vector file OGR can read (with GDAL's message).
VectorDataset OpenVectorFile(const std::string& path);

// The transform from `layer`'s CRS to `target_wkt`; null if the layer has no
// CRS. Throws InputError as CrsTransform does.
std::unique_ptr<CrsTransform> TransformFromLayer(OGRLayer& layer, const std::string& target_wkt);

}  // namespace survey::raster
