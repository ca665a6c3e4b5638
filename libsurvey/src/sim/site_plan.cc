#include "site_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace survey::sim::internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A street edge as an obstacle.
struct RoadShape {
  int edge = -1;
  Polyline points;
  double half_width = 0.0;
  double extent = 0.0;  // half width plus verge and sidewalk, if any
  double width = 0.0;
  Box box;
  int first = 0, last = kForever;
  Vec2 bulb_centre;
  double bulb_radius = 0.0;
};

bool Overlap(int f0, int l0, int f1, int l1) { return f0 <= l1 && f1 <= l0; }

cv::Vec3d Jitter(Rng& rng, const cv::Vec3d& rgb, double amount) {
  const double common = rng.Uniform(-amount, amount);
  return cv::Vec3d(rgb[0] + common + rng.Uniform(-2, 2),
                   rgb[1] + common + rng.Uniform(-2, 2),
                   rgb[2] + common + rng.Uniform(-2, 2));
}

Polygon Blob(
    Rng& rng, const Vec2& centre, double rx, double ry, double angle, double roughness, int n) {
  double amp[6], phase[6];
  for (int k = 2; k < 6; ++k) {
    amp[k] = rng.Uniform(0.0, roughness);
    phase[k] = rng.Uniform(0.0, 2.0 * kPi);
  }
  Polygon p;
  p.reserve(n);
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    double f = 1.0;
    for (int k = 2; k < 6; ++k) f += amp[k] * std::cos(k * phi + phase[k]);
    p.push_back(centre + Rotate(Vec2(rx * f * std::cos(phi), ry * f * std::sin(phi)), angle));
  }
  return p;
}

class Planner {
 public:
  Planner(const Network& net, const SceneOptions& o, uint64_t seed)
      : net_(net), o_(o), rng_(seed) {}

  SitePlan Run();

 private:
  bool InsideExtended(const Vec2& p, double margin) const {
    return p.x >= -margin && p.x <= o_.width_m + margin && p.y <= margin &&
           p.y >= -o_.height_m - margin;
  }
  // Smallest gap between `poly` and the road surfaces (with sidewalks) that
  // exist during [first, last]; `skip_edge` is ignored.
  double RoadGap(const Polygon& poly, int first, int last, int skip_edge = -1) const {
    const Box pb = BoundsOf(poly);
    double best = kInf;
    for (const RoadShape& r : roads_) {
      if (r.edge == skip_edge || !Overlap(first, last, r.first, r.last)) continue;
      if (!pb.Overlaps(r.box, r.extent + r.bulb_radius + 15.0)) continue;
      best = std::min(best, DistancePolygonPolyline(poly, r.points) - r.extent);
      if (r.bulb_radius > 0.0) {
        const double d = PointInPolygon(r.bulb_centre, poly)
                             ? 0.0
                             : DistancePointPolygonBoundary(r.bulb_centre, poly);
        best = std::min(best, d - r.bulb_radius - (r.extent - r.half_width));
      }
    }
    return best;
  }
  double PolygonGap(const Polygon& poly, const std::vector<Polygon>& others) const {
    double best = kInf;
    const Box pb = BoundsOf(poly);
    for (const Polygon& q : others) {
      if (!pb.Overlaps(BoundsOf(q), 20.0)) continue;
      best = std::min(best, DistancePolygonPolygon(poly, q));
    }
    return best;
  }
  double HouseGap(const Polygon& poly) const {
    double best = kInf;
    const Box pb = BoundsOf(poly);
    for (size_t k = 0; k < plan_.houses.size(); ++k) {
      if (!pb.Overlaps(house_boxes_[k], 10.0)) continue;
      best = std::min(best, DistancePolygonPolygon(poly, plan_.houses[k].footprint_m));
    }
    return best;
  }
  bool InAreas(const Polygon& poly, const std::vector<Polygon>& areas) const {
    for (const Polygon& a : areas) {
      if (DistancePolygonPolygon(poly, a) == 0.0) return true;
    }
    return false;
  }
  double WaterGap(const Polygon& poly) const {
    return plan_.water_m.empty() ? kInf : DistancePolygonPolygon(poly, plan_.water_m);
  }
  std::vector<Polygon> ParkingOutlines() const {
    std::vector<Polygon> out;
    for (const ParkingLot& p : plan_.parking) out.push_back(p.outline_m);
    return out;
  }
  void AddHouse(House h) {
    house_boxes_.push_back(BoundsOf(h.footprint_m));
    plan_.houses.push_back(std::move(h));
  }

