#include "survey/raster/raster.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>

#include "survey/raster/gdal.h"
#include "survey/util/error.h"

namespace survey::raster {
void EnsureGdalRegistered() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Where GDAL's messages go is the program's choice (raster/diagnostics.h).
    GDALAllRegister();
  });
}

std::string LastGdalError() {
  const char* msg = CPLGetLastErrorMsg();
  return (msg && *msg) ? std::string(": ") + msg : std::string();
}

const char* BandLayoutName(BandLayout layout) {
  switch (layout) {
    case BandLayout::kGray:
      return "gray";
    case BandLayout::kRgb:
      return "rgb";
    case BandLayout::kRgbNir:
      return "rgbn";
  }
  return "?";
}

BandLayout BandLayoutFromName(const std::string& name) {
  if (name == "gray") return BandLayout::kGray;
  if (name == "rgb") return BandLayout::kRgb;
  if (name == "rgbn") return BandLayout::kRgbNir;
  throw InputError(StrCat("unknown band layout '", name, "' (expected gray, rgb or rgbn)"));
}

int ColourBandCount(BandLayout layout) {
  switch (layout) {
    case BandLayout::kGray:
      return 1;
    case BandLayout::kRgb:
      return 3;
    case BandLayout::kRgbNir:
      return 4;
  }
  return 0;
}

bool CanMapLayout(BandLayout from, BandLayout to) {
  return from == to || (from == BandLayout::kRgbNir && to == BandLayout::kRgb) ||
         to == BandLayout::kGray;
}

void MapToLayout(Image* image, BandLayout to) {
  if (image->layout == to) return;
  if (!CanMapLayout(image->layout, to)) {
    throw IncompatibleError(StrCat("no band mapping from '",
                                   BandLayoutName(image->layout),
                                   "' to '",
                                   BandLayoutName(to),
                                   "'"));
  }
  if (to == BandLayout::kGray) {
    // Rec. 601 luma of the BGR planes, rounded (the bundled gray model's
    // training pan, libsurvey/models/labels/drawing/pan.py).
    cv::Mat gray(image->colour.size(), CV_8UC1);
    for (int y = 0; y < gray.rows; ++y) {
      const uint8_t* c = image->colour.ptr<uint8_t>(y);
      uint8_t* g = gray.ptr<uint8_t>(y);
      for (int x = 0; x < gray.cols; ++x, c += 3) {
        const double luma = 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2];
        g[x] = static_cast<uint8_t>(std::min(255.0, std::floor(luma + 0.5)));
      }
    }
    image->colour = gray;
  }
  image->nir.release();
  image->layout = to;
}

struct RasterReader::Impl {
  GDALDataset* dataset = nullptr;
  std::vector<int> colour_bands;  // GDAL band indices in R, G, B(, NIR) or gray order
  ~Impl() {
    if (dataset) GDALClose(dataset);
  }
};

