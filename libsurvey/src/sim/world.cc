#include "survey/sim/world.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "survey/raster/georef.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

#include "geometry.h"
#include "scene_edit.h"

namespace survey::sim {
namespace {

using internal::Box;
using internal::kPi;
using internal::Polygon;
using internal::Rng;
using internal::Vec2;

// Streets, houses and lots keep this far from the lake and the forest.
constexpr double kClearance_m = 15.0;

// An irregular closed outline (a few low harmonics on an ellipse).
Polygon Outline(Rng& rng, const Vec2& centre, double rx, double ry, double roughness, int n) {
  double amp[6], phase[6];
  for (int k = 2; k < 6; ++k) {
    amp[k] = rng.Uniform(0.0, roughness);
    phase[k] = rng.Uniform(0.0, 2.0 * kPi);
  }
  const double angle = rng.Uniform(-0.2, 0.2);
  Polygon p;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    double f = 1.0;
    for (int k = 2; k < 6; ++k) f += amp[k] * std::cos(k * phi + phase[k]);
    p.push_back(centre +
                internal::Rotate(Vec2(rx * f * std::cos(phi), ry * f * std::sin(phi)), angle));
  }
  return p;
}

// Inside `area` or within `margin` of its boundary.
bool Near(const Vec2& p, const Polygon& area, double margin) {
  return internal::PointInPolygon(p, area) ||
         internal::DistancePointPolygonBoundary(p, area) < margin;
}

bool AnyNear(const std::vector<Vec2>& points, const Polygon& area, double margin) {
  const Box box = internal::BoundsOf(area);
  for (const Vec2& p : points) {
    if (p.x < box.x0 - margin || p.x > box.x1 + margin || p.y < box.y0 - margin ||
        p.y > box.y1 + margin) {
      continue;
    }
    if (Near(p, area, margin)) return true;
  }
  return false;
}

struct Carving {
  Polygon lake, forest, clearing;  // local metres (road_network.h)
};

void Carve(const Carving& c, internal::Network* net, internal::SitePlan* plan, uint64_t seed) {
  Rng rng(seed);
  const std::vector<const Polygon*> areas = {&c.lake, &c.forest};
  auto blocked = [&](const std::vector<Vec2>& points, double margin) {
    for (const Polygon* a : areas) {
      if (AnyNear(points, *a, margin)) return true;
    }
    return false;
  };
  for (internal::Edge& e : net->edges) {
    if (blocked(internal::Densified(e.points_m, 5.0), kClearance_m)) e.removed = true;
  }
  plan->water_m = c.lake;
  plan->footpath_m.clear();
  auto erase_if = [](auto* items, auto pred) {
    items->erase(std::remove_if(items->begin(), items->end(), pred), items->end());
  };
  erase_if(&plan->houses, [&](const internal::House& h) { return blocked(h.footprint_m, 5.0); });
  erase_if(&plan->driveways,
           [&](const internal::Driveway& d) { return blocked(d.outline_m, 5.0); });
  erase_if(&plan->parking,
           [&](const internal::ParkingLot& l) { return blocked(l.outline_m, 5.0); });
  erase_if(&plan->soil_m, [&](const Polygon& s) { return blocked(s, 2.0); });
  erase_if(&plan->trees, [&](const internal::Tree& t) { return blocked({t.centre_m}, 8.0); });
  // The forest: a jittered lattice of crowns, a closed canopy.
  static const cv::Vec3d kGreens[] = {
      {40, 70, 36}, {50, 82, 40}, {36, 64, 44}, {60, 80, 40}, {32, 58, 34}, {52, 74, 48}};
  const Box box = internal::BoundsOf(c.forest);
  const double step = 4.6;
  for (double y = box.y0; y <= box.y1; y += step) {
    for (double x = box.x0; x <= box.x1; x += step) {
      const Vec2 centre(x + rng.Uniform(-1.6, 1.6), y + rng.Uniform(-1.6, 1.6));
      const double r = rng.Uniform(2.8, 4.2);
      if (!internal::PointInPolygon(centre, c.forest) ||
          internal::DistancePointPolygonBoundary(centre, c.forest) < 0.5 * r) {
        continue;
      }
      internal::Tree tree;
      tree.centre_m = centre;
      tree.radius_m = r;
      tree.height_m = 8.0 + rng.Uniform(0.0, 8.0);
      const cv::Vec3d& g = kGreens[rng.Int(0, 5)];
      const double common = rng.Uniform(-6, 6);
      tree.rgb = cv::Vec3d(g[0] + common, g[1] + common, g[2] + common);
      const int lobes = rng.Int(5, 8);
      const double phase = rng.Uniform(0.0, 2.0 * kPi);
      for (int k = 0; k < 16; ++k) {
        const double phi = 2.0 * kPi * k / 16;
        const double f = 1.0 + 0.08 * std::sin(lobes * phi + phase) + rng.Uniform(-0.04, 0.04);
        tree.crown_m.push_back(centre + r * f * internal::FromAngle(phi));
      }
      // Felled after the first year in the clearing.
      if (internal::PointInPolygon(centre, c.clearing)) tree.last_epoch = 0;
      plan->trees.push_back(std::move(tree));
    }
  }
}

std::vector<cv::Point2d> ToMap(const SceneOptions& o, const Polygon& local) {
  std::vector<cv::Point2d> out;
  for (const Vec2& p : local) out.emplace_back(o.origin_easting_m + p.x, o.origin_northing_m + p.y);
  return out;
}

}  // namespace

