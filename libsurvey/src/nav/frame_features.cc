#include "survey/nav/frame_features.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "survey/util/elapsed.h"
#include "survey/util/error.h"

namespace survey::nav {
namespace {

int RoundUp32(double v) { return std::max(32, static_cast<int>(std::ceil(v / 32.0)) * 32); }

Eigen::Vector2d NeFromMap(const cv::Point2d& map) { return {map.y, map.x}; }

}  // namespace

void FrameGridOptions::Check() const {
  if (!(gsd_m == 0.0 || (gsd_m >= 0.1 && gsd_m <= 5.0))) {
    throw OptionError(StrCat("grid gsd_m must be 0 (auto) or in [0.1, 5], got ", gsd_m));
  }
  if (!(max_pixels_factor >= 1.0 && max_pixels_factor <= 16.0)) {
    throw OptionError(StrCat("grid max_pixels_factor must be in [1, 16], got ", max_pixels_factor));
  }
}

struct FrameFeatureExtractor::Impl {
  Impl(const classify::Model& model,
       const features::ExtractOptions& options,
       const geo::PinholeCamera& cam,
       const FrameGridOptions& g)
      : extractor(model, options), camera(cam), grid_options(g), layout(model.layout) {}

  features::NetworkExtractor extractor;
  geo::PinholeCamera camera;
  FrameGridOptions grid_options;
  raster::BandLayout layout;
  raster::Image grid;  // kept: the warp writes into it frame after frame
  features::ExtractResult result;
};

FrameFeatureExtractor::FrameFeatureExtractor(const classify::Model& model,
                                             const features::ExtractOptions& options,
                                             const geo::PinholeCamera& camera,
                                             const FrameGridOptions& grid) {
  camera.Check();
  grid.Check();
  if (model.layout != raster::BandLayout::kRgb && model.layout != raster::BandLayout::kGray) {
    throw IncompatibleError(StrCat("frame feature extraction needs an rgb or gray model, got ",
                                   raster::BandLayoutName(model.layout)));
  }
  impl_ = std::make_unique<Impl>(model, options, camera, grid);
}

FrameFeatureExtractor::~FrameFeatureExtractor() = default;

const raster::Image& FrameFeatureExtractor::last_grid() const { return impl_->grid; }
const features::ExtractResult& FrameFeatureExtractor::last_result() const { return impl_->result; }

GroundFeatures FrameFeatureExtractor::Extract(const raster::Image& frame,
                                              double time_s,
                                              const geo::CameraPose& pose,
                                              double ground_down_m,
                                              FrameTimes* times) {
  Impl& m = *impl_;
  auto t = std::chrono::steady_clock::now();
  SURVEY_CHECK(frame.width() == m.camera.width_px && frame.height() == m.camera.height_px)
      << "frame " << frame.width() << "x" << frame.height() << ", camera " << m.camera.width_px
      << "x" << m.camera.height_px;
  if (frame.layout != m.layout) {
    throw IncompatibleError(StrCat("frame band layout ",
                                   raster::BandLayoutName(frame.layout),
                                   " is not the model's ",
                                   raster::BandLayoutName(m.layout)));
  }
  GroundFeatures out;
  out.time_s = time_s;
  if (times) *times = FrameTimes();
  const double altitude_m = ground_down_m - pose.position_ned_m.z();
  if (!(altitude_m > 0.0)) return out;
  out.camera_ground_ne_m = pose.position_ned_m.head<2>();

  // Grid axes on the ground, (north, east): `right` along the grid's columns,
  // `down` along its rows; the grid's up is the nose's horizontal direction.
  double heading_rad = 0.0;
  if (!m.grid_options.north_up) {
    const Eigen::Vector3d up_image = -pose.ned_from_camera.col(1);  // image up = nose (nadir)
    if (up_image.head<2>().norm() > 1e-6) heading_rad = std::atan2(up_image.y(), up_image.x());
  }
  const Eigen::Vector2d right(-std::sin(heading_rad), std::cos(heading_rad));
  const Eigen::Vector2d down(-std::cos(heading_rad), -std::sin(heading_rad));

  double gsd_m = m.grid_options.gsd_m;
  if (gsd_m == 0.0) {
    gsd_m = std::clamp(std::round(altitude_m / m.camera.fx_px / 0.05) * 0.05, 0.25, 2.0);
  }

  // The footprint in grid axes about the predicted nadir point.
  const Eigen::Vector2d c = out.camera_ground_ne_m;
  double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
  int corners = 0;
  const double w = m.camera.width_px - 0.5, h = m.camera.height_px - 0.5;
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(-0.5, -0.5),
                                    Eigen::Vector2d(w, -0.5),
                                    Eigen::Vector2d(w, h),
                                    Eigen::Vector2d(-0.5, h)}) {
    const auto g = geo::GroundFromPixel(m.camera, pose, ground_down_m, px);
    if (!g) continue;
    const Eigen::Vector2d d = *g - c;
    a0 = std::min(a0, d.dot(right));
    a1 = std::max(a1, d.dot(right));
    b0 = std::min(b0, d.dot(down));
    b1 = std::max(b1, d.dot(down));
    ++corners;
  }
  if (corners < 4) return out;  // a corner at or above the horizon: not a mapping view
  // Cut an oblique footprint to max_pixels_factor times the frame's pixels.
  const double max_px = m.grid_options.max_pixels_factor * m.camera.width_px * m.camera.height_px;
  const double area_px = (a1 - a0) * (b1 - b0) / (gsd_m * gsd_m);
  if (area_px > max_px) {
    const double s = std::sqrt(max_px / area_px);
    a0 *= s, a1 *= s, b0 *= s, b1 *= s;
  }
  const int cols = RoundUp32((a1 - a0) / gsd_m);
  const int rows = RoundUp32((b1 - b0) / gsd_m);
  // Centre the rounded grid on the footprint.
  a0 -= 0.5 * (cols * gsd_m - (a1 - a0));
  b0 -= 0.5 * (rows * gsd_m - (b1 - b0));

  // ground (n, e, 1) = ground_from_grid * (u, v, 1), u, v OpenCV pixel centres.
  Eigen::Matrix3d ground_from_grid;
  const Eigen::Vector2d o = c + (a0 + 0.5 * gsd_m) * right + (b0 + 0.5 * gsd_m) * down;
  ground_from_grid << gsd_m * right.x(), gsd_m * down.x(), o.x(), gsd_m * right.y(),
      gsd_m * down.y(), o.y(), 0.0, 0.0, 1.0;
  const Eigen::Matrix3d frame_from_grid =
      geo::PixelFromGroundHomography(m.camera, pose, ground_down_m) * ground_from_grid;
  cv::Matx33d warp;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) warp(i, j) = frame_from_grid(i, j);

  raster::Image& grid = m.grid;
  grid.layout = frame.layout;
  grid.gsd_m = gsd_m;
  const cv::Size size(cols, rows);
  cv::warpPerspective(frame.colour,
                      grid.colour,
                      warp,
                      size,
                      cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                      // Replicated, not black: the grid pixels at the frame's
                      // edge would blend with black (dark, road-like); the
                      // mask below makes the outside nodata.
                      cv::BORDER_REPLICATE);
  // An all-valid frame (the usual case) covers a convex quadrilateral of the
  // grid: filled, not warped (a third of the warp's time). A frame with
  // nodata has its mask warped.
  const bool all_valid =
      frame.valid.empty() || cv::countNonZero(frame.valid) == frame.valid.cols * frame.valid.rows;
  if (all_valid) {
    grid.valid.create(size, CV_8UC1);
    grid.valid.setTo(0);
    const Eigen::Matrix3d grid_from_frame = frame_from_grid.inverse();
    constexpr int kShift = 8;  // fixed-point bits of the corners
    cv::Point quad[4];
    int k = 0;
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(-0.5, -0.5),
                                      Eigen::Vector2d(w, -0.5),
                                      Eigen::Vector2d(w, h),
                                      Eigen::Vector2d(-0.5, h)}) {
      const Eigen::Vector3d g = grid_from_frame * px.homogeneous();
      quad[k++] = cv::Point(static_cast<int>(std::lround(g.x() / g.z() * (1 << kShift))),
                            static_cast<int>(std::lround(g.y() / g.z() * (1 << kShift))));
    }
    cv::fillConvexPoly(grid.valid, quad, 4, cv::Scalar(255), cv::LINE_8, kShift);
  } else {
    cv::warpPerspective(frame.valid,
                        grid.valid,
                        warp,
                        size,
                        cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                        cv::BORDER_CONSTANT,
                        cv::Scalar(0));
  }
  // Map coordinates x = east, y = north (GDAL pixel corners: OpenCV + 0.5).
  grid.georef.valid = true;
  grid.georef.crs_wkt.clear();  // a local metric frame, not a CRS
  const Eigen::Vector2d corner = c + a0 * right + b0 * down;
  grid.georef.map_from_pixel.gt = {corner.y(),
                                   gsd_m * right.y(),
                                   gsd_m * down.y(),
                                   corner.x(),
                                   gsd_m * right.x(),
                                   gsd_m * down.x()};
  const double projection_ms = MsSince(&t);

  out.gsd_m = gsd_m;
  m.extractor.Extract(grid, gsd_m, &m.result);
  if (times) {
    times->projection_ms = projection_ms;
    times->extraction = m.result.times;
  }

  const features::RoadNetwork& net = m.result.network;
  std::unordered_map<int, int> index_of_id;
  out.intersections.reserve(net.intersections.size());
  for (const features::Intersection& in : net.intersections) {
    index_of_id[in.id] = static_cast<int>(out.intersections.size());
    GroundIntersection g;
    g.position_ne_m = NeFromMap(in.position_map);
    g.branch_azimuths_deg = in.branch_azimuths_deg;
    g.angle_gaps_deg = in.angle_gaps_deg;
    g.branch_widths_m = in.branch_widths_m;
    out.intersections.push_back(std::move(g));
  }
  out.roads.reserve(net.roads.size());
  for (const features::Road& r : net.roads) {
    if (r.centreline_map.size() < 2) continue;
    GroundRoad g;
    g.centreline_ne_m.reserve(r.centreline_map.size());
    for (const auto& p : r.centreline_map) g.centreline_ne_m.push_back(NeFromMap(p));
    for (const auto& p : r.nodes_map) g.nodes_ne_m.push_back(NeFromMap(p));
    g.width_m = r.width_m;
    g.length_m = r.length_m;
    const auto from = index_of_id.find(r.from_intersection);
    const auto to = index_of_id.find(r.to_intersection);
    g.from_intersection = from == index_of_id.end() ? -1 : from->second;
    g.to_intersection = to == index_of_id.end() ? -1 : to->second;
    out.roads.push_back(std::move(g));
  }
  return out;
}

}  // namespace survey::nav
