#include "ship_blobs.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "survey/util/error.h"

#include "coding.h"
#include "validate.h"

namespace survey::store::internal {

void EncodeShipBranches(const IntersectionRecord& x, std::vector<uint8_t>* out) {
  out->clear();
  const size_t n = x.branch_azimuths_deg.size();
  SURVEY_CHECK(n <= 255) << "intersection " << x.id << ": " << n << " branches, at most 255";
  std::vector<std::pair<uint16_t, uint16_t>> branches(n);
  for (size_t k = 0; k < n; ++k) {
    // 359.996 rounds to 36000, which is 0 again.
    const long centi = std::lround(x.branch_azimuths_deg[k] * 100.0) % 36000;
    const double width_cm = std::round(x.branch_widths_m[k] * 100.0);
    SURVEY_CHECK(width_cm >= 0.0 && width_cm <= 65535.0)
        << "intersection " << x.id << ": branch width " << x.branch_widths_m[k]
        << " m outside [0, 655.35]";
    branches[k] = {static_cast<uint16_t>(centi < 0 ? centi + 36000 : centi),
                   static_cast<uint16_t>(width_cm)};
  }
  std::stable_sort(branches.begin(), branches.end(), [](const auto& a, const auto& b) {
    return a.first < b.first;
  });
  ByteWriter w(out);
  w.U8(kShipBranchesFormat);
  w.U8(static_cast<uint8_t>(n));
  for (const auto& [azimuth, width] : branches) {
    w.U16(azimuth);
    w.U16(width);
  }
}

bool DecodeShipBranches(const uint8_t* data, size_t size, IntersectionRecord* x) {
  ByteReader r(data, size);
  if (r.U8() != kShipBranchesFormat) return false;
  const size_t n = r.U8();
  if (!r.ok() || r.remaining() != 4 * n) return false;
  x->branch_azimuths_deg.resize(n);
  x->branch_widths_m.resize(n);
  x->angle_gaps_deg.resize(n);
  int previous = -1;
  std::array<int, 255> centi{};  // n is a byte: no allocation per record
  for (size_t k = 0; k < n; ++k) {
    centi[k] = r.U16();
    const int width = r.U16();
    if (centi[k] >= 36000 || centi[k] < previous) return false;
    previous = centi[k];
    x->branch_azimuths_deg[k] = 0.01 * centi[k];
    x->branch_widths_m[k] = 0.01 * width;
  }
  // As the descriptors define them (features/network.h): gap i is azimuth
  // i+1 - azimuth i, cyclic, in (0, 360]; in whole 0.01 deg so they sum to
  // 360 exactly.
  for (size_t k = 0; k < n; ++k) {
    int gap = centi[(k + 1) % n] - centi[k];
    if (gap <= 0) gap += 36000;
    x->angle_gaps_deg[k] = 0.01 * gap;
  }
  return r.ok();
}

void EncodeShipSpline(const SplineRecord& spline, std::vector<uint8_t>* out) {
  out->clear();
  if (spline.control_en_m.empty()) return;
  SURVEY_CHECK(spline.knots_m.size() <= 65535 && spline.control_en_m.size() <= 65535)
      << "spline of " << spline.knots_m.size() << " knots: a ship file takes at most 65535";
  ByteWriter w(out);
  w.U8(kShipSplineFormat);
  w.U8(static_cast<uint8_t>(spline.degree));
  w.U16(static_cast<uint16_t>(spline.knots_m.size()));
  w.U16(static_cast<uint16_t>(spline.control_en_m.size()));
  w.F64(spline.origin.lon_deg);
  w.F64(spline.origin.lat_deg);
  w.F32(static_cast<float>(spline.origin_height_m));
  for (double k : spline.knots_m) w.F32(static_cast<float>(k));
  for (const auto& c : spline.control_en_m) {
    w.F32(static_cast<float>(c[0]));
    w.F32(static_cast<float>(c[1]));
  }
}

bool DecodeShipSpline(const uint8_t* data, size_t size, SplineRecord* spline) {
  ByteReader r(data, size);
  if (r.U8() != kShipSplineFormat) return false;
  spline->degree = r.U8();
  const uint32_t n_knots = r.U16();
  const uint32_t n_control = r.U16();
  spline->origin.lon_deg = r.F64();
  spline->origin.lat_deg = r.F64();
  spline->origin_height_m = r.F32();
  if (!r.ok() || spline->degree < 1 || n_knots != n_control + spline->degree + 1 ||
      r.remaining() != 4 * (static_cast<uint64_t>(n_knots) + 2 * n_control)) {
    return false;
  }
  spline->knots_m.resize(n_knots);
  for (double& k : spline->knots_m) k = r.F32();
  spline->control_en_m.resize(n_control);
  for (auto& c : spline->control_en_m) {
    c[0] = r.F32();
    c[1] = r.F32();
  }
  return r.ok() && IsValidSpline(*spline);
}

}  // namespace survey::store::internal
