// A navigated flight scored against its truth: the figures, nav.csv,
// matches.csv and summary.json of hand-made frame logs.
#include "survey/replay/report.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace survey::replay {
namespace {

// Truth flying north at 10 m/s, sampled at 100 Hz for `seconds`.
flight::Recording NorthFlight(double seconds) {
  flight::Recording rec;
  rec.meta.origin = {-94.5, 37.08, 300.0};
  for (int i = 0; i <= static_cast<int>(seconds * 100.0); ++i) {
    flight::TruthSample s;
    s.t_s = i * 0.01;
    s.position_ned_m = {10.0 * s.t_s, 0.0, -120.0};
    rec.truth.push_back(s);
  }
  return rec;
}

// A frame at `t_s` whose aided estimate is `error_n_m` north of the truth.
nav::FrameLog Frame(int index, double t_s, double error_n_m) {
  nav::FrameLog log;
  log.index = index;
  log.time_s = t_s;
  log.aided.state.position_ned_m = {10.0 * t_s + error_n_m, 0.0, -120.0};
  log.unaided.state.position_ned_m = {10.0 * t_s, 30.0, -120.0};
  log.times.extraction_ms = 4.0;
  log.times.matching_ms = 3.0;
  log.times.query_ms = 1.0;
  return log;
}

// `log` with a fix `fix_error_n_m` north of the truth, fused or rejected.
void AddFix(nav::FrameLog* log, double fix_error_n_m, bool accepted) {
  log->has_fix = true;
  log->fix.dof = 2;
  log->fix.position_ne_m = {10.0 * log->time_s + fix_error_n_m, 0.0};
  log->fix_update.dof = 2;
  log->fix_update.status = accepted ? nav::UpdateStatus::kAccepted : nav::UpdateStatus::kRejected;
  nav::MatchedPair pair;
  pair.map_id = 42;
  pair.frame_ne_m = {1.0, 2.0};
  pair.map_ne_m = {4.0, 6.0};
  log->pairs = {pair, pair};
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

TEST(TruthAt, NearestWithinTwentyMilliseconds) {
  const flight::Recording rec = NorthFlight(1.0);
  ASSERT_NE(TruthAt(rec.truth, 0.504), nullptr);
  EXPECT_DOUBLE_EQ(TruthAt(rec.truth, 0.504)->t_s, 0.50);
  EXPECT_DOUBLE_EQ(TruthAt(rec.truth, 0.506)->t_s, 0.51);
  EXPECT_DOUBLE_EQ(TruthAt(rec.truth, 5.0)->t_s, 1.0);  // after the end: the last
  EXPECT_EQ(TruthAt(rec.truth, -0.5), nullptr);
  std::vector<flight::TruthSample> sparse(2);
  sparse[1].t_s = 1.0;
  EXPECT_EQ(TruthAt(sparse, 0.5), nullptr);
  EXPECT_EQ(TruthAt({}, 0.5), nullptr);
}

TEST(YawDeg, ClockwiseFromNorthInZeroTo360) {
  EXPECT_NEAR(YawDeg(Eigen::Quaterniond::Identity()), 0.0, 1e-12);
  const auto about_down = [](double deg) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  };
  EXPECT_NEAR(YawDeg(about_down(90.0)), 90.0, 1e-9);
  EXPECT_NEAR(YawDeg(about_down(-30.0)), 330.0, 1e-9);
}

TEST(FlightLengthM, HorizontalOnly) {
  std::vector<flight::TruthSample> t(3);
  t[1].position_ned_m = {3.0, 4.0, -50.0};
  t[2].position_ned_m = {3.0, 10.0, 0.0};
  EXPECT_DOUBLE_EQ(FlightLengthM(t), 11.0);
}

TEST(FlightReport, ScoresFromTheFirstFixAndCountsFalseFixes) {
  const flight::Recording rec = NorthFlight(10.0);
  FlightReport report(rec);
  // Frame 0: no fix, 20 m off (before the first fix: not in the RMSE).
  report.Add(0, Frame(0, 1.0, 20.0));
  // Frame 1: an accepted fix 3 m off; the estimate 3 m off.
  nav::FrameLog f1 = Frame(1, 2.0, 3.0);
  AddFix(&f1, 3.0, true);
  const FrameScore s1 = report.Add(1, f1);
  EXPECT_DOUBLE_EQ(s1.error_m, 3.0);
  EXPECT_DOUBLE_EQ(s1.unaided_error_m, 30.0);
  EXPECT_DOUBLE_EQ(s1.fix_error_m, 3.0);
  // Frame 2: a rejected fix 50 m off (not false: not fused); estimate 4 m off.
  nav::FrameLog f2 = Frame(2, 3.0, 4.0);
  AddFix(&f2, 50.0, false);
  report.Add(2, f2);
  // Frame 3: an accepted fix 9 m off (false, over 8 m); estimate 0 m off.
  nav::FrameLog f3 = Frame(3, 4.0, 0.0);
  AddFix(&f3, 9.0, true);
  report.Add(3, f3);
  EXPECT_EQ(report.frames(), 4);
  EXPECT_EQ(report.fixes(), 2);
  EXPECT_EQ(report.false_fixes(), 1);
  EXPECT_EQ(report.first_fix_frame(), 1);
  EXPECT_DOUBLE_EQ(report.max_error_m(), 4.0);
  EXPECT_DOUBLE_EQ(report.RmseM(), std::sqrt((9.0 + 16.0 + 0.0) / 3.0));

  const std::vector<std::string> nav = Lines(report.NavCsv());
  ASSERT_EQ(nav.size(), 5u);
  const std::vector<std::string> header = Fields(nav[0]);
  const auto column = [&](const std::string& name) {
    return std::find(header.begin(), header.end(), name) - header.begin();
  };
  EXPECT_EQ(header.size(), 72u);
  EXPECT_EQ(header.back(), "sigma_bg_z_mradps");
  const std::vector<std::string> row1 = Fields(nav[2]);
  ASSERT_EQ(row1.size(), header.size()) << nav[2];
  EXPECT_EQ(row1[column("frame")], "1");
  EXPECT_EQ(row1[column("t_s")], "2.0000");
  EXPECT_EQ(row1[column("true_n_m")], "20.0000");
  EXPECT_EQ(row1[column("est_n_m")], "23.0000");
  EXPECT_EQ(row1[column("outcome")], f1.Outcome());
  EXPECT_EQ(row1[column("fix_error_m")], "3.0000");
  EXPECT_EQ(row1[column("fix_dof")], "2");
  EXPECT_EQ(Fields(nav[1])[column("fix_error_m")], "");  // no fix
  EXPECT_EQ(row1[column("extraction_ms")], "4.000");

  // matches.csv: the pairs of accepted fixes only.
  const std::vector<std::string> matches = Lines(report.MatchesCsv());
  ASSERT_EQ(matches.size(), 5u);  // header, 2 pairs of frame 1, 2 of frame 3
  EXPECT_EQ(matches[1], "1,2.0000,42,1.0000,2.0000,4.0000,6.0000,5.0000,");
  EXPECT_EQ(matches[3].rfind("3,4.0000,42,", 0), 0u) << matches[3];

  nav::UpdateCounts counts;
  counts.accepted[0] = 2;
  counts.rejected[0] = 1;
  const std::string json = report.SummaryJson({"REC", "DB", false}, rec.meta, 9.5, counts);
  EXPECT_NE(json.find("\"recording\": \"REC\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"frames\": 4"), std::string::npos) << json;
  EXPECT_NE(json.find("\"duration_s\": 9.5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"flight_length_m\": 100"), std::string::npos) << json;
  EXPECT_NE(json.find("\"first_fix_frame\": 1"), std::string::npos) << json;
  EXPECT_NE(json.find("\"horizontal_max_error_m\": 4"), std::string::npos) << json;
  EXPECT_NE(json.find("\"fixes\": 2"), std::string::npos) << json;
  EXPECT_NE(json.find("\"fixes_rejected_by_gate\": 1"), std::string::npos) << json;
  EXPECT_NE(json.find("\"false_fixes\": 1"), std::string::npos) << json;
  EXPECT_NE(json.find("\"unaided_max_drift_m\": 30"), std::string::npos) << json;
  EXPECT_NE(json.find("\"relative_updates\": false"), std::string::npos) << json;
  EXPECT_EQ(json.back(), '\n');
}

TEST(FlightReport, AFrameWithoutTruthIsNotScored) {
  flight::Recording rec;
  rec.truth.resize(2);
  rec.truth[1].t_s = 1.0;
  FlightReport report(rec);
  nav::FrameLog f = Frame(0, 0.5, 3.0);
  AddFix(&f, 3.0, true);
  const FrameScore s = report.Add(0, f);
  EXPECT_TRUE(std::isnan(s.error_m));
  EXPECT_TRUE(std::isnan(s.fix_error_m));
  EXPECT_EQ(report.fixes(), 1);
  EXPECT_EQ(report.false_fixes(), 0);
  EXPECT_EQ(report.RmseM(), 0.0);
  const std::vector<std::string> nav = Lines(report.NavCsv());
  ASSERT_EQ(nav.size(), 2u);
  EXPECT_EQ(nav[1].rfind("0,0.5000,,,,", 0), 0u) << nav[1];
  const std::string json = report.SummaryJson({}, rec.meta, 1.0, {});
  EXPECT_NE(json.find("\"horizontal_rmse_m\": null"), std::string::npos) << json;
}

}  // namespace
}  // namespace survey::replay
