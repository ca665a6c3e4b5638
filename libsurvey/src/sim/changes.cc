// Survey diff's synthetic truth: exact misregistration with rotation, nodata
// areas in later epochs, and the truth changes between two epochs.
#include "changes.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "survey/raster/georef.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

#include "geometry.h"

namespace survey::sim {
namespace internal {

cv::Point2d RotateAbout(const cv::Point2d& p, const cv::Point2d& c, double angle_deg) {
  const double a = angle_deg * CV_PI / 180.0;
  const cv::Point2d d = p - c;
  return c +
         cv::Point2d(std::cos(a) * d.x - std::sin(a) * d.y, std::sin(a) * d.x + std::cos(a) * d.y);
}

void ExactMisregistration(const SceneOptions& o, Epoch* e) {
  e->rotation_centre_m = {o.origin_easting_m + 0.5 * o.width_m,
                          o.origin_northing_m - 0.5 * o.height_m};
  if (o.later_shift_east_m == 0.0 && o.later_shift_north_m == 0.0 && o.later_rotation_deg == 0.0)
    return;
  e->shift_x_m = o.later_shift_east_m;
  e->shift_y_m = o.later_shift_north_m;
  e->rotation_deg = o.later_rotation_deg;
}

void ApplyLaterEpochEdits(const SceneOptions& o, const Epoch& first, Epoch* e) {
  const raster::GeoTransform& g = e->georef.map_from_pixel;
  if (e->rotation_deg != 0.0) {
    // Destination pixel -> map -> un-rotated map -> source pixel, from three
    // points (the mapping is affine).
    std::vector<cv::Point2f> dst, src;
    for (const cv::Point2d q : {cv::Point2d(0, 0), cv::Point2d(1000, 0), cv::Point2d(0, 1000)}) {
      double mx = 0, my = 0;
      g.MapFromPixel(q.x, q.y, &mx, &my);
      const cv::Point2d m = RotateAbout({mx, my}, e->rotation_centre_m, -e->rotation_deg);
      double px = 0, py = 0;
      g.PixelFromMap(m.x, m.y, &px, &py);
      dst.emplace_back(static_cast<float>(q.x), static_cast<float>(q.y));
      src.emplace_back(static_cast<float>(px), static_cast<float>(py));
    }
    // Pixel centres sit at +0.5 in both frames, which the affine map keeps
    // (a rotation and translation of the same plane).
    const cv::Mat dst_to_src = cv::getAffineTransform(dst, src);
    // Outside the rotated footprint is nodata (0; the GeoTIFF declares it),
    // as in a rotated real image.
    cv::Mat image, labels;
    cv::max(e->image, cv::Scalar(1, 1, 1), e->image);
    cv::warpAffine(e->image,
                   image,
                   dst_to_src,
                   e->image.size(),
                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT,
                   cv::Scalar(0, 0, 0));
    cv::warpAffine(e->labels,
                   labels,
                   dst_to_src,
                   e->labels.size(),
                   cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT,
                   cv::Scalar(kTruthNodata));
    e->image = image;
    e->labels = labels;
  }
  // Places are chosen away from the changes (with 20 m to spare), so none
  // hides under them.
  std::vector<cv::Point2d> changed;
  if (o.later_nodata_m > 0.0 || o.later_cloud_m > 0.0) {
    for (const TruthChange& c : TruthChanges(first, *e)) {
      if (c.kind == "unchanged") continue;
      for (size_t k = 0; k < c.geometry_m.size(); ++k) {
        changed.push_back(c.geometry_m[k]);
        if (k + 1 < c.geometry_m.size()) {
          const cv::Point2d d = c.geometry_m[k + 1] - c.geometry_m[k];
          const int n = static_cast<int>(cv::norm(d) / 2.0);
          for (int i = 1; i < n; ++i) changed.push_back(c.geometry_m[k] + d * (double(i) / n));
        }
      }
    }
  }
  // A square of side `side` centred on a junction unchanged since the first
  // epoch, away from the border, the changes and `avoid`, nearest to `aim`.
  auto place = [&](double side, const cv::Point2d& aim, const std::vector<cv::Rect2d>& avoid) {
    const double half = 0.5 * side;
    const TruthJunction* best = nullptr;
    for (const TruthJunction& j : first.junctions) {
      bool clear = true;
      for (const auto& p : changed)
        clear = clear && (std::abs(p.x - j.x_m) > half + 20 || std::abs(p.y - j.y_m) > half + 20);
      const cv::Rect2d area(j.x_m - half - 20, j.y_m - half - 20, side + 40, side + 40);
      for (const cv::Rect2d& a : avoid) clear = clear && (area & a).area() <= 0;
      if (!clear) continue;
      const bool inside = j.x_m - half > o.origin_easting_m + 20 &&
                          j.x_m + half < o.origin_easting_m + o.width_m - 20 &&
                          j.y_m + half < o.origin_northing_m - 20 &&
                          j.y_m - half > o.origin_northing_m - o.height_m + 20;
      if (!inside) continue;
      bool kept = false;
      for (const TruthJunction& n : e->junctions) {
        kept = kept || (std::hypot(n.x_m - j.x_m, n.y_m - j.y_m) < 0.5 &&
                        n.branch_azimuths_deg.size() == j.branch_azimuths_deg.size());
      }
      if (!kept) continue;
      if (!best || std::hypot(j.x_m - aim.x, j.y_m - aim.y) <
                       std::hypot(best->x_m - aim.x, best->y_m - aim.y)) {
        best = &j;
      }
    }
    std::vector<cv::Point> corners;
    if (!best) return std::make_pair(cv::Rect2d(), corners);
    const cv::Rect2d area(best->x_m - half, best->y_m - half, 2 * half, 2 * half);
    for (const cv::Point2d c : {area.tl(),
                                cv::Point2d(area.x + area.width, area.y),
                                area.br(),
                                cv::Point2d(area.x, area.y + area.height)}) {
      const cv::Point2d px = PixelOfMapPoint(*e, c.x, c.y);
      corners.emplace_back(static_cast<int>(std::lround(px.x)),
                           static_cast<int>(std::lround(px.y)));
    }
    return std::make_pair(area, corners);
  };
  if (o.later_nodata_m > 0.0) {
    // Nearest to the point at 30% of the width and height.
    const auto [area, corners] =
        place(o.later_nodata_m,
              {o.origin_easting_m + 0.3 * o.width_m, o.origin_northing_m - 0.3 * o.height_m},
              {});
    if (!corners.empty()) {
      e->nodata_areas_m.push_back(area);
      // Keep 0 for nodata only: the GeoTIFF declares it.
      cv::max(e->image, cv::Scalar(1, 1, 1), e->image);
      cv::fillConvexPoly(e->image, corners, cv::Scalar(0, 0, 0));
      cv::fillConvexPoly(e->labels, corners, cv::Scalar(kTruthNodata));
    }
  }
  if (o.later_cloud_m > 0.0) {
    // Nearest to the point at 70% of the width, 30% of the height.
    const auto [area, corners] =
        place(o.later_cloud_m,
              {o.origin_easting_m + 0.7 * o.width_m, o.origin_northing_m - 0.3 * o.height_m},
              e->nodata_areas_m);
    if (!corners.empty()) {
      e->cloud_areas_m.push_back(area);
      // Valid pixels, near white with a faint haze of noise (deterministic).
      cv::Mat mask = cv::Mat::zeros(e->image.size(), CV_8UC1);
      cv::fillConvexPoly(mask, corners, cv::Scalar(255));
      cv::Mat cloud(e->image.size(), CV_8UC3);
      cv::RNG rng(static_cast<uint64_t>(o.seed) * 7919u + 17u);
      rng.fill(cloud, cv::RNG::UNIFORM, cv::Scalar(238, 240, 242), cv::Scalar(250, 252, 254));
      cloud.copyTo(e->image, mask);
      e->labels.setTo(cv::Scalar(kTruthNodata), mask);
    }
  }
}

void AddReroute(const SceneOptions& o, Network* net) {
  std::vector<int> degree(net->nodes_m.size(), 0);
  for (const Edge& e : net->edges) {
    if (e.removed || e.first_epoch != 0 || e.last_epoch != kForever) continue;
    ++degree[e.from];
    ++degree[e.to];
  }
  std::set<int> changing(net->removed_edges.begin(), net->removed_edges.end());
  // The aim: 70% across and down (the nodata square aims at 30%).
  const Vec2 aim(0.7 * o.width_m, -0.7 * o.height_m);
  int best = -1;
  double best_d = 1e300;
  Polyline best_line;
  for (int k = 0; k < static_cast<int>(net->edges.size()); ++k) {
    const Edge& e = net->edges[k];
    if (e.removed || e.first_epoch != 0 || e.last_epoch != kForever || changing.count(k)) continue;
    if (e.bulb_radius_m > 0 || degree[e.from] < 3 || degree[e.to] < 3) continue;
    const Street& st = net->streets[e.street];
    if (st.dual_carriageway || st.curved) continue;
    const Vec2 a = net->nodes_m[e.from], b = net->nodes_m[e.to];
    const double len = Norm(b - a);
    if (len < 80 || len > 170 || std::abs(PolylineLength(e.points_m) - len) > 0.5) continue;
    const Vec2 d = (b - a) * (1.0 / len);
    for (double side : {1.0, -1.0}) {
      const Vec2 n = LeftNormal(d) * (20.0 * side);
      const Polyline detour = {a,
                               a + d * (0.3 * len),
                               a + d * (0.3 * len) + n,
                               b - d * (0.3 * len) + n,
                               b - d * (0.3 * len),
                               b};
      const Vec2 mid = (a + b) * 0.5 + n;
      bool clear = mid.x > 30 && mid.x < o.width_m - 30 && mid.y < -30 && mid.y > -o.height_m + 30;
      if (!net->water_area.empty()) clear = clear && !PointInPolygon(mid, net->water_area);
      for (const Polygon& p : net->special_areas) clear = clear && !PointInPolygon(mid, p);
      for (const Polygon& p : net->no_house_areas) clear = clear && !PointInPolygon(mid, p);
      // No other road within 30 m of the detour's far side.
      for (const Edge& other : net->edges) {
        if (&other == &e || other.removed) continue;
        for (size_t i = 0; i + 1 < other.points_m.size() && clear; ++i) {
          clear = SegmentSegmentDistance(
                      detour[2], detour[3], other.points_m[i], other.points_m[i + 1]) > 30.0;
        }
      }
      if (!clear) continue;
      const double dist = Norm(mid - aim);
      if (dist < best_d) best = k, best_d = dist, best_line = detour;
    }
  }
  if (best < 0) return;
  Edge detour = net->edges[best];
  detour.points_m = best_line;
  detour.first_epoch = 1;
  net->edges[best].last_epoch = 0;
  net->edges.push_back(detour);
}

void AddBranch(const SceneOptions& o, Network* net) {
  // Degrees and incident edges over the edges of every epoch.
  std::vector<std::vector<int>> incident(net->nodes_m.size());
  for (int k = 0; k < static_cast<int>(net->edges.size()); ++k) {
    const Edge& e = net->edges[k];
    if (e.removed) continue;
    incident[e.from].push_back(k);
    incident[e.to].push_back(k);
  }
  std::set<int> changing(net->removed_edges.begin(), net->removed_edges.end());
  // The aim: 30% across, 70% down (the nodata square aims at 30%/30%, the
  // re-route at 70%/70%, the cloud at 70%/30%).
  const Vec2 aim(0.3 * o.width_m, -0.7 * o.height_m);
  constexpr double kLengthM = 40.0;
  int best_node = -1, best_street = -1;
  Vec2 best_dir(0, 0);
  double best_d = 1e300;
  for (int node = 0; node < static_cast<int>(net->nodes_m.size()); ++node) {
    if (incident[node].size() != 3) continue;
    std::vector<Vec2> dirs;
    bool plain = true;
    for (int k : incident[node]) {
      const Edge& e = net->edges[k];
      plain = plain && e.first_epoch == 0 && e.last_epoch == kForever && !changing.count(k) &&
              e.bulb_radius_m == 0 && !net->streets[e.street].dual_carriageway;
      const Polyline& p = e.points_m;
      const Vec2 next = e.from == node ? p[1] : p[p.size() - 2];
      dirs.push_back((next - net->nodes_m[node]) * (1.0 / Norm(next - net->nodes_m[node])));
    }
    if (!plain) continue;
    // The widest gap between the three branches, if at least 150 degrees
    // (a T's or a wide Y's open side): the new branch bisects it.
    std::vector<std::pair<double, int>> angles;
    for (int k = 0; k < 3; ++k) angles.push_back({std::atan2(dirs[k].y, dirs[k].x), k});
    std::sort(angles.begin(), angles.end());
    for (int k = 0; k < 3; ++k) {
      const double a0 = angles[k].first;
      double a1 = angles[(k + 1) % 3].first;
      if (a1 <= a0) a1 += 2 * CV_PI;
      if (a1 - a0 < 150.0 * CV_PI / 180.0) continue;
      const double mid_angle = 0.5 * (a0 + a1);
      const Vec2 dir(std::cos(mid_angle), std::sin(mid_angle));
      const Vec2 start = net->nodes_m[node];
      const Vec2 end = start + dir * kLengthM;
      bool clear = end.x > 30 && end.x < o.width_m - 30 && end.y < -30 && end.y > -o.height_m + 30;
      const Vec2 mid = start + dir * (0.5 * kLengthM);
      for (const Vec2& q : {mid, end}) {
        if (!net->water_area.empty()) clear = clear && !PointInPolygon(q, net->water_area);
        for (const Polygon& p : net->special_areas) clear = clear && !PointInPolygon(q, p);
      }
      // No other road within 25 m of the stub beyond the junction's own.
      const Vec2 from = start + dir * 12.0;
      for (int e = 0; e < static_cast<int>(net->edges.size()) && clear; ++e) {
        const Edge& other = net->edges[e];
        if (other.removed || other.from == node || other.to == node) continue;
        for (size_t i = 0; i + 1 < other.points_m.size() && clear; ++i) {
          clear =
              SegmentSegmentDistance(from, end, other.points_m[i], other.points_m[i + 1]) > 25.0;
        }
      }
      if (!clear) continue;
      const double dist = Norm(mid - aim);
      if (dist < best_d) {
        best_d = dist, best_node = node, best_dir = dir;
        best_street = net->edges[incident[node][angles[k].second]].street;
      }
    }
  }
  if (best_node < 0) return;
  Street street = net->streets[best_street];
  street.curved = false;
  street.built_epoch = 1;
  net->streets.push_back(street);
  net->nodes_m.push_back(net->nodes_m[best_node] + best_dir * kLengthM);
  Edge stub;
  stub.from = best_node;
  stub.to = static_cast<int>(net->nodes_m.size()) - 1;
  stub.points_m = {net->nodes_m[best_node], net->nodes_m.back()};
  stub.street = static_cast<int>(net->streets.size()) - 1;
  stub.first_epoch = 1;
  net->edges.push_back(stub);
}

}  // namespace internal

namespace {

double PointPolylineDistance(const cv::Point2d& p, const std::vector<cv::Point2d>& line) {
  double best = 1e300;
  for (size_t k = 0; k + 1 < line.size(); ++k) {
    const cv::Point2d a = line[k], b = line[k + 1], d = b - a;
    const double len2 = d.dot(d);
    const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, cv::norm(p - (a + t * d)));
  }
  return best;
}

std::vector<cv::Point2d> Samples(const std::vector<cv::Point2d>& line, double step) {
  std::vector<cv::Point2d> out;
  for (size_t k = 0; k + 1 < line.size(); ++k) {
    const double len = cv::norm(line[k + 1] - line[k]);
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int i = 0; i < n; ++i) out.push_back(line[k] + (line[k + 1] - line[k]) * (double(i) / n));
  }
  if (!line.empty()) out.push_back(line.back());
  return out;
}

