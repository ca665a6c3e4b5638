// Tests of the synthetic scene generator: options, determinism, and that the
// truth (graph, labels, objects) is exact and consistent with the rendering.
#include "survey/sim/scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "survey/util/error.h"

namespace survey::sim {
namespace {

const Scene& DefaultScene() {
  static const Scene scene = GenerateScene(SceneOptions{});
  return scene;
}

double PointSegmentDistance(const cv::Point2d& p, const cv::Point2d& a, const cv::Point2d& b) {
  const cv::Point2d ab = b - a;
  const double len2 = ab.dot(ab);
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return cv::norm(p - (a + t * ab));
}

double DistanceToLine(const cv::Point2d& p, const std::vector<cv::Point2d>& line) {
  double best = 1e300;
  for (size_t i = 1; i < line.size(); ++i) {
    best = std::min(best, PointSegmentDistance(p, line[i - 1], line[i]));
  }
  return best;
}

double Length(const std::vector<cv::Point2d>& line) {
  double s = 0;
  for (size_t i = 1; i < line.size(); ++i) s += cv::norm(line[i] - line[i - 1]);
  return s;
}

cv::Point2d PointAt(const std::vector<cv::Point2d>& line, double s) {
  for (size_t i = 1; i < line.size(); ++i) {
    const double len = cv::norm(line[i] - line[i - 1]);
    if (s <= len || i + 1 == line.size()) {
      const double t = len > 0 ? std::min(1.0, s / len) : 0.0;
      return line[i - 1] + t * (line[i] - line[i - 1]);
    }
    s -= len;
  }
  return line.back();
}

// Label at the pixel where the true map point appears in `epoch`; 0 outside.
uint8_t LabelAt(const Epoch& e, const cv::Point2d& map) {
  const cv::Point2d px = PixelOfMapPoint(e, map.x, map.y);
  const int c = static_cast<int>(std::floor(px.x)), r = static_cast<int>(std::floor(px.y));
  if (c < 0 || r < 0 || c >= e.labels.cols || r >= e.labels.rows) return 0;
  return e.labels.at<uint8_t>(r, c);
}

double AngleBetween(double a, double b) {
  double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180 ? 360 - d : d;
}

bool SameMat(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type() || !a.isContinuous() || !b.isContinuous()) {
    return false;
  }
  return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

TEST(SceneOptionsTest, DefaultsAreValid) { EXPECT_NO_THROW(SceneOptions{}.Check()); }

TEST(SceneOptionsTest, RejectsOutOfRangeValues) {
  auto rejects = [](auto change) {
    SceneOptions o;
    change(o);
    EXPECT_THROW(o.Check(), OptionError);
    EXPECT_THROW(GenerateScene(o), OptionError);
  };
  rejects([](SceneOptions& o) { o.gsd_m = 0.29; });
  rejects([](SceneOptions& o) { o.gsd_m = 1.01; });
  rejects([](SceneOptions& o) { o.gsd_m = std::nan(""); });
  rejects([](SceneOptions& o) { o.years = 0; });
  rejects([](SceneOptions& o) { o.years = 9; });
  rejects([](SceneOptions& o) { o.width_m = 100.0; });
  rejects([](SceneOptions& o) { o.height_m = 6000.0; });
  rejects([](SceneOptions& o) { o.block_size_m = 20.0; });
  rejects([](SceneOptions& o) { o.misregistration_m = -0.5; });
  rejects([](SceneOptions& o) { o.max_grid_rotation_deg = 60.0; });
  rejects([](SceneOptions& o) { o.epsg = 4326; });    // geographic, not metres
  rejects([](SceneOptions& o) { o.epsg = 999999; });  // unknown
  rejects([](SceneOptions& o) { o.origin_easting_m = INFINITY; });
}

TEST(SceneOptionsTest, MessageNamesTheOption) {
  SceneOptions o;
  o.gsd_m = 2.0;
  try {
    o.Check();
    FAIL() << "no exception";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("gsd_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.3"), std::string::npos) << e.what();
  }
}

TEST(SceneTest, SameSeedGivesIdenticalBytesOtherSeedDiffers) {
  SceneOptions o;
  o.width_m = o.height_m = 300.0;
  o.seed = 7;
  const Scene a = GenerateScene(o);
  const Scene b = GenerateScene(o);
  ASSERT_EQ(a.epochs.size(), 2u);
  ASSERT_EQ(b.epochs.size(), 2u);
  for (size_t k = 0; k < a.epochs.size(); ++k) {
    EXPECT_TRUE(SameMat(a.epochs[k].image, b.epochs[k].image)) << "epoch " << k;
    EXPECT_TRUE(SameMat(a.epochs[k].labels, b.epochs[k].labels)) << "epoch " << k;
    EXPECT_EQ(a.epochs[k].date, b.epochs[k].date);
    EXPECT_EQ(a.epochs[k].shift_x_m, b.epochs[k].shift_x_m);
    ASSERT_EQ(a.epochs[k].junctions.size(), b.epochs[k].junctions.size());
    for (size_t j = 0; j < a.epochs[k].junctions.size(); ++j) {
      EXPECT_EQ(a.epochs[k].junctions[j].x_m, b.epochs[k].junctions[j].x_m);
    }
  }
  o.seed = 8;
  const Scene c = GenerateScene(o);
  EXPECT_FALSE(SameMat(a.epochs[0].image, c.epochs[0].image));
  EXPECT_FALSE(SameMat(a.epochs[0].labels, c.epochs[0].labels));
}

TEST(SceneTest, ImageAndLabelsHaveTheSceneSize) {
  const Scene& s = DefaultScene();
  for (const Epoch& e : s.epochs) {
    EXPECT_EQ(e.image.type(), CV_8UC3);
    EXPECT_EQ(e.labels.type(), CV_8UC1);
    EXPECT_EQ(e.image.cols, 1024);
    EXPECT_EQ(e.image.rows, 1024);
    EXPECT_EQ(e.labels.size(), e.image.size());
    ASSERT_TRUE(e.georef.valid);
    EXPECT_EQ(e.georef.map_from_pixel.gt[0], s.options.origin_easting_m);
    EXPECT_EQ(e.georef.map_from_pixel.gt[1], 0.5);
    EXPECT_EQ(e.georef.map_from_pixel.gt[3], s.options.origin_northing_m);
    EXPECT_EQ(e.georef.map_from_pixel.gt[5], -0.5);
    double lo, hi;
    cv::minMaxLoc(e.labels, &lo, &hi);
    EXPECT_GE(lo, kTruthRoad);  // no nodata inside the scene
    EXPECT_LE(hi, kTruthGlare);
  }
}

// Junctions are centreline vertices, with the branches their roads give.
void ExpectGraphConsistent(const Scene& s, const Epoch& e) {
  const double x0 = s.options.origin_easting_m, y0 = s.options.origin_northing_m;
  const double x1 = x0 + s.options.width_m, y1 = y0 - s.options.height_m;
  auto on_border = [&](const cv::Point2d& p) {
    return std::abs(p.x - x0) < 1e-6 || std::abs(p.x - x1) < 1e-6 || std::abs(p.y - y0) < 1e-6 ||
           std::abs(p.y - y1) < 1e-6;
  };
  std::map<int, std::vector<std::pair<const TruthRoad*, bool>>>
      ends;  // junction -> (road, at start)
  for (const TruthRoad& r : e.roads) {
    ASSERT_GE(r.centreline_m.size(), 2u);
    EXPECT_GE(r.width_m, 6.0);
    EXPECT_LE(r.width_m, 12.0);
    if (r.from_junction >= 0) ends[r.from_junction].push_back({&r, true});
    if (r.to_junction >= 0) ends[r.to_junction].push_back({&r, false});
    // An end is a junction, a cul-de-sac or the scene border: no degree-2 nodes
    // and no dangling ends.
    if (r.from_junction < 0) {
      EXPECT_TRUE(on_border(r.centreline_m.front())) << "road " << r.id;
    }
    if (r.to_junction < 0) {
      EXPECT_TRUE(on_border(r.centreline_m.back()) || r.bulb_radius_m > 0.0) << "road " << r.id;
    }
    if (r.bulb_radius_m > 0.0) {
      EXPECT_EQ(r.to_junction, -1);
    }
  }
  for (size_t k = 0; k < e.junctions.size(); ++k) {
    const TruthJunction& j = e.junctions[k];
    ASSERT_EQ(j.id, static_cast<int>(k));
    const cv::Point2d p(j.x_m, j.y_m);
    const auto& mine = ends[j.id];
    ASSERT_GE(mine.size(), 3u) << "junction " << j.id;
    EXPECT_EQ(j.branch_azimuths_deg.size(), mine.size()) << "junction " << j.id;
    EXPECT_EQ(j.branch_widths_m.size(), mine.size());
    EXPECT_TRUE(std::is_sorted(j.branch_azimuths_deg.begin(), j.branch_azimuths_deg.end()));
    for (double az : j.branch_azimuths_deg) {
      EXPECT_GE(az, 0.0);
      EXPECT_LT(az, 360.0);
    }
    for (const auto& [road, at_start] : mine) {
      const cv::Point2d end = at_start ? road->centreline_m.front() : road->centreline_m.back();
      EXPECT_LT(cv::norm(end - p), 1e-6) << "junction " << j.id << " road " << road->id;
      EXPECT_LT(DistanceToLine(p, road->centreline_m), 1e-6);
      // The branch direction over the first 12 m is one of the azimuths.
      std::vector<cv::Point2d> line = road->centreline_m;
      if (!at_start) std::reverse(line.begin(), line.end());
      if (Length(line) < 12.0) continue;
      const cv::Point2d d = PointAt(line, 12.0) - p;
      double az = std::atan2(d.x, d.y) * 180.0 / CV_PI;
      if (az < 0) az += 360.0;
      double best = 360.0;
      for (double a : j.branch_azimuths_deg) best = std::min(best, AngleBetween(a, az));
      EXPECT_LT(best, 1e-6) << "junction " << j.id;
    }
    // Kind follows from the azimuths.
    const auto& az = j.branch_azimuths_deg;
    JunctionKind expected = JunctionKind::kOther;
    if (az.size() == 4) expected = JunctionKind::kX;
    if (az.size() == 3) {
      expected = JunctionKind::kY;
      for (int a = 0; a < 3; ++a) {
        for (int b = a + 1; b < 3; ++b) {
          if (AngleBetween(az[a], az[b]) >= 155.0) expected = JunctionKind::kT;
        }
      }
    }
    EXPECT_EQ(j.kind, expected) << "junction " << j.id;
    // No two branches closer than 30 degrees.
    for (size_t a = 0; a < az.size(); ++a) {
      for (size_t b = a + 1; b < az.size(); ++b) EXPECT_GT(AngleBetween(az[a], az[b]), 30.0);
    }
    const uint8_t label = LabelAt(e, p);  // 0: shifted out of the image
    if (label != 0) {
      EXPECT_EQ(label, kTruthRoad) << "junction " << j.id;
    }
  }
  // Junctions at least two road widths apart.
  for (size_t a = 0; a < e.junctions.size(); ++a) {
    for (size_t b = a + 1; b < e.junctions.size(); ++b) {
      const TruthJunction& ja = e.junctions[a];
      const TruthJunction& jb = e.junctions[b];
      double w = 0;
      for (double x : ja.branch_widths_m) w = std::max(w, x);
      for (double x : jb.branch_widths_m) w = std::max(w, x);
      EXPECT_GE(std::hypot(ja.x_m - jb.x_m, ja.y_m - jb.y_m), 2.0 * w)
          << "junctions " << ja.id << " and " << jb.id;
    }
  }
}

TEST(SceneTest, TruthGraphIsExactInEveryEpoch) {
  const Scene& s = DefaultScene();
  for (const Epoch& e : s.epochs) {
    SCOPED_TRACE(e.name);
    ExpectGraphConsistent(s, e);
  }
}

TEST(SceneTest, CentrelinesAreLabelledRoad) {
  const Scene& s = DefaultScene();
  for (const Epoch& e : s.epochs) {
    int road = 0, green = 0, other = 0;
    for (const TruthRoad& r : e.roads) {
      const double len = Length(r.centreline_m);
      for (double t = 0.0; t <= len; t += 0.5) {
        const uint8_t l = LabelAt(e, PointAt(r.centreline_m, t));
        if (l == 0) continue;  // the shift moved it out of the image
        if (l == kTruthRoad) {
          ++road;
        } else if (l == kTruthGreenery) {
          ++green;
        } else {
          ++other;
        }
      }
    }
    const double n = road + green + other;
    EXPECT_GT(n, 5000);
    EXPECT_GE(road / n, 0.99) << e.name << ": greenery " << green << ", other " << other;
    EXPECT_LE(other / n, 0.001) << e.name;
  }
}

TEST(SceneTest, HasEveryKindOfContent) {
  const Scene& s = DefaultScene();
  for (const Epoch& e : s.epochs) {
    SCOPED_TRACE(e.name);
    std::set<JunctionKind> kinds;
    for (const TruthJunction& j : e.junctions) kinds.insert(j.kind);
    EXPECT_TRUE(kinds.count(JunctionKind::kT));
    EXPECT_TRUE(kinds.count(JunctionKind::kX));
    EXPECT_TRUE(kinds.count(JunctionKind::kY));
    int bulbs = 0, dual = 0;
    for (const TruthRoad& r : e.roads) {
      bulbs += r.bulb_radius_m > 0.0;
      dual += r.dual_carriageway;
    }
    EXPECT_GE(bulbs, 1);
    EXPECT_GE(dual, 2);
    int counts[8] = {0};
    for (int r = 0; r < e.labels.rows; ++r) {
      for (int c = 0; c < e.labels.cols; ++c) ++counts[e.labels.at<uint8_t>(r, c)];
    }
    const double n = e.labels.total();
    EXPECT_GT(counts[kTruthRoad] / n, 0.08);
    EXPECT_LT(counts[kTruthRoad] / n, 0.35);
    EXPECT_GT(counts[kTruthGreenery] / n, 0.3);
    EXPECT_GT(counts[kTruthWater], 2000);
    EXPECT_GT(counts[kTruthGlare], 20);
    EXPECT_GT(counts[kTruthBackground], 20000);
    EXPECT_GT(counts[kTruthParking], 1000);
    EXPECT_GT(counts[kTruthRoadLikeRoof], 500);
  }
}

// Point-in-polygon (even-odd) for the test's own checks.
bool Inside(const cv::Point2d& p, const std::vector<cv::Point2d>& poly) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y > p.y) != (poly[j].y > p.y) &&
        p.x < poly[i].x + (p.y - poly[i].y) * (poly[j].x - poly[i].x) / (poly[j].y - poly[i].y)) {
      in = !in;
    }
  }
  return in;
}

