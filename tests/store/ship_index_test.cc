// The in-memory intersection index of the aircraft's open path
// (store/ship_file.h, ShipIndex): every query gives exactly the records of
// the file's R-tree path (ShipIndex::kNone) and of a brute-force reference.
#include <Eigen/LU>
#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "survey/store/ship_file.h"
#include "survey/store/store.h"
#include "survey/util/error.h"
#include "survey/util/sha256.h"

#include "export/ship_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

using store::IntersectionRecord;
using store::LonLat;
using store::LonLatBox;
using store::ShipIndex;
using store::Store;
using store::UncertaintyEllipse;

constexpr double kLon0 = -94.5, kLat0 = 37.08;
constexpr double kDLatPerM = 1.0 / 111000.0;
const double kDLonPerM = kDLatPerM / std::cos(kLat0 * M_PI / 180.0);

// 3000 intersections of two surveys over 2 x 2 km: uniform, in tight
// clusters, on shared longitudes and latitudes (ties at the k-d splits), and
// some at the very same position; 1-6 branches.
store::ShipContent RandomContent() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1000.0, 1000.0), unit(0.0, 1.0);
  std::normal_distribution<double> cluster(0.0, 15.0);
  store::ShipContent content;
  content.store_schema_version = 5;
  for (int s = 1; s <= 2; ++s) {
    store::SurveyRecord v;
    v.id = s;
    v.name = "survey" + std::to_string(s);
    v.acquisition_date = s == 1 ? "2009-01-01" : "2011-01-01";
    v.gsd_m = 0.5;
    v.crs_wkt = "EPSG:4326";
    v.status = store::SurveyStatus::kComplete;
    content.surveys.push_back(v);
  }
  const std::vector<double> shared_east = {-300.0, 0.0, 250.0};
  for (int k = 0; k < 3000; ++k) {
    double e = u(rng), n = u(rng);
    if (k % 5 == 1) {
      e = 400.0 + cluster(rng);
      n = -200.0 + cluster(rng);
    } else if (k % 5 == 2) {
      e = shared_east[static_cast<size_t>(k) % shared_east.size()];
    } else if (k % 5 == 3) {
      n = 100.0;
    }
    IntersectionRecord x;
    x.id = 10 + 3 * k;  // not in position order
    x.survey_id = 1 + k % 2;
    x.position = {kLon0 + e * kDLonPerM, kLat0 + n * kDLatPerM};
    if (k % 97 == 5) x.position = content.intersections[5].position;
    x.height_m = 280.0 + 20.0 * unit(rng);
    x.lineage_id = k % 3 == 0 ? x.id : 10 + 3 * (k / 2);
    x.persistence = 1 + k % 3;
    const int branches = 1 + k % 6;
    double azimuth = 360.0 * unit(rng) / branches;
    for (int b = 0; b < branches; ++b) {
      x.branch_azimuths_deg.push_back(azimuth);
      x.branch_widths_m.push_back(3.0 + 10.0 * unit(rng));
      azimuth += 360.0 / branches;
    }
    x.angle_gaps_deg.assign(branches, 360.0 / branches);
    content.intersections.push_back(x);
  }
  return content;
}

// Writes `content` as a ship file with a manifest that verifies.
void WriteShipFile(const std::string& path, const store::ShipContent& content) {
  store::WriteShipDatabase(path, content);
  store::ShipManifest m;
  m.file_name = std::filesystem::path(path).filename().string();
  m.size_bytes = static_cast<int64_t>(std::filesystem::file_size(path));
  m.sha256 = Sha256OfFile(path);
  m.store_schema_version = content.store_schema_version;
  m.software_version = "test";
  m.created_utc = "2026-12-25T00:00:00.000Z";
  m.intersections = static_cast<int64_t>(content.intersections.size());
  m.roads = static_cast<int64_t>(content.roads.size());
  std::ofstream(store::ShipManifestPath(path)) << store::ShipManifestJson(m);
}

Store Open(const std::string& path, ShipIndex index, int64_t budget = int64_t{1} << 30) {
  store::ShipOpenOptions o;
  o.index = index;
  o.max_index_memory_bytes = budget;
  return store::OpenShipFile(path, nullptr, o);
}

