#include "survey/ingest/misregistration.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "survey/ingest/point_grid.h"
#include "survey/util/error.h"

namespace survey::ingest {
namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Nearest reference of equal branch count within radius_m of q; -1 if none.
int NearestEqual(const PointGrid& grid,
                 const std::vector<AlignmentPoint>& reference,
                 const cv::Point2d& q,
                 int n_branches,
                 double radius_m) {
  double best = 1e300;
  int best_i = -1;
  for (int i : grid.Near(q, radius_m)) {
    if (reference[i].n_branches != n_branches) continue;
    const double dist = cv::norm(reference[i].en_m - q);
    if (dist < best) best = dist, best_i = i;
  }
  return best_i;
}

}  // namespace

void MisregistrationOptions::Check() const {
  if (!(search_radius_m > 0 && inlier_m > 0))
    throw OptionError("misregistration search and inlier radii must be > 0");
  if (iterations < 1 || min_pairs < 1)
    throw OptionError("misregistration iterations and min_pairs must be >= 1");
  if (estimate_scale && !estimate_rotation)
    throw OptionError("misregistration: scale is estimated only with the rotation");
  if (!(max_rotation_deg > 0 && max_rotation_deg <= 45))
    throw OptionError("misregistration max_rotation_deg must be in (0, 45]");
}

cv::Point2d Misregistration::Apply(const cv::Point2d& p) const {
  const double c = std::cos(rotation_rad) * scale, s = std::sin(rotation_rad) * scale;
  const cv::Point2d d = p - centre_m;
  return centre_m + offset_m + cv::Point2d(c * d.x - s * d.y, s * d.x + c * d.y);
}

cv::Point2d Misregistration::Invert(const cv::Point2d& q) const {
  const double c = std::cos(rotation_rad) / scale, s = std::sin(rotation_rad) / scale;
  const cv::Point2d d = q - centre_m - offset_m;
  return centre_m + cv::Point2d(c * d.x + s * d.y, -s * d.x + c * d.y);
}

double Misregistration::ApplyAzimuthDeg(double azimuth_deg) const {
  double a = std::fmod(azimuth_deg - rotation_deg(), 360.0);
  if (a < 0) a += 360.0;
  if (a >= 360.0) a -= 360.0;
  return a;
}

Misregistration EstimateMisregistration(const std::vector<AlignmentPoint>& fresh,
                                        const std::vector<AlignmentPoint>& reference,
                                        const MisregistrationOptions& options) {
  options.Check();
  Misregistration m;
  if (fresh.empty() || reference.empty()) return m;
  for (const AlignmentPoint& p : fresh) m.centre_m += p.en_m;
  m.centre_m /= static_cast<double>(fresh.size());
  std::vector<cv::Point2d> ref_points;
  for (const AlignmentPoint& r : reference) ref_points.push_back(r.en_m);
  const PointGrid grid(ref_points, 25.0);

  // 1. The translation.
  cv::Point2d t(0, 0);
  std::vector<cv::Point2d> inlier_residuals, inlier_points;
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    std::vector<cv::Point2d> d, from;
    for (const AlignmentPoint& p : fresh) {
      const int i =
          NearestEqual(grid, reference, p.en_m + t, p.n_branches, options.search_radius_m);
      if (i >= 0) d.push_back(reference[i].en_m - p.en_m), from.push_back(p.en_m);
    }
    if (static_cast<int>(d.size()) < options.min_pairs) {
      t = {0, 0};
      m.pairs = 0;
      inlier_residuals.clear();
      inlier_points.clear();
      break;
    }
    std::vector<double> dx, dy;
    for (const auto& v : d) dx.push_back(v.x), dy.push_back(v.y);
    const cv::Point2d median(Median(dx), Median(dy));
    cv::Point2d sum(0, 0);
    int inliers = 0;
    for (const auto& v : d) {
      if (cv::norm(v - median) <= options.inlier_m) sum += v, ++inliers;
    }
    t = inliers > 0 ? sum / inliers : median;
    m.pairs = inliers;
    inlier_residuals.clear();
    inlier_points.clear();
    for (size_t k = 0; k < d.size(); ++k) {
      if (cv::norm(d[k] - median) > options.inlier_m) continue;
      inlier_residuals.push_back(d[k] - t);
      inlier_points.push_back(from[k]);
    }
  }
  m.offset_m = t;
  int dof = 2;

  // 2. Rotation (and scale) about the centroid.
  if (options.estimate_rotation && m.pairs > 0) {
    dof = options.estimate_scale ? 4 : 3;
    for (int iteration = 0; iteration < options.iterations; ++iteration) {
      std::vector<cv::Point2d> src, dst;
      for (const AlignmentPoint& p : fresh) {
        const int i =
            NearestEqual(grid, reference, m.Apply(p.en_m), p.n_branches, options.inlier_m);
        if (i >= 0)
          src.push_back(p.en_m - m.centre_m), dst.push_back(reference[i].en_m - m.centre_m);
      }
      if (static_cast<int>(src.size()) < std::max(options.min_pairs, 3)) break;
      Eigen::Matrix2Xd a(2, src.size()), b(2, src.size());
      for (size_t k = 0; k < src.size(); ++k) {
        a.col(k) << src[k].x, src[k].y;
        b.col(k) << dst[k].x, dst[k].y;
      }
      const Eigen::Matrix3d h = Eigen::umeyama(a, b, options.estimate_scale);
      const double scale = std::hypot(h(0, 0), h(1, 0));
      const double theta = std::atan2(h(1, 0), h(0, 0));
      if (std::abs(theta) * 180.0 / CV_PI > options.max_rotation_deg) break;
      Misregistration next = m;
      next.rotation_rad = theta;
      next.scale = options.estimate_scale ? scale : 1.0;
      next.offset_m = {h(0, 2), h(1, 2)};
      next.pairs = static_cast<int>(src.size());
      inlier_residuals.clear();
      inlier_points.clear();
      for (size_t k = 0; k < src.size(); ++k) {
        inlier_residuals.push_back(dst[k] + m.centre_m - next.Apply(src[k] + m.centre_m));
        inlier_points.push_back(src[k] + m.centre_m);
      }
      m = next;
    }
  }

  const int n = static_cast<int>(inlier_residuals.size());
  if (n > 0) {
    double ss = 0.0, spread = 0.0;
    for (const auto& r : inlier_residuals) ss += r.dot(r);
    cv::Point2d mean(0, 0);
    for (const auto& p : inlier_points) mean += p / n;
    for (const auto& p : inlier_points) spread += (p - mean).dot(p - mean);
    m.rms_m = std::sqrt(ss / n);
    m.sigma_m = 2 * n > dof ? std::sqrt(ss / (2 * n - dof)) : 0.0;
    m.offset_sigma_m = m.sigma_m / std::sqrt(static_cast<double>(n));
    m.rotation_sigma_rad = spread > 0 ? m.sigma_m / std::sqrt(spread) : 0.0;
  }
  return m;
}

}  // namespace survey::ingest
