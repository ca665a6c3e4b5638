// The extraction chain on synthetic scenes (exact truth) and degenerate input.
#include "survey/features/extract.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "survey/classify/training.h"
#include "survey/eval/evaluate.h"
#include "survey/sim/scene.h"

#include "sim_support.h"

namespace survey::features {
namespace {

const classify::Model& SyntheticModel() { return testing::ModelOfSeeds101To103(); }

// Scores the extraction of a held-out scene's first year against its exact
// truth with the eval library, in the map frame (metres). Everything closer
// than kBorderM to the frame border is left out of truth and prediction
// alike: junctions there have branches that leave the frame before the
// azimuth window ends, and a road running along the border is seen only in
// part (the ingest gives every feature a tile with that much context).
constexpr double kBorderM = 20.0;

// The parts of `line` (densified to 0.5 m) inside the rectangle.
template <typename Inside>
void AddClipped(const eval::Polyline& line,
                const Inside& inside,
                std::vector<eval::Polyline>* out) {
  eval::Polyline run;
  auto flush = [&] {
    if (run.size() >= 2) out->push_back(run);
    run.clear();
  };
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const int steps =
        std::max(1, static_cast<int>(std::ceil((line[i + 1] - line[i]).norm() / 0.5)));
    for (int k = 0; k < steps; ++k) {
      const eval::Vec2 q = line[i] + (line[i + 1] - line[i]) * (static_cast<double>(k) / steps);
      if (inside(q.x(), q.y())) {
        run.push_back(q);
      } else {
        flush();
      }
    }
  }
  if (!line.empty() && inside(line.back().x(), line.back().y())) run.push_back(line.back());
  flush();
}

eval::EvaluationReport ScoreScene(uint64_t seed, double gsd_m) {
  sim::SceneOptions o;
  o.seed = seed;
  o.years = 1;
  o.gsd_m = gsd_m;
  const sim::Scene scene = sim::GenerateScene(o);
  const sim::Epoch& e = scene.epochs[0];
  NetworkExtractor extractor(SyntheticModel(), ExtractOptions{});
  ExtractResult r;
  extractor.Extract(sim::ImageOfEpoch(e, gsd_m), gsd_m, &r);
  double x0, y0, x1, y1;
  e.georef.map_from_pixel.MapFromPixel(0, 0, &x0, &y0);
  e.georef.map_from_pixel.MapFromPixel(e.labels.cols, e.labels.rows, &x1, &y1);
  auto inside = [&](double x, double y) {
    return x >= std::min(x0, x1) + kBorderM && x <= std::max(x0, x1) - kBorderM &&
           y >= std::min(y0, y1) + kBorderM && y <= std::max(y0, y1) - kBorderM;
  };
  // The same test in the local frame (map minus the top-left corner).
  auto inside_local = [&](double x, double y) { return inside(x + x0, y + y0); };
  eval::EvaluationInputs in;
  in.truth_junctions_given = true;
  for (const sim::TruthRoad& road : e.roads) {
    eval::Polyline line;
    for (const cv::Point2d& p : road.centreline_m) line.emplace_back(p.x - x0, p.y - y0);
    AddClipped(line, inside_local, &in.truth_lines);
  }
  for (const sim::TruthJunction& j : e.junctions) {
    if (!inside(j.x_m, j.y_m)) continue;
    eval::Junction t;
    t.position_m = eval::Vec2(j.x_m - x0, j.y_m - y0);
    t.n_branches = static_cast<int>(j.branch_azimuths_deg.size());
    t.branch_azimuths_deg = j.branch_azimuths_deg;
    in.truth_junctions.push_back(t);
  }
  for (const Road& road : r.network.roads) {
    eval::Polyline line;
    for (const cv::Point2d& p : road.centreline_map) line.emplace_back(p.x - x0, p.y - y0);
    AddClipped(line, inside_local, &in.pred_lines);
  }
  for (const Intersection& i : r.network.intersections) {
    if (!inside(i.position_map.x, i.position_map.y)) continue;
    eval::Junction p;
    p.position_m = eval::Vec2(i.position_map.x - x0, i.position_map.y - y0);
    p.n_branches = i.n_branches;
    p.branch_azimuths_deg = i.branch_azimuths_deg;
    in.pred_junctions.push_back(p);
  }
  eval::EvaluationOptions options;
  options.junctions.radius_m = 3.0;
  options.centrelines.buffer_m = 2.0;
  return eval::Evaluate(in, options);
}

// The floors on scenes of seeds the model never saw (trained on
// 101-103), at the paper's range of GSDs: junction precision and recall >=
// 0.95 at 3 m (pooled), branch-count agreement >= 0.95 (pooled), median
// position error <= 1 m and median azimuth error <= 2 deg (each scene),
// centreline completeness and correctness >= 0.95 at 2 m (each scene).
// Measured 2026-12-14 (0.5 m, seeds 100/104/105/106/107): see the printout.
TEST(Extract, SyntheticAccuracyFloors) {
  struct Case {
    uint64_t seed;
    double gsd_m;
  };
  int truth = 0, pred = 0, matched = 0, pairs = 0, same = 0;
  for (const Case& c : {Case{100, 0.5},
                        Case{104, 0.5},
                        Case{105, 0.5},
                        Case{106, 0.5},
                        Case{107, 0.5},
                        Case{108, 0.3},
                        Case{109, 1.0}}) {
    const eval::EvaluationReport rep = ScoreScene(c.seed, c.gsd_m);
    const eval::JunctionScores& j = rep.junctions;
    std::printf(
        "seed %llu at %.1f m: junctions %d truth, %d extracted, %d matched (P %.3f R %.3f), "
        "branch counts %.3f, median position %.2f m, azimuth %.2f deg; centrelines "
        "completeness %.3f correctness %.3f; APLS %.3f\n",
        static_cast<unsigned long long>(c.seed),
        c.gsd_m,
        j.truth_count,
        j.pred_count,
        j.matched,
        j.precision,
        j.recall,
        j.branch_count_agreement,
        j.median_position_error_m,
        j.median_azimuth_error_deg,
        rep.centrelines.completeness,
        rep.centrelines.correctness,
        rep.apls.apls);
    truth += j.truth_count;
    pred += j.pred_count;
    matched += j.matched;
    pairs += j.branch_count_pairs;
    same += static_cast<int>(std::lround(j.branch_count_agreement * j.branch_count_pairs));
    EXPECT_LE(j.median_position_error_m, 1.0) << "seed " << c.seed;
    EXPECT_LE(j.median_azimuth_error_deg, 2.0) << "seed " << c.seed;
    EXPECT_GE(rep.centrelines.completeness, 0.95) << "seed " << c.seed;
    EXPECT_GE(rep.centrelines.correctness, 0.95) << "seed " << c.seed;
  }
  const double precision = static_cast<double>(matched) / pred;
  const double recall = static_cast<double>(matched) / truth;
  const double agreement = static_cast<double>(same) / pairs;
  std::printf("pooled: precision %.3f recall %.3f branch-count agreement %.3f\n",
              precision,
              recall,
              agreement);
  EXPECT_GE(precision, 0.95);
  EXPECT_GE(recall, 0.95);
  EXPECT_GE(agreement, 0.95);
}

// Ingest workers keep one ExtractResult from tile to tile: a result that
// held another frame (larger, with roads) gives what a fresh one gives.
TEST(Extract, ReusedResultEqualsAFreshOne) {
  sim::SceneOptions o;
  o.seed = 100;
  o.years = 1;
  const sim::Scene scene = sim::GenerateScene(o);
  const raster::Image whole = sim::ImageOfEpoch(scene.epochs[0], o.gsd_m);
  raster::Image part = whole;
  const cv::Rect crop(96, 160, 600, 500);
  part.colour = whole.colour(crop).clone();
  part.valid = whole.valid(crop).clone();
  NetworkExtractor extractor(SyntheticModel(), ExtractOptions{});
  ExtractResult reused, fresh;
  extractor.Extract(whole, o.gsd_m, &reused);
  ASSERT_FALSE(reused.network.intersections.empty());
  extractor.Extract(part, o.gsd_m, &reused);
  extractor.Extract(part, o.gsd_m, &fresh);
  ASSERT_FALSE(fresh.network.intersections.empty());
  EXPECT_EQ(cv::norm(reused.labels, fresh.labels, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(reused.skeleton, fresh.skeleton, cv::NORM_INF), 0.0);
  EXPECT_EQ(NetworkToGeoJson(reused.network, part.georef),
            NetworkToGeoJson(fresh.network, part.georef));
}

TEST(Extract, DegenerateImagesGiveEmptyOrSaneResults) {
  NetworkExtractor extractor(SyntheticModel(), ExtractOptions{});
  ExtractResult r;
  // No road at all: uniform grass colour.
  raster::Image grass;
  grass.layout = raster::BandLayout::kRgb;
  grass.colour = cv::Mat(200, 300, CV_8UC3, cv::Scalar(60, 130, 70));
  grass.valid = cv::Mat(200, 300, CV_8UC1, cv::Scalar(255));
  extractor.Extract(grass, 0.5, &r);
  EXPECT_TRUE(r.network.intersections.empty());
  EXPECT_TRUE(r.network.roads.empty());
  // All road: one asphalt-coloured image (a blob, not a network).
  raster::Image asphalt = grass;
  asphalt.colour = cv::Mat(200, 300, CV_8UC3, cv::Scalar(100, 102, 104));
  extractor.Extract(asphalt, 0.5, &r);
  EXPECT_TRUE(r.network.intersections.empty());
  // One pixel.
  raster::Image one = grass;
  one.colour = cv::Mat(1, 1, CV_8UC3, cv::Scalar(100, 102, 104));
  one.valid = cv::Mat(1, 1, CV_8UC1, cv::Scalar(255));
  extractor.Extract(one, 0.5, &r);
  EXPECT_TRUE(r.network.roads.empty());
  // Nodata everywhere.
  raster::Image none = asphalt;
  none.valid.setTo(0);
  extractor.Extract(none, 0.5, &r);
  EXPECT_TRUE(r.network.roads.empty());
}

}  // namespace
}  // namespace survey::features