  void CollectRoads();
  void PlanLake();
  void PlanParking();
  bool TryParkingLot(const RoadShape& road, bool attached);
  void PlanHouses();
  House MakeHouse(
      const Vec2& centre, const Vec2& axis, double half_along, double half_across, int first_epoch);
  void PlanSoil();
  void PlanTrees();
  bool TreeConflict(const Vec2& t, double r, int epoch) const;
  void TryTree(const Vec2& t, double r, int first_epoch);

  const Network& net_;
  const SceneOptions& o_;
  Rng rng_;
  SitePlan plan_;
  std::vector<RoadShape> roads_;
  std::vector<Box> house_boxes_;
};

void Planner::CollectRoads() {
  for (size_t k = 0; k < net_.edges.size(); ++k) {
    const Edge& e = net_.edges[k];
    const Street& s = net_.streets[e.street];
    RoadShape r;
    r.edge = static_cast<int>(k);
    r.points = e.points_m;
    r.width = s.width_m;
    r.half_width = 0.5 * s.width_m;
    r.extent = r.half_width + (s.sidewalks ? plan_.verge_m + plan_.sidewalk_m : 0.0);
    r.box = BoundsOf(e.points_m);
    r.first = e.first_epoch;
    r.last = e.last_epoch;
    if (e.bulb_radius_m > 0.0) {
      r.bulb_centre = net_.nodes_m[e.to];
      r.bulb_radius = e.bulb_radius_m;
    }
    roads_.push_back(std::move(r));
  }
}

void Planner::PlanLake() {
  if (net_.water_area.size() != 4) return;
  const Polygon& a = net_.water_area;
  const Vec2 c = Centroid(a);
  const double side0 = 0.5 * (Norm(a[1] - a[0]) + Norm(a[2] - a[3]));
  const double side1 = 0.5 * (Norm(a[3] - a[0]) + Norm(a[2] - a[1]));
  const Vec2 axis = Normalized((a[1] - a[0]) + (a[2] - a[3]));
  double max_w = 0.0;
  for (const RoadShape& r : roads_) {
    if (DistancePolygonPolyline(a, r.points) < 1.0) max_w = std::max(max_w, r.extent);
  }
  const double clear = max_w + 14.0;
  double rx = 0.5 * side0 - clear, ry = 0.5 * side1 - clear;
  if (rx < 12.0 || ry < 12.0) return;
  const double angle = std::atan2(axis.y, axis.x) + rng_.Uniform(-0.15, 0.15);
  const Vec2 centre = c + Vec2(rng_.Uniform(-3, 3), rng_.Uniform(-3, 3));
  for (int attempt = 0; attempt < 8; ++attempt) {
    Polygon lake = Blob(rng_, centre, rx, ry, angle, 0.06, 160);
    if (RoadGap(lake, 0, kForever) >= 10.0) {
      plan_.water_m = lake;
      break;
    }
    rx *= 0.9;
    ry *= 0.9;
  }
  if (plan_.water_m.empty()) return;
  // Gravel path round the lake.
  const double offset = rng_.Uniform(6.0, 9.0);
  Polygon path = OffsetPolygon(plan_.water_m, offset);
  if (RoadGap(path, 0, kForever) >= 3.0 + plan_.footpath_width_m) {
    plan_.footpath_m.assign(path.begin(), path.end());
    plan_.footpath_m.push_back(path.front());
  }
}