bool InAreas(const cv::Point2d& p, const std::vector<cv::Rect2d>& areas) {
  for (const auto& a : areas) {
    if (p.x >= a.x && p.x <= a.x + a.width && p.y >= a.y && p.y <= a.y + a.height) return true;
  }
  return false;
}

// (matched share, kept unmatched metres) of `line` against `others`.
std::pair<double, double> RoadShare(const std::vector<cv::Point2d>& line,
                                    const std::vector<TruthRoad>& others) {
  const std::vector<cv::Point2d> s = Samples(line, 2.0);
  std::vector<bool> hit(s.size());
  for (size_t k = 0; k < s.size(); ++k) {
    for (const TruthRoad& o : others) {
      if (PointPolylineDistance(s[k], o.centreline_m) <= 1.5) {
        hit[k] = true;
        break;
      }
    }
  }
  double matched = 0, kept = 0;
  const double step = s.size() > 1 ? 2.0 : 0.0;
  for (size_t k = 0; k < s.size();) {
    size_t e = k;
    while (e < s.size() && hit[e] == hit[k]) ++e;
    const double run = step * (e - k);
    if (hit[k])
      matched += run;
    else if (run >= 15.0)
      kept += run;
    k = e;
  }
  const double total = step * (s.size() - 1);
  return {total > 0 ? std::min(1.0, matched / total) : 1.0, kept};
}

