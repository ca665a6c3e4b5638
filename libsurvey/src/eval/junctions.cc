#include "survey/eval/junctions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include "survey/util/error.h"

namespace survey::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Ratio(double num, double den) { return den > 0.0 ? num / den : kNaN; }

double Mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double Wrap360(double a) {
  double r = std::fmod(a, 360.0);
  if (r < 0.0) r += 360.0;
  if (r >= 360.0) r -= 360.0;
  return r;
}

int BranchCount(const Junction& j) {
  if (j.n_branches >= 0) return j.n_branches;
  return j.branch_azimuths_deg.empty() ? -1 : static_cast<int>(j.branch_azimuths_deg.size());
}

}  // namespace

void JunctionMatchOptions::Check() const {
  if (!(radius_m > 0.0 && radius_m <= 1000.0)) {
    throw OptionError(StrCat("--junction-radius-m must be in (0, 1000] m, got ", radius_m));
  }
  if (!(azimuth_tolerance_deg > 0.0 && azimuth_tolerance_deg <= 180.0)) {
    throw OptionError(
        StrCat("--azimuth-tolerance-deg must be in (0, 180] deg, got ", azimuth_tolerance_deg));
  }
}

double Median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  const size_t n = values.size();
  std::nth_element(values.begin(), values.begin() + n / 2, values.end());
  const double upper = values[n / 2];
  if (n % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + n / 2);
  return 0.5 * (lower + upper);
}

std::vector<double> BranchAzimuthErrors(std::vector<double> a_deg, std::vector<double> b_deg) {
  SURVEY_CHECK(a_deg.size() == b_deg.size()) << a_deg.size() << " vs " << b_deg.size();
  for (double& a : a_deg) a = Wrap360(a);
  for (double& b : b_deg) b = Wrap360(b);
  std::sort(a_deg.begin(), a_deg.end());
  std::sort(b_deg.begin(), b_deg.end());
  const size_t n = a_deg.size();
  std::vector<double> best;
  double best_sum = std::numeric_limits<double>::infinity();
  // Both lists sorted by azimuth: a one-to-one pairing that keeps the
  // branches' circular order is a cyclic shift.
  for (size_t shift = 0; shift < n; ++shift) {
    std::vector<double> errors(n);
    double sum = 0.0;
    for (size_t i = 0; i < n; ++i) {
      errors[i] = AngleDifferenceDeg(a_deg[i], b_deg[(i + shift) % n]);
      sum += errors[i];
    }
    if (sum < best_sum) {
      best_sum = sum;
      best = std::move(errors);
    }
  }
  return best;
}

JunctionScores ScoreJunctions(const std::vector<Junction>& truth,
                              const std::vector<Junction>& pred,
                              const JunctionMatchOptions& options) {
  options.Check();
  JunctionScores s;
  s.truth_count = static_cast<int>(truth.size());
  s.pred_count = static_cast<int>(pred.size());

  // All candidate pairs within the radius (greedy matching needs every pair,
  // not only the nearest); a grid over the predictions keeps this linear.
  struct Candidate {
    double distance_m;
    int truth, pred;
  };
  std::vector<Candidate> candidates;
  {
    const double cell = options.radius_m;
    std::unordered_map<int64_t, std::vector<int>> grid;
    auto cell_of = [cell](double v) { return static_cast<int64_t>(std::floor(v / cell)); };
    for (size_t p = 0; p < pred.size(); ++p) {
      grid[GridCellKey(cell_of(pred[p].position_m.x()), cell_of(pred[p].position_m.y()))].push_back(
          static_cast<int>(p));
    }
    for (size_t t = 0; t < truth.size(); ++t) {
      const Vec2& q = truth[t].position_m;
      const int64_t cx = cell_of(q.x()), cy = cell_of(q.y());
      for (int64_t ix = cx - 1; ix <= cx + 1; ++ix) {
        for (int64_t iy = cy - 1; iy <= cy + 1; ++iy) {
          auto it = grid.find(GridCellKey(ix, iy));
          if (it == grid.end()) continue;
          for (int p : it->second) {
            const double d = (pred[p].position_m - q).norm();
            if (d <= options.radius_m) candidates.push_back({d, static_cast<int>(t), p});
          }
        }
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.distance_m, a.truth, a.pred) < std::tie(b.distance_m, b.truth, b.pred);
  });
  std::vector<char> truth_used(truth.size(), 0), pred_used(pred.size(), 0);
  for (const Candidate& c : candidates) {
    if (truth_used[c.truth] || pred_used[c.pred]) continue;
    truth_used[c.truth] = pred_used[c.pred] = 1;
    s.matches.push_back({c.truth, c.pred, c.distance_m});
  }

  s.matched = static_cast<int>(s.matches.size());
  s.precision = Ratio(s.matched, s.pred_count);
  s.recall = Ratio(s.matched, s.truth_count);
  s.f1 = (s.precision + s.recall > 0.0)
             ? 2.0 * s.precision * s.recall / (s.precision + s.recall)
             : (std::isnan(s.precision) || std::isnan(s.recall) ? kNaN : 0.0);

  std::vector<double> position_errors, branch_errors;
  int count_equal = 0, within = 0;
  for (const JunctionMatch& m : s.matches) {
    position_errors.push_back(m.distance_m);
    const Junction& t = truth[m.truth];
    const Junction& p = pred[m.pred];
    const int nt = BranchCount(t), np = BranchCount(p);
    if (nt < 0 || np < 0) continue;
    ++s.branch_count_pairs;
    if (nt != np) continue;
    ++count_equal;
    if (static_cast<int>(t.branch_azimuths_deg.size()) != nt ||
        static_cast<int>(p.branch_azimuths_deg.size()) != np || nt == 0) {
      continue;
    }
    const std::vector<double> errors =
        BranchAzimuthErrors(t.branch_azimuths_deg, p.branch_azimuths_deg);
    ++s.azimuth_pairs;
    s.azimuth_branches += static_cast<int>(errors.size());
    branch_errors.insert(branch_errors.end(), errors.begin(), errors.end());
    if (*std::max_element(errors.begin(), errors.end()) < options.azimuth_tolerance_deg) ++within;
  }
  s.branch_count_agreement = Ratio(count_equal, s.branch_count_pairs);
  s.median_position_error_m = Median(position_errors);
  s.mean_position_error_m = Mean(position_errors);
  s.median_azimuth_error_deg = Median(branch_errors);
  s.mean_azimuth_error_deg = Mean(branch_errors);
  s.azimuth_within_tolerance = Ratio(within, s.azimuth_pairs);
  return s;
}

}  // namespace survey::eval