bool Planner::TryParkingLot(const RoadShape& road, bool attached) {
  if (road.points.size() != 2 || road.first != 0 || road.last != kForever) return false;
  const Street& street = net_.streets[net_.edges[road.edge].street];
  if (street.width_m < 6.9) return false;
  const Vec2 a = road.points[0], b = road.points[1];
  const double len = Norm(b - a);
  const Vec2 t = Normalized(b - a);
  const double length = attached ? rng_.Uniform(42.0, 60.0) : rng_.Uniform(32.0, 45.0);
  const double depth = attached ? rng_.Uniform(26.0, 36.0) : rng_.Uniform(22.0, 30.0);
  const double margin = 12.0 + 12.0;  // away from the junction areas
  if (len < length + 2.0 * margin) return false;
  const double s = rng_.Uniform(margin + 0.5 * length, len - margin - 0.5 * length);
  const double side = rng_.Chance(0.5) ? 1.0 : -1.0;
  const Vec2 n = LeftNormal(t) * side;
  const Vec2 base = a + s * t;
  auto at = [&](double u, double v) { return base + u * t + v * n; };
  const double v_front = attached ? road.half_width - 0.4 : road.extent + 5.0;
  const double v_back = v_front + depth;
  const double hl = 0.5 * length;
  Polygon outline;
  if (attached) {
    outline = {at(-hl, v_front), at(hl, v_front), at(hl, v_back), at(-hl, v_back)};
  } else {
    const double vs = road.half_width - 0.3;
    outline = {at(-3.0, vs),
               at(3.0, vs),
               at(3.0, v_front),
               at(hl, v_front),
               at(hl, v_back),
               at(-hl, v_back),
               at(-hl, v_front),
               at(-3.0, v_front)};
  }
  const Polygon lot_only = {at(-hl, v_front), at(hl, v_front), at(hl, v_back), at(-hl, v_back)};
  if (RoadGap(lot_only, 0, kForever, road.edge) < 3.0) return false;
  if (RoadGap(outline, 0, kForever, road.edge) < 1.0) return false;
  if (InAreas(outline, net_.special_areas) || WaterGap(outline) < 10.0) return false;
  if (PolygonGap(outline, ParkingOutlines()) < 10.0) return false;
  for (const Vec2& p : outline) {
    if (!InsideExtended(p, -6.0)) return false;
  }
  ParkingLot lot;
  lot.outline_m = outline;
  lot.asphalt_grey = rng_.Uniform(92.0, 120.0);
  // Stall rows from the back: a single row, then double rows with aisles.
  const double stall_w = 2.5, stall_d = 5.0, aisle = 6.5;
  std::vector<std::pair<double, double>> bands;  // v ranges of stall rows
  double top = v_back - 0.5;
  bands.push_back({top - stall_d, top});
  top -= stall_d + aisle;
  while (top - 2.0 * stall_d >= v_front + aisle) {
    bands.push_back({top - stall_d, top});
    bands.push_back({top - 2.0 * stall_d, top - stall_d});
    top -= 2.0 * stall_d + aisle;
  }
  const int n_stalls = static_cast<int>(std::floor((length - 2.0) / stall_w));
  for (const auto& band : bands) {
    for (int k = 0; k <= n_stalls; ++k) {
      const double u = -hl + 1.0 + k * stall_w;
      lot.stall_lines_m.push_back({at(u, band.first), at(u, band.second)});
      if (k < n_stalls) {
        lot.slots.push_back({at(u + 0.5 * stall_w, 0.5 * (band.first + band.second)), n});
      }
    }
  }
  plan_.parking.push_back(lot);
  if (attached) {
    // A store behind the lot, with a road-like flat roof.
    const double store_depth = rng_.Uniform(16.0, 24.0);
    const double half = hl * rng_.Uniform(0.7, 0.9);
    const double v0 = v_back + 1.5;
    House store = MakeHouse(
        at(rng_.Uniform(-0.1, 0.1) * hl, v0 + 0.5 * store_depth), t, half, 0.5 * store_depth, 0);
    store.roof = RoofKind::kFlat;
    store.road_like = true;
    const double g = rng_.Uniform(96.0, 120.0);
    store.roof_rgb = cv::Vec3d(g + 2, g + 1, g);
    store.height_m = rng_.Uniform(6.0, 8.0);
    if (RoadGap(store.footprint_m, 0, kForever) >= 3.0 && WaterGap(store.footprint_m) > 6.0 &&
        !InAreas(store.footprint_m, net_.special_areas)) {
      AddHouse(store);
    }
  }
  return true;
}