TEST(SceneTest, ObjectsCarryTheirLabels) {
  const Scene& s = DefaultScene();
  for (const Epoch& e : s.epochs) {
    std::map<int, int> n_objects;
    for (const TruthObject& o : e.objects) {
      ++n_objects[o.label];
      // Pixel centres inside the outline (in true map coordinates).
      double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
      for (const auto& p : o.outline_m) {
        xmin = std::min(xmin, p.x), xmax = std::max(xmax, p.x);
        ymin = std::min(ymin, p.y), ymax = std::max(ymax, p.y);
      }
      const cv::Point2d p0 = PixelOfMapPoint(e, xmin, ymax), p1 = PixelOfMapPoint(e, xmax, ymin);
      const auto& gt = e.georef.map_from_pixel.gt;
      int inside = 0, labelled = 0, covered = 0;
      for (int r = std::max(0, int(p0.y) - 1); r <= std::min(e.labels.rows - 1, int(p1.y) + 1);
           ++r) {
        for (int c = std::max(0, int(p0.x) - 1); c <= std::min(e.labels.cols - 1, int(p1.x) + 1);
             ++c) {
          const cv::Point2d centre(gt[0] + (c + 0.5) * gt[1] - e.shift_x_m,
                                   gt[3] + (r + 0.5) * gt[5] - e.shift_y_m);
          if (!Inside(centre, o.outline_m)) continue;
          const uint8_t l = e.labels.at<uint8_t>(r, c);
          ++inside;
          labelled += l == o.label;
          // What may lie on top: a tree crown, or a road over a lot's edge
          // and parked cars (background).
          covered += l == kTruthGreenery ||
                     (o.label == kTruthParking && (l == kTruthRoad || l == kTruthBackground));
        }
      }
      if (inside < 20) continue;  // mostly outside the image
      EXPECT_GE(labelled, 0.6 * inside) << e.name << " object label " << int(o.label);
      EXPECT_GE(labelled + covered, inside - 1) << e.name << " object label " << int(o.label);
    }
    EXPECT_GE(n_objects[kTruthParking], 2) << e.name;
    EXPECT_GE(n_objects[kTruthRoadLikeRoof], 2) << e.name;
    EXPECT_GE(n_objects[kTruthGlare], 2) << e.name;
  }
}

