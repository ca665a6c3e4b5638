#include "survey/ingest/misregistration.h"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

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
  auto positive = [](const char* name, double v) {
    if (!(v > 0)) throw OptionError(StrCat("misregistration ", name, " must be > 0, got ", v));
  };
  positive("search_radius_m", search_radius_m);
  positive("inlier_m", inlier_m);
  if (iterations < 1) {
    throw OptionError(StrCat("misregistration iterations must be >= 1, got ", iterations));
  }
  if (min_pairs < 1) {
    throw OptionError(StrCat("misregistration min_pairs must be >= 1, got ", min_pairs));
  }
  if (estimate_scale && !estimate_rotation)
    throw OptionError("misregistration estimate_scale needs estimate_rotation");
  if (!(max_rotation_deg > 0 && max_rotation_deg <= 45)) {
    throw OptionError(
        StrCat("misregistration max_rotation_deg must be in (0, 45], got ", max_rotation_deg));
  }
  positive("sample_step_m", sample_step_m);
  positive("grid_m", grid_m);
  positive("huber_m", huber_m);
  if (!(direction_deg > 0 && direction_deg < 90)) {
    throw OptionError(
        StrCat("misregistration direction_deg must be in (0, 90), got ", direction_deg));
  }
  if (icp_iterations < 1) {
    throw OptionError(StrCat("misregistration icp_iterations must be >= 1, got ", icp_iterations));
  }
  if (min_samples < 3) {
    throw OptionError(StrCat("misregistration min_samples must be >= 3, got ", min_samples));
  }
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

std::string Misregistration::Summary() const {
  char buf[256];
  std::snprintf(buf,
                sizeof buf,
                "(%.2f, %.2f) m +- %.2f, rotation %.3f deg +- %.3f, %d inliers (%s)",
                offset_m.x,
                offset_m.y,
                offset_sigma_m,
                rotation_deg(),
                rotation_sigma_rad * 180.0 / CV_PI,
                pairs,
                method.empty() ? "none" : method.c_str());
  return buf;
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
    m.offset_cov_m2[0] = m.offset_cov_m2[2] = m.offset_sigma_m * m.offset_sigma_m;
    m.method = "intersections";
  } else {
    m.note = StrCat("fewer than ", options.min_pairs, " intersection pairs");
  }
  return m;
}

