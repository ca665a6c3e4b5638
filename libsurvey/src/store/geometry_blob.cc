#include "geometry_blob.h"

#include <algorithm>
#include <cmath>

#include "coding.h"

namespace survey::store::internal {
namespace {

constexpr uint32_t kWkbPoint = 1;
constexpr uint32_t kWkbLineString = 2;
constexpr uint32_t kWkbPolygon = 3;
constexpr uint32_t kWkbGeometryCollection = 7;
constexpr int32_t kSrsWgs84 = 4326;
constexpr int kMaxNesting = 32;

void WriteHeader(const Envelope& envelope, std::vector<uint8_t>* out, bool with_envelope) {
  ByteWriter w(out);
  w.U8('G');
  w.U8('P');
  w.U8(0);
  w.U8(with_envelope ? 0x03 : 0x01);  // little-endian, xy envelope or none
  w.U32(static_cast<uint32_t>(kSrsWgs84));
  if (!with_envelope) return;
  w.F64(envelope.min_x);
  w.F64(envelope.max_x);
  w.F64(envelope.min_y);
  w.F64(envelope.max_y);
}

// Positions `r` on the WKB and reports the header's envelope (if any) and
// empty flag. False if the header is malformed.
bool ReadHeader(ByteReader& r, Envelope* envelope, bool* has_envelope, bool* empty) {
  if (r.U8() != 'G' || r.U8() != 'P' || r.U8() != 0) return false;
  const uint8_t flags = r.U8();
  r.set_big_endian((flags & 1) == 0);
  r.U32();  // srs_id
  const int kind = (flags >> 1) & 7;
  static constexpr int kEnvelopeDoubles[] = {0, 4, 6, 6, 8};
  if (kind > 4) return false;
  *empty = (flags & 0x10) != 0;
  *has_envelope = kind > 0;
  if (kind > 0) {
    envelope->min_x = r.F64();
    envelope->max_x = r.F64();
    envelope->min_y = r.F64();
    envelope->max_y = r.F64();
    envelope->empty = false;
    r.Skip(8 * static_cast<size_t>(kEnvelopeDoubles[kind] - 4));
  }
  return r.ok();
}

// Reads a WKB geometry type: base type (1..7) and coordinates per point.
// Accepts ISO (1000/2000/3000 offsets) and EWKB (high-bit) dimensions.
bool ReadType(ByteReader& r, uint32_t* base, int* dims) {
  r.set_big_endian(r.U8() == 0);
  uint32_t type = r.U32();
  int extra = 0;
  if (type & 0x80000000u) ++extra;
  if (type & 0x40000000u) ++extra;
  type &= 0x0fffffffu;
  const uint32_t iso = type / 1000;
  if (iso > 3) return false;
  extra += iso == 3 ? 2 : (iso > 0 ? 1 : 0);
  *base = type % 1000;
  *dims = 2 + extra;
  return r.ok() && *base >= kWkbPoint && *base <= kWkbGeometryCollection;
}

// Reads a count of items of at least `item_bytes` each, refusing counts the
// remaining bytes cannot hold (a corrupt count must not drive a huge loop).
bool ReadCount(ByteReader& r, size_t item_bytes, uint32_t* n) {
  *n = r.U32();
  return r.ok() && static_cast<uint64_t>(*n) * item_bytes <= r.remaining();
}

bool ReadPoints(ByteReader& r, int dims, uint32_t n, Envelope* envelope) {
  for (uint32_t i = 0; i < n; ++i) {
    const double x = r.F64();
    const double y = r.F64();
    r.Skip(8 * static_cast<size_t>(dims - 2));
    // An empty WKB point is written as NaN coordinates.
    if (!std::isnan(x) || !std::isnan(y)) envelope->Extend(x, y);
  }
  return r.ok();
}

bool WkbEnvelope(ByteReader& r, Envelope* envelope, int depth) {
  uint32_t base = 0;
  int dims = 0;
  if (depth > kMaxNesting || !ReadType(r, &base, &dims)) return false;
  const size_t point_bytes = 8 * static_cast<size_t>(dims);
  uint32_t n = 0;
  switch (base) {
    case kWkbPoint:
      return ReadPoints(r, dims, 1, envelope);
    case kWkbLineString:
      return ReadCount(r, point_bytes, &n) && ReadPoints(r, dims, n, envelope);
    case kWkbPolygon:
      if (!ReadCount(r, 4, &n)) return false;
      for (uint32_t ring = 0; ring < n; ++ring) {
        uint32_t m = 0;
        if (!ReadCount(r, point_bytes, &m) || !ReadPoints(r, dims, m, envelope)) return false;
      }
      return true;
    default:  // multi-geometries and collections: a list of WKB geometries
      if (!ReadCount(r, 5, &n)) return false;
      for (uint32_t k = 0; k < n; ++k) {
        if (!WkbEnvelope(r, envelope, depth + 1)) return false;
      }
      return true;
  }
}

// Positions `r` on the coordinates of a non-empty blob of the given type.
bool OpenTyped(ByteReader* r, uint32_t want, int* dims) {
  Envelope header;
  bool has_envelope = false, empty = false;
  uint32_t base = 0;
  return ReadHeader(*r, &header, &has_envelope, &empty) && !empty && ReadType(*r, &base, dims) &&
         base == want;
}

}  // namespace

void Envelope::Extend(double x, double y) {
  if (empty) {
    min_x = max_x = x;
    min_y = max_y = y;
    empty = false;
    return;
  }
  min_x = std::min(min_x, x);
  max_x = std::max(max_x, x);
  min_y = std::min(min_y, y);
  max_y = std::max(max_y, y);
}

void WritePointBlob(const LonLat& p, std::vector<uint8_t>* out, bool with_envelope) {
  out->clear();
  Envelope envelope;
  envelope.Extend(p.lon_deg, p.lat_deg);
  WriteHeader(envelope, out, with_envelope);
  ByteWriter w(out);
  w.U8(1);
  w.U32(kWkbPoint);
  w.F64(p.lon_deg);
  w.F64(p.lat_deg);
}

void WriteLineStringBlob(const std::vector<LonLat>& line,
                         std::vector<uint8_t>* out,
                         bool with_envelope) {
  out->clear();
  Envelope envelope;
  for (const LonLat& p : line) envelope.Extend(p.lon_deg, p.lat_deg);
  WriteHeader(envelope, out, with_envelope);
  ByteWriter w(out);
  w.U8(1);
  w.U32(kWkbLineString);
  w.U32(static_cast<uint32_t>(line.size()));
  for (const LonLat& p : line) {
    w.F64(p.lon_deg);
    w.F64(p.lat_deg);
  }
}

bool BlobEnvelope(const uint8_t* data, size_t size, Envelope* envelope) {
  ByteReader r(data, size);
  bool has_envelope = false, empty = false;
  *envelope = Envelope();
  if (!ReadHeader(r, envelope, &has_envelope, &empty)) return false;
  if (empty) {
    *envelope = Envelope();
    return true;
  }
  if (has_envelope) return true;
  return WkbEnvelope(r, envelope, 0);
}

bool ReadPointBlob(const uint8_t* data, size_t size, LonLat* p) {
  ByteReader r(data, size);
  int dims = 0;
  if (!OpenTyped(&r, kWkbPoint, &dims)) return false;
  p->lon_deg = r.F64();
  p->lat_deg = r.F64();
  return r.ok() && !std::isnan(p->lon_deg);
}

bool ReadLineStringBlob(const uint8_t* data, size_t size, std::vector<LonLat>* line) {
  ByteReader r(data, size);
  int dims = 0;
  uint32_t n = 0;
  if (!OpenTyped(&r, kWkbLineString, &dims) || !ReadCount(r, 8 * dims, &n)) {
    return false;
  }
  line->resize(n);
  for (LonLat& p : *line) {
    p.lon_deg = r.F64();
    p.lat_deg = r.F64();
    r.Skip(8 * static_cast<size_t>(dims - 2));
  }
  return r.ok();
}

}  // namespace survey::store::internal
