#include "survey/features/network.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "survey/features/network_steps.h"
#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::features {
namespace {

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

// The line of one branch leaving the junction at `junction_px` along the
// pixels `p` (ordered away from it).
BranchLine LineOfBranch(const std::vector<cv::Point>& p,
                        int road,
                        const cv::Point2d& junction_px,
                        const cv::Mat& distance_px,
                        double gsd_m,
                        double from_px,
                        double to_px) {
  // The junction distorts the skeleton for about a road width (more with
  // kerb fillets): start the window past 1.5 branch widths.
  double begin_px = from_px;
  if (!distance_px.empty()) {
    std::vector<double> near;
    double a = 0.0;
    for (size_t i = 1; i < p.size() && a < to_px; ++i) {
      a += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
      if (a >= from_px) near.push_back(2.0 * distance_px.at<float>(p[i]));
    }
    begin_px = std::max(from_px, 1.5 * Median(near));
  }
  const double end_px = begin_px + (to_px - from_px);
  double arc = 0.0;
  std::vector<cv::Point2d> window;
  std::vector<double> widths;
  for (size_t i = 1; i < p.size(); ++i) {
    arc += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
    if (arc < begin_px) continue;
    if (arc > end_px && !window.empty()) break;
    window.emplace_back(p[i].x, p[i].y);
    if (!distance_px.empty()) widths.push_back(2.0 * distance_px.at<float>(p[i]) * gsd_m);
  }
  if (window.empty()) window.emplace_back(p.back().x, p.back().y);  // very short branch
  // Principal direction of the window, oriented away from the junction.
  cv::Point2d mean, axis;
  roads::FitLine(window, &mean, &axis);
  cv::Point2d dir = mean - junction_px;
  if (window.size() >= 3) {
    if (axis.dot(dir) < 0.0) axis = -axis;
    dir = axis;
  }
  const double len = cv::norm(dir);
  if (len > 0.0) dir /= len;
  return {mean, dir, Median(widths), road, std::move(window)};
}

}  // namespace

cv::Point2d MapOfPixel(const raster::GeoTransform& t, const cv::Point2d& px) {
  double x = 0.0, y = 0.0;
  // Pixel centres: chain coordinates are integer pixel indices.
  t.MapFromPixel(px.x + 0.5, px.y + 0.5, &x, &y);
  return {x, y};
}

std::vector<int> IntersectionsOfJunctions(const roads::RoadGraph& graph,
                                          const raster::GeoTransform& map_from_pixel,
                                          RoadNetwork* net) {
  std::vector<int> intersection_of(graph.nodes.size(), -1);
  for (size_t n = 0; n < graph.nodes.size(); ++n) {
    if (graph.nodes[n].kind != roads::NodeKind::kJunction) continue;
    intersection_of[n] = static_cast<int>(net->intersections.size());
    Intersection in;
    in.id = static_cast<int>(net->intersections.size());
    in.position_px = graph.nodes[n].position_px;
    in.position_map = MapOfPixel(map_from_pixel, in.position_px);
    net->intersections.push_back(in);
  }
  return intersection_of;
}

Road DescribeRoad(const roads::GraphBranch& br,
                  int id,
                  const std::vector<int>& intersection_of,
                  const cv::Mat& distance_px,
                  const raster::GeoTransform& map_from_pixel,
                  double gsd_m,
                  const DescribeOptions& options) {
  Road r;
  r.id = id;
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
  for (const auto& p : r.centreline_px) r.centreline_map.push_back(MapOfPixel(map_from_pixel, p));
  for (const auto& p : r.nodes_px) r.nodes_map.push_back(MapOfPixel(map_from_pixel, p));
  r.width_m = Median(widths);
  r.from_intersection = intersection_of[br.from];
  r.to_intersection = intersection_of[br.to];
  return r;
}

