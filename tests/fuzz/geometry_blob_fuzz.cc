// GeoPackage geometry blobs (store/geometry_blob.h): the envelope of any
// blob (as the R-tree triggers' ST_MinX... compute it), and the point and
// line string decoders. A decoded point or line string must encode to a blob
// that decodes to the same coordinates.
#include <cmath>
#include <vector>

#include "fuzz_support.h"
#include "geometry_blob.h"

using survey::store::LonLat;
namespace internal = survey::store::internal;

namespace {

bool Same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

bool Same(const LonLat& a, const LonLat& b) {
  return Same(a.lon_deg, b.lon_deg) && Same(a.lat_deg, b.lat_deg);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  internal::Envelope envelope;
  if (internal::BlobEnvelope(data, size, &envelope) && !envelope.empty) {
    // min <= max unless a NaN made it in (comparisons are then false).
    if (envelope.min_x > envelope.max_x || envelope.min_y > envelope.max_y) {
      // A header envelope is taken as written; only a computed one is checked.
      if (size >= 4 && ((data[3] >> 1) & 7) == 0) {
        survey::fuzz::Finding("computed envelope with min > max");
      }
    }
  }
  std::vector<uint8_t> written;
  LonLat p;
  if (internal::ReadPointBlob(data, size, &p)) {
    for (bool with_envelope : {true, false}) {
      internal::WritePointBlob(p, &written, with_envelope);
      LonLat back;
      if (!internal::ReadPointBlob(written.data(), written.size(), &back) || !Same(back, p)) {
        survey::fuzz::Finding("point blob does not round-trip");
      }
    }
  }
  std::vector<LonLat> line;
  if (internal::ReadLineStringBlob(data, size, &line)) {
    internal::WriteLineStringBlob(line, &written);
    std::vector<LonLat> back;
    if (!internal::ReadLineStringBlob(written.data(), written.size(), &back) ||
        back.size() != line.size()) {
      survey::fuzz::Finding("line string blob does not round-trip");
    }
    for (size_t i = 0; i < line.size(); ++i) {
      if (!Same(back[i], line[i])) survey::fuzz::Finding("line string point changed");
    }
  }
  return 0;
}
