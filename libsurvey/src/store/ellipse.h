// Internal to store: the uncertainty ellipse as a query region (query.h
// defines it): a conservative lon/lat bounding box for the R-tree and the
// exact membership test.
#pragma once

#include <Eigen/Core>
#include <GeographicLib/LocalCartesian.hpp>

#include "survey/store/query.h"

#include "sql_functions.h"

namespace survey::store::internal {

class EllipseRegion : public BoxFilter {
 public:
  // Throws OptionError via UncertaintyEllipse::Check.
  explicit EllipseRegion(const UncertaintyEllipse& ellipse);

  // Contains every point of the region, clamped to [-180, 180] x [-90, 90]
  // (all longitudes when the region reaches the antimeridian or a pole).
  const LonLatBox& bounding_box() const { return box_; }
  bool Contains(const LonLat& p) const;
  // Conservative: false only if no point of the lon/lat box is in the region
  // (the Mahalanobis distance of the box centre, less the box's reach).
  bool MayTouch(double lon_min, double lon_max, double lat_min, double lat_max) const override;

 private:
  GeographicLib::LocalCartesian enu_;
  Eigen::Matrix2d information_;  // covariance inverse
  double sigma2_ = 0.0;
  double sigma_ = 0.0;
  double inv_sqrt_lambda_min_ = 0.0;  // 1 / sqrt(smallest eigenvalue of C)
  LonLatBox box_;
};

}  // namespace survey::store::internal
