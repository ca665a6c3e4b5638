// Raster input and output through GDAL.
//
// Reading gives an `Image`: 8-bit colour planes plus a validity mask. Band
// layouts GDAL gives are mapped as follows (alpha bands are detected by their
// colour interpretation, or as the 4th band of an RGBA-looking 4-band raster):
//   1 band (+ alpha)            -> BandLayout::kGray
//   3 bands (+ alpha)           -> BandLayout::kRgb
//   4 bands, 4th not alpha      -> BandLayout::kRgbNir (R, G, B, near infrared)
// Pixels that are nodata (every colour band equal to its nodata value) or have
// alpha 0 are invalid; they are never classified.
// 16-bit (and other wider) bands are scaled to 8 bits linearly from 0 to one
// maximum shared by the colour bands (the largest of their 99.5th
// percentiles over a subsample), so one scaling holds for all windows of a
// raster and colour balance is kept. Real (Float32/Float64) bands scale the
// same way; a NaN or infinite sample in any colour band makes its pixel
// invalid, with or without a declared nodata value. Complex bands are
// refused (InputError).
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "survey/raster/georef.h"
#include "survey/util/atomic_file.h"

namespace survey::raster {

enum class BandLayout { kGray, kRgb, kRgbNir };

// "gray", "rgb", "rgbn".
const char* BandLayoutName(BandLayout layout);
// Throws InputError on an unknown name.
BandLayout BandLayoutFromName(const std::string& name);
int ColourBandCount(BandLayout layout);

struct Image {
  BandLayout layout = BandLayout::kRgb;
  cv::Mat colour;      // CV_8UC3 (BGR order, as OpenCV) or CV_8UC1 for kGray
  cv::Mat nir;         // CV_8UC1 for kRgbNir, empty otherwise
  cv::Mat valid;       // CV_8UC1, 255 = valid pixel, 0 = nodata/alpha 0
  GeoRef georef;       // of this image (window origin applied)
  double gsd_m = 0.0;  // metres per pixel; 0 when unknown

  int width() const { return colour.cols; }
  int height() const { return colour.rows; }
};

struct RasterInfo {
  std::string path;
  int width = 0;
  int height = 0;
  int band_count = 0;     // all bands, alpha included
  std::string data_type;  // GDAL's name, e.g. "Byte", "UInt16"
  BandLayout layout = BandLayout::kRgb;
  int alpha_band = 0;                         // 1-based GDAL index, 0 when none
  std::vector<std::optional<double>> nodata;  // per colour band
  GeoRef georef;
  double gsd_m = 0.0;  // 0 when not georeferenced
};

// Reads windows of a raster. Not thread-safe: use one reader per thread.
class RasterReader {
 public:
  // `path` may name a file in one of GDAL's virtual file systems (/vsimem/,
  // /vsicurl/, ...). Throws InputError if the file is missing or not a raster
  // GDAL can read, or has a band count survey does not support.
  explicit RasterReader(const std::string& path);
  ~RasterReader();
  RasterReader(const RasterReader&) = delete;
  RasterReader& operator=(const RasterReader&) = delete;

  const RasterInfo& info() const { return info_; }

  // Reads a window (clipped to the raster). Throws InputError if GDAL fails to
  // read it. The result's georef has the window's origin.
  Image Read(const cv::Rect& window) const;
  Image ReadAll() const { return Read(cv::Rect(0, 0, info_.width, info_.height)); }

  // Per colour band 8-bit scaling maxima (1.0 = identity for Byte data).
  const std::vector<double>& scale_max() const { return scale_max_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RasterInfo info_;
  std::vector<double> scale_max_;
};

// Memory an image processed in one piece (survey classify, extract, train:
// read whole, then classified and extracted) needs per pixel: the peak RSS
// per pixel of `survey extract`, the hungrier verb, rounded up
// (BENCHMARKS.md has the measurement).
constexpr double kBytesPerPixelInOnePiece = 72.0;

// Throws InputError naming `path` when processing `size` pixels of it in one
// piece would need more than the machine's physical memory
// (kBytesPerPixelInOnePiece a pixel): a 100000 x 100000 raster is refused at
// once instead of failing in an allocation minutes later.
void CheckFitsInMemory(const std::string& path, const cv::Size& size);

// The band mappings that let an image be classified by a model of another
// layout (documented in the README's band layout section):
//   rgbn -> rgb    the first three bands (R, G, B); near infrared dropped
//   rgb, rgbn -> gray   Rec. 601 luma Y = 0.299 R + 0.587 G + 0.114 B, rounded
//                  (how the bundled gray model's training pan was made)
// None from gray to colour, nor to rgbn (colour or near infrared cannot be
// made up): those need a model trained for the imagery.
bool CanMapLayout(BandLayout from, BandLayout to);
// Maps `image` in place to layout `to` (nothing when it has it already).
// Throws IncompatibleError naming both layouts if !CanMapLayout.
void MapToLayout(Image* image, BandLayout to);

// Convenience: opens and reads the whole raster.
Image ReadImage(const std::string& path);

// Reads a single-band 8-bit raster (a label raster) whole. Throws InputError.
// With `expected_size`, a raster of another size is refused before any pixel
// is read or allocated: "PATH: WxH labels do not match the <expected_what>".
cv::Mat ReadLabelRaster(const std::string& path,
                        GeoRef* georef = nullptr,
                        const std::optional<cv::Size>& expected_size = std::nullopt,
                        const std::string& expected_what = "");

struct WriteOptions {
  std::optional<double> nodata;  // written as the band's nodata value
  bool compress = true;          // DEFLATE, tiled
  std::vector<std::string> band_descriptions;
  // Optional colour table for a single-band 8-bit raster: index -> RGBA.
  std::vector<std::array<unsigned char, 4>> colour_table;

  // Throws OptionError: nodata finite; a colour table of at most 256
  // entries.
  void Check() const;
};

// Writes a GeoTIFF from a CV_8UC1, CV_8UC3 (BGR, written as RGB) or CV_32FC1
// matrix with the given georeference (none if !georef.valid), atomically
// (util/atomic_file.h): a failure leaves no partial output and an existing
// file as it was. Throws OutputError naming `path`; OptionError for options
// that fail WriteOptions::Check.
void WriteGeoTiff(const std::string& path,
                  const cv::Mat& data,
                  const GeoRef& georef,
                  const WriteOptions& options = {});
// The same into an AtomicFile's temporary, for outputs committed together
// (AtomicFileGroup); the caller commits.
void WriteGeoTiff(AtomicFile& file,
                  const cv::Mat& data,
                  const GeoRef& georef,
                  const WriteOptions& options = {});

// Writes a PNG (BGR or gray) through OpenCV, atomically. Throws OutputError.
void WritePng(const std::string& path, const cv::Mat& image);
void WritePng(AtomicFile& file, const cv::Mat& image);

}  // namespace survey::raster
