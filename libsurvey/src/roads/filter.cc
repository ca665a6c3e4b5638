#include "survey/roads/filter.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "survey/classify/classes.h"
#include "survey/roads/morphology.h"
#include "survey/roads/runs.h"

namespace survey::roads {
namespace {

cv::Mat Disc(double radius_px) {
  const int r = std::max(1, static_cast<int>(std::lround(radius_px)));
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
}

// Eigenvalues l1 >= l2 > 0 of the covariance [[cxx, cxy], [cxy, cyy]] (l2
// floored so a one-pixel-wide set keeps a finite aspect ratio).
void Eigenvalues(double cxx, double cyy, double cxy, double* l1, double* l2) {
  const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  *l1 = 0.5 * tr + disc;
  *l2 = std::max(1e-12, 0.5 * tr - disc);
}

// Whether at least `fraction` of the ring that `ring_kernel` grows around
// component `i` of `components` (bounding box `box`) is water.
bool IsGlare(const cv::Mat& components,
             int i,
             cv::Rect box,
             const cv::Mat& water,
             const cv::Mat& ring_kernel,
             double fraction) {
  const int pad = ring_kernel.cols;
  box = cv::Rect(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad) &
        cv::Rect(0, 0, components.cols, components.rows);
  const cv::Mat comp = components(box) == i;
  cv::Mat grown;
  MorphologyBinary(comp, cv::MORPH_DILATE, ring_kernel, &grown);
  const cv::Mat ring = grown & ~comp;
  const int ring_px = cv::countNonZero(ring);
  return ring_px > 0 && cv::countNonZero(ring & water(box)) >= fraction * ring_px;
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
  in_range(glare_max_area_m2, 1e6, "glare_max_area_m2");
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
  strips.Check();
}

cv::Mat CutWideBlobs(double gsd_m, const FilterOptions& o, cv::Mat* road_mask) {
  cv::Mat& road = *road_mask;
  // Blobs are found on a mask closed over car-sized holes (parked cars break
  // a lot's asphalt into aisles), but cut from the real mask.
  // Blobs are tens of metres across, so the test runs on the mask reduced to
  // pixels of about kBlobPixelM: the opening's disc costs ~30 ms per
  // 1024x768 frame at 0.5 m at full resolution, ~1 ms reduced; the margin
  // below covers the coarser edge.
  constexpr double kBlobPixelM = 1.0;
  const int f = std::max(1, static_cast<int>(std::lround(kBlobPixelM / gsd_m)));
  const double coarse_m = f * gsd_m;
  cv::Mat small;
  if (f > 1) {
    // Padded to whole blocks, so each reduced pixel is exactly one f x f block.
    cv::Mat padded;
    cv::copyMakeBorder(road,
                       padded,
                       0,
                       (f - road.rows % f) % f,
                       0,
                       (f - road.cols % f) % f,
                       cv::BORDER_CONSTANT,
                       cv::Scalar(0));
    cv::resize(padded, small, cv::Size(padded.cols / f, padded.rows / f), 0, 0, cv::INTER_AREA);
    cv::threshold(small, small, 127, 255, cv::THRESH_BINARY);
  } else {
    small = road.clone();
  }
  // Strips are found on the mask as classified: the closing fills the
  // landscaped strip between an arterial and the lot beside it.
  const cv::Mat unclosed = small.clone();
  MorphologyBinary(small, cv::MORPH_CLOSE, Disc(o.blob_close_m / coarse_m), &small);
  MorphologyBinary(small, cv::MORPH_OPEN, Disc(0.5 * o.max_road_width_m / coarse_m), &small);
  // A wide region that is itself elongated is a wide road (an arterial with
  // its median), not a lot: keep it.
  RunComponents runs;
  {
    // The central moments of cv::moments over each blob's box, from its runs.
    LabelRuns(small, true, 8, &runs);
    const std::vector<RunMoments> moments = ComponentMoments(runs);
    std::vector<uint8_t> keep_blob(runs.count + 1, 0);
    for (int i = 1; i <= runs.count; ++i) {
      double mu20, mu11, mu02;
      moments[i].Central(&mu20, &mu11, &mu02);
      const double m00 = static_cast<double>(moments[i].m00);
      double l1, l2;
      Eigenvalues(mu20 / m00, mu02 / m00, mu11 / m00, &l1, &l2);
      keep_blob[i] = std::sqrt(l1 / l2) >= o.min_aspect_ratio;
    }
    PaintRuns(runs, keep_blob, 0, &small);
  }
  const cv::Mat strips = FindRoadStrips(unclosed, small, coarse_m, o.strips);
  // The opening stops just short of the far kerb of a road running along a
  // lot; the sliver it leaves would pull that road's centreline off. Cut a
  // little wider, so the road ends cleanly either side of the lot and the
  // joining step bridges it along its own centreline.
  if (o.blob_margin_m > 0.0) {
    MorphologyBinary(small, cv::MORPH_DILATE, Disc(o.blob_margin_m / coarse_m), &small);
  }
  small.setTo(0, strips);
  // Back at full resolution each pixel takes its block's verdict (the
  // nearest neighbour of the f-fold enlargement), on road pixels only, and
  // those leave the road mask: one pass.
  cv::Mat blob_mask(road.size(), CV_8UC1);
  std::vector<int> block_x(road.cols);
  for (int x = 0; x < road.cols; ++x) block_x[x] = x / f;
  for (int y = 0; y < road.rows; ++y) {
    const uint8_t* s = small.ptr<uint8_t>(y / f);
    uint8_t* r = road.ptr<uint8_t>(y);
    uint8_t* b = blob_mask.ptr<uint8_t>(y);
    for (int x = 0; x < road.cols; ++x) {
      const uint8_t v = s[block_x[x]] & r[x];
      b[x] = v;
      r[x] = static_cast<uint8_t>(r[x] & ~v);
    }
  }
  return blob_mask;
}

void FillSmallHoles(double gsd_m,
                    double max_hole_m2,
                    const cv::Mat& blob_mask,
                    cv::Mat* road_mask) {
  // Holes up to max_hole_m2 (crossings' zebra stripes, cars, the islands of
  // cul-de-sac bulbs) are road: thinning would ring each one. A hole is a
  // 4-connected component of non-road that does not touch the frame.
  if (!(max_hole_m2 > 0.0)) return;
  cv::Mat& road = *road_mask;
  RunComponents runs;
  LabelRuns(road, false, 4, &runs);
  const double max_px = max_hole_m2 / (gsd_m * gsd_m);
  std::vector<int64_t> area(runs.count + 1, 0);
  std::vector<uint8_t> fill(runs.count + 1, 1);
  fill[0] = 0;
  for (size_t k = 0; k < runs.runs.size(); ++k) {
    const PixelRun& r = runs.runs[k];
    const int i = runs.label[k];
    area[i] += r.x_end - r.x_begin;
    if (r.y == 0 || r.y + 1 == road.rows || r.x_begin == 0 || r.x_end == road.cols) fill[i] = 0;
  }
  for (int i = 1; i <= runs.count; ++i) fill[i] = fill[i] && area[i] <= max_px;
  PaintRuns(runs, fill, 255, &road);
  // What was cut stays cut (a divided road's median, blob_split.h).
  if (!blob_mask.empty()) road.setTo(0, blob_mask);
}

void DropUnkeptRoadLabels(const cv::Mat& road_mask, cv::Mat* labels) {
  // Sixteen pixels at a time (GCC/Clang vector extensions).
  typedef uint8_t V16u8 __attribute__((vector_size(16)));
  const V16u8 road_code = V16u8{} + static_cast<uint8_t>(classify::kRoad);
  const V16u8 background = V16u8{} + static_cast<uint8_t>(classify::kBackground);
  for (int y = 0; y < road_mask.rows; ++y) {
    const uint8_t* out = road_mask.ptr<uint8_t>(y);
    uint8_t* l = labels->ptr<uint8_t>(y);
    int x = 0;
    for (; x + 16 <= road_mask.cols; x += 16) {
      V16u8 lv, ov;
      std::memcpy(&lv, l + x, sizeof(lv));
      std::memcpy(&ov, out + x, sizeof(ov));
      const V16u8 dropped =
          reinterpret_cast<V16u8>(lv == road_code) & reinterpret_cast<V16u8>(ov == V16u8{});
      lv = (lv & ~dropped) | (background & dropped);
      std::memcpy(l + x, &lv, sizeof(lv));
    }
    for (; x < road_mask.cols; ++x) {
      const bool dropped = l[x] == classify::kRoad && !out[x];
      l[x] = dropped ? static_cast<uint8_t>(classify::kBackground) : l[x];
    }
  }
}

FilterResult FilterRoads(const cv::Mat& labels, double gsd_m, const FilterOptions& o) {
  o.Check();
  SURVEY_CHECK(labels.type() == CV_8UC1);
  if (!(gsd_m > 0.0)) throw OptionError(StrCat("GSD must be positive, got ", gsd_m));
  FilterResult result;
  result.labels = labels.clone();
  cv::Mat road = labels == classify::kRoad;

  // Clean-up closing, then cut blobs wider than a road.
  if (o.close_m > 0.0) MorphologyBinary(road, cv::MORPH_CLOSE, Disc(o.close_m / gsd_m), &road);
  result.blob_mask = CutWideBlobs(gsd_m, o, &road);
  FillSmallHoles(gsd_m, o.max_hole_m2, result.blob_mask, &road);

  // 8-connected road components, their bounding boxes and second moments
  // from their runs in closed form.
  RunComponents runs;
  LabelRuns(road, true, 8, &runs);
  const int n = runs.count + 1;
  // Glare candidates: components that come within the ring of some water
  // (a square dilation, a superset of the disc's ring, finds them).
  const cv::Mat water = labels == classify::kWater;
  const cv::Mat ring_kernel = Disc(o.glare_ring_m / gsd_m);
  RunComponents water_runs;
  LabelRuns(water, true, 4, &water_runs);
  const std::vector<uint8_t> near = ComponentsNear(runs, water_runs, ring_kernel.cols / 2);
  // The label image written once: each row's runs and the gaps between.
  result.components_image.create(road.size(), CV_32SC1);
  for (int y = 0; y < road.rows; ++y) {
    int* c = result.components_image.ptr<int>(y);
    int x = 0;
    for (int k = runs.row_begin[y]; k < runs.row_begin[y + 1]; ++k) {
      const PixelRun& r = runs.runs[k];
      std::fill(c + x, c + r.x_begin, 0);
      std::fill(c + r.x_begin, c + r.x_end, runs.label[k]);
      x = r.x_end;
    }
    std::fill(c + x, c + road.cols, 0);
  }
  const std::vector<RunMoments> moments = ComponentMoments(runs);
  std::vector<uint8_t> keep(n, 0);
  const double px_area = gsd_m * gsd_m;
  for (int i = 1; i < n; ++i) {
    RoadComponent rc;
    rc.label = i;
    const RunMoments& mo = moments[i];
    const double m = static_cast<double>(mo.m00);
    rc.area_m2 = m * px_area;
    const double mx = static_cast<double>(mo.SumX()) / m, my = static_cast<double>(mo.SumY()) / m;
    rc.centroid_px = {mx, my};
    // Covariance of a pixel set: add 1/12 per axis for the pixel extent.
    const double cxx = static_cast<double>(mo.SumXX()) / m - mx * mx + 1.0 / 12.0;
    const double cyy = static_cast<double>(mo.SumYY()) / m - my * my + 1.0 / 12.0;
    const double cxy = static_cast<double>(mo.SumXY()) / m - mx * my;
    double l1, l2;
    Eigenvalues(cxx, cyy, cxy, &l1, &l2);
    rc.semi_major_px = 2.0 * std::sqrt(l1);
    rc.semi_minor_px = 2.0 * std::sqrt(l2);
    rc.angle_rad = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
    rc.aspect_ratio = rc.semi_major_px / rc.semi_minor_px;
    rc.road_ratio = m / (M_PI * rc.semi_major_px * rc.semi_minor_px);
    const cv::Rect& box = mo.box;
    if (near[i] && rc.area_m2 <= o.glare_max_area_m2 &&
        IsGlare(result.components_image, i, box, water, ring_kernel, o.glare_water_fraction)) {
      rc.verdict = ComponentVerdict::kGlare;
      result.labels(box).setTo(classify::kWater, result.components_image(box) == i);
    } else if (rc.area_m2 < o.min_area_m2) {
      rc.verdict = ComponentVerdict::kTooSmall;
    } else if (rc.aspect_ratio >= o.min_aspect_ratio || rc.road_ratio <= o.max_road_ratio) {
      rc.verdict = ComponentVerdict::kRoad;
      keep[i] = 1;
    } else {
      rc.verdict = ComponentVerdict::kCompact;
    }
    result.components.push_back(rc);
  }
  // The kept mask; road-class pixels not kept become background.
  result.road_mask = cv::Mat::zeros(road.size(), CV_8UC1);
  PaintRuns(runs, keep, 255, &result.road_mask);
  DropUnkeptRoadLabels(result.road_mask, &result.labels);
  return result;
}

}  // namespace survey::roads