void Planner::PlanParking() {
  if (!o_.parking_lots) return;
  // Candidates in a seeded shuffle; wider streets first for the attached lot.
  std::vector<int> order(roads_.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  for (int k = static_cast<int>(order.size()) - 1; k > 0; --k) {
    std::swap(order[k], order[rng_.Int(0, k)]);
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return (roads_[a].width >= 9.0) > (roads_[b].width >= 9.0);
  });
  for (int pass = 0; pass < 2; ++pass) {
    for (int k : order) {
      if (!InsideExtended(roads_[k].points.front(), -10.0) ||
          !InsideExtended(roads_[k].points.back(), -10.0)) {
        continue;
      }
      bool placed = false;
      for (int attempt = 0; attempt < 3 && !placed; ++attempt) {
        placed = TryParkingLot(roads_[k], pass == 0);
      }
      if (placed) break;
    }
  }
}

House Planner::MakeHouse(
    const Vec2& centre, const Vec2& axis, double half_along, double half_across, int first_epoch) {
  House h;
  h.centre_m = centre;
  h.first_epoch = first_epoch;
  // The ridge runs along the longer side.
  if (half_across > half_along) {
    h.axis = LeftNormal(axis);
    h.half_along_m = half_across;
    h.half_across_m = half_along;
  } else {
    h.axis = axis;
    h.half_along_m = half_along;
    h.half_across_m = half_across;
  }
  h.footprint_m = OrientedRectangle(centre, h.axis, h.half_along_m, h.half_across_m);
  const double kind = rng_.Uniform();
  h.roof = kind < 0.47 ? RoofKind::kGable : kind < 0.85 ? RoofKind::kHip : RoofKind::kFlat;
  h.height_m = h.roof == RoofKind::kFlat ? rng_.Uniform(3.5, 6.0) : rng_.Uniform(5.0, 8.0);
  static const cv::Vec3d kPalette[] = {
      {170, 86, 62},    // terracotta
      {128, 72, 56},    // red-brown
      {116, 96, 76},    // brown
      {80, 67, 58},     // dark brown-grey (warmer than asphalt)
      {198, 196, 188},  // light grey (lighter than asphalt)
      {214, 212, 205},  // white
      {128, 108, 90},   // weathered wood
      {150, 112, 82},   // tan shingle
  };
  static const double kWeights[] = {0.2, 0.14, 0.14, 0.12, 0.12, 0.1, 0.1, 0.08};
  double u = rng_.Uniform(), acc = 0.0;
  int pick = 0;
  for (int k = 0; k < 8; ++k) {
    acc += kWeights[k];
    if (u < acc) {
      pick = k;
      break;
    }
  }
  h.roof_rgb = Jitter(rng_, kPalette[pick], 8.0);
  if (h.roof == RoofKind::kFlat) {
    // Flat roofs: gravel/membrane light grey, or road-like grey.
    if (rng_.Chance(0.4)) {
      h.road_like = true;
      const double g = rng_.Uniform(95.0, 122.0);
      h.roof_rgb = cv::Vec3d(g + rng_.Uniform(-2, 3), g, g - rng_.Uniform(0, 3));
    } else {
      h.roof_rgb = Jitter(rng_, cv::Vec3d(188, 185, 176), 10.0);
    }
  }
  return h;
}