TEST(SceneTest, LaterYearChangesAndIsMisregistered) {
  const Scene& s = DefaultScene();
  ASSERT_EQ(s.epochs.size(), 2u);
  const Epoch& a = s.epochs[0];
  const Epoch& b = s.epochs[1];
  EXPECT_EQ(a.name, "year1");
  EXPECT_EQ(b.name, "year2");
  EXPECT_EQ(a.date.substr(0, 5), "2009-");
  EXPECT_EQ(b.date.substr(0, 5), "2011-");
  EXPECT_EQ(a.shift_x_m, 0.0);
  EXPECT_EQ(a.shift_y_m, 0.0);
  const double shift = std::hypot(b.shift_x_m, b.shift_y_m);
  EXPECT_GT(shift, 0.0);
  EXPECT_LE(shift, s.options.misregistration_m);
  // The georeference stays nominal.
  EXPECT_EQ(a.georef.map_from_pixel.gt, b.georef.map_from_pixel.gt);

  // A road that exists in only one of the years, each way.
  auto missing_in = [](const Epoch& from, const Epoch& in) {
    int n = 0;
    for (const TruthRoad& r : from.roads) {
      const cv::Point2d mid = PointAt(r.centreline_m, 0.5 * Length(r.centreline_m));
      double best = 1e300;
      for (const TruthRoad& q : in.roads)
        best = std::min(best, DistanceToLine(mid, q.centreline_m));
      n += best > 10.0;
    }
    return n;
  };
  EXPECT_GE(missing_in(a, b), 1) << "no road removed";
  EXPECT_GE(missing_in(b, a), 1) << "no road added";
  std::set<int> streets_a, streets_b;
  for (const TruthRoad& r : a.roads) streets_a.insert(r.street_id);
  for (const TruthRoad& r : b.roads) streets_b.insert(r.street_id);
  bool new_street = false;
  for (int id : streets_b) new_street |= !streets_a.count(id);
  EXPECT_TRUE(new_street);

  // The content of year 2 really is displaced: points just inside the road
  // edges (and road in year 1, so not under a tree) are road where the shift
  // says, and less often without it.
  auto edge_hits = [&](double sign) {
    int hits = 0, n = 0;
    for (const TruthRoad& r : b.roads) {
      const double len = Length(r.centreline_m);
      for (double t = 15.0; t + 15.0 < len; t += 2.0) {
        const cv::Point2d p = PointAt(r.centreline_m, t);
        const cv::Point2d q = PointAt(r.centreline_m, t + 0.5);
        cv::Point2d n_dir(-(q - p).y, (q - p).x);
        n_dir *= 1.0 / cv::norm(n_dir);
        for (int side = -1; side <= 1; side += 2) {
          const cv::Point2d m = p + side * (0.5 * r.width_m - 0.25) * n_dir;
          if (LabelAt(a, m) != kTruthRoad) continue;
          Epoch probe;
          probe.georef = b.georef;
          probe.labels = b.labels;
          probe.shift_x_m = sign * b.shift_x_m;
          probe.shift_y_m = sign * b.shift_y_m;
          const uint8_t l = LabelAt(probe, m);
          if (l == 0) continue;
          ++n;
          hits += l == kTruthRoad;
        }
      }
    }
    return static_cast<double>(hits) / std::max(1, n);
  };
  const double right = edge_hits(1.0), wrong = edge_hits(-1.0);
  EXPECT_GT(right, 0.97);
  EXPECT_LT(wrong, right - 0.1) << "right " << right << " wrong " << wrong;
}

