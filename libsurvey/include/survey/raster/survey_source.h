// The imagery of one survey: one raster or many (a list of files, a folder,
// a VRT), seen as one raster with one pixel grid.
//
// How the inputs become one raster:
//   one input          read as it is, rotated geotransform included (no
//                      resampling: georegistration handles the rotation);
//   all north-up       a GDAL mosaic VRT (gdalbuildvrt): inputs keep their
//                      pixels where they share a grid, nearest-neighbour
//                      otherwise, at the finest input resolution;
//   any rotated        each input warped (bilinear) onto one north-up grid at
//                      the finest input GSD, then the warped inputs mosaicked
//                      as above (gdalbuildvrt refuses rotated inputs, and a
//                      gdalwarp VRT holds a single source).
// The VRTs live in GDAL's in-memory file system (/vsimem/) and reference the
// inputs by absolute path; nothing is written to disk and pixels are warped
// only when a window is read. Where inputs overlap, the later one wins; alpha
// and nodata are kept, so pixels outside every input read as invalid. Inputs
// that only abut (independently fitted tiles) leave sub-pixel gaps: a warped
// mosaic marks the few output pixels whose centre falls in one as nodata.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "survey/raster/raster.h"

namespace survey::raster {

class SurveySource {
 public:
  enum class Mosaic { kSingle, kVrt, kWarpedVrt };

  // `inputs`: raster files (a VRT is a raster file) and folders, whose
  // rasters (files GDAL identifies as rasters or named as one: .tif, .tiff,
  // .vrt, .jp2, .img; sidecars such as .ovr, .msk and .aux.xml excepted)
  // are taken in name order. Throws InputError if an input is missing, a
  // folder holds no raster, a file of a folder named as a raster cannot be
  // opened (unless `skip_unreadable`: it is then left out and listed in
  // skipped()), a file is listed twice, an input is not a georeferenced
  // raster RasterReader supports, or the inputs differ in CRS, band count or
  // data type (the message names both files).
  //
  // `parallel_readers`: how many OpenReader() readers will read at once. A
  // mosaic's inputs are opened through GDAL's dataset pool, shared by the
  // process and sized by GDAL_MAX_DATASET_POOL_SIZE (default 100) when it is
  // created; each reader of a mosaic holds up to two of its datasets while
  // it reads (a warped input and its file), and readers that find the pool
  // full fail their reads (measured: --threads 256 on a 256-file folder
  // failed 60-74 of 256 tiles, or stalled). So while this source lives it
  // sets GDAL_MAX_DATASET_POOL_SIZE for the process to 2 x parallel_readers
  // + 16 (GDAL caps the pool at 1000, enough for 492 readers) unless it asks
  // for more; a pool that already exists in the process (another mosaic
  // being read) keeps its size.
  explicit SurveySource(const std::vector<std::string>& inputs,
                        bool skip_unreadable = false,
                        int parallel_readers = 1);
  ~SurveySource();
  SurveySource(const SurveySource&) = delete;
  SurveySource& operator=(const SurveySource&) = delete;

  // The input rasters, folders expanded, in mosaic order.
  const std::vector<std::string>& files() const { return files_; }
  Mosaic mosaic() const { return mosaic_; }
  // Files of the input folders left out as unreadable (skip_unreadable).
  struct Skipped {
    std::string path, reason;
  };
  const std::vector<Skipped>& skipped() const { return skipped_; }
  // What GDAL opens: the single input, or the mosaic VRT in /vsimem/.
  const std::string& mosaic_path() const { return mosaic_path_; }

  // The mosaic's size, bands, georeference and GSD.
  const RasterInfo& info() const { return reader_->info(); }
  const GeoRef& georef() const { return info().georef; }
  int width() const { return info().width; }
  int height() const { return info().height; }

  // Reads a window of the mosaic (RasterReader::Read). Not thread-safe.
  Image Read(const cv::Rect& window) const { return reader_->Read(window); }
  // A reader of its own for a worker thread; valid while this object lives.
  std::unique_ptr<RasterReader> OpenReader() const;

 private:
  void BuildMosaic();
  void RestorePoolSize();

  std::vector<std::string> files_;
  std::vector<Skipped> skipped_;
  Mosaic mosaic_ = Mosaic::kSingle;
  std::string vsimem_dir_;  // empty for kSingle
  std::string mosaic_path_;
  std::unique_ptr<RasterReader> reader_;
  // GDAL_MAX_DATASET_POOL_SIZE as it was before this source raised it.
  bool pool_option_set_ = false;
  std::string previous_pool_size_;
};

}  // namespace survey::raster