SceneOptions FlightWorldOptions() {
  SceneOptions o;
  o.width_m = 3000.0;
  o.height_m = 2000.0;
  o.gsd_m = 0.5;
  o.years = 2;
  o.seed = 1;
  return o;
}

FlightWorld GenerateFlightWorld(const SceneOptions& options) {
  options.Check();
  if (options.width_m < 1500.0 || options.height_m < 1000.0) {
    throw OptionError(StrCat("a flight world must be at least 1500 m x 1000 m, got ",
                             options.width_m,
                             " m x ",
                             options.height_m,
                             " m"));
  }
  const double w = options.width_m, h = options.height_m;
  Rng rng(internal::MixSeed(options.seed, 0x574f524c44ull));
  Carving c;
  // Local metres: x east from the left edge, y north from the top (so < 0).
  c.lake = Outline(rng, Vec2(0.22 * w, -0.35 * h), 0.14 * w, 0.15 * h, 0.06, 180);
  c.forest = Outline(rng, Vec2(0.72 * w, -0.72 * h), 0.15 * w, 0.14 * h, 0.08, 180);
  c.clearing = Outline(rng, Vec2(0.70 * w, -0.70 * h), 0.02 * w, 0.03 * h, 0.1, 40);
  FlightWorld world;
  world.scene = internal::GenerateEditedScene(
      options, [&c](internal::Network* net, internal::SitePlan* plan, uint64_t seed) {
        Carve(c, net, plan, seed);
      });
  world.lake_m = ToMap(options, c.lake);
  world.forest_m = ToMap(options, c.forest);
  world.clearing_m = ToMap(options, c.clearing);
  return world;
}

void WriteFlightWorld(const FlightWorld& world, const std::string& out_dir) {
  WriteScene(world.scene, out_dir);
  const raster::CrsTransform to_wgs84(raster::WktFromEpsg(world.scene.options.epsg),
                                      raster::Wgs84Wkt());
  JsonWriter w(1);
  w.BeginObject().Key("type").String("FeatureCollection").Key("name").String("world");
  w.Key("features").BeginArray();
  const std::pair<const char*, const std::vector<cv::Point2d>*> areas[] = {
      {"lake", &world.lake_m}, {"forest", &world.forest_m}, {"clearing", &world.clearing_m}};
  for (const auto& [kind, outline] : areas) {
    std::vector<cv::Point2d> ring;
    for (cv::Point2d p : *outline) {
      to_wgs84.Transform(&p.x, &p.y);
      ring.push_back(p);
    }
    // RFC 7946: exterior rings counter-clockwise, closed.
    double area = 0.0;
    for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
      area += ring[j].x * ring[i].y - ring[i].x * ring[j].y;
    }
    if (area < 0.0) std::reverse(ring.begin(), ring.end());
    ring.push_back(ring.front());
    w.BeginObject().Key("type").String("Feature");
    w.Key("properties").BeginObject().Key("kind").String(kind).EndObject();
    w.Key("geometry").BeginObject().Key("type").String("Polygon").Key("coordinates");
    w.BeginArray().BeginArray();
    for (const cv::Point2d& p : ring) w.BeginArray().Double(p.x, 12).Double(p.y, 12).EndArray();
    w.EndArray().EndArray().EndObject().EndObject();
  }
  w.EndArray().EndObject();
  const std::filesystem::path path = std::filesystem::path(out_dir) / "world.geojson";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << w.str() << "\n";
  out.close();
  if (!out) throw OutputError(StrCat(path.string(), ": cannot write"));
}

}  // namespace survey::sim
