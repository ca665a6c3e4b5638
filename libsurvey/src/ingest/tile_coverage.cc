#include "survey/ingest/tile_coverage.h"

#include <algorithm>
#include <cmath>

#include "survey/classify/classes.h"

namespace survey::ingest {

store::TileCoverage CoverageOfTile(const cv::Rect& core,
                                   const cv::Point& window_tl,
                                   const cv::Mat& valid,
                                   const cv::Mat& labels,
                                   int label_scale,
                                   double gsd_m,
                                   const geo::Georegistration& geo) {
  store::TileCoverage cov;
  const int cell_px = std::max(1, static_cast<int>(std::lround(kCoverageCellM / gsd_m)));
  cov.cell_m = cell_px * gsd_m;
  cov.cols = std::max(1, (core.width + cell_px - 1) / cell_px);
  cov.rows = std::max(1, (core.height + cell_px - 1) / cell_px);
  const size_t n = static_cast<size_t>(cov.cols) * cov.rows;
  std::vector<int> usable(n, 0), road(n, 0), total(n, 0);
  const int scale = std::max(1, label_scale);
  for (int y = core.y; y < core.y + core.height; ++y) {
    const int ly = y - window_tl.y;
    if (ly < 0 || ly >= valid.rows) continue;
    const uint8_t* v = valid.ptr<uint8_t>(ly);
    const uint8_t* l =
        labels.empty() ? nullptr : labels.ptr<uint8_t>(std::min(ly / scale, labels.rows - 1));
    const size_t row = static_cast<size_t>((y - core.y) / cell_px) * cov.cols;
    for (int x = core.x; x < core.x + core.width; ++x) {
      const int lx = x - window_tl.x;
      if (lx < 0 || lx >= valid.cols) continue;
      const size_t k = row + (x - core.x) / cell_px;
      ++total[k];
      if (!v[lx]) continue;
      const uint8_t label = l ? l[std::min(lx / scale, labels.cols - 1)]
                              : static_cast<uint8_t>(classify::kBackground);
      if (label == classify::kNodata || label == classify::kUnclassified) continue;
      ++usable[k];
      road[k] += label == classify::kRoad;
    }
  }
  cov.usable_pct.resize(n);
  cov.road_pct.resize(n);
  for (size_t k = 0; k < n; ++k) {
    cov.usable_pct[k] =
        static_cast<uint8_t>(total[k] ? std::lround(100.0 * usable[k] / total[k]) : 0);
    cov.road_pct[k] =
        static_cast<uint8_t>(usable[k] ? std::lround(100.0 * road[k] / usable[k]) : 0);
  }
  // The affine lon/lat grid from three cell centres.
  auto centre = [&](double c, double r) {
    const geo::Geodetic g =
        geo.GeodeticFromPixel({core.x + (c + 0.5) * cell_px, core.y + (r + 0.5) * cell_px});
    return cv::Point2d(g.lon_deg, g.lat_deg);
  };
  const double far_c = std::max(1, cov.cols - 1), far_r = std::max(1, cov.rows - 1);
  const cv::Point2d o = centre(0, 0), pc = centre(far_c, 0), pr = centre(0, far_r);
  cov.origin = {o.x, o.y};
  cov.col_dlon_deg = (pc.x - o.x) / far_c;
  cov.col_dlat_deg = (pc.y - o.y) / far_c;
  cov.row_dlon_deg = (pr.x - o.x) / far_r;
  cov.row_dlat_deg = (pr.y - o.y) / far_r;
  return cov;
}

}  // namespace survey::ingest
