// The spline blobs: the store's (roads.spline, format 1, f64) and the ship
// file's (format 2, f32), decoded from the same input (each checks its own
// format byte). A blob that decodes must encode back to the same bytes (the
// layouts are exact-size, so there is one encoding per record), except a
// spline without control points, which is written as NULL.
#include <cstring>
#include <vector>

#include "fuzz_support.h"
#include "ship_blobs.h"
#include "spline_blob.h"

using survey::store::SplineRecord;
namespace internal = survey::store::internal;

namespace {

void CheckSameBytes(const char* what,
                    const uint8_t* data,
                    size_t size,
                    const std::vector<uint8_t>& written) {
  if (written.size() != size || std::memcmp(written.data(), data, size) != 0) {
    survey::fuzz::Finding(std::string(what) + ": decoded blob does not encode back to itself");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  SplineRecord spline;
  std::vector<uint8_t> written;
  if (internal::ReadSplineBlob(data, size, &spline)) {
    if (spline.knots_m.size() != spline.control_en_m.size() + spline.degree + 1) {
      survey::fuzz::Finding("store spline: knot count is not C + degree + 1");
    }
    internal::WriteSplineBlob(spline, &written);
    if (!spline.control_en_m.empty()) CheckSameBytes("store spline", data, size, written);
  }
  SplineRecord ship;
  if (internal::DecodeShipSpline(data, size, &ship)) {
    if (ship.degree < 1 || ship.knots_m.size() != ship.control_en_m.size() + ship.degree + 1) {
      survey::fuzz::Finding("ship spline: degree or knot count out of the layout");
    }
    survey::fuzz::ExpectOnlyInputErrors([&] { internal::EncodeShipSpline(ship, &written); });
    if (!ship.control_en_m.empty()) CheckSameBytes("ship spline", data, size, written);
  }
  return 0;
}