RasterReader::RasterReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  EnsureGdalRegistered();
  info_.path = path;
  // GDAL's virtual file systems (/vsimem/ mosaics, /vsicurl/) are not on disk.
  if (path.rfind("/vsi", 0) != 0) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(StrCat(path, ": no such file"));
    if (std::filesystem::is_directory(path, ec)) {
      throw InputError(StrCat(path, ": is a directory, not a raster"));
    }
  }
  CPLErrorReset();
  impl_->dataset = static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (impl_->dataset == nullptr) {
    throw InputError(StrCat(path, ": not a raster GDAL can read", LastGdalError()));
  }
  GDALDataset* ds = impl_->dataset;
  info_.width = ds->GetRasterXSize();
  info_.height = ds->GetRasterYSize();
  info_.band_count = ds->GetRasterCount();
  if (info_.width <= 0 || info_.height <= 0 || info_.band_count <= 0) {
    throw InputError(StrCat(path, ": raster has no pixels or no bands"));
  }

  std::vector<int> colour;
  for (int b = 1; b <= info_.band_count; ++b) {
    if (ds->GetRasterBand(b)->GetColorInterpretation() == GCI_AlphaBand) {
      if (info_.alpha_band == 0) info_.alpha_band = b;
    } else {
      colour.push_back(b);
    }
  }
  switch (colour.size()) {
    case 1:
      info_.layout = BandLayout::kGray;
      break;
    case 3:
      info_.layout = BandLayout::kRgb;
      break;
    case 4:
      info_.layout = BandLayout::kRgbNir;
      break;
    default:
      throw InputError(StrCat(path,
                              ": ",
                              colour.size(),
                              " colour bands; survey reads 1 (gray), 3 (RGB) or 4 (RGB+NIR) bands "
                              "plus an optional alpha band"));
  }
  impl_->colour_bands = colour;
  GDALRasterBand* first = ds->GetRasterBand(colour[0]);
  info_.data_type = GDALGetDataTypeName(first->GetRasterDataType());
  for (int b : colour) {
    const GDALDataType type = ds->GetRasterBand(b)->GetRasterDataType();
    if (GDALDataTypeIsComplex(type)) {
      throw InputError(StrCat(path,
                              ": band ",
                              b,
                              " holds complex numbers (",
                              GDALGetDataTypeName(type),
                              "), not imagery; survey reads integer or real bands"));
    }
  }
  for (int b : colour) {
    int has = 0;
    double v = ds->GetRasterBand(b)->GetNoDataValue(&has);
    info_.nodata.push_back(has ? std::optional<double>(v) : std::nullopt);
  }

  double gt[6];
  const char* wkt = ds->GetProjectionRef();
  if (ds->GetGeoTransform(gt) == CE_None && wkt != nullptr && *wkt != '\0') {
    info_.georef.valid = true;
    std::copy(gt, gt + 6, info_.georef.map_from_pixel.gt.begin());
    info_.georef.crs_wkt = wkt;
    try {
      info_.gsd_m = info_.georef.GsdMetres(info_.width, info_.height);
    } catch (const InputError&) {
      info_.gsd_m = 0.0;
    }
  }

  // 8-bit scaling of wider bands: 99.5th percentile of a decimated read.
  for (int b : colour) {
    GDALRasterBand* band = ds->GetRasterBand(b);
    if (band->GetRasterDataType() == GDT_Byte) {
      scale_max_.push_back(255.0);
      continue;
    }
    const int sw = std::min(info_.width, 512);
    const int sh = std::min(info_.height, 512);
    std::vector<float> sample(static_cast<size_t>(sw) * sh);
    CPLErrorReset();
    if (band->RasterIO(
            GF_Read, 0, 0, info_.width, info_.height, sample.data(), sw, sh, GDT_Float32, 0, 0) !=
        CE_None) {
      throw InputError(StrCat(path, ": cannot read band ", b, LastGdalError()));
    }
    int has_nodata = 0;
    const double nodata = band->GetNoDataValue(&has_nodata);
    std::vector<float> values;
    values.reserve(sample.size());
    for (float v : sample) {
      const bool is_nodata =
          has_nodata && (std::isnan(nodata) ? std::isnan(v) : v == static_cast<float>(nodata));
      if (!is_nodata && std::isfinite(v)) values.push_back(v);
    }
    double max_value = 1.0;
    if (!values.empty()) {
      const size_t k = std::min(values.size() - 1, static_cast<size_t>(0.995 * values.size()));
      std::nth_element(values.begin(), values.begin() + k, values.end());
      max_value = std::max(1.0, static_cast<double>(values[k]));
    }
    scale_max_.push_back(max_value);
  }
  // One scale for all colour bands, so colour balance survives the stretch.
  if (!scale_max_.empty() && first->GetRasterDataType() != GDT_Byte) {
    const double common = *std::max_element(scale_max_.begin(), scale_max_.end());
    for (double& v : scale_max_) v = common;
  }
}

RasterReader::~RasterReader() = default;

