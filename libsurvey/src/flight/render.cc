#include "survey/flight/render.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "survey/geo/georegistration.h"
#include "survey/raster/raster.h"
#include "survey/util/error.h"

namespace survey::flight {
namespace {

constexpr double kMaxRangeFactor = 20.0;

}  // namespace

struct FrameRenderer::Impl {
  Impl(const std::string& path, const geo::LocalNed& local) : reader(path), ned(local) {}
  raster::RasterReader reader;
  std::unique_ptr<geo::Georegistration> georeg;
  geo::LocalNed ned;
  double ground_down_m = 0.0;
  geo::PinholeCamera camera;
  FrameEffects effects;
  uint64_t seed = 1;
  // Per frame, reused.
  cv::Mat map_x, map_y, sampled_valid;
};

FrameRenderer::FrameRenderer(const std::string& ortho_path,
                             const geo::LocalNed& ned,
                             double ground_down_m,
                             const geo::PinholeCamera& camera,
                             const FrameEffects& effects,
                             uint64_t seed)
    : impl_(std::make_unique<Impl>(ortho_path, ned)) {
  const raster::RasterInfo& info = impl_->reader.info();
  if (!info.georef.valid) {
    throw InputError(StrCat(ortho_path, ": not georeferenced (frames need the imagery's CRS)"));
  }
  try {
    impl_->georeg = std::make_unique<geo::Georegistration>(info.georef);
  } catch (const InputError& e) {  // e.g. a CRS with no transformation to WGS84
    throw InputError(StrCat(ortho_path, ": ", e.what()));
  }
  camera.Check();
  if (!(effects.blur_px >= 0.0 && effects.blur_px <= 10.0 && effects.noise_sigma >= 0.0 &&
        effects.noise_sigma <= 50.0 && effects.brightness_gain > 0.0 &&
        effects.brightness_gain <= 4.0 && std::abs(effects.brightness_offset) <= 128.0)) {
    throw OptionError(
        "frame effects out of range: blur_px [0, 10], noise_sigma [0, 50], brightness_gain "
        "(0, 4], brightness_offset [-128, 128]");
  }
  impl_->ground_down_m = ground_down_m;
  impl_->camera = camera;
  impl_->effects = effects;
  impl_->seed = seed;
}

FrameRenderer::~FrameRenderer() = default;

cv::Size FrameRenderer::raster_size() const {
  return {impl_->reader.info().width, impl_->reader.info().height};
}

cv::Point2d FrameRenderer::RasterPixelOfGround(const Eigen::Vector2d& ne) const {
  const geo::Geodetic g =
      impl_->ned.GeodeticFromNed(Eigen::Vector3d(ne.x(), ne.y(), impl_->ground_down_m));
  return impl_->georeg->PixelFromGeodetic(g.lon_deg, g.lat_deg);
}

RenderedFrame FrameRenderer::Render(const geo::CameraPose& pose, int frame_index) {
  Impl& m = *impl_;
  const int w = m.camera.width_px, h = m.camera.height_px;
  const int step = kGridStepPx;
  const int gw = (w - 1 + step - 1) / step + 1;  // grid nodes cover [0, w - 1]
  const int gh = (h - 1 + step - 1) / step + 1;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double height_m = std::abs(m.ground_down_m - pose.position_ned_m.z());
  // Raster pixel (GDAL convention) of each grid node; NaN above the horizon.
  std::vector<cv::Point2d> node(static_cast<size_t>(gw) * gh, cv::Point2d(nan, nan));
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int j = 0; j < gh; ++j) {
    for (int i = 0; i < gw; ++i) {
      const Eigen::Vector2d px(std::min(i * step, w - 1), std::min(j * step, h - 1));
      const auto ground = geo::GroundFromPixel(m.camera, pose, m.ground_down_m, px);
      if (!ground) continue;
      // Rays that graze the ground land far away: nodata beyond
      // kMaxRangeFactor heights, so the window stays the footprint's.
      if ((*ground - pose.position_ned_m.head<2>()).norm() > kMaxRangeFactor * height_m) continue;
      cv::Point2d r;
      try {
        r = RasterPixelOfGround(*ground);
      } catch (const InputError&) {
        continue;  // not transformable (far outside the CRS's area)
      }
      node[static_cast<size_t>(j) * gw + i] = r;
      x0 = std::min(x0, r.x);
      y0 = std::min(y0, r.y);
      x1 = std::max(x1, r.x);
      y1 = std::max(y1, r.y);
    }
  }
  RenderedFrame out;
  out.bgr = cv::Mat::zeros(h, w, CV_8UC3);
  out.valid = cv::Mat::zeros(h, w, CV_8UC1);
  const cv::Size size = raster_size();
  if (!(x1 >= x0)) return out;  // every ray above the horizon
  // The footprint's bounding window plus a margin for the bilinear taps.
  const int wx0 = std::max(0, static_cast<int>(std::floor(x0)) - 2);
  const int wy0 = std::max(0, static_cast<int>(std::floor(y0)) - 2);
  const int wx1 = std::min(size.width, static_cast<int>(std::ceil(x1)) + 2);
  const int wy1 = std::min(size.height, static_cast<int>(std::ceil(y1)) + 2);
  if (wx1 <= wx0 || wy1 <= wy0) return out;  // entirely outside the raster
  out.window = cv::Rect(wx0, wy0, wx1 - wx0, wy1 - wy0);
  const raster::Image src = m.reader.Read(out.window);