TEST(SceneTest, OtherSeedsAlsoHaveAllFeatures) {
  for (uint64_t seed : {2, 3, 4, 5}) {
    SceneOptions o;
    o.seed = seed;
    o.years = 1;
    const Scene s = GenerateScene(o);
    const Epoch& e = s.epochs[0];
    std::set<JunctionKind> kinds;
    for (const TruthJunction& j : e.junctions) kinds.insert(j.kind);
    int bulbs = 0, dual = 0;
    for (const TruthRoad& r : e.roads) {
      bulbs += r.bulb_radius_m > 0.0;
      dual += r.dual_carriageway;
    }
    EXPECT_TRUE(kinds.count(JunctionKind::kT) && kinds.count(JunctionKind::kX) &&
                kinds.count(JunctionKind::kY))
        << "seed " << seed;
    EXPECT_GE(bulbs, 1) << "seed " << seed;
    EXPECT_GE(dual, 2) << "seed " << seed;
    ExpectGraphConsistent(s, e);
  }
}

TEST(SceneTest, ContentTogglesAreHonoured) {
  SceneOptions o;
  o.years = 1;
  o.water = false;
  o.parking_lots = false;
  o.dual_carriageway = false;
  const Scene s = GenerateScene(o);
  const Epoch& e = s.epochs[0];
  for (int r = 0; r < e.labels.rows; ++r) {
    for (int c = 0; c < e.labels.cols; ++c) {
      const uint8_t l = e.labels.at<uint8_t>(r, c);
      ASSERT_TRUE(l != kTruthWater && l != kTruthGlare && l != kTruthParking) << int(l);
    }
  }
  for (const TruthRoad& road : e.roads) EXPECT_FALSE(road.dual_carriageway);
  for (const TruthObject& obj : e.objects) EXPECT_EQ(obj.label, kTruthRoadLikeRoof);
}

TEST(SceneTest, ExtremeGsdsWork) {
  for (double gsd : {0.3, 1.0}) {
    SceneOptions o;
    o.gsd_m = gsd;
    o.years = 1;
    const Scene s = GenerateScene(o);
    const Epoch& e = s.epochs[0];
    const int n = static_cast<int>(std::lround(512.0 / gsd));
    EXPECT_EQ(e.image.cols, n);
    EXPECT_EQ(e.image.rows, n);
    EXPECT_EQ(e.labels.size(), e.image.size());
    EXPECT_EQ(e.georef.map_from_pixel.gt[1], gsd);
    ASSERT_GT(e.junctions.size(), 10u);
    for (const TruthJunction& j : e.junctions) {
      EXPECT_EQ(LabelAt(e, {j.x_m, j.y_m}), kTruthRoad) << "gsd " << gsd << " junction " << j.id;
    }
  }
}

}  // namespace
}  // namespace survey::sim