std::vector<BranchLine> BranchLines(const roads::RoadGraph& graph,
                                    int node,
                                    const cv::Point2d& junction_px,
                                    const cv::Mat& distance_px,
                                    double gsd_m,
                                    const DescribeOptions& options) {
  const double from_px = options.azimuth_from_m / gsd_m, to_px = options.azimuth_to_m / gsd_m;
  std::vector<BranchLine> lines;
  // A loop branch leaves the node twice: once from each end.
  std::vector<int> seen_once(graph.branches.size(), 0);
  for (int b : graph.nodes[node].branches) {
    const roads::GraphBranch& br = graph.branches[b];
    const bool second_end = br.from == br.to && seen_once[b]++ > 0;
    lines.push_back(LineOfBranch(
        Outward(br, node, second_end), b, junction_px, distance_px, gsd_m, from_px, to_px));
  }
  return lines;
}

std::vector<BranchLine> ThroughLines(const std::vector<BranchLine>& lines) {
  const double kOpposite = -std::cos(15.0 * kPi / 180.0);
  std::vector<BranchLine> out;
  std::vector<uint8_t> used(lines.size(), 0);
  while (true) {
    int bi = -1, bj = -1;
    double best = kOpposite;
    for (size_t i = 0; i < lines.size(); ++i) {
      for (size_t j = i + 1; j < lines.size(); ++j) {
        const double c = lines[i].dir_px.dot(lines[j].dir_px);
        if (!used[i] && !used[j] && c < best && lines[i].window.size() >= 3 &&
            lines[j].window.size() >= 3) {
          best = c;
          bi = static_cast<int>(i);
          bj = static_cast<int>(j);
        }
      }
    }
    if (bi < 0) break;
    used[bi] = used[bj] = 1;
    BranchLine through;
    through.window = lines[bi].window;
    through.window.insert(through.window.end(), lines[bj].window.begin(), lines[bj].window.end());
    roads::FitLine(through.window, &through.mean_px, &through.dir_px);
    through.width_m = 0.5 * (lines[bi].width_m + lines[bj].width_m);
    out.push_back(std::move(through));
  }
  for (size_t i = 0; i < lines.size(); ++i) {
    if (!used[i]) out.push_back(lines[i]);
  }
  return out;
}