namespace {

struct LineSample {
  cv::Point2d p;
  cv::Point2d dir;  // unit
};

// Samples every step_m along each line (its first vertex included), with the
// local direction.
std::vector<LineSample> SampleLines(const std::vector<AlignmentLine>& lines, double step_m) {
  std::vector<LineSample> out;
  for (const AlignmentLine& line : lines) {
    double carry = 0.0;
    for (size_t k = 0; k + 1 < line.size(); ++k) {
      const cv::Point2d d = line[k + 1] - line[k];
      const double len = cv::norm(d);
      if (len <= 0) continue;
      const cv::Point2d dir = d / len;
      double s = carry;
      for (; s < len; s += step_m) out.push_back({line[k] + dir * s, dir});
      carry = s - len;
    }
  }
  return out;
}

// Direction (mod 180 deg) of a unit vector, degrees in [0, 180).
double AxisDeg(const cv::Point2d& dir) {
  double a = std::atan2(dir.y, dir.x) * 180.0 / CV_PI;
  if (a < 0) a += 180.0;
  if (a >= 180.0) a -= 180.0;
  return a;
}

double AxisDiffDeg(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}

constexpr int kBands = 8;  // direction bands of 22.5 deg

// The coarse translation: the oriented chamfer search.
cv::Point2d CoarseTranslation(const std::vector<LineSample>& fresh,
                              const std::vector<AlignmentLine>& reference,
                              const MisregistrationOptions& o) {
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  for (const AlignmentLine& l : reference) {
    for (const cv::Point2d& p : l) {
      min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
      min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
    }
  }
  const double cap_m = o.inlier_m;
  const double margin = cap_m + 2.0;
  min_x -= margin, min_y -= margin, max_x += margin, max_y += margin;
  // At most 4096 cells a side: a large store is searched at a coarser grid.
  const double cell = std::max(o.grid_m, std::max(max_x - min_x, max_y - min_y) / 4096.0);
  const int cols = static_cast<int>(std::ceil((max_x - min_x) / cell)) + 1;
  const int rows = static_cast<int>(std::ceil((max_y - min_y) / cell)) + 1;
  auto pixel = [&](const cv::Point2d& p) {
    return cv::Point2d((p.x - min_x) / cell, (max_y - p.y) / cell);
  };
  std::vector<cv::Mat> distance(kBands);
  for (int b = 0; b < kBands; ++b) {
    cv::Mat lines(rows, cols, CV_8U, cv::Scalar(255));
    const double centre = b * 180.0 / kBands;
    for (const AlignmentLine& l : reference) {
      for (size_t k = 0; k + 1 < l.size(); ++k) {
        const cv::Point2d d = l[k + 1] - l[k];
        if (cv::norm(d) <= 0 || AxisDiffDeg(AxisDeg(d / cv::norm(d)), centre) > 30.0) continue;
        const cv::Point2d a = pixel(l[k]), e = pixel(l[k + 1]);
        cv::line(lines,
                 cv::Point(cvRound(a.x), cvRound(a.y)),
                 cv::Point(cvRound(e.x), cvRound(e.y)),
                 cv::Scalar(0));
      }
    }
    cv::distanceTransform(lines, distance[b], cv::DIST_L2, cv::DIST_MASK_5);
  }
  // At most 4000 samples, evenly strided.
  const size_t stride = std::max<size_t>(1, fresh.size() / 4000);
  std::vector<std::pair<cv::Point2d, int>> samples;
  for (size_t k = 0; k < fresh.size(); k += stride) {
    const int band =
        static_cast<int>(std::lround(AxisDeg(fresh[k].dir) / (180.0 / kBands))) % kBands;
    samples.push_back({pixel(fresh[k].p), band});
  }
  const int reach = static_cast<int>(std::floor(o.search_radius_m / cell));
  double best = 1e300, best_r2 = 1e300;
  cv::Point2d best_t(0, 0);
  const double cap_px = cap_m / cell;
  for (int iy = -reach; iy <= reach; ++iy) {
    for (int ix = -reach; ix <= reach; ++ix) {
      const double r2 = double(ix) * ix + double(iy) * iy;
      if (r2 > double(reach) * reach) continue;
      double score = 0.0;
      for (const auto& [px, band] : samples) {
        // +x east is +col; +y north is -row.
        const int c = cvRound(px.x + ix), r = cvRound(px.y - iy);
        double d = cap_px;
        if (c >= 0 && r >= 0 && c < cols && r < rows)
          d = std::min<double>(d, distance[band].at<float>(r, c));
        score += d * d;
        if (score > best) break;
      }
      if (score < best || (score == best && r2 < best_r2)) {
        best = score, best_r2 = r2, best_t = {ix * cell, iy * cell};
      }
    }
  }
  return best_t;
}

}  // namespace

