// Road class filtering (seed section 3.2): from the classifier's road pixels
// to road components, rejecting what is road-coloured but not road.
//
// Per 8-connected component i of the (cleaned) road mask, with its second
// moments giving the equivalent ellipse (semi-axes a_i >= b_i, a = 2 sqrt(l1),
// b = 2 sqrt(l2) for the covariance eigenvalues l1 >= l2):
//   area_i = pixels x GSD^2                     discard if < min_area_m2
//   AR_i   = a_i / b_i            (eq. 1)      elongated: AR_i >= min_aspect_ratio
//   RR_i   = pixels / (pi a_i b_i) (eq. 2)      curved or branching: RR_i <= max_road_ratio
// A component is road if area_i >= min_area_m2 and (AR_i >= min_aspect_ratio
// or RR_i <= max_road_ratio): parking lots and roofs are compact (low AR) and
// fill their ellipse (high RR). Before that:
//   - glare: road components whose surroundings (a ring of glare_ring_m) are
//     mostly water (>= glare_water_fraction) and that are at most
//     glare_max_area_m2 (glare is a highlight, not an island's road network)
//     become water, as the paper's
//     contextual rule (no islands or built-up areas in confined water);
//   - blobs: road regions wider than max_road_width_m (what survives a
//     morphological opening with a disc of that diameter, after a closing of
//     blob_close_m that fills parked cars) are parking lots or plazas fused
//     to a road; they are cut off, blob_margin_m wider so no sliver of a
//     road running along them is left, unless the wide region is itself
//     elongated (aspect ratio >= min_aspect_ratio: a wide arterial), and
//     except its straight road strips (blob_split.h: a wide arterial fused
//     along its side to a lot), found on the mask before that closing;
//   - clean-up: a closing of close_m fills lane markings and small holes;
//     before the component tests, holes in the road up to max_hole_m2
//     (zebra crossings, cars, cul-de-sac islands) are filled, since thinning
//     would turn each into a ring and two false junctions; what the blob
//     test cut is not filled back (a divided road's median stays cut).
// All thresholds are in metres or square metres, converted with the GSD.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "survey/roads/blob_split.h"
#include "survey/util/error.h"

namespace survey::roads {

struct FilterOptions {
  double min_area_m2 = 150.0;      // A_thresh
  double min_aspect_ratio = 3.0;   // t_AR, eq. (1)
  double max_road_ratio = 0.45;    // t_RR, eq. (2)
  double max_road_width_m = 24.0;  // wider regions are blobs, not roads
  double close_m = 1.0;            // closing radius
  double blob_close_m = 3.0;       // closing radius before the blob test (cars)
  double blob_margin_m = 3.0;      // blobs are cut this much wider
  double glare_ring_m = 4.0;
  double max_hole_m2 = 60.0;  // 0 = keep all holes
  double glare_water_fraction = 0.6;
  double glare_max_area_m2 = 2500.0;
  StripOptions strips;  // road strips kept out of a blob

  void Check() const;  // throws OptionError naming the option
};

enum class ComponentVerdict { kRoad, kTooSmall, kCompact, kGlare };

struct RoadComponent {
  int label = 0;  // in FilterResult::components_image
  double area_m2 = 0.0;
  double aspect_ratio = 0.0;  // eq. (1)
  double road_ratio = 0.0;    // eq. (2)
  cv::Point2d centroid_px;
  double semi_major_px = 0.0, semi_minor_px = 0.0, angle_rad = 0.0;
  ComponentVerdict verdict = ComponentVerdict::kRoad;
};

struct FilterResult {
  cv::Mat road_mask;         // CV_8UC1, 255 = kept road
  cv::Mat labels;            // input labels with glare moved to water and
                             // rejected road pixels moved to background
  cv::Mat components_image;  // CV_32SC1 component labels of the cleaned mask
  cv::Mat blob_mask;         // CV_8UC1, 255 = cut as too wide
  std::vector<RoadComponent> components;
};

// `labels`: CV_8UC1 classifier codes (classify/classes.h). `gsd_m` > 0.
FilterResult FilterRoads(const cv::Mat& labels, double gsd_m, const FilterOptions& options);

// The steps of FilterRoads after its clean-up closing, in order; masks are
// CV_8UC1 (255 = road) at `gsd_m` metres per pixel.
//
// The blob test: road regions wider than max_road_width_m (on a mask of about
// 1 m pixels, after a blob_close_m closing), unless elongated (aspect ratio
// >= min_aspect_ratio) or a road strip (blob_split.h), grown by
// blob_margin_m. They are removed from *road_mask and returned as a mask.
cv::Mat CutWideBlobs(double gsd_m, const FilterOptions& options, cv::Mat* road_mask);

// Holes of *road_mask up to max_hole_m2 (4-connected non-road not touching
// the frame) become road, except the pixels of `blob_mask` (may be empty).
// max_hole_m2 = 0: nothing changes.
void FillSmallHoles(double gsd_m, double max_hole_m2, const cv::Mat& blob_mask, cv::Mat* road_mask);

// Road-class pixels of *labels outside `road_mask` become background.
void DropUnkeptRoadLabels(const cv::Mat& road_mask, cv::Mat* labels);

}  // namespace survey::roads