bool CorrectJunction(const std::vector<BranchLine>& lines,
                     double gsd_m,
                     double max_correction_m,
                     cv::Point2d* position_px) {
  if (lines.size() < 3) return false;
  // The skeleton's junction is pulled towards the stem of a T, the branch
  // lines away from it are not. A branch that bends soon after the junction
  // gives a line that misses it: only lines passing within half their road
  // width of the skeleton's junction take part (the bias corrected is
  // smaller).
  std::vector<BranchLine> fitted;
  for (BranchLine& l : ThroughLines(lines)) {
    const cv::Point2d d = *position_px - l.mean_px;
    const double off_px = std::abs(d.x * l.dir_px.y - d.y * l.dir_px.x);
    if (off_px * gsd_m <= 0.5 * l.width_m) fitted.push_back(std::move(l));
  }
  Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (const auto& l : fitted) {
    const Eigen::Vector2d d(l.dir_px.x, l.dir_px.y);
    const Eigen::Matrix2d proj = Eigen::Matrix2d::Identity() - d * d.transpose();
    a += proj;
    rhs += proj * Eigen::Vector2d(l.mean_px.x, l.mean_px.y);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(a);
  if (fitted.size() < 2 ||
      !(eig.eigenvalues()(0) > 0.2 * static_cast<double>(fitted.size()) / 3.0)) {
    return false;
  }
  const Eigen::Vector2d x = a.ldlt().solve(rhs);
  const cv::Point2d corrected(x(0), x(1));
  if (!(cv::norm(corrected - *position_px) * gsd_m <= max_correction_m)) return false;
  *position_px = corrected;
  return true;
}

void SetBranchDescriptors(const std::vector<BranchLine>& lines,
                          const raster::GeoTransform& map_from_pixel,
                          bool map_is_geographic,
                          Intersection* in) {
  struct BranchDir {
    double azimuth_deg, width_m;
    int road;
  };
  std::vector<BranchDir> dirs;
  for (const auto& l : lines) {
    const cv::Point2d a0 = MapOfPixel(map_from_pixel, l.mean_px);
    const cv::Point2d a1 = MapOfPixel(map_from_pixel, l.mean_px + l.dir_px);
    const double east_scale = map_is_geographic ? std::cos(a0.y * kPi / 180.0) : 1.0;
    dirs.push_back({AzimuthDeg((a1.x - a0.x) * east_scale, a1.y - a0.y), l.width_m, l.road});
  }
  std::sort(dirs.begin(), dirs.end(), [](const BranchDir& x, const BranchDir& y) {
    return x.azimuth_deg < y.azimuth_deg;
  });
  in->n_branches = static_cast<int>(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) {
    in->branch_azimuths_deg.push_back(dirs[i].azimuth_deg);
    in->branch_widths_m.push_back(dirs[i].width_m);
    in->road_ids.push_back(dirs[i].road);
    const double next = dirs[(i + 1) % dirs.size()].azimuth_deg;
    double gap = next - dirs[i].azimuth_deg;
    if (gap <= 0.0) gap += 360.0;
    in->angle_gaps_deg.push_back(gap);
  }
}

void SnapRoadEnds(RoadNetwork* net) {
  for (Road& r : net->roads) {
    if (r.centreline_px.empty()) continue;
    if (r.from_intersection >= 0) {
      const Intersection& in = net->intersections[r.from_intersection];
      r.centreline_px.front() = in.position_px;
      r.centreline_map.front() = in.position_map;
      r.nodes_px.front() = in.position_px;
      r.nodes_map.front() = in.position_map;
    }
    if (r.to_intersection >= 0) {
      const Intersection& in = net->intersections[r.to_intersection];
      r.centreline_px.back() = in.position_px;
      r.centreline_map.back() = in.position_map;
      r.nodes_px.back() = in.position_px;
      r.nodes_map.back() = in.position_map;
    }
  }
}

void DescribeOptions::Check() const {
  if (!(azimuth_from_m >= 0.0 && azimuth_to_m > azimuth_from_m)) {
    throw OptionError(
        StrCat("azimuth_from_m, azimuth_to_m must satisfy 0 <= from < to (metres), got ",
               azimuth_from_m,
               ", ",
               azimuth_to_m));
  }
  spline.Check();
  if (!(max_correction_m >= 0.0)) {
    throw OptionError(StrCat("max_correction_m must be >= 0, got ", max_correction_m));
  }
}

RoadNetwork DescribeNetwork(const roads::RoadGraph& graph,
                            const cv::Mat& distance_px,
                            const raster::GeoTransform& map_from_pixel,
                            double gsd_m,
                            const DescribeOptions& options,
                            bool map_is_geographic) {
  options.Check();
  SURVEY_CHECK(gsd_m > 0.0);
  SURVEY_CHECK(distance_px.empty() || distance_px.type() == CV_32FC1);
  RoadNetwork net;
  const std::vector<int> intersection_of = IntersectionsOfJunctions(graph, map_from_pixel, &net);
  for (size_t b = 0; b < graph.branches.size(); ++b) {
    net.roads.push_back(DescribeRoad(graph.branches[b],
                                     static_cast<int>(b),
                                     intersection_of,
                                     distance_px,
                                     map_from_pixel,
                                     gsd_m,
                                     options));
  }
  for (size_t n = 0; n < graph.nodes.size(); ++n) {
    const int id = intersection_of[n];
    if (id < 0) continue;
    Intersection& in = net.intersections[id];
    in.raw_position_px = in.position_px;
    const std::vector<BranchLine> lines =
        BranchLines(graph, static_cast<int>(n), in.position_px, distance_px, gsd_m, options);
    if (options.correct_junctions &&
        CorrectJunction(lines, gsd_m, options.max_correction_m, &in.position_px)) {
      in.position_map = MapOfPixel(map_from_pixel, in.position_px);
    }
    SetBranchDescriptors(lines, map_from_pixel, map_is_geographic, &in);
  }
  SnapRoadEnds(&net);
  return net;
}

}  // namespace survey::features
