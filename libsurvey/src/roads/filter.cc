#include "survey/roads/filter.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "survey/classify/classes.h"

namespace survey::roads {
namespace {

cv::Mat Disc(double radius_px) {
  const int r = std::max(1, static_cast<int>(std::lround(radius_px)));
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
}

}  // namespace

void FilterOptions::Check() const {
  auto in_range = [](double v, double hi, const char* name) {
    if (!(v > 0.0 && v <= hi)) {
      throw OptionError(StrCat(name, " must be in (0, ", hi, "], got ", v));
    }
  };
  in_range(min_area_m2, 1e6, "min_area_m2");
  in_range(min_aspect_ratio, 100.0, "min_aspect_ratio");
  in_range(max_road_width_m, 200.0, "max_road_width_m");
  in_range(glare_ring_m, 100.0, "glare_ring_m");
  if (!(blob_margin_m >= 0.0 && blob_margin_m <= 20.0)) {
    throw OptionError(StrCat("blob_margin_m must be in [0, 20], got ", blob_margin_m));
  }
  if (!(max_hole_m2 >= 0.0 && max_hole_m2 <= 1e4)) {
    throw OptionError(StrCat("max_hole_m2 must be in [0, 10000], got ", max_hole_m2));
  }
  if (!(max_road_ratio > 0.0 && max_road_ratio <= 1.0)) {
    throw OptionError(StrCat("max_road_ratio must be in (0, 1], got ", max_road_ratio));
  }
  if (!(close_m >= 0.0 && close_m <= 20.0)) throw OptionError("close_m must be in [0, 20]");
  if (!(blob_close_m >= 0.0 && blob_close_m <= 20.0)) {
    throw OptionError("blob_close_m must be in [0, 20]");
  }
  if (!(glare_water_fraction > 0.0 && glare_water_fraction <= 1.0)) {
    throw OptionError("glare_water_fraction must be in (0, 1]");
  }
}

FilterResult FilterRoads(const cv::Mat& labels, double gsd_m, const FilterOptions& o) {
  o.Check();
  SURVEY_CHECK(labels.type() == CV_8UC1);
  if (!(gsd_m > 0.0)) throw OptionError(StrCat("GSD must be positive, got ", gsd_m));
  FilterResult result;
  result.labels = labels.clone();
  cv::Mat road = labels == classify::kRoad;
  const cv::Mat water = labels == classify::kWater;

  // Glare: road components surrounded by water.
  {
    cv::Mat cc, stats, centroids;
    const int n = cv::connectedComponentsWithStats(road, cc, stats, centroids, 8, CV_32S);
    const cv::Mat ring_kernel = Disc(o.glare_ring_m / gsd_m);
    for (int i = 1; i < n; ++i) {
      const int pad = ring_kernel.cols;
      cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT) - pad,
                   stats.at<int>(i, cv::CC_STAT_TOP) - pad,
                   stats.at<int>(i, cv::CC_STAT_WIDTH) + 2 * pad,
                   stats.at<int>(i, cv::CC_STAT_HEIGHT) + 2 * pad);
      box &= cv::Rect(0, 0, labels.cols, labels.rows);
      cv::Mat comp = cc(box) == i;
      cv::Mat grown;
      cv::dilate(comp, grown, ring_kernel);
      cv::Mat ring = grown & ~comp;
      const int ring_px = cv::countNonZero(ring);
      if (ring_px == 0) continue;
      const int water_px = cv::countNonZero(ring & water(box));
      if (water_px >= o.glare_water_fraction * ring_px) {
        result.labels(box).setTo(classify::kWater, comp);
        road(box).setTo(0, comp);
      }
    }
  }

  // Clean-up closing, then cut blobs wider than a road.
  if (o.close_m > 0.0) cv::morphologyEx(road, road, cv::MORPH_CLOSE, Disc(o.close_m / gsd_m));
  // Blobs are found on a mask closed over car-sized holes (parked cars break
  // a lot's asphalt into aisles), but cut from the real mask.
  cv::Mat solid;
  cv::morphologyEx(road, solid, cv::MORPH_CLOSE, Disc(o.blob_close_m / gsd_m));
  cv::morphologyEx(solid, result.blob_mask, cv::MORPH_OPEN, Disc(0.5 * o.max_road_width_m / gsd_m));
  // The opening stops just short of the far kerb of a road running along a
  // lot; the sliver it leaves would pull that road's centreline off. Cut a
  // little wider, so the road ends cleanly either side of the lot and the
  // joining step bridges it along its own centreline.
  if (o.blob_margin_m > 0.0) cv::dilate(result.blob_mask, result.blob_mask, Disc(o.blob_margin_m / gsd_m));
  result.blob_mask &= road;
  // A wide region that is itself elongated is a wide road (an arterial with
  // its median), not a lot: keep it.
  {
    cv::Mat cc, st, ct;
    const int nb = cv::connectedComponentsWithStats(result.blob_mask, cc, st, ct, 8, CV_32S);
    std::vector<cv::Moments> moments(nb);
    std::vector<uint8_t> keep_blob(nb, 0);
    for (int i = 1; i < nb; ++i) {
      const cv::Rect box(st.at<int>(i, cv::CC_STAT_LEFT),
                         st.at<int>(i, cv::CC_STAT_TOP),
                         st.at<int>(i, cv::CC_STAT_WIDTH),
                         st.at<int>(i, cv::CC_STAT_HEIGHT));
      const cv::Moments mo = cv::moments(cc(box) == i, true);
      const double cxx = mo.mu20 / mo.m00, cyy = mo.mu02 / mo.m00, cxy = mo.mu11 / mo.m00;
      const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
      const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
      const double l1 = 0.5 * tr + disc, l2 = std::max(1e-12, 0.5 * tr - disc);
      keep_blob[i] = std::sqrt(l1 / l2) >= o.min_aspect_ratio;
    }
    for (int y = 0; y < cc.rows; ++y) {
      const int* c = cc.ptr<int>(y);
      uint8_t* b = result.blob_mask.ptr<uint8_t>(y);
      for (int x = 0; x < cc.cols; ++x) {
        if (keep_blob[c[x]]) b[x] = 0;
      }
    }
  }
  road.setTo(0, result.blob_mask);

  cv::Mat stats, centroids;
  const int n =
      cv::connectedComponentsWithStats(road, result.components_image, stats, centroids, 8, CV_32S);
  // Second moments per component in one pass.
  std::vector<double> sx(n, 0), sy(n, 0), sxx(n, 0), syy(n, 0), sxy(n, 0);
  std::vector<int64_t> count(n, 0);
  for (int y = 0; y < road.rows; ++y) {
    const int* c = result.components_image.ptr<int>(y);
    for (int x = 0; x < road.cols; ++x) {
      const int i = c[x];
      if (i == 0) continue;
      ++count[i];
      sx[i] += x;
      sy[i] += y;
      sxx[i] += static_cast<double>(x) * x;
      syy[i] += static_cast<double>(y) * y;
      sxy[i] += static_cast<double>(x) * y;
    }
  }
  std::vector<uint8_t> keep(n, 0);
  const double px_area = gsd_m * gsd_m;
  for (int i = 1; i < n; ++i) {
    RoadComponent rc;
    rc.label = i;
    const double m = static_cast<double>(count[i]);
    rc.area_m2 = m * px_area;
    const double mx = sx[i] / m, my = sy[i] / m;
    rc.centroid_px = {mx, my};
    // Covariance of a pixel set: add 1/12 per axis for the pixel extent.
    const double cxx = sxx[i] / m - mx * mx + 1.0 / 12.0;
    const double cyy = syy[i] / m - my * my + 1.0 / 12.0;
    const double cxy = sxy[i] / m - mx * my;
    const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
    const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
    const double l1 = 0.5 * tr + disc, l2 = std::max(1e-12, 0.5 * tr - disc);
    rc.semi_major_px = 2.0 * std::sqrt(l1);
    rc.semi_minor_px = 2.0 * std::sqrt(l2);
    rc.angle_rad = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
    rc.aspect_ratio = rc.semi_major_px / rc.semi_minor_px;
    rc.road_ratio = m / (M_PI * rc.semi_major_px * rc.semi_minor_px);
    if (rc.area_m2 < o.min_area_m2) {
      rc.verdict = ComponentVerdict::kTooSmall;
    } else if (rc.aspect_ratio >= o.min_aspect_ratio || rc.road_ratio <= o.max_road_ratio) {
      rc.verdict = ComponentVerdict::kRoad;
      keep[i] = 1;
    } else {
      rc.verdict = ComponentVerdict::kCompact;
    }
    result.components.push_back(rc);
  }
  result.road_mask = cv::Mat::zeros(road.size(), CV_8UC1);
  for (int y = 0; y < road.rows; ++y) {
    const int* c = result.components_image.ptr<int>(y);
    uint8_t* out = result.road_mask.ptr<uint8_t>(y);
    for (int x = 0; x < road.cols; ++x) out[x] = keep[c[x]] ? 255 : 0;
  }
  // Holes smaller than max_hole_m2 (crossings' zebra stripes, cars, the
  // islands of cul-de-sac bulbs) are road: thinning would ring them.
  if (o.max_hole_m2 > 0.0) {
    std::vector<std::vector<cv::Point>> contours;
    std::vector<cv::Vec4i> hierarchy;
    cv::findContours(
        result.road_mask.clone(), contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
    // Contour areas run through boundary pixel centres: add half a pixel of
    // perimeter so a one-pixel hole counts about one pixel.
    const double max_px = o.max_hole_m2 / px_area;
    for (size_t i = 0; i < contours.size(); ++i) {
      if (hierarchy[i][3] < 0) continue;  // outer boundary, not a hole
      const double area = cv::contourArea(contours[i]) + 0.5 * cv::arcLength(contours[i], true);
      if (area <= max_px) {
        cv::drawContours(result.road_mask, contours, static_cast<int>(i), cv::Scalar(255), cv::FILLED);
      }
    }
  }
  // Road-class pixels that are not kept road become background.
  cv::Mat dropped = (labels == classify::kRoad) & ~result.road_mask;
  result.labels.setTo(classify::kBackground, dropped & (result.labels == classify::kRoad));
  return result;
}

}  // namespace survey::roads
