#include "survey/raster/survey_source.h"

#include <GeographicLib/Geodesic.hpp>
#include <cpl_error.h>
#include <cpl_string.h>
#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "survey/raster/gdal.h"
#include "survey/util/error.h"

namespace survey::raster {
namespace {

namespace fs = std::filesystem;

bool IsVirtualPath(const std::string& path) { return path.rfind("/vsi", 0) == 0; }

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Files GDAL opens together with their raster, never rasters of a survey.
bool IsSidecar(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) {
    return static_cast<char>(std::tolower(c));
  });
  return EndsWith(lower, ".ovr") || EndsWith(lower, ".msk") || EndsWith(lower, ".aux.xml");
}

// Files named as the rasters of a survey: one GDAL does not identify is
// unreadable, not something else.
bool IsRasterName(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) {
    return static_cast<char>(std::tolower(c));
  });
  for (const char* ext : {".tif", ".tiff", ".vrt", ".jp2", ".img"}) {
    if (EndsWith(lower, ext)) return true;
  }
  return false;
}

std::vector<std::string> RastersInFolder(const fs::path& folder,
                                         bool skip_unreadable,
                                         std::vector<SurveySource::Skipped>* skipped) {
  std::vector<std::string> names;
  std::vector<fs::path> entries;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || name.front() == '.' || IsSidecar(name)) continue;
    entries.push_back(entry.path());
  }
  std::sort(entries.begin(), entries.end());
  for (const fs::path& path : entries) {
    const bool identified =
        GDALIdentifyDriverEx(path.c_str(), GDAL_OF_RASTER, nullptr, nullptr) != nullptr;
    if (!identified && !IsRasterName(path.filename().string())) continue;  // notes, vectors
    CPLErrorReset();
    GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
    if (ds) {
      names.push_back(path.string());
      continue;
    }
    const std::string reason = StrCat("not a raster GDAL can read", LastGdalError());
    if (!skip_unreadable) {
      throw InputError(StrCat(
          path.string(), ": ", reason, "; pass --skip-unreadable to ingest the folder without it"));
    }
    skipped->push_back({path.string(), reason});
  }
  if (names.empty()) throw InputError(StrCat(folder.string(), ": the folder holds no raster"));
  return names;
}

// Files and folders to absolute raster paths: the VRTs in /vsimem/ resolve
// relative source paths against their own location.
std::vector<std::string> ExpandInputs(const std::vector<std::string>& inputs,
                                      bool skip_unreadable,
                                      std::vector<SurveySource::Skipped>* skipped) {
  if (inputs.empty()) throw InputError("no input raster given");
  std::vector<std::string> files;
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (IsVirtualPath(input)) {
      files.push_back(input);
    } else if (fs::is_directory(input, ec)) {
      const std::vector<std::string> found =
          RastersInFolder(fs::absolute(input), skip_unreadable, skipped);
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::exists(input, ec)) {
      files.push_back(fs::absolute(input).lexically_normal().string());
    } else {
      throw InputError(StrCat(input, ": no such file or folder"));
    }
  }
  std::set<std::string> seen;
  for (const std::string& f : files) {
    if (!seen.insert(f).second) throw InputError(StrCat(f, ": listed twice in one survey"));
  }
  return files;
}

// What the mosaic needs to know of one input.
struct Probe {
  std::string path;
  int width = 0, height = 0, bands = 0;
  GDALDataType type = GDT_Unknown;
  GeoRef georef;
  OGRSpatialReference srs;
};