double ShareInAreas(const std::vector<cv::Point2d>& line, const std::vector<cv::Rect2d>& areas) {
  const std::vector<cv::Point2d> s = Samples(line, 2.0);
  int in = 0;
  for (const auto& p : s) in += InAreas(p, areas);
  return s.empty() ? 0.0 : double(in) / s.size();
}

}  // namespace

std::vector<TruthChange> TruthChanges(const Epoch& older, const Epoch& newer) {
  std::vector<TruthChange> out;
  std::vector<cv::Rect2d> areas = newer.nodata_areas_m;
  areas.insert(areas.end(), newer.cloud_areas_m.begin(), newer.cloud_areas_m.end());
  for (const TruthRoad& r : older.roads) {
    const auto [share, kept] = RoadShare(r.centreline_m, newer.roads);
    TruthChange c;
    c.road = true;
    c.older_id = r.id;
    c.geometry_m = r.centreline_m;
    c.kind = kept == 0 ? "unchanged" : share < 0.2 ? "removed" : "changed";
    if (ShareInAreas(r.centreline_m, areas) >= 0.5) c.kind = "not_observed";
    out.push_back(std::move(c));
  }
  for (const TruthRoad& r : newer.roads) {
    const auto [share, kept] = RoadShare(r.centreline_m, older.roads);
    if (kept == 0) continue;
    TruthChange c;
    c.road = true;
    c.newer_id = r.id;
    c.geometry_m = r.centreline_m;
    c.kind = share < 0.2 ? "added" : "changed";
    if (ShareInAreas(r.centreline_m, areas) >= 0.5) c.kind = "not_observed";
    out.push_back(std::move(c));
  }
  std::vector<bool> newer_used(newer.junctions.size());
  for (const TruthJunction& j : older.junctions) {
    TruthChange c;
    c.older_id = j.id;
    c.geometry_m = {{j.x_m, j.y_m}};
    int best = -1;
    double best_d = 3.0;
    for (size_t k = 0; k < newer.junctions.size(); ++k) {
      const double d = std::hypot(newer.junctions[k].x_m - j.x_m, newer.junctions[k].y_m - j.y_m);
      if (!newer_used[k] && d <= best_d) best = static_cast<int>(k), best_d = d;
    }
    if (best >= 0) {
      newer_used[best] = true;
      c.newer_id = newer.junctions[best].id;
      c.kind = newer.junctions[best].branch_azimuths_deg.size() == j.branch_azimuths_deg.size()
                   ? "unchanged"
                   : "changed";
    } else {
      c.kind = "removed";
    }
    if (InAreas(c.geometry_m[0], areas)) c.kind = "not_observed";
    out.push_back(std::move(c));
  }
  for (size_t k = 0; k < newer.junctions.size(); ++k) {
    if (newer_used[k]) continue;
    TruthChange c;
    c.newer_id = newer.junctions[k].id;
    c.geometry_m = {{newer.junctions[k].x_m, newer.junctions[k].y_m}};
    c.kind = InAreas(c.geometry_m[0], areas) ? "not_observed" : "added";
    out.push_back(std::move(c));
  }
  return out;
}

