#include "validate.h"

#include <Eigen/LU>

#include <cctype>
#include <cmath>

#include "survey/store/query.h"
#include "survey/store/store.h"
#include "survey/util/date.h"
#include "survey/util/error.h"

namespace survey::store {
namespace {

bool ValidLonLat(const LonLat& p) {
  return std::isfinite(p.lon_deg) && std::isfinite(p.lat_deg) && std::abs(p.lon_deg) <= 180.0 &&
         std::abs(p.lat_deg) <= 90.0;
}

bool AllFinite(const std::vector<double>& values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

void LonLatBox::Check() const {
  const bool ok = ValidLonLat({lon_min_deg, lat_min_deg}) &&
                  ValidLonLat({lon_max_deg, lat_max_deg}) && lon_min_deg <= lon_max_deg &&
                  lat_min_deg <= lat_max_deg;
  if (!ok) {
    throw OptionError(StrCat("query box (",
                             lon_min_deg,
                             ", ",
                             lat_min_deg,
                             ", ",
                             lon_max_deg,
                             ", ",
                             lat_max_deg,
                             "): want lon_min <= lon_max in [-180, 180] and ",
                             "lat_min <= lat_max in [-90, 90]"));
  }
}

void UncertaintyEllipse::Check() const {
  const Eigen::Matrix2d& c = covariance_en_m2;
  if (!ValidLonLat(centre)) {
    throw OptionError(StrCat("ellipse centre (",
                             centre.lon_deg,
                             ", ",
                             centre.lat_deg,
                             ") is not a longitude/latitude in degrees"));
  }
  if (!c.allFinite() || c(0, 1) != c(1, 0) || c(0, 0) <= 0.0 || c.determinant() <= 0.0) {
    throw OptionError(StrCat("ellipse covariance [[",
                             c(0, 0),
                             ", ",
                             c(0, 1),
                             "], [",
                             c(1, 0),
                             ", ",
                             c(1, 1),
                             "]] m^2 must be symmetric positive definite"));
  }
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw OptionError(StrCat("ellipse sigma ", sigma, " must be > 0"));
  }
  const double semi_major_m =
      sigma * std::sqrt(0.5 * (c.trace() + std::hypot(c(0, 0) - c(1, 1), 2.0 * c(0, 1))));
  if (semi_major_m > kMaxSemiAxisM) {
    throw OptionError(
        StrCat("ellipse semi-major axis ", semi_major_m, " m exceeds ", kMaxSemiAxisM, " m"));
  }
}

void StoreOptions::Check() const {
  if (max_size_bytes < 0) {
    throw OptionError(StrCat("max_size_bytes ", max_size_bytes, " must be >= 0 (0: no cap)"));
  }
}

namespace internal {

void CheckSurvey(const SurveyRecord& survey) {
  SURVEY_CHECK(!survey.name.empty()) << "survey name is empty";
  SURVEY_CHECK(IsCalendarDate(survey.acquisition_date))
      << "survey '" << survey.name << "': acquisition date '" << survey.acquisition_date
      << "' is not YYYY-MM-DD";
  SURVEY_CHECK(survey.gsd_m > 0.0 && std::isfinite(survey.gsd_m))
      << "survey '" << survey.name << "': gsd_m " << survey.gsd_m << " must be > 0";
}

void CheckIntersection(const IntersectionRecord& x, size_t index) {
  SURVEY_CHECK(ValidLonLat(x.position) && std::isfinite(x.height_m))
      << "intersection " << index << ": position " << x.position.lon_deg << ", "
      << x.position.lat_deg << ", height " << x.height_m;
  SURVEY_CHECK(x.angle_gaps_deg.size() == x.branch_azimuths_deg.size() &&
               x.branch_widths_m.size() == x.branch_azimuths_deg.size())
      << "intersection " << index << ": " << x.branch_azimuths_deg.size() << " azimuths, "
      << x.angle_gaps_deg.size() << " gaps, " << x.branch_widths_m.size() << " widths";
  SURVEY_CHECK(AllFinite(x.branch_azimuths_deg) && AllFinite(x.angle_gaps_deg) &&
               AllFinite(x.branch_widths_m))
      << "intersection " << index << ": non-finite branch values";
  for (double a : x.branch_azimuths_deg) {
    SURVEY_CHECK(a >= 0.0 && a < 360.0)
        << "intersection " << index << ": azimuth " << a << " deg outside [0, 360)";
  }
  SURVEY_CHECK(x.persistence >= 1 && x.lineage_id >= 0)
      << "intersection " << index << ": persistence " << x.persistence << ", lineage "
      << x.lineage_id;
}

bool IsValidSpline(const SplineRecord& s) {
  if (!(s.degree >= 1 && s.degree <= 255 && !s.control_en_m.empty() &&
        s.knots_m.size() == s.control_en_m.size() + s.degree + 1 && ValidLonLat(s.origin) &&
        std::isfinite(s.origin_height_m) && AllFinite(s.knots_m))) {
    return false;
  }
  for (size_t k = 1; k < s.knots_m.size(); ++k) {
    if (!(s.knots_m[k] >= s.knots_m[k - 1])) return false;
  }
  for (const auto& c : s.control_en_m) {
    if (!std::isfinite(c[0]) || !std::isfinite(c[1])) return false;
  }
  return true;
}

void CheckRoad(const RoadRecord& r, size_t index, size_t n_tile_intersections) {
  SURVEY_CHECK(r.polyline.size() >= 2)
      << "road " << index << ": " << r.polyline.size() << " polyline points, want >= 2";
  for (const LonLat& p : r.polyline) {
    SURVEY_CHECK(ValidLonLat(p)) << "road " << index << ": point " << p.lon_deg << ", "
                                 << p.lat_deg;
  }
  SURVEY_CHECK(r.width_m >= 0.0 && std::isfinite(r.width_m) && r.length_m >= 0.0 &&
               std::isfinite(r.length_m))
      << "road " << index << ": width " << r.width_m << " m, length " << r.length_m << " m";
  SURVEY_CHECK(r.persistence >= 1 && r.lineage_id >= 0)
      << "road " << index << ": persistence " << r.persistence << ", lineage " << r.lineage_id;
  const SplineRecord& s = r.spline;
  SURVEY_CHECK(s.control_en_m.empty() || IsValidSpline(s))
      << "road " << index << ": spline of degree " << s.degree << " with " << s.knots_m.size()
      << " knots and " << s.control_en_m.size()
      << " control points (or a non-finite value, or decreasing knots)";
  for (const IntersectionRef& end : r.ends) {
    SURVEY_CHECK(end.tile_index < 0 || end.stored_id == kInvalidIntersectionId)
        << "road " << index << ": an end refers to both a tile index and a stored id";
    SURVEY_CHECK(end.tile_index < static_cast<int>(n_tile_intersections))
        << "road " << index << ": end tile index " << end.tile_index << " but the tile has "
        << n_tile_intersections << " intersections";
    SURVEY_CHECK(end.stored_id >= 0) << "road " << index << ": end id " << end.stored_id;
  }
}

}  // namespace internal
}  // namespace survey::store