  // Full-resolution maps into the window (OpenCV's remap samples pixel
  // centres at integers: GDAL pixel - 0.5).
  m.map_x.create(h, w, CV_32FC1);
  m.map_y.create(h, w, CV_32FC1);
  cv::Mat1b horizon(h, w, static_cast<uint8_t>(255));
  const double ox = wx0 + 0.5, oy = wy0 + 0.5;
  for (int y = 0; y < h; ++y) {
    const int j = std::min(y / step, gh - 2);
    const double ty =
        (y - j * step) / static_cast<double>(std::min((j + 1) * step, h - 1) - j * step);
    float* mx = m.map_x.ptr<float>(y);
    float* my = m.map_y.ptr<float>(y);
    uint8_t* hz = horizon.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const int i = std::min(x / step, gw - 2);
      const double tx =
          (x - i * step) / static_cast<double>(std::min((i + 1) * step, w - 1) - i * step);
      const cv::Point2d& a = node[static_cast<size_t>(j) * gw + i];
      const cv::Point2d& b = node[static_cast<size_t>(j) * gw + i + 1];
      const cv::Point2d& c = node[static_cast<size_t>(j + 1) * gw + i];
      const cv::Point2d& d = node[static_cast<size_t>(j + 1) * gw + i + 1];
      const cv::Point2d p = (1 - ty) * ((1 - tx) * a + tx * b) + ty * ((1 - tx) * c + tx * d);
      if (std::isnan(p.x) || std::isnan(p.y)) {
        mx[x] = -1e6f;
        my[x] = -1e6f;
        hz[x] = 0;
        continue;
      }
      mx[x] = static_cast<float>(p.x - ox);
      my[x] = static_cast<float>(p.y - oy);
    }
  }
  cv::remap(src.colour,
            out.bgr,
            m.map_x,
            m.map_y,
            cv::INTER_LINEAR,
            cv::BORDER_CONSTANT,
            cv::Scalar::all(0));
  if (out.bgr.channels() == 1) cv::cvtColor(out.bgr, out.bgr, cv::COLOR_GRAY2BGR);
  // Valid where every bilinear tap is valid and inside the raster.
  cv::remap(src.valid,
            m.sampled_valid,
            m.map_x,
            m.map_y,
            cv::INTER_LINEAR,
            cv::BORDER_CONSTANT,
            cv::Scalar(0));
  cv::compare(m.sampled_valid, 255, out.valid, cv::CMP_GE);
  out.valid &= horizon;

  const FrameEffects& e = m.effects;
  if (e.brightness_gain != 1.0 || e.brightness_offset != 0.0) {
    out.bgr.convertTo(out.bgr, CV_8UC3, e.brightness_gain, e.brightness_offset);
  }
  if (e.blur_px > 0.0) cv::GaussianBlur(out.bgr, out.bgr, cv::Size(0, 0), e.blur_px);
  if (e.noise_sigma > 0.0) {
    cv::RNG rng(m.seed * 1000003ull + static_cast<uint64_t>(frame_index) + 1);
    cv::Mat noise(out.bgr.size(), CV_16SC3);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(e.noise_sigma));
    cv::Mat sum;
    out.bgr.convertTo(sum, CV_16SC3);
    sum += noise;
    sum.convertTo(out.bgr, CV_8UC3);
  }
  out.bgr.setTo(cv::Scalar::all(0), out.valid == 0);
  out.valid_fraction = cv::countNonZero(out.valid) / static_cast<double>(w * h);
  return out;
}

}  // namespace survey::flight