void WriteTruthChanges(const Epoch& older, const Epoch& newer, const std::string& path) {
  const raster::CrsTransform to_wgs84(newer.georef.crs_wkt, raster::Wgs84Wkt());
  JsonWriter w(1);
  w.BeginObject().Key("type").String("FeatureCollection");
  w.Key("older").String(older.name).Key("newer").String(newer.name);
  w.Key("features").BeginArray();
  for (const TruthChange& c : TruthChanges(older, newer)) {
    w.BeginObject().Key("type").String("Feature").Key("geometry").BeginObject();
    w.Key("type").String(c.road ? "LineString" : "Point").Key("coordinates");
    auto position = [&](const cv::Point2d& p) {
      double x = p.x, y = p.y;
      to_wgs84.Transform(&x, &y);
      w.BeginArray().Double(x, 10).Double(y, 10).EndArray();
    };
    if (c.road) {
      w.BeginArray();
      for (const auto& p : c.geometry_m) position(p);
      w.EndArray();
    } else {
      position(c.geometry_m[0]);
    }
    w.EndObject().Key("properties").BeginObject();
    w.Key("kind").String(c.kind).Key("feature").String(c.road ? "road" : "intersection");
    w.Key("older_id").Int(c.older_id).Key("newer_id").Int(c.newer_id);
    w.EndObject().EndObject();
  }
  w.EndArray().EndObject();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << w.str() << "\n";
    f.flush();
    if (!f) throw OutputError(StrCat(tmp, ": write failed"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw OutputError(StrCat(path, ": cannot rename: ", ec.message()));
}

}  // namespace survey::sim
