// Region queries against brute force over every stored point.
#include <Eigen/Cholesky>
#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "store/store_support.h"
#include "test_support.h"

namespace survey::store {
namespace {

// The ellipse membership written out independently of the store: tangent
// plane at the centre, 2x2 inverse by hand.
bool InEllipse(const UncertaintyEllipse& e, const LonLat& p) {
  GeographicLib::LocalCartesian enu(e.centre.lat_deg, e.centre.lon_deg, 0.0);
  double x = 0.0, y = 0.0, z = 0.0;
  enu.Forward(p.lat_deg, p.lon_deg, 0.0, x, y, z);
  const Eigen::Matrix2d& c = e.covariance_en_m2;
  const double det = c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0);
  const double q = (c(1, 1) * x * x - 2.0 * c(0, 1) * x * y + c(0, 0) * y * y) / det;
  return q <= e.sigma * e.sigma;
}

Eigen::Matrix2d Covariance(double sigma_major_m, double sigma_minor_m, double angle_deg) {
  const double a = angle_deg * M_PI / 180.0;
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  Eigen::Matrix2d d = Eigen::Matrix2d::Zero();
  d(0, 0) = sigma_major_m * sigma_major_m;
  d(1, 1) = sigma_minor_m * sigma_minor_m;
  Eigen::Matrix2d c = r * d * r.transpose();
  c(1, 0) = c(0, 1);  // exactly symmetric
  return c;
}

// Points just inside and just outside the ellipse boundary, so the R-tree
// box must be conservative to the centimetre.
std::vector<IntersectionRecord> BoundaryPoints(const UncertaintyEllipse& e, int n) {
  GeographicLib::LocalCartesian enu(e.centre.lat_deg, e.centre.lon_deg, 0.0);
  const Eigen::Matrix2d l = e.covariance_en_m2.llt().matrixL();
  std::vector<IntersectionRecord> out;
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * M_PI * k / n;
    for (double scale : {0.9999, 1.0001}) {
      const Eigen::Vector2d d = l * Eigen::Vector2d(std::cos(t), std::sin(t)) * e.sigma * scale;
      double lat = 0.0, lon = 0.0, h = 0.0;
      enu.Reverse(d.x(), d.y(), -d.squaredNorm() / (2.0 * 6.37e6), lat, lon, h);
      out.push_back(testing::SampleIntersection(lon, lat));
    }
  }
  return out;
}

std::vector<IntersectionId> Ids(const std::vector<IntersectionRecord>& records) {
  std::vector<IntersectionId> ids;
  for (const auto& r : records) ids.push_back(r.id);
  return ids;
}

class QueryTest : public ::testing::Test {
 protected:
  void Write(const std::vector<IntersectionRecord>& xs) {
    store_->WriteTile(survey_, "t" + std::to_string(tile_++), xs, {});
  }
  std::vector<IntersectionId> BruteForce(const UncertaintyEllipse& e, SurveyId survey) {
    std::vector<IntersectionId> ids;
    for (SurveyId s : {survey_, other_}) {
      if (survey != kAllSurveys && s != survey) continue;
      for (const IntersectionRecord& x : store_->Intersections(s)) {
        if (InEllipse(e, x.position)) ids.push_back(x.id);
      }
    }
    std::sort(ids.begin(), ids.end());
    return ids;
  }

  testing::TempDir tmp_;
  std::unique_ptr<Store> store_ = std::make_unique<Store>(tmp_.Path("q.gpkg"), OpenMode::kCreate);
  SurveyId survey_ = store_->CreateSurvey(testing::SampleSurvey("a"));
  SurveyId other_ = store_->CreateSurvey(testing::SampleSurvey("b"));
  int tile_ = 0;
};