Image RasterReader::Read(const cv::Rect& requested) const {
  const cv::Rect window = requested & cv::Rect(0, 0, info_.width, info_.height);
  SURVEY_CHECK(window.area() > 0) << "empty window";
  GDALDataset* ds = impl_->dataset;
  const int w = window.width;
  const int h = window.height;
  const int n = static_cast<int>(impl_->colour_bands.size());

  Image image;
  image.layout = info_.layout;
  std::vector<cv::Mat> planes(n);  // R, G, B, (NIR) or gray; 8-bit
  cv::Mat nodata_count(h, w, CV_8UC1, cv::Scalar(0));
  cv::Mat raw(h, w, CV_32FC1);
  const bool real = info_.data_type == "Float32" || info_.data_type == "Float64";
  cv::Mat not_finite(h, w, CV_8UC1, cv::Scalar(0));
  for (int i = 0; i < n; ++i) {
    GDALRasterBand* band = ds->GetRasterBand(impl_->colour_bands[i]);
    CPLErrorReset();
    if (band->RasterIO(
            GF_Read, window.x, window.y, w, h, raw.ptr<float>(), w, h, GDT_Float32, 0, 0) !=
        CE_None) {
      throw InputError(StrCat(info_.path,
                              ": cannot read window ",
                              w,
                              "x",
                              h,
                              "+",
                              window.x,
                              "+",
                              window.y,
                              " of band ",
                              impl_->colour_bands[i],
                              LastGdalError()));
    }
    if (info_.nodata[i] && !std::isnan(*info_.nodata[i])) {
      nodata_count += (raw == static_cast<float>(*info_.nodata[i])) / 255;
    }
    if (real) {
      // NaN and infinite samples are no measurement, declared nodata or not
      // (a NaN never compares equal, so test each sample): the pixel is
      // invalid when any of its bands holds one.
      for (int y = 0; y < h; ++y) {
        float* v = raw.ptr<float>(y);
        uint8_t* m = not_finite.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x) {
          if (!std::isfinite(v[x])) m[x] = 255, v[x] = 0.0f;
        }
      }
    }
    raw.convertTo(planes[i], CV_8U, 255.0 / scale_max_[i]);
  }
  image.valid = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
  if (std::any_of(info_.nodata.begin(), info_.nodata.end(), [](auto v) { return v.has_value(); })) {
    image.valid.setTo(0, nodata_count == n);
  }
  if (real) image.valid.setTo(0, not_finite);
  if (info_.alpha_band > 0) {
    cv::Mat alpha(h, w, CV_8UC1);
    CPLErrorReset();
    if (ds->GetRasterBand(info_.alpha_band)
            ->RasterIO(GF_Read, window.x, window.y, w, h, alpha.data, w, h, GDT_Byte, 0, 0) !=
        CE_None) {
      throw InputError(StrCat(info_.path, ": cannot read alpha band", LastGdalError()));
    }
    image.valid.setTo(0, alpha == 0);
  }

  if (info_.layout == BandLayout::kGray) {
    image.colour = planes[0];
  } else {
    cv::merge(std::vector<cv::Mat>{planes[2], planes[1], planes[0]}, image.colour);
    if (info_.layout == BandLayout::kRgbNir) image.nir = planes[3];
  }
  image.georef = info_.georef.valid ? info_.georef.OfWindow(window.x, window.y) : info_.georef;
  image.gsd_m = info_.gsd_m;
  return image;
}

void CheckFitsInMemory(const std::string& path, const cv::Size& size) {
  const double pages = static_cast<double>(sysconf(_SC_PHYS_PAGES));
  const double page_size = static_cast<double>(sysconf(_SC_PAGESIZE));
  if (pages <= 0 || page_size <= 0) return;  // unknown: let the allocation decide
  const double physical = pages * page_size;
  const double needed = static_cast<double>(size.width) * size.height * kBytesPerPixelInOnePiece;
  if (needed <= physical) return;
  char text[64];
  std::snprintf(
      text, sizeof text, "%.0f GB, more than this machine's %.0f GB", needed / 1e9, physical / 1e9);
  throw InputError(StrCat(path,
                          ": ",
                          size.width,
                          "x",
                          size.height,
                          " px needs about ",
                          text,
                          " to process in one piece: pass --window, or use survey ingest, "
                          "which works in tiles"));
}

Image ReadImage(const std::string& path) { return RasterReader(path).ReadAll(); }

cv::Mat ReadLabelRaster(const std::string& path,
                        GeoRef* georef,
                        const std::optional<cv::Size>& expected_size,
                        const std::string& expected_what) {
  EnsureGdalRegistered();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(StrCat(path, ": no such file"));
  CPLErrorReset();
  GDALDataset* ds = static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (ds == nullptr)
    throw InputError(StrCat(path, ": not a raster GDAL can read", LastGdalError()));
  struct Closer {
    GDALDataset* d;
    ~Closer() { GDALClose(d); }
  } closer{ds};
  if (ds->GetRasterCount() != 1) {
    throw InputError(
        StrCat(path, ": a label raster has one band, this one has ", ds->GetRasterCount()));
  }
  const int w = ds->GetRasterXSize();
  const int h = ds->GetRasterYSize();
  if (expected_size && *expected_size != cv::Size(w, h)) {
    throw InputError(StrCat(path, ": ", w, "x", h, " labels do not match the ", expected_what));
  }
  cv::Mat labels(h, w, CV_8UC1);
  CPLErrorReset();
  if (ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, w, h, labels.data, w, h, GDT_Byte, 0, 0) !=
      CE_None) {
    throw InputError(StrCat(path, ": cannot read labels", LastGdalError()));
  }
  if (georef) {
    *georef = GeoRef();
    double gt[6];
    const char* wkt = ds->GetProjectionRef();
    if (ds->GetGeoTransform(gt) == CE_None && wkt && *wkt) {
      georef->valid = true;
      std::copy(gt, gt + 6, georef->map_from_pixel.gt.begin());
      georef->crs_wkt = wkt;
    }
  }
  return labels;
}