void Planner::PlanHouses() {
  const std::vector<Polygon> lots = ParkingOutlines();
  auto fits = [&](const House& h) {
    if (!InsideExtended(h.centre_m, 25.0)) return false;
    if (RoadGap(h.footprint_m, h.first_epoch, kForever) < 2.5) return false;
    if (InAreas(h.footprint_m, net_.no_house_areas)) return false;
    if (WaterGap(h.footprint_m) < 6.0) return false;
    if (PolygonGap(h.footprint_m, lots) < 2.0) return false;
    if (HouseGap(h.footprint_m) < 2.0) return false;
    return true;
  };
  // Frontage houses along every street, both sides.
  for (size_t k = 0; k < roads_.size(); ++k) {
    const RoadShape& road = roads_[k];
    const double len = PolylineLength(road.points);
    const Street& street = net_.streets[net_.edges[road.edge].street];
    for (int side = -1; side <= 1; side += 2) {
      double s = rng_.Uniform(3.0, 9.0);
      while (s < len - 4.0) {
        const double frontage = rng_.Uniform(15.0, 22.0);
        const double sc = s + 0.5 * frontage;
        s += frontage;
        if (sc > len - 4.0) break;
        if (!rng_.Chance(0.88)) continue;
        const double half_along = rng_.Uniform(4.5, std::min(7.5, 0.5 * frontage - 1.5));
        const double half_depth = rng_.Uniform(4.0, 6.5);
        const double setback = rng_.Uniform(4.5, 8.0) + (street.dual_carriageway ? 4.0 : 0.0);
        const Vec2 p = PointAt(road.points, sc);
        const Vec2 t = TangentAt(road.points, sc);
        const Vec2 n = LeftNormal(t) * static_cast<double>(side);
        const double front = road.extent + setback;
        House h = MakeHouse(p + n * (front + half_depth), t, half_along, half_depth, road.first);
        if (!fits(h)) continue;
        AddHouse(h);
        // Driveway from the road to the house front, beside the centre.
        if (rng_.Chance(0.7)) {
          const double ds = sc + (rng_.Chance(0.5) ? 1.0 : -1.0) * (half_along - 2.0);
          const Vec2 pd = PointAt(road.points, ds);
          const Vec2 nd = LeftNormal(TangentAt(road.points, ds)) * static_cast<double>(side);
          const double v0 = road.half_width - 0.3, v1 = front + 0.6;
          Driveway d;
          d.outline_m = OrientedRectangle(
              pd + nd * (0.5 * (v0 + v1)), nd, 0.5 * (v1 - v0), rng_.Uniform(1.5, 1.8));
          d.first_epoch = h.first_epoch;
          // Must not touch another house or a lot.
          bool ok = PolygonGap(d.outline_m, lots) > 1.0 && WaterGap(d.outline_m) > 3.0;
          for (size_t q = 0; ok && q + 1 < plan_.houses.size(); ++q) {
            if (DistancePolygonPolygon(d.outline_m, plan_.houses[q].footprint_m) < 1.0) ok = false;
          }
          if (ok) plan_.driveways.push_back(d);
        }
      }
    }
  }
  // New houses where a street was removed.
  for (int e : net_.removed_edges) {
    const Edge& edge = net_.edges[e];
    const double len = PolylineLength(edge.points_m);
    for (double s = 14.0; s < len - 14.0; s += rng_.Uniform(16.0, 22.0)) {
      const Vec2 t = TangentAt(edge.points_m, s);
      const Vec2 p = PointAt(edge.points_m, s) + LeftNormal(t) * rng_.Uniform(-1.0, 1.0);
      House h =
          MakeHouse(p, t, rng_.Uniform(5.0, 7.0), rng_.Uniform(4.5, 6.0), edge.last_epoch + 1);
      if (fits(h)) AddHouse(h);
    }
  }
  // Infill: a few new buildings in later epochs.
  const Vec2 grid_axis = FromAngle(net_.grid_rotation_rad);
  const double scale = o_.width_m * o_.height_m / (512.0 * 512.0);
  for (int epoch = 1; epoch < o_.years; ++epoch) {
    const int wanted = std::max(2, static_cast<int>(std::round(5.0 * scale)));
    int placed = 0;
    for (int attempt = 0; attempt < 300 && placed < wanted; ++attempt) {
      const Vec2 c(rng_.Uniform(10.0, o_.width_m - 10.0), -rng_.Uniform(10.0, o_.height_m - 10.0));
      const Vec2 axis = rng_.Chance(0.5) ? grid_axis : LeftNormal(grid_axis);
      House h = MakeHouse(c, axis, rng_.Uniform(4.5, 8.0), rng_.Uniform(4.0, 6.0), epoch);
      if (h.road_like) continue;
      if (!fits(h) || RoadGap(h.footprint_m, epoch, kForever) < 8.0) continue;
      AddHouse(h);
      ++placed;
    }
  }
}