// Every field, exactly.
void ExpectSame(const std::vector<IntersectionRecord>& got,
                const std::vector<IntersectionRecord>& want,
                const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t k = 0; k < got.size(); ++k) {
    const IntersectionRecord& g = got[k];
    const IntersectionRecord& w = want[k];
    EXPECT_EQ(g.id, w.id) << what;
    EXPECT_EQ(g.survey_id, w.survey_id) << what;
    EXPECT_EQ(g.tile_id, w.tile_id) << what;
    EXPECT_EQ(g.ecef_m, w.ecef_m) << what;
    EXPECT_EQ(g.position, w.position) << what;
    EXPECT_EQ(g.height_m, w.height_m) << what;
    EXPECT_EQ(g.lineage_id, w.lineage_id) << what;
    EXPECT_EQ(g.persistence, w.persistence) << what;
    EXPECT_EQ(g.branch_azimuths_deg, w.branch_azimuths_deg) << what;
    EXPECT_EQ(g.angle_gaps_deg, w.angle_gaps_deg) << what;
    EXPECT_EQ(g.branch_widths_m, w.branch_widths_m) << what;
  }
}

std::vector<store::IntersectionId> Ids(const std::vector<IntersectionRecord>& xs) {
  std::vector<store::IntersectionId> ids;
  for (const IntersectionRecord& x : xs) ids.push_back(x.id);
  return ids;
}

// query.h's definition of the ellipse, evaluated directly.
bool InEllipse(const UncertaintyEllipse& e, const LonLat& p) {
  const GeographicLib::LocalCartesian enu(e.centre.lat_deg, e.centre.lon_deg, 0.0);
  double x = 0.0, y = 0.0, z = 0.0;
  enu.Forward(p.lat_deg, p.lon_deg, 0.0, x, y, z);
  const Eigen::Vector2d d(x, y);
  return d.dot(e.covariance_en_m2.inverse() * d) <= e.sigma * e.sigma;
}

// Random ellipses: semi-axes 0.5 m to 1.5 km at any rotation, sigma 1-4,
// centres over and around the data.
std::vector<UncertaintyEllipse> RandomEllipses(int n) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> centre(-1300.0, 1300.0), unit(0.0, 1.0);
  std::vector<UncertaintyEllipse> out;
  for (int k = 0; k < n; ++k) {
    UncertaintyEllipse e;
    e.centre = {kLon0 + centre(rng) * kDLonPerM, kLat0 + centre(rng) * kDLatPerM};
    const double a = std::pow(10.0, -0.3 + 3.3 * unit(rng));
    const double b = a * (0.05 + 0.95 * unit(rng));
    const double t = M_PI * unit(rng);
    Eigen::Matrix2d r;
    r << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
    e.sigma = 1.0 + 3.0 * unit(rng);
    const Eigen::Vector2d sigmas(a / e.sigma, b / e.sigma);
    e.covariance_en_m2 = r * sigmas.cwiseProduct(sigmas).asDiagonal() * r.transpose();
    e.covariance_en_m2(1, 0) = e.covariance_en_m2(0, 1);
    out.push_back(e);
  }
  return out;
}

class ShipIndexTest : public ::testing::Test {
 protected:
  void SetUp() override {
    content_ = RandomContent();
    path_ = tmp_.Path("ship.gpkg");
    WriteShipFile(path_, content_);
  }

  TempDir tmp_;
  std::string path_;
  store::ShipContent content_;
};

