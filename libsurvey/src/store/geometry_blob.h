// Internal to store: GeoPackage geometry blobs (GeoPackage 1.3, 2.1.3):
//   "GP", version 0, flags, int32 srs_id, envelope, ISO WKB.
// flags: bit 0 byte order of srs_id and envelope (1 little-endian), bits 1-3
// envelope kind (0 none, 1 xy, 2 xyz, 3 xym, 4 xyzm), bit 4 empty, bit 5
// extended type. This module writes little-endian blobs with an xy envelope
// [min_x, max_x, min_y, max_y] and srs_id 4326; it reads any standard blob,
// also without an envelope (as GDAL writes points).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "survey/store/records.h"

namespace survey::store::internal {

struct Envelope {
  double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;
  bool empty = true;
  void Extend(double x, double y);
};

// `with_envelope` false writes flags 0x01 and no envelope (GeoPackage's
// space-saving form; ship files use it).
void WritePointBlob(const LonLat& p, std::vector<uint8_t>* out, bool with_envelope = true);
void WriteLineStringBlob(const std::vector<LonLat>& line,
                         std::vector<uint8_t>* out,
                         bool with_envelope = true);

// The envelope of a blob: from its header when it has one, else from its WKB
// (points, line strings, polygons, multi-geometries and collections, with Z
// and M). False if the blob is malformed.
bool BlobEnvelope(const uint8_t* data, size_t size, Envelope* envelope);

// Decode a POINT / LINESTRING blob (Z and M ignored); false if the blob is
// malformed, empty or of another type.
bool ReadPointBlob(const uint8_t* data, size_t size, LonLat* p);
bool ReadLineStringBlob(const uint8_t* data, size_t size, std::vector<LonLat>* line);

}  // namespace survey::store::internal