void Planner::PlanSoil() {
  const int wanted =
      std::max(1, static_cast<int>(std::round(3.0 * o_.width_m * o_.height_m / (512.0 * 512.0))));
  int placed = 0;
  std::vector<Polygon> houses;
  for (const House& h : plan_.houses) houses.push_back(h.footprint_m);
  const std::vector<Polygon> lots = ParkingOutlines();
  for (int attempt = 0; attempt < 200 && placed < wanted; ++attempt) {
    const Vec2 c(rng_.Uniform(0.0, o_.width_m), -rng_.Uniform(0.0, o_.height_m));
    const double r = rng_.Uniform(6.0, 13.0);
    Polygon soil = Blob(rng_, c, r, r * rng_.Uniform(0.6, 1.0), rng_.Uniform(0, kPi), 0.12, 40);
    if (RoadGap(soil, 0, kForever) < 2.0 || PolygonGap(soil, houses) < 1.5 ||
        WaterGap(soil) < 5.0 || PolygonGap(soil, lots) < 2.0) {
      continue;
    }
    if (!plan_.footpath_m.empty() && DistancePolygonPolyline(soil, plan_.footpath_m) < 3.0) {
      continue;
    }
    plan_.soil_m.push_back(soil);
    ++placed;
  }
}

bool Planner::TreeConflict(const Vec2& t, double r, int epoch) const {
  for (const RoadShape& road : roads_) {
    if (epoch < road.first || epoch > road.last) continue;
    if (!road.box.Overlaps(Box{t.x, t.y, t.x, t.y}, road.extent + r + road.bulb_radius + 2.0)) {
      continue;
    }
    const double d = DistancePointPolyline(t, road.points);
    // Trunk off the carriageway; crown over at most the outer 20% of it.
    if (d < road.half_width + 0.8 || d - r < 0.3 * road.width) return true;
    if (road.bulb_radius > 0.0) {
      const double db = Norm(t - road.bulb_centre);
      if (db < road.bulb_radius + 0.8 || db - r < 0.6 * road.bulb_radius) return true;
    }
  }
  for (size_t k = 0; k < plan_.houses.size(); ++k) {
    const House& h = plan_.houses[k];
    if (epoch < h.first_epoch) continue;
    if (!house_boxes_[k].Overlaps(Box{t.x, t.y, t.x, t.y}, r + 1.0)) continue;
    if (PointInPolygon(t, h.footprint_m) ||
        DistancePointPolygonBoundary(t, h.footprint_m) < std::max(1.0, 0.55 * r)) {
      return true;
    }
  }
  for (const Driveway& d : plan_.driveways) {
    if (epoch >= d.first_epoch && PointInPolygon(t, d.outline_m)) return true;
  }
  return false;
}