Probe ProbeInput(const std::string& path) {
  CPLErrorReset();
  GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!ds) throw InputError(StrCat(path, ": not a raster GDAL can read", LastGdalError()));
  Probe p;
  p.path = path;
  p.width = ds->GetRasterXSize();
  p.height = ds->GetRasterYSize();
  p.bands = ds->GetRasterCount();
  if (p.width <= 0 || p.height <= 0 || p.bands <= 0) {
    throw InputError(StrCat(path, ": raster has no pixels or no bands"));
  }
  p.type = ds->GetRasterBand(1)->GetRasterDataType();
  double gt[6];
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  if (ds->GetGeoTransform(gt) != CE_None || srs == nullptr) {
    throw InputError(StrCat(path, ": not georeferenced (no geotransform or no CRS)"));
  }
  p.georef.valid = true;
  std::copy(gt, gt + 6, p.georef.map_from_pixel.gt.begin());
  p.georef.crs_wkt = ds->GetProjectionRef();
  p.srs = *srs;
  return p;
}

// Refuses a survey whose inputs cannot form one raster, naming both files.
void CheckCompatible(const Probe& first, const Probe& other) {
  if (!other.srs.IsSame(&first.srs)) {
    throw InputError(StrCat("mixed coordinate reference systems in one survey: ",
                            first.path,
                            " is in '",
                            first.srs.GetName(),
                            "' but ",
                            other.path,
                            " is in '",
                            other.srs.GetName(),
                            "'; reproject the inputs to one CRS first (gdalwarp -t_srs)"));
  }
  if (other.bands != first.bands || other.type != first.type) {
    throw InputError(StrCat("inputs of one survey differ in bands: ",
                            first.path,
                            " has ",
                            first.bands,
                            " bands of ",
                            GDALGetDataTypeName(first.type),
                            " but ",
                            other.path,
                            " has ",
                            other.bands,
                            " of ",
                            GDALGetDataTypeName(other.type)));
  }
}

// Full precision for coordinates passed to GDAL's utilities as text.
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

struct Box {
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  void Add(double x, double y) {
    x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  }
};

Box MapBox(const Probe& p) {
  Box box;
  for (const auto& [px, py] : {std::pair<double, double>{0, 0},
                               {static_cast<double>(p.width), 0},
                               {0, static_cast<double>(p.height)},
                               {static_cast<double>(p.width), static_cast<double>(p.height)}}) {
    double x = 0.0, y = 0.0;
    p.georef.map_from_pixel.MapFromPixel(px, py, &x, &y);
    box.Add(x, y);
  }
  return box;
}

// A north-up grid: origin (top-left corner), pixel size in map units.
struct Grid {
  double x0 = 0.0, y1 = 0.0, x_res = 0.0, y_res = 0.0;
  int width = 0, height = 0;
};

// The grid of the warped mosaic: the inputs' union extent with square ground
// pixels of the finest input GSD. In a geographic CRS a degree of longitude
// is shorter than one of latitude, so the two pixel sizes in map units come
// from the ground length of a map unit along x and along y at the centre.
Grid WarpGrid(const std::vector<Probe>& probes) {
  Box extent;
  double gsd_m = INFINITY;
  for (const Probe& p : probes) {
    const Box b = MapBox(p);
    extent.Add(b.x0, b.y0);
    extent.Add(b.x1, b.y1);
    gsd_m = std::min(gsd_m, p.georef.GsdMetres(p.width, p.height));
  }
  const auto& g = probes[0].georef.map_from_pixel.gt;
  const double step = 16.0 * std::hypot(g[1], g[4]);  // about 16 input pixels
  double lon[3] = {0.5 * (extent.x0 + extent.x1), 0.0, 0.0};
  double lat[3] = {0.5 * (extent.y0 + extent.y1), 0.0, 0.0};
  lon[1] = lon[0] + step, lat[1] = lat[0];
  lon[2] = lon[0], lat[2] = lat[0] + step;
  CrsTransform to_wgs84(probes[0].georef.crs_wkt, Wgs84Wkt());
  for (int i = 0; i < 3; ++i) to_wgs84.Transform(&lon[i], &lat[i]);
  const GeographicLib::Geodesic& geod = GeographicLib::Geodesic::WGS84();
  double x_m = 0.0, y_m = 0.0;
  geod.Inverse(lat[0], lon[0], lat[1], lon[1], x_m);
  geod.Inverse(lat[0], lon[0], lat[2], lon[2], y_m);
  Grid grid;
  grid.x0 = extent.x0;
  grid.y1 = extent.y1;
  grid.x_res = gsd_m * step / x_m;
  grid.y_res = gsd_m * step / y_m;
  grid.width = static_cast<int>(std::ceil((extent.x1 - extent.x0) / grid.x_res - 1e-9));
  grid.height = static_cast<int>(std::ceil((extent.y1 - extent.y0) / grid.y_res - 1e-9));
  return grid;
}