TEST_F(QueryTest, EllipseMatchesBruteForce) {
  struct Case {
    double lon, lat, major_m, minor_m, angle_deg, sigma;
  };
  const Case cases[] = {
      {-94.5, 37.08, 33.3, 33.3, 0.0, 3.0},    // the matcher's +-100 m 3-sigma circle
      {-94.5, 37.08, 200.0, 15.0, 30.0, 3.0},  // elongated and rotated
      {-94.49, 37.081, 80.0, 5.0, -75.0, 2.0},
      {-94.48, 37.07, 150.0, 0.2, 60.0, 3.0},    // narrower than an R-tree box (about 0.7 m)
      {12.0, 69.5, 300.0, 40.0, 120.0, 3.0},     // high latitude: strong convergence
      {179.9995, -10.0, 60.0, 20.0, 45.0, 3.0},  // across the antimeridian
  };
  std::mt19937 rng(42);
  for (const Case& c : cases) {
    UncertaintyEllipse e;
    e.centre = {c.lon, c.lat};
    e.covariance_en_m2 = Covariance(c.major_m, c.minor_m, c.angle_deg);
    e.sigma = c.sigma;
    Write(testing::RandomIntersections(3000, c.lon, c.lat, 1.5 * c.sigma * c.major_m, rng()));
    Write(BoundaryPoints(e, 400));
  }
  // The other survey holds points in the same places.
  store_->WriteTile(other_, "t", testing::RandomIntersections(500, -94.5, 37.08, 600.0, 9), {});
  for (const Case& c : cases) {
    UncertaintyEllipse e;
    e.centre = {c.lon, c.lat};
    e.covariance_en_m2 = Covariance(c.major_m, c.minor_m, c.angle_deg);
    e.sigma = c.sigma;
    for (SurveyId filter : {kAllSurveys, survey_}) {
      const std::vector<IntersectionId> want = BruteForce(e, filter);
      EXPECT_GT(want.size(), 400u) << c.lon << ", " << c.lat;  // boundary points inside
      EXPECT_EQ(Ids(store_->QueryEllipse(e, filter)), want) << c.lon << ", " << c.lat;
    }
  }
}

TEST_F(QueryTest, BoxMatchesBruteForce) {
  Write(testing::RandomIntersections(5000, 7.0, 45.0, 2000.0, 3));
  const LonLatBox box{6.99, 44.995, 7.004, 45.01};
  std::vector<IntersectionId> want;
  for (const auto& x : store_->Intersections(survey_)) {
    if (box.Contains(x.position)) want.push_back(x.id);
  }
  EXPECT_GT(want.size(), 100u);
  EXPECT_EQ(Ids(store_->QueryBox(box)), want);
  EXPECT_TRUE(store_->QueryBox(box, other_).empty());
}

TEST_F(QueryTest, RoadsByBox) {
  // A road crossing the box without a vertex inside, one with a vertex
  // inside, one whose bounding box overlaps but whose line misses.
  RoadRecord crossing = testing::SampleRoad({9.0, 50.0}, {11.0, 50.0});
  crossing.polyline = {{9.0, 50.0}, {11.0, 50.0}};
  RoadRecord inside = testing::SampleRoad({10.0, 50.0}, {10.5, 51.0});
  RoadRecord missing = testing::SampleRoad({9.0, 49.0}, {11.0, 49.0});
  missing.polyline = {{9.0, 49.0}, {9.0, 49.9}, {11.0, 51.0}};  // passes west of the box
  RoadRecord far = testing::SampleRoad({20.0, 50.0}, {20.1, 50.0});
  const auto written = store_->WriteTile(survey_, "roads", {}, {crossing, inside, missing, far});
  const LonLatBox box{9.9, 49.95, 10.1, 50.05};
  const std::vector<RoadRecord> got = store_->QueryRoadsBox(box);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, written.road_ids[0]);
  EXPECT_EQ(got[1].id, written.road_ids[1]);
  EXPECT_TRUE(store_->QueryRoadsBox(box, other_).empty());
}

TEST_F(QueryTest, InvalidRegionsRefused) {
  EXPECT_THROW(store_->QueryBox({10.0, 50.0, 9.0, 51.0}), OptionError);
  EXPECT_THROW(store_->QueryBox({10.0, 50.0, 11.0, 95.0}), OptionError);
  UncertaintyEllipse e;
  e.centre = {10.0, 50.0};
  e.covariance_en_m2 << 4.0, 3.0, 3.0, 1.0;  // indefinite
  EXPECT_THROW(store_->QueryEllipse(e), OptionError);
  e.covariance_en_m2 = Eigen::Matrix2d::Identity();
  e.sigma = 0.0;
  EXPECT_THROW(store_->QueryEllipse(e), OptionError);
  e.sigma = 3.0;
  e.covariance_en_m2 = Eigen::Matrix2d::Identity() * 1e12;  // 3000 km
  EXPECT_THROW(store_->QueryEllipse(e), OptionError);
}

}  // namespace
}  // namespace survey::store