void Planner::TryTree(const Vec2& t, double r, int first_epoch) {
  if (r < 1.8 || !InsideExtended(t, 20.0)) return;
  if (!plan_.water_m.empty()) {
    if (PointInPolygon(t, plan_.water_m) ||
        DistancePointPolygonBoundary(t, plan_.water_m) < 0.6 * r + 0.5) {
      return;
    }
  }
  for (const ParkingLot& lot : plan_.parking) {
    if (PointInPolygon(t, lot.outline_m) ||
        DistancePointPolygonBoundary(t, lot.outline_m) < 0.5 * r) {
      return;
    }
  }
  if (!plan_.footpath_m.empty() && DistancePointPolyline(t, plan_.footpath_m) < 1.5) return;
  for (const Polygon& soil : plan_.soil_m) {
    if (PointInPolygon(t, soil)) return;
  }
  for (const Tree& other : plan_.trees) {
    if (Norm(other.centre_m - t) < 0.75 * (other.radius_m + r)) return;
  }
  int last = o_.years - 1;
  for (int epoch = first_epoch; epoch < o_.years; ++epoch) {
    if (TreeConflict(t, r, epoch)) {
      last = epoch - 1;
      break;
    }
  }
  if (last < first_epoch) return;
  Tree tree;
  tree.centre_m = t;
  tree.radius_m = r;
  tree.height_m = 2.0 + r * rng_.Uniform(1.5, 2.3);
  tree.first_epoch = first_epoch;
  tree.last_epoch = last == o_.years - 1 ? kForever : last;
  static const cv::Vec3d kGreens[] = {
      {48, 78, 40}, {58, 90, 44}, {42, 72, 52}, {72, 90, 46}, {38, 66, 38}, {62, 82, 56}};
  tree.rgb = Jitter(rng_, kGreens[rng_.Int(0, 5)], 5.0);
  const int lobes = rng_.Int(5, 8);
  const double phase = rng_.Uniform(0.0, 2.0 * kPi);
  const int n = 24;
  for (int k = 0; k < n; ++k) {
    const double phi = 2.0 * kPi * k / n;
    const double f = 1.0 + 0.07 * std::sin(lobes * phi + phase) + rng_.Uniform(-0.04, 0.04);
    tree.crown_m.push_back(t + r * f * FromAngle(phi));
  }
  // A few trees are felled in a later epoch.
  if (first_epoch <= o_.years - 2 && tree.last_epoch == kForever && rng_.Chance(0.04)) {
    tree.last_epoch = rng_.Int(first_epoch, o_.years - 2);
  }
  plan_.trees.push_back(std::move(tree));
}

