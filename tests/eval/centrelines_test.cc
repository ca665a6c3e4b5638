// Wiedemann completeness / correctness / quality on hand-computed cases.
#include "survey/eval/centrelines.h"

#include <gtest/gtest.h>

#include <cmath>

#include "survey/util/error.h"

namespace survey::eval {
namespace {

// Truth: an L of two 100 m legs, (0, 100) -> (0, 0) -> (100, 0).
std::vector<Polyline> TruthL() { return {{Vec2(0, 100), Vec2(0, 0), Vec2(100, 0)}}; }

std::vector<Polyline> Shifted(const std::vector<Polyline>& lines, const Vec2& d) {
  std::vector<Polyline> out = lines;
  for (auto& l : out) {
    for (auto& p : l) p += d;
  }
  return out;
}

TEST(Centrelines, ShiftedOneMetreIsFullyMatched) {
  // Shift by (1, 1): every point of either L is within sqrt(2) m of the
  // other (the farthest are the ends, e.g. (1, 101) vs (0, 100)) < 3 m.
  const CentrelineScores s = ScoreCentrelines(TruthL(), Shifted(TruthL(), {1, 1}), {});
  EXPECT_NEAR(s.truth_length_m, 200.0, 1e-9);
  EXPECT_NEAR(s.pred_length_m, 200.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.completeness, 1.0);
  EXPECT_DOUBLE_EQ(s.correctness, 1.0);
  EXPECT_DOUBLE_EQ(s.quality, 1.0);
  // Almost every prediction piece is exactly 1 m from the truth.
  EXPECT_NEAR(s.rms_m, 1.0, 0.01);
}

TEST(Centrelines, ShiftedFiveMetresIsUnmatched) {
  // Shift by (5, 5): each leg moves 5 m perpendicular to itself and the
  // nearest truth point of any prediction point is >= 5 m away (> 3 m).
  const CentrelineScores s = ScoreCentrelines(TruthL(), Shifted(TruthL(), {5, 5}), {});
  EXPECT_DOUBLE_EQ(s.completeness, 0.0);
  EXPECT_DOUBLE_EQ(s.correctness, 0.0);
  EXPECT_DOUBLE_EQ(s.quality, 0.0);
  EXPECT_TRUE(std::isnan(s.rms_m));
}

TEST(Centrelines, HalfCoverage) {
  // Prediction = the horizontal leg only. correctness = 1. The truth's
  // vertical leg is matched where it is within 3 m of the prediction, i.e.
  // its first 3 m from the corner (point (0, y) is y from (0, 0)):
  //   completeness = (100 + 3) / 200 = 0.515
  //   quality = matched pred / (pred + unmatched truth) = 100 / (100 + 97)
  // (the 0.5 m pieces of the vertical leg have midpoints 0.25, 0.75, ...: the
  // six below 3 m make exactly 3 m).
  const std::vector<Polyline> pred = {{Vec2(0, 0), Vec2(100, 0)}};
  const CentrelineScores s = ScoreCentrelines(TruthL(), pred, {});
  EXPECT_NEAR(s.completeness, 103.0 / 200.0, 1e-9);
  EXPECT_NEAR(s.correctness, 1.0, 1e-12);
  EXPECT_NEAR(s.quality, 100.0 / 197.0, 1e-9);
  EXPECT_NEAR(s.rms_m, 0.0, 1e-12);
  // Swapping the roles swaps completeness and correctness.
  const CentrelineScores r = ScoreCentrelines(pred, TruthL(), {});
  EXPECT_NEAR(r.correctness, s.completeness, 1e-12);
  EXPECT_NEAR(r.completeness, s.correctness, 1e-12);
}

TEST(Centrelines, BufferIsTheLimit) {
  const std::vector<Polyline> truth = {{Vec2(0, 0), Vec2(100, 0)}};
  for (double offset : {2.9, 3.1}) {
    const CentrelineScores s = ScoreCentrelines(truth, {{Vec2(0, offset), Vec2(100, offset)}}, {});
    const double expected = offset < 3.0 ? 1.0 : 0.0;
    EXPECT_DOUBLE_EQ(s.completeness, expected) << offset;
    EXPECT_DOUBLE_EQ(s.correctness, expected) << offset;
  }
  CentrelineOptions wide;
  wide.buffer_m = 3.5;
  EXPECT_DOUBLE_EQ(ScoreCentrelines(truth, {{Vec2(0, 3.1), Vec2(100, 3.1)}}, wide).completeness,
                   1.0);
}

TEST(Centrelines, EmptyPredictionAndBadOptions) {
  const CentrelineScores s = ScoreCentrelines(TruthL(), {}, {});
  EXPECT_DOUBLE_EQ(s.completeness, 0.0);
  EXPECT_TRUE(std::isnan(s.correctness));
  EXPECT_DOUBLE_EQ(s.quality, 0.0);
  CentrelineOptions bad;
  bad.buffer_m = 0.0;
  EXPECT_THROW(ScoreCentrelines(TruthL(), {}, bad), OptionError);
}

}  // namespace
}  // namespace survey::eval
