#include "survey/features/network.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "survey/util/error.h"

namespace survey::features {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

cv::Point2d ToMap(const raster::GeoTransform& t, const cv::Point2d& px) {
  double x = 0.0, y = 0.0;
  // Pixel centres: chain coordinates are integer pixel indices.
  t.MapFromPixel(px.x + 0.5, px.y + 0.5, &x, &y);
  return {x, y};
}

// Pixels of a branch ordered away from `node`.
std::vector<cv::Point> Outward(const roads::GraphBranch& b, int node, bool from_end) {
  std::vector<cv::Point> p = b.pixels;
  if (from_end || (b.to == node && b.from != node)) std::reverse(p.begin(), p.end());
  return p;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

}  // namespace

void DescribeOptions::Check() const {
  if (!(azimuth_from_m >= 0.0 && azimuth_to_m > azimuth_from_m)) {
    throw OptionError("branch azimuth window must satisfy 0 <= from < to (metres)");
  }
  spline.Check();
}

double AzimuthDeg(double dx, double dy) {
  double a = std::atan2(dx, dy) * kRadToDeg;
  if (a < 0.0) a += 360.0;
  if (a >= 360.0) a -= 360.0;
  return a;
}

RoadNetwork DescribeNetwork(const roads::RoadGraph& graph,
                            const cv::Mat& distance_px,
                            const raster::GeoTransform& map_from_pixel,
                            double gsd_m,
                            const DescribeOptions& options) {
  options.Check();
  SURVEY_CHECK(gsd_m > 0.0);
  SURVEY_CHECK(distance_px.empty() || distance_px.type() == CV_32FC1);
  RoadNetwork net;
  // Intersections: junction nodes.
  std::vector<int> intersection_of(graph.nodes.size(), -1);
  for (size_t n = 0; n < graph.nodes.size(); ++n) {
    if (graph.nodes[n].kind != roads::NodeKind::kJunction) continue;
    intersection_of[n] = static_cast<int>(net.intersections.size());
    Intersection in;
    in.id = static_cast<int>(net.intersections.size());
    in.position_px = graph.nodes[n].position_px;
    in.position_map = ToMap(map_from_pixel, in.position_px);
    net.intersections.push_back(in);
  }
  // Roads: one per branch.
  for (size_t b = 0; b < graph.branches.size(); ++b) {
    const roads::GraphBranch& br = graph.branches[b];
    Road r;
    r.id = static_cast<int>(b);
    std::vector<double> widths;
    std::vector<cv::Point2d> chain;
    for (const cv::Point& p : br.pixels) {
      chain.emplace_back(p.x, p.y);
      if (!distance_px.empty() && p.x >= 0 && p.y >= 0 && p.x < distance_px.cols &&
          p.y < distance_px.rows) {
        widths.push_back(2.0 * distance_px.at<float>(p) * gsd_m);
      }
    }
    if (chain.size() >= 2) {
      const roads::Centreline spline = roads::FitCentreline(chain, gsd_m, options.spline);
      r.centreline_px = spline.samples_px;
      r.nodes_px = spline.Nodes();
      r.length_m = spline.length_px * gsd_m;
    } else {
      r.centreline_px = chain;
      r.nodes_px = chain;
    }
    for (const auto& p : r.centreline_px) r.centreline_map.push_back(ToMap(map_from_pixel, p));
    for (const auto& p : r.nodes_px) r.nodes_map.push_back(ToMap(map_from_pixel, p));
    r.width_m = Median(widths);
    r.from_intersection = intersection_of[br.from];
    r.to_intersection = intersection_of[br.to];
    net.roads.push_back(std::move(r));
  }
  // Branch azimuths and widths per intersection.
  const double from_px = options.azimuth_from_m / gsd_m, to_px = options.azimuth_to_m / gsd_m;
  for (size_t n = 0; n < graph.nodes.size(); ++n) {
    const int id = intersection_of[n];
    if (id < 0) continue;
    Intersection& in = net.intersections[id];
    struct BranchDir {
      double azimuth_deg, width_m;
      int road;
    };
    std::vector<BranchDir> dirs;
    // A loop branch leaves the node twice: once from each end.
    std::vector<int> seen_once(graph.branches.size(), 0);
    for (int b : graph.nodes[n].branches) {
      const roads::GraphBranch& br = graph.branches[b];
      const bool second_end = br.from == br.to && seen_once[b]++ > 0;
      const std::vector<cv::Point> p = Outward(br, static_cast<int>(n), second_end);
      double arc = 0.0;
      cv::Point2d sum(0, 0);
      int count = 0;
      std::vector<double> widths;
      for (size_t i = 1; i < p.size(); ++i) {
        arc += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
        if (arc < from_px) continue;
        if (arc > to_px && count > 0) break;
        sum += cv::Point2d(p[i].x, p[i].y);
        ++count;
        if (!distance_px.empty()) widths.push_back(2.0 * distance_px.at<float>(p[i]) * gsd_m);
      }
      if (count == 0) {  // very short branch: use its far end
        sum = cv::Point2d(p.back().x, p.back().y);
        count = 1;
      }
      const cv::Point2d target = ToMap(map_from_pixel, sum / count);
      const cv::Point2d origin = in.position_map;
      dirs.push_back({AzimuthDeg(target.x - origin.x, target.y - origin.y), Median(widths), b});
    }
    std::sort(dirs.begin(), dirs.end(),
              [](const BranchDir& a, const BranchDir& c) { return a.azimuth_deg < c.azimuth_deg; });
    in.n_branches = static_cast<int>(dirs.size());
    for (size_t i = 0; i < dirs.size(); ++i) {
      in.branch_azimuths_deg.push_back(dirs[i].azimuth_deg);
      in.branch_widths_m.push_back(dirs[i].width_m);
      in.road_ids.push_back(dirs[i].road);
      const double next = dirs[(i + 1) % dirs.size()].azimuth_deg;
      double gap = next - dirs[i].azimuth_deg;
      if (gap <= 0.0) gap += 360.0;
      in.angle_gaps_deg.push_back(gap);
    }
  }
  return net;
}

}  // namespace survey::features
