#include "survey/roads/spline.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

#include "survey/util/error.h"

namespace survey::roads {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

// Cox-de Boor basis values of degree 3 at t for a clamped knot vector; writes
// the 4 non-zero values and returns the index of the first. `*span`: the
// last index k with knots[k] <= t (-1 if none) of the previous call, or any
// index of `knots` at the first; the search walks from it (parameters come
// in increasing order) and leaves it there.
int CubicBasis(const std::vector<double>& knots, int n_ctrl, double t, int* span, double out[4]) {
  // Span k: knots[k] <= t < knots[k+1], with k in [3, n_ctrl - 1].
  const int n_knots = static_cast<int>(knots.size());
  int k = std::clamp(*span, 0, n_knots - 1);
  while (k + 1 < n_knots && knots[k + 1] <= t) ++k;
  while (k >= 0 && knots[k] > t) --k;
  *span = k;
  k = std::clamp(k, 3, n_ctrl - 1);
  double left[4], right[4], n[4];
  n[0] = 1.0;
  for (int j = 1; j <= 3; ++j) {
    left[j] = t - knots[k + 1 - j];
    right[j] = knots[k + j] - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double denom = right[r + 1] + left[j - r];
      const double temp = denom != 0.0 ? n[r] / denom : 0.0;
      n[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    n[j] = saved;
  }
  for (int i = 0; i < 4; ++i) out[i] = n[i];
  return k - 3;
}

// Rows first..first + 3 of the normal equations (the 4 x 4 block of A^T A
// and the rows of A^T b that a point of span `first` reaches), held here
// while consecutive points share the span: each element receives the same
// additions in the same order as in the matrices, so the sums are bit for
// bit theirs, without a round trip through memory per term. A^T A is
// symmetric term by term (x * y == y * x): its upper triangle is summed and
// stored both ways.
class NormalBlock {
 public:
  // Stores the block held (if any) and loads rows first..first + 3 (none
  // for first < 0).
  void MoveTo(int first, Eigen::MatrixXd* ata, Eigen::MatrixXd* atb) {
    if (first == first_) return;
    if (first_ >= 0) {
      for (int a = 0; a < 4; ++a) {
        for (int b = a; b < 4; ++b) {
          (*ata)(first_ + a, first_ + b) = (*ata)(first_ + b, first_ + a) = aa_[a][b];
        }
        (*atb)(first_ + a, 0) = bx_[a];
        (*atb)(first_ + a, 1) = by_[a];
      }
    }
    first_ = first;
    if (first_ < 0) return;
    for (int a = 0; a < 4; ++a) {
      for (int b = a; b < 4; ++b) aa_[a][b] = (*ata)(first_ + a, first_ + b);
      bx_[a] = (*atb)(first_ + a, 0);
      by_[a] = (*atb)(first_ + a, 1);
    }
  }

  void Add(const double basis[4], const cv::Point2d& p) {
    for (int a = 0; a < 4; ++a) {
      bx_[a] += basis[a] * p.x;
      by_[a] += basis[a] * p.y;
      for (int b = a; b < 4; ++b) aa_[a][b] += basis[a] * basis[b];
    }
  }

 private:
  int first_ = -1;
  double aa_[4][4] = {}, bx_[4] = {}, by_[4] = {};
};

}  // namespace

void SplineOptions::Check() const {
  if (!(knot_spacing_m > 0.0 && knot_spacing_m <= 1000.0)) {
    throw OptionError(StrCat("knot_spacing_m must be in (0, 1000], got ", knot_spacing_m));
  }
  if (!(smoothing >= 0.0)) throw OptionError("spline smoothing must be >= 0");
  if (!(sample_spacing_m > 0.0 && sample_spacing_m <= 100.0)) {
    throw OptionError(StrCat("sample_spacing_m must be in (0, 100], got ", sample_spacing_m));
  }
  if (!(node_turn_deg > 0.0 && node_turn_deg <= 180.0)) {
    throw OptionError(StrCat("node_turn_deg must be in (0, 180], got ", node_turn_deg));
  }
  if (!(max_node_spacing_m > 0.0)) throw OptionError("max_node_spacing_m must be positive");
}

std::vector<cv::Point2d> Centreline::Nodes() const {
  std::vector<cv::Point2d> nodes;
  for (int i : node_indices) nodes.push_back(samples_px[i]);
  return nodes;
}

Centreline FitCentreline(const std::vector<cv::Point2d>& chain,
                         double gsd_m,
                         const SplineOptions& o) {
  o.Check();
  SURVEY_CHECK(gsd_m > 0.0);
  SURVEY_CHECK(chain.size() >= 2) << "a centreline needs two points";
  // Arc-length parameter.
  std::vector<double> s(chain.size(), 0.0);
  for (size_t i = 1; i < chain.size(); ++i) {
    s[i] = s[i - 1] + std::hypot(chain[i].x - chain[i - 1].x, chain[i].y - chain[i - 1].y);
  }
  Centreline c;
  if (s.back() <= 0.0) {
    c.samples_px = {chain.front()};
    c.curvature_per_px = {0.0};
    c.node_indices = {0};
    return c;
  }
  const double spacing_px = o.knot_spacing_m / gsd_m;
  const double step = o.sample_spacing_m / gsd_m;
  const int m = static_cast<int>(chain.size());
  double basis[4];
  // Fit, then re-parameterise the chain by arc length along the fitted curve
  // (foot points) and fit again: the chain's own arc length is inflated by
  // pixel staircases and jitter, which would stretch the fit past the ends.
  for (int iteration = 0; iteration < 3; ++iteration) {
    const double length = s.back();
    const int segments = std::max(1, static_cast<int>(std::lround(length / spacing_px)));
    const int n_ctrl = segments + 3;
    c.knots.assign(4, 0.0);
    for (int i = 1; i < segments; ++i) c.knots.push_back(length * i / segments);
    for (int i = 0; i < 4; ++i) c.knots.push_back(length);
    // Least squares with a second-difference penalty.
    Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(n_ctrl, n_ctrl);
    Eigen::MatrixXd atb = Eigen::MatrixXd::Zero(n_ctrl, 2);
    NormalBlock block;
    int span = 0;
    for (int i = 0; i < m; ++i) {
      const int first =
          CubicBasis(c.knots, n_ctrl, std::min(s[i], length * (1 - 1e-12)), &span, basis);
      block.MoveTo(first, &ata, &atb);
      block.Add(basis, chain[i]);
    }
    block.MoveTo(-1, &ata, &atb);
    // Second differences at the Greville abscissae g_i (where a straight
    // line's control points sit), so a straight chain costs nothing and the
    // clamped ends are not pulled outwards.
    const double lambda = o.smoothing * m / n_ctrl;
    std::vector<double> greville(n_ctrl);
    for (int i = 0; i < n_ctrl; ++i) {
      greville[i] = (c.knots[i + 1] + c.knots[i + 2] + c.knots[i + 3]) / 3.0;
    }
    const double h = length / segments;
    for (int i = 0; i + 2 < n_ctrl; ++i) {
      const double a = h / std::max(1e-9, greville[i + 1] - greville[i]);
      const double b = h / std::max(1e-9, greville[i + 2] - greville[i + 1]);
      const double d[3] = {a, -(a + b), b};
      for (int u = 0; u < 3; ++u) {
        for (int v = 0; v < 3; ++v) ata(i + u, i + v) += lambda * d[u] * d[v];
      }
    }
    const Eigen::MatrixXd ctrl = ata.ldlt().solve(atb);
    c.control_px.clear();
    for (int i = 0; i < n_ctrl; ++i) c.control_px.emplace_back(ctrl(i, 0), ctrl(i, 1));
    // Samples, the last one exactly at the end.
    const int n_samples = std::max(2, static_cast<int>(std::ceil(length / step)) + 1);
    c.samples_px.clear();
    span = 0;
    for (int i = 0; i < n_samples; ++i) {
      const double t = std::min(length * i / (n_samples - 1), length * (1 - 1e-12));
      const int first = CubicBasis(c.knots, n_ctrl, t, &span, basis);
      cv::Point2d p(0, 0);
      for (int a = 0; a < 4; ++a) p += basis[a] * c.control_px[first + a];
      c.samples_px.push_back(p);
    }
    std::vector<double> arc(c.samples_px.size(), 0.0);
    for (size_t i = 1; i < c.samples_px.size(); ++i) {
      arc[i] = arc[i - 1] + cv::norm(c.samples_px[i] - c.samples_px[i - 1]);
    }
    c.length_px = arc.back();
    if (iteration == 2) break;
    // Foot points: monotone search along the samples, projection onto the
    // nearest sample segment.
    size_t j = 0;
    for (int i = 0; i < m; ++i) {
      while (j + 1 < c.samples_px.size() &&
             cv::norm(chain[i] - c.samples_px[j + 1]) <= cv::norm(chain[i] - c.samples_px[j])) {
        ++j;
      }
      double t = arc[j];
      const size_t k = j + 1 < c.samples_px.size() ? j : j - 1;
      const cv::Point2d seg = c.samples_px[k + 1] - c.samples_px[k];
      const double len2 = seg.dot(seg);
      if (len2 > 0.0) {
        const double u = std::clamp((chain[i] - c.samples_px[k]).dot(seg) / len2, 0.0, 1.0);
        t = arc[k] + u * std::sqrt(len2);
      }
      s[i] = i > 0 ? std::max(s[i - 1], t) : t;
    }
    // The parameter starts at the first point's foot: an overshooting fit
    // shrinks back to the data's extent.
    const double s0 = s[0];
    for (double& v : s) v -= s0;
    if (s.back() <= 0.0) break;
  }

  // Curvature and nodes.
  const size_t n = c.samples_px.size();
  c.curvature_per_px.assign(n, 0.0);
  std::vector<double> turn(n, 0.0);
  for (size_t i = 1; i + 1 < n; ++i) {
    const cv::Point2d a = c.samples_px[i] - c.samples_px[i - 1];
    const cv::Point2d b = c.samples_px[i + 1] - c.samples_px[i];
    const double la = cv::norm(a), lb = cv::norm(b);
    if (la <= 0.0 || lb <= 0.0) continue;
    const double angle = std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
    turn[i] = angle;
    c.curvature_per_px[i] = angle / (0.5 * (la + lb));
  }
  c.node_indices.push_back(0);
  double accumulated_deg = 0.0, since_px = 0.0;
  const double max_spacing_px = o.max_node_spacing_m / gsd_m;
  for (size_t i = 1; i + 1 < n; ++i) {
    accumulated_deg += std::abs(turn[i]) * kRadToDeg;
    since_px += cv::norm(c.samples_px[i] - c.samples_px[i - 1]);
    if (accumulated_deg >= o.node_turn_deg || since_px >= max_spacing_px) {
      c.node_indices.push_back(static_cast<int>(i));
      accumulated_deg = 0.0;
      since_px = 0.0;
    }
  }
  c.node_indices.push_back(static_cast<int>(n - 1));
  return c;
}

}  // namespace survey::roads
