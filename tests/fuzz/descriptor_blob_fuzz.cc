// The junction descriptors as stored: the ship file's branches blob (format
// 1, quantised azimuths and widths) and the store's JSON number arrays
// (intersections.branch_azimuths_deg and friends), from the same input. A
// decoded branches blob must encode back to the same bytes and its gaps must
// sum to 360 degrees when its azimuths are distinct; a parsed array must
// format and parse back unchanged.
#include <cmath>
#include <cstring>
#include <string_view>
#include <vector>

#include "coding.h"
#include "fuzz_support.h"
#include "ship_blobs.h"

using survey::store::IntersectionRecord;
namespace internal = survey::store::internal;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  IntersectionRecord x;
  if (internal::DecodeShipBranches(data, size, &x)) {
    const size_t n = x.branch_azimuths_deg.size();
    if (x.branch_widths_m.size() != n || x.angle_gaps_deg.size() != n) {
      survey::fuzz::Finding("branches: descriptor vectors of different sizes");
    }
    double sum = 0.0;
    bool distinct = true;
    for (size_t k = 0; k < n; ++k) {
      const double g = x.angle_gaps_deg[k];
      if (!(g > 0.0 && g <= 360.0)) survey::fuzz::Finding("branches: gap outside (0, 360]");
      sum += g;
      distinct = distinct && (k == 0 || x.branch_azimuths_deg[k] != x.branch_azimuths_deg[k - 1]);
    }
    // Equal azimuths make a gap of 360, not 0, as features/network.cc
    // defines the gaps (gap <= 0 wraps): the sum is 360 for distinct ones.
    if (n > 0 && distinct && std::abs(sum - 360.0) > 1e-6) {
      survey::fuzz::Finding("branches: gaps of distinct azimuths do not sum to 360");
    }
    std::vector<uint8_t> written;
    survey::fuzz::ExpectOnlyInputErrors([&] { internal::EncodeShipBranches(x, &written); });
    if (written.size() != size || std::memcmp(written.data(), data, size) != 0) {
      survey::fuzz::Finding("branches: decoded blob does not encode back to itself");
    }
  }
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<double> values;
  if (internal::ParseJsonNumbers(text, &values)) {
    bool finite = true;
    for (double v : values) finite = finite && std::isfinite(v);
    if (finite) {  // FormatJsonNumbers takes finite values only
      std::vector<double> back;
      if (!internal::ParseJsonNumbers(internal::FormatJsonNumbers(values), &back) ||
          back != values) {
        survey::fuzz::Finding("JSON numbers do not round-trip");
      }
    }
  }
  return 0;
}
