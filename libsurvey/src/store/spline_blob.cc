#include "spline_blob.h"

#include "coding.h"
#include "validate.h"

namespace survey::store::internal {

void WriteSplineBlob(const SplineRecord& spline, std::vector<uint8_t>* out) {
  out->clear();
  if (spline.control_en_m.empty()) return;
  ByteWriter w(out);
  w.U8(kSplineFormat);
  w.U8(static_cast<uint8_t>(spline.degree));
  w.U32(static_cast<uint32_t>(spline.knots_m.size()));
  w.U32(static_cast<uint32_t>(spline.control_en_m.size()));
  w.F64(spline.origin.lon_deg);
  w.F64(spline.origin.lat_deg);
  w.F64(spline.origin_height_m);
  for (double k : spline.knots_m) w.F64(k);
  for (const auto& c : spline.control_en_m) {
    w.F64(c[0]);
    w.F64(c[1]);
  }
}

bool ReadSplineBlob(const uint8_t* data, size_t size, SplineRecord* spline) {
  ByteReader r(data, size);
  if (r.U8() != kSplineFormat) return false;
  spline->degree = r.U8();
  const uint32_t n_knots = r.U32();
  const uint32_t n_control = r.U32();
  spline->origin.lon_deg = r.F64();
  spline->origin.lat_deg = r.F64();
  spline->origin_height_m = r.F64();
  if (!r.ok() || n_knots != static_cast<uint64_t>(n_control) + spline->degree + 1 ||
      r.remaining() != 8 * (static_cast<uint64_t>(n_knots) + 2 * n_control)) {
    return false;
  }
  spline->knots_m.resize(n_knots);
  for (double& k : spline->knots_m) k = r.F64();
  spline->control_en_m.resize(n_control);
  for (auto& c : spline->control_en_m) {
    c[0] = r.F64();
    c[1] = r.F64();
  }
  return r.ok() && IsValidSpline(*spline);
}

}  // namespace survey::store::internal