Misregistration EstimateMisregistrationFromCentrelines(const std::vector<AlignmentLine>& fresh,
                                                       const std::vector<AlignmentLine>& reference,
                                                       const MisregistrationOptions& o) {
  o.Check();
  Misregistration m;
  const std::vector<LineSample> samples = SampleLines(fresh, o.sample_step_m);
  // The reference densely (1 m or finer), with its directions.
  const std::vector<LineSample> dense = SampleLines(reference, std::min(1.0, o.inlier_m / 3.0));
  if (static_cast<int>(samples.size()) < o.min_samples || dense.empty()) {
    m.note = "too few centreline samples";
    return m;
  }
  for (const LineSample& s : samples) m.centre_m += s.p;
  m.centre_m /= static_cast<double>(samples.size());
  m.offset_m = CoarseTranslation(samples, reference, o);

  std::vector<cv::Point2d> dense_points;
  for (const LineSample& s : dense) dense_points.push_back(s.p);
  const PointGrid grid(dense_points, std::max(o.inlier_m, 2.0));
  const double cos_tol = std::cos(o.direction_deg * CV_PI / 180.0);
  const int dof = o.estimate_rotation ? 3 : 2;
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  double weighted_ss = 0.0, ss = 0.0;
  int n = 0;
  for (int iteration = 0; iteration < o.icp_iterations; ++iteration) {
    const double c = std::cos(m.rotation_rad), s = std::sin(m.rotation_rad);
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    weighted_ss = ss = 0.0;
    n = 0;
    for (const LineSample& sample : samples) {
      const cv::Point2d q = m.Apply(sample.p);
      const cv::Point2d dir(c * sample.dir.x - s * sample.dir.y,
                            s * sample.dir.x + c * sample.dir.y);
      double best = 1e300;
      int best_i = -1;
      for (int i : grid.Near(q, o.inlier_m)) {
        if (std::abs(dense[i].dir.dot(dir)) < cos_tol) continue;
        const double d = cv::norm(dense[i].p - q);
        if (d < best) best = d, best_i = i;
      }
      if (best_i < 0) continue;
      const cv::Point2d normal(-dense[best_i].dir.y, dense[best_i].dir.x);
      const double r = normal.dot(q - dense[best_i].p);
      const cv::Point2d v = q - m.centre_m - m.offset_m;  // R (p - c)
      Eigen::Vector3d j(normal.x, normal.y, normal.dot(cv::Point2d(-v.y, v.x)));
      const double w = std::abs(r) <= o.huber_m ? 1.0 : o.huber_m / std::abs(r);
      if (!o.estimate_rotation) j(2) = 0.0;
      h += w * j * j.transpose();
      g += w * r * j;
      weighted_ss += w * r * r;
      ss += r * r;
      ++n;
    }
    if (n < o.min_samples) {
      m = Misregistration();
      m.note = StrCat("only ", n, " centreline samples matched (want ", o.min_samples, ")");
      return m;
    }
    if (!o.estimate_rotation) h(2, 2) = 1.0;
    info = h;
    const Eigen::Vector3d delta = -h.ldlt().solve(g);
    m.offset_m += cv::Point2d(delta(0), delta(1));
    m.rotation_rad += delta(2);
    if (std::abs(m.rotation_deg()) > o.max_rotation_deg) {
      // Too little road to pin a rotation down: the translation alone.
      const double rotation = m.rotation_deg();
      MisregistrationOptions translation = o;
      translation.estimate_rotation = false;
      m = EstimateMisregistrationFromCentrelines(fresh, reference, translation);
      m.note = StrCat("translation only: the rotation fit went to ",
                      std::lround(rotation * 10) / 10.0,
                      " deg, beyond ",
                      o.max_rotation_deg,
                      m.note.empty() ? "" : "; ",
                      m.note);
      return m;
    }
    if (std::hypot(delta(0), delta(1)) < 1e-4 && std::abs(delta(2)) < 1e-7) break;
  }
  // Every road one way: the translation along them is unobservable.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(info.topLeftCorner<2, 2>());
  if (eig.eigenvalues()(0) < eig.eigenvalues()(1) / 25.0) {
    m = Misregistration();
    m.note = "the centrelines run (nearly) one way: the shift along them is unobservable";
    return m;
  }
  const double sigma2 = n > dof ? weighted_ss / (n - dof) : 0.0;
  Eigen::Matrix3d cov = sigma2 * info.inverse();
  if (!o.estimate_rotation) cov(2, 2) = 0.0;
  m.pairs = n;
  m.sigma_m = std::sqrt(sigma2);
  m.rms_m = std::sqrt(ss / n);
  m.offset_cov_m2[0] = cov(0, 0);
  m.offset_cov_m2[1] = cov(0, 1);
  m.offset_cov_m2[2] = cov(1, 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> axes(cov.topLeftCorner<2, 2>());
  m.offset_sigma_m = std::sqrt(std::max(0.0, axes.eigenvalues()(1)));
  m.rotation_sigma_rad = std::sqrt(std::max(0.0, cov(2, 2)));
  m.method = "centrelines";
  return m;
}

}  // namespace survey::ingest