void Planner::PlanTrees() {
  if (!o_.trees) return;
  // Street trees on the verge.
  for (const RoadShape& road : roads_) {
    const Street& street = net_.streets[net_.edges[road.edge].street];
    if (!street.street_trees || street.dual_carriageway) continue;
    const double len = PolylineLength(road.points);
    const double spacing = rng_.Uniform(9.0, 14.0);
    for (int side = -1; side <= 1; side += 2) {
      for (double s = rng_.Uniform(3.0, 8.0); s < len - 3.0;
           s += spacing * rng_.Uniform(0.85, 1.15)) {
        if (rng_.Chance(0.15)) continue;
        const double off =
            road.half_width + (street.sidewalks ? 0.5 * plan_.verge_m : rng_.Uniform(1.2, 2.6));
        const Vec2 t =
            PointAt(road.points, s) + LeftNormal(TangentAt(road.points, s)) * (side * off);
        const double r = std::min(rng_.Uniform(2.6, 4.6), off - 0.3 * road.width - 0.05);
        TryTree(t, road.first > 0 ? std::min(r, 2.4) : r, road.first);
      }
    }
  }
  // Median trees.
  if (net_.median_m.size() >= 2) {
    const double len = PolylineLength(net_.median_m);
    const double half_sep = 0.5 * net_.median_width_m;
    for (double s = rng_.Uniform(0.0, 10.0); s < len; s += rng_.Uniform(10.0, 16.0)) {
      const Vec2 p = PointAt(net_.median_m, s);
      if (!InsideExtended(p, 15.0)) continue;
      TryTree(p + LeftNormal(TangentAt(net_.median_m, s)) * rng_.Uniform(-1.0, 1.0),
              std::min(rng_.Uniform(2.5, 4.5), half_sep + 0.2 * 7.0),
              0);
    }
  }
  // Park trees, then yard trees.
  for (const Polygon& area : net_.no_house_areas) {
    const Box b = BoundsOf(area);
    const double area_m2 = std::abs(SignedArea(area));
    const int n = static_cast<int>(area_m2 / 300.0);
    for (int k = 0; k < n; ++k) {
      const Vec2 t(rng_.Uniform(b.x0, b.x1), rng_.Uniform(b.y0, b.y1));
      if (!PointInPolygon(t, area)) continue;
      TryTree(t, rng_.Uniform(2.5, 6.0), 0);
    }
  }
  const double ext = 20.0;
  const double area_m2 = (o_.width_m + 2 * ext) * (o_.height_m + 2 * ext);
  const int n = static_cast<int>(area_m2 / 420.0);
  for (int k = 0; k < n; ++k) {
    const Vec2 t(rng_.Uniform(-ext, o_.width_m + ext), -rng_.Uniform(-ext, o_.height_m + ext));
    // Occasionally a young tree planted later.
    const int first = o_.years >= 2 && rng_.Chance(0.04) ? rng_.Int(1, o_.years - 1) : 0;
    TryTree(t, first > 0 ? rng_.Uniform(1.9, 3.0) : rng_.Uniform(2.2, 5.5), first);
  }
}

SitePlan Planner::Run() {
  plan_.verge_m = rng_.Uniform(1.5, 2.5);
  plan_.sidewalk_m = rng_.Uniform(1.5, 2.0);
  CollectRoads();
  if (o_.water) PlanLake();
  PlanParking();
  PlanHouses();
  PlanSoil();
  PlanTrees();
  return plan_;
}

}  // namespace

std::vector<Polygon> PlanGlare(const SitePlan& plan, uint64_t seed) {
  std::vector<Polygon> patches;
  if (plan.water_m.empty()) return patches;
  Rng rng(seed);
  const Box b = BoundsOf(plan.water_m);
  const int wanted = rng.Int(3, 6);
  // Glare gathers in one part of the lake (towards the sun's reflection).
  const Vec2 focus(rng.Uniform(b.x0, b.x1), rng.Uniform(b.y0, b.y1));
  for (int attempt = 0; attempt < 400 && static_cast<int>(patches.size()) < wanted; ++attempt) {
    const double spread = 0.25 * std::max(b.x1 - b.x0, b.y1 - b.y0);
    const Vec2 c = focus + Vec2(rng.Normal() * spread, rng.Normal() * spread);
    const double rx = rng.Uniform(2.0, 7.0), ry = rx * rng.Uniform(0.35, 0.8);
    Polygon p = Blob(rng, c, rx, ry, rng.Uniform(0.0, kPi), 0.05, 28);
    bool ok = true;
    for (const Vec2& v : p) {
      if (!PointInPolygon(v, plan.water_m) || DistancePointPolygonBoundary(v, plan.water_m) < 2.0) {
        ok = false;
        break;
      }
    }
    for (const Polygon& q : patches) {
      if (ok && DistancePolygonPolygon(p, q) < 2.0) ok = false;
    }
    if (ok) patches.push_back(std::move(p));
  }
  return patches;
}

SitePlan PlanSite(const Network& network, const SceneOptions& options, uint64_t seed) {
  Planner planner(network, options, seed);
  return planner.Run();
}

}  // namespace survey::sim::internal