void WriteOptions::Check() const {
  if (nodata && std::isinf(*nodata)) {
    throw OptionError(StrCat("raster nodata must be finite or NaN, not ", *nodata));
  }
  if (colour_table.size() > 256) {
    throw OptionError(
        StrCat("a colour table holds at most 256 entries, not ", colour_table.size()));
  }
}

void WriteGeoTiff(AtomicFile& file,
                  const cv::Mat& data,
                  const GeoRef& georef,
                  const WriteOptions& options) {
  EnsureGdalRegistered();
  options.Check();
  SURVEY_CHECK(!data.empty());
  SURVEY_CHECK(data.type() == CV_8UC1 || data.type() == CV_8UC3 || data.type() == CV_32FC1)
      << "unsupported matrix type " << data.type();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  SURVEY_CHECK(driver != nullptr);
  const std::string& path = file.path();
  const std::string& tmp = file.temp_path();
  const int bands = data.channels();
  const GDALDataType type = data.depth() == CV_8U ? GDT_Byte : GDT_Float32;
  CPLStringList create_options;
  if (options.compress) {
    create_options.SetNameValue("COMPRESS", "DEFLATE");
    create_options.SetNameValue("TILED", "YES");
  }
  if (bands == 3) create_options.SetNameValue("PHOTOMETRIC", "RGB");
  CPLErrorReset();
  GDALDataset* ds =
      driver->Create(tmp.c_str(), data.cols, data.rows, bands, type, create_options.List());
  if (ds == nullptr) throw OutputError(StrCat(path, ": cannot create", LastGdalError()));
  bool ok = true;
  if (georef.valid) {
    double gt[6];
    std::copy(georef.map_from_pixel.gt.begin(), georef.map_from_pixel.gt.end(), gt);
    ok = ok && ds->SetGeoTransform(gt) == CE_None;
    ok = ok && ds->SetProjection(georef.crs_wkt.c_str()) == CE_None;
  }
  std::vector<cv::Mat> planes;
  cv::split(data, planes);
  if (bands == 3) std::swap(planes[0], planes[2]);  // BGR -> RGB
  for (int b = 0; b < bands && ok; ++b) {
    GDALRasterBand* band = ds->GetRasterBand(b + 1);
    cv::Mat plane = planes[b].isContinuous() ? planes[b] : planes[b].clone();
    ok = band->RasterIO(
             GF_Write, 0, 0, data.cols, data.rows, plane.data, data.cols, data.rows, type, 0, 0) ==
         CE_None;
    if (options.nodata) band->SetNoDataValue(*options.nodata);
    if (b < static_cast<int>(options.band_descriptions.size())) {
      band->SetDescription(options.band_descriptions[b].c_str());
    }
    if (bands == 3) band->SetColorInterpretation(static_cast<GDALColorInterp>(GCI_RedBand + b));
    if (bands == 1 && !options.colour_table.empty()) {
      GDALColorTable table;
      for (size_t i = 0; i < options.colour_table.size(); ++i) {
        const auto& c = options.colour_table[i];
        GDALColorEntry entry{c[0], c[1], c[2], c[3]};
        table.SetColorEntry(static_cast<int>(i), &entry);
      }
      band->SetColorTable(&table);
      band->SetColorInterpretation(GCI_PaletteIndex);
    }
  }
  // GDALClose flushes: a full disk shows here as an error.
  GDALClose(ds);
  if (CPLGetLastErrorType() >= CE_Failure) ok = false;
  if (!ok) {
    const std::string error = LastGdalError();
    file.Discard();
    throw OutputError(StrCat(path, ": cannot write", error));
  }
}

void WriteGeoTiff(const std::string& path,
                  const cv::Mat& data,
                  const GeoRef& georef,
                  const WriteOptions& options) {
  AtomicFile file(path);
  WriteGeoTiff(file, data, georef, options);
  file.Commit();
}

void WritePng(AtomicFile& file, const cv::Mat& image) {
  // Encoded in memory and written with every write checked: cv::imwrite
  // does not report a full disk.
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(".png", image, bytes);
  } catch (const cv::Exception& e) {
    throw OutputError(StrCat(file.path(), ": cannot write PNG: ", e.what()));
  }
  if (!ok) throw OutputError(StrCat(file.path(), ": cannot write PNG"));
  file.Write(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void WritePng(const std::string& path, const cv::Mat& image) {
  AtomicFile file(path);
  WritePng(file, image);
  file.Commit();
}

}  // namespace survey::raster