// Warps one input onto the part of `grid` its footprint covers, as a warped
// VRT with an alpha band at `out`.
void WarpOnto(const Probe& p, const Grid& grid, const std::string& out) {
  const Box b = MapBox(p);
  const int ix0 = std::max(0, static_cast<int>(std::floor((b.x0 - grid.x0) / grid.x_res + 1e-9)));
  const int ix1 =
      std::min(grid.width, static_cast<int>(std::ceil((b.x1 - grid.x0) / grid.x_res - 1e-9)));
  const int iy0 = std::max(0, static_cast<int>(std::floor((grid.y1 - b.y1) / grid.y_res + 1e-9)));
  const int iy1 =
      std::min(grid.height, static_cast<int>(std::ceil((grid.y1 - b.y0) / grid.y_res - 1e-9)));
  CPLStringList args;
  for (const std::string& a : {std::string("-of"),
                               std::string("VRT"),
                               std::string("-r"),
                               std::string("bilinear"),
                               std::string("-dstalpha"),
                               std::string("-te"),
                               Num(grid.x0 + ix0 * grid.x_res),
                               Num(grid.y1 - iy1 * grid.y_res),
                               Num(grid.x0 + ix1 * grid.x_res),
                               Num(grid.y1 - iy0 * grid.y_res),
                               std::string("-ts"),
                               std::to_string(ix1 - ix0),
                               std::to_string(iy1 - iy0)}) {
    args.AddString(a.c_str());
  }
  GDALWarpAppOptions* options = GDALWarpAppOptionsNew(args.List(), nullptr);
  SURVEY_CHECK(options != nullptr) << "bad gdalwarp arguments";
  CPLErrorReset();
  GDALDatasetH src = GDALOpenEx(p.path.c_str(), GDAL_OF_RASTER, nullptr, nullptr, nullptr);
  GDALDatasetH dst = src ? GDALWarp(out.c_str(), nullptr, 1, &src, options, nullptr) : nullptr;
  const std::string error = LastGdalError();
  GDALWarpAppOptionsFree(options);
  if (dst) GDALClose(dst);
  if (src) GDALClose(src);
  if (!dst) throw InputError(StrCat(p.path, ": cannot warp onto the survey's grid", error));
}

// A mosaic VRT of north-up inputs at `out`; `grid_args` fixes extent and
// resolution, or picks the finest input resolution.
void BuildVrt(const std::vector<std::string>& sources,
              const std::vector<std::string>& grid_args,
              const std::string& out) {
  CPLStringList args;
  args.AddString("-strict");  // fail instead of skipping an incompatible input
  for (const std::string& a : grid_args) args.AddString(a.c_str());
  GDALBuildVRTOptions* options = GDALBuildVRTOptionsNew(args.List(), nullptr);
  SURVEY_CHECK(options != nullptr) << "bad gdalbuildvrt arguments";
  CPLStringList names;
  for (const std::string& s : sources) names.AddString(s.c_str());
  CPLErrorReset();
  GDALDatasetH dst =
      GDALBuildVRT(out.c_str(), names.size(), nullptr, names.List(), options, nullptr);
  const std::string error = LastGdalError();
  GDALBuildVRTOptionsFree(options);
  if (!dst) throw InputError(StrCat("cannot mosaic ", sources.front(), " and the others", error));
  GDALClose(dst);
}