TEST_F(ShipIndexTest, EllipsesAndBoxesGiveTheRTreePathsRecords) {
  const Store rtree = Open(path_, ShipIndex::kNone);
  const Store positions = Open(path_, ShipIndex::kPositions);
  const Store descriptors = Open(path_, ShipIndex::kDescriptors);
  EXPECT_EQ(store::ShipIndexOf(rtree).kind, ShipIndex::kNone);
  EXPECT_EQ(store::ShipIndexOf(positions).kind, ShipIndex::kPositions);
  EXPECT_EQ(store::ShipIndexOf(descriptors).kind, ShipIndex::kDescriptors);
  EXPECT_EQ(store::ShipIndexOf(descriptors).intersections, 3000);
  // Positions 32 B each; descriptors 56 B plus the 2 + 4 x branches blob.
  EXPECT_EQ(store::ShipIndexOf(positions).memory_bytes, 3000 * 32);
  EXPECT_EQ(store::ShipIndexOf(descriptors).memory_bytes, 3000 * (56 + 2) + 4 * 500 * 21);

  const std::vector<IntersectionRecord> all = rtree.QueryBox({-180.0, -90.0, 180.0, 90.0});
  ASSERT_EQ(all.size(), 3000u);
  size_t hits = 0, empty = 0;
  for (const UncertaintyEllipse& e : RandomEllipses(400)) {
    for (const store::SurveyId survey : {store::kAllSurveys, int64_t{1}, int64_t{2}, int64_t{7}}) {
      const std::vector<IntersectionRecord> want = rtree.QueryEllipse(e, survey);
      const std::string what = "ellipse at " + std::to_string(e.centre.lon_deg) + ", " +
                               std::to_string(e.centre.lat_deg) + ", survey " +
                               std::to_string(survey);
      std::vector<store::IntersectionId> brute;
      for (const IntersectionRecord& x : all) {
        if ((survey == store::kAllSurveys || x.survey_id == survey) && InEllipse(e, x.position)) {
          brute.push_back(x.id);
        }
      }
      EXPECT_EQ(Ids(want).size(), brute.size()) << what;
      EXPECT_EQ(Ids(want), brute) << what;
      ExpectSame(positions.QueryEllipse(e, survey), want, what);
      ExpectSame(descriptors.QueryEllipse(e, survey), want, what);
      hits += want.size();
      empty += want.empty() ? 1 : 0;
      if (HasFailure()) return;
    }
  }
  // The ellipses reach from empty to most of the file.
  EXPECT_GT(hits, 30000u);
  EXPECT_GT(empty, 200u);

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> m(-1200.0, 1200.0);
  for (int k = 0; k < 300; ++k) {
    double e0 = m(rng), e1 = m(rng), n0 = m(rng), n1 = m(rng);
    if (k % 3 == 0) e1 = e0 + 0.1 * (e1 - e0);
    // Edges through shared coordinates: edges are included.
    if (k % 7 == 0) e0 = 0.0;
    if (k % 11 == 0) n1 = 100.0;
    const LonLatBox box{kLon0 + std::min(e0, e1) * kDLonPerM,
                        kLat0 + std::min(n0, n1) * kDLatPerM,
                        kLon0 + std::max(e0, e1) * kDLonPerM,
                        kLat0 + std::max(n0, n1) * kDLatPerM};
    const std::vector<IntersectionRecord> want = rtree.QueryBox(box, k % 4 == 0 ? 2 : 0);
    ExpectSame(positions.QueryBox(box, k % 4 == 0 ? 2 : 0), want, "box");
    ExpectSame(descriptors.QueryBox(box, k % 4 == 0 ? 2 : 0), want, "box");
    std::vector<store::IntersectionId> brute;
    for (const IntersectionRecord& x : all) {
      if ((k % 4 != 0 || x.survey_id == 2) && box.Contains(x.position)) brute.push_back(x.id);
    }
    EXPECT_EQ(Ids(want), brute) << "box " << k;
    if (HasFailure()) return;
  }
}

TEST_F(ShipIndexTest, TheIndexThatFitsTheMemoryBudgetIsBuilt) {
  const int64_t positions = 3000 * 32;
  const int64_t descriptors = 3000 * (56 + 2) + 4 * 500 * 21;
  EXPECT_EQ(store::ShipIndexOf(Open(path_, ShipIndex::kDescriptors, descriptors)).kind,
            ShipIndex::kDescriptors);
  EXPECT_EQ(store::ShipIndexOf(Open(path_, ShipIndex::kDescriptors, descriptors - 1)).kind,
            ShipIndex::kPositions);
  EXPECT_EQ(store::ShipIndexOf(Open(path_, ShipIndex::kDescriptors, positions - 1)).kind,
            ShipIndex::kNone);
  EXPECT_EQ(store::ShipIndexOf(Open(path_, ShipIndex::kPositions, positions)).kind,
            ShipIndex::kPositions);
  // A Store opened otherwise has none.
  EXPECT_EQ(store::ShipIndexOf(Store(path_, store::OpenMode::kImmutable)).kind, ShipIndex::kNone);
  store::ShipOpenOptions bad;
  bad.max_index_memory_bytes = -1;
  EXPECT_THROW(store::OpenShipFile(path_, nullptr, bad), OptionError);
}

TEST_F(ShipIndexTest, AMalformedRowWithAMatchingManifestFailsTheOpen) {
  // A branch blob of 3 branches with a count column of 4, and a manifest
  // rewritten to match the edited file: quick_check passes, the index
  // decodes every row and refuses it.
  const std::string path = tmp_.Path("edited.gpkg");
  store::ShipContent content = content_;
  WriteShipFile(path, content);
  Sql(path, "UPDATE intersections SET n_branches = 4 WHERE fid = 16");
  store::ShipManifest m = store::ReadShipManifest(store::ShipManifestPath(path));
  m.size_bytes = static_cast<int64_t>(std::filesystem::file_size(path));
  m.sha256 = Sha256OfFile(path);
  std::ofstream(store::ShipManifestPath(path)) << store::ShipManifestJson(m);
  try {
    Open(path, ShipIndex::kDescriptors);
    ADD_FAILURE() << "opened";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("intersection 16: malformed branches"), std::string::npos)
        << e.what();
  }
  // Without the index the open passes and a query reaching the row throws.
  const Store rtree = Open(path, ShipIndex::kNone);
  EXPECT_THROW(rtree.QueryBox({-180.0, -90.0, 180.0, 90.0}), InputError);
}

}  // namespace
}  // namespace survey::testing