std::string NewVsimemDir() {
  static std::atomic<int> counter{0};
  return StrCat("/vsimem/survey_source_", counter++);
}

}  // namespace

SurveySource::SurveySource(const std::vector<std::string>& inputs,
                           bool skip_unreadable,
                           int parallel_readers) {
  EnsureGdalRegistered();
  // GDAL reads the pool size when the pool is created, which VRTs do when
  // they first read a source: in a worker thread. So the option is set for
  // the process while this source lives (restored by the destructor).
  const int pool_size = std::min(1000, 2 * std::max(1, parallel_readers) + 16);
  const char* configured = CPLGetConfigOption("GDAL_MAX_DATASET_POOL_SIZE", nullptr);
  if (pool_size > (configured ? std::atoi(configured) : 100)) {
    pool_option_set_ = true;
    if (configured) previous_pool_size_ = configured;
    CPLSetConfigOption("GDAL_MAX_DATASET_POOL_SIZE", std::to_string(pool_size).c_str());
  }
  files_ = ExpandInputs(inputs, skip_unreadable, &skipped_);
  try {
    if (files_.size() == 1) {
      ProbeInput(files_[0]);  // refuses a raster without georeferencing
      mosaic_path_ = files_[0];
      reader_ = std::make_unique<RasterReader>(mosaic_path_);
      return;
    }
    BuildMosaic();
    try {
      reader_ = std::make_unique<RasterReader>(mosaic_path_);
    } catch (const InputError& e) {
      throw InputError(StrCat("mosaic of ", files_.front(), " and the others: ", e.what()));
    }
  } catch (...) {
    // The destructor does not run for a constructor that throws.
    if (!vsimem_dir_.empty()) VSIRmdirRecursive(vsimem_dir_.c_str());
    RestorePoolSize();
    throw;
  }
}

SurveySource::~SurveySource() {
  reader_.reset();
  if (!vsimem_dir_.empty()) VSIRmdirRecursive(vsimem_dir_.c_str());
  RestorePoolSize();
}

void SurveySource::RestorePoolSize() {
  if (!pool_option_set_) return;
  CPLSetConfigOption("GDAL_MAX_DATASET_POOL_SIZE",
                     previous_pool_size_.empty() ? nullptr : previous_pool_size_.c_str());
  pool_option_set_ = false;
}

void SurveySource::BuildMosaic() {
  std::vector<Probe> probes;
  for (const std::string& f : files_) {
    probes.push_back(ProbeInput(f));
    CheckCompatible(probes.front(), probes.back());
  }
  vsimem_dir_ = NewVsimemDir();
  mosaic_path_ = vsimem_dir_ + "/mosaic.vrt";
  const bool all_north_up = std::all_of(probes.begin(), probes.end(), [](const Probe& p) {
    return p.georef.map_from_pixel.IsNorthUp();
  });
  if (all_north_up) {
    mosaic_ = Mosaic::kVrt;
    BuildVrt(files_, {"-resolution", "highest"}, mosaic_path_);
    return;
  }
  mosaic_ = Mosaic::kWarpedVrt;
  const Grid grid = WarpGrid(probes);
  std::vector<std::string> warped;
  for (size_t i = 0; i < probes.size(); ++i) {
    warped.push_back(StrCat(vsimem_dir_, "/input_", i, ".vrt"));
    WarpOnto(probes[i], grid, warped.back());
  }
  BuildVrt(warped,
           {"-te",
            Num(grid.x0),
            Num(grid.y1 - grid.height * grid.y_res),
            Num(grid.x0 + grid.width * grid.x_res),
            Num(grid.y1),
            "-tr",
            Num(grid.x_res),
            Num(grid.y_res)},
           mosaic_path_);
}

std::unique_ptr<RasterReader> SurveySource::OpenReader() const {
  return std::make_unique<RasterReader>(mosaic_path_);
}

}  // namespace survey::raster
