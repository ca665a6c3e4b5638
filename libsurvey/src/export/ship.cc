#include "survey/export/ship.h"

#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/GeodesicLine.hpp>
#include <GeographicLib/PolygonArea.hpp>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>

#include "survey/util/atomic_file.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"
#include "survey/util/sha256.h"

namespace survey::exports {

using store::IntersectionRecord;
using store::LonLat;
using store::LonLatBox;
using store::RoadRecord;

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kMetresPerDegLat = 110574.0;  // the smallest, at the equator

const GeographicLib::Geodesic& Wgs84() { return GeographicLib::Geodesic::WGS84(); }

bool ValidLonLat(const LonLat& p) {
  return std::isfinite(p.lon_deg) && std::isfinite(p.lat_deg) && std::abs(p.lon_deg) <= 180.0 &&
         std::abs(p.lat_deg) <= 90.0;
}

// Even-odd rule over all rings of one polygon (outer ring and holes).
bool InPolygon(const std::vector<std::vector<LonLat>>& rings, const LonLat& p) {
  bool inside = false;
  for (const auto& ring : rings) {
    const size_t n = ring.size();
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
      const LonLat& a = ring[i];
      const LonLat& b = ring[j];
      if ((a.lat_deg > p.lat_deg) != (b.lat_deg > p.lat_deg) &&
          p.lon_deg < (b.lon_deg - a.lon_deg) * (p.lat_deg - a.lat_deg) / (b.lat_deg - a.lat_deg) +
                          a.lon_deg) {
        inside = !inside;
      }
    }
  }
  return inside;
}

double Cross(const LonLat& o, const LonLat& a, const LonLat& b) {
  return (a.lon_deg - o.lon_deg) * (b.lat_deg - o.lat_deg) -
         (a.lat_deg - o.lat_deg) * (b.lon_deg - o.lon_deg);
}

bool SegmentsCross(const LonLat& a, const LonLat& b, const LonLat& c, const LonLat& d) {
  const double d1 = Cross(c, d, a), d2 = Cross(c, d, b), d3 = Cross(a, b, c), d4 = Cross(a, b, d);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

// Geodesic distance from p to the geodesic segment a-b: the foot point is
// found by Newton steps along the segment (each moves by the along-track
// component of the geodesic from the current foot to p), clamped to the
// segment, until it moves by under 1 mm.
double DistanceToSegmentM(const LonLat& p, const LonLat& a, const LonLat& b) {
  const GeographicLib::GeodesicLine line =
      Wgs84().InverseLine(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg);
  const double length = line.Distance();
  double s = 0.0;
  double distance = 0.0;
  for (int iteration = 0; iteration < 30; ++iteration) {
    double lat = 0.0, lon = 0.0, azimuth = 0.0;
    line.Position(s, lat, lon, azimuth);
    double azimuth_to_p = 0.0, azimuth_at_p = 0.0;
    Wgs84().Inverse(lat, lon, p.lat_deg, p.lon_deg, distance, azimuth_to_p, azimuth_at_p);
    const double along = distance * std::cos((azimuth_to_p - azimuth) * kDegToRad);
    const double next = std::clamp(s + along, 0.0, length);
    if (std::abs(next - s) < 1e-3) break;
    s = next;
  }
  return distance;
}

// The lon/lat box of a segment's ends widened by the buffer, 1 m and 1% of
// the segment's rough length (a geodesic leaves the box of its ends by under
// 0.4% of its length below 60 deg latitude): it holds every point within
// the buffer of the segment. NearSegmentBox is the cheap necessary test
// before the geodesic one.
LonLatBox SegmentBox(const LonLat& a, const LonLat& b, double buffer_m) {
  const double lat = std::max(std::abs(a.lat_deg), std::abs(b.lat_deg));
  const double coslat = std::max(1e-6, std::cos(std::min(90.0, lat + 1.0) * kDegToRad));
  const double length_m =
      kMetresPerDegLat * std::hypot(b.lat_deg - a.lat_deg, (b.lon_deg - a.lon_deg) * coslat);
  const double margin_deg = (buffer_m + 1.0 + 0.01 * length_m) / kMetresPerDegLat;
  const double margin_lon_deg = std::min(360.0, margin_deg / coslat);
  return {std::max(-180.0, std::min(a.lon_deg, b.lon_deg) - margin_lon_deg),
          std::max(-90.0, std::min(a.lat_deg, b.lat_deg) - margin_deg),
          std::min(180.0, std::max(a.lon_deg, b.lon_deg) + margin_lon_deg),
          std::min(90.0, std::max(a.lat_deg, b.lat_deg) + margin_deg)};
}

bool NearSegmentBox(const LonLat& p, const LonLat& a, const LonLat& b, double buffer_m) {
  return SegmentBox(a, b, buffer_m).Contains(p);
}

// Douglas-Peucker in a local metric approximation (equirectangular at the
// line's first point; the tolerance is small, so its 0.5% scale error is
// immaterial). Keeps the first and last points.
std::vector<LonLat> Simplify(const std::vector<LonLat>& line, double tolerance_m) {
  if (line.size() <= 2 || tolerance_m <= 0.0) return line;
  const double ky = 111132.0, kx = 111320.0 * std::cos(line.front().lat_deg * kDegToRad);
  auto xy = [&](const LonLat& p) {
    return std::array<double, 2>{(p.lon_deg - line.front().lon_deg) * kx,
                                 (p.lat_deg - line.front().lat_deg) * ky};
  };
  std::vector<char> keep(line.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<size_t, size_t>> stack = {{0, line.size() - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    const auto a = xy(line[i]), b = xy(line[j]);
    const double dx = b[0] - a[0], dy = b[1] - a[1], len = std::hypot(dx, dy);
    double worst = -1.0;
    size_t at = i;
    for (size_t k = i + 1; k < j; ++k) {
      const auto c = xy(line[k]);
      const double d = len > 0 ? std::abs(dx * (c[1] - a[1]) - dy * (c[0] - a[0])) / len
                               : std::hypot(c[0] - a[0], c[1] - a[1]);
      if (d > worst) worst = d, at = k;
    }
    if (worst > tolerance_m) {
      keep[at] = 1;
      stack.push_back({i, at});
      stack.push_back({at, j});
    }
  }
  std::vector<LonLat> out;
  for (size_t k = 0; k < line.size(); ++k) {
    if (keep[k]) out.push_back(line[k]);
  }
  return out;
}

std::string UtcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[64];
  std::snprintf(buffer,
                sizeof buffer,
                "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ",
                tm.tm_year + 1900,
                tm.tm_mon + 1,
                tm.tm_mday,
                tm.tm_hour,
                tm.tm_min,
                tm.tm_sec,
                static_cast<int>(ms));
  return buffer;
}

void RemoveFile(const std::string& path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
}

void SyncFolder(const std::string& dir, const std::string& what) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_CLOEXEC | O_DIRECTORY);
  const bool ok = fd >= 0 && (::fsync(fd) == 0 || errno == EINVAL);
  if (fd >= 0) ::close(fd);
  if (!ok) throw OutputError(StrCat(what, ": cannot sync ", dir, " to disk"));
}

bool Stopped(const ShipOptions& o) { return o.stop != nullptr && o.stop->load(); }

ShipSummary Interrupted() {
  ShipSummary s;
  s.interrupted = true;
  return s;
}

// The base survey: by name, or the latest complete one.
store::SurveyRecord BaseSurvey(const store::Store& source, const ShipOptions& o) {
  const std::vector<store::SurveyRecord> surveys = source.Surveys();
  auto names = [&] {
    std::string list;
    for (const auto& s : surveys) list += (list.empty() ? "" : ", ") + s.name;
    return list.empty() ? std::string("none") : list;
  };
  if (!o.survey.empty()) {
    for (const auto& s : surveys) {
      if (s.name != o.survey) continue;
      if (s.status != store::SurveyStatus::kComplete) {
        throw InputError(StrCat(o.store_path,
                                ": survey '",
                                s.name,
                                "' is still ingesting (finish it with survey ingest --resume)"));
      }
      return s;
    }
    throw InputError(
        StrCat(o.store_path, ": no survey named '", o.survey, "' (surveys: ", names(), ")"));
  }
  const store::SurveyRecord* best = nullptr;
  for (const auto& s : surveys) {
    if (s.status != store::SurveyStatus::kComplete) continue;
    if (best == nullptr || s.acquisition_date > best->acquisition_date ||
        (s.acquisition_date == best->acquisition_date && s.id > best->id)) {
      best = &s;
    }
  }
  if (best == nullptr) {
    throw InputError(StrCat(o.store_path, ": no complete survey to ship (surveys: ", names(), ")"));
  }
  return *best;
}

std::string SelectionJson(const ShipOptions& o, const store::SurveyRecord& base) {
  JsonWriter w;
  w.BeginObject().Key("region").BeginObject();
  const ShipRegion& r = o.region;
  switch (r.kind) {
    case ShipRegion::Kind::kBox:
      w.Key("kind").String("bbox").Key("bbox").BeginArray();
      for (double v : {r.box.lon_min_deg, r.box.lat_min_deg, r.box.lon_max_deg, r.box.lat_max_deg})
        w.Double(v, 17);
      w.EndArray();
      break;
    case ShipRegion::Kind::kPolygon:
      w.Key("kind").String("polygon").Key("polygons").Int(static_cast<int64_t>(r.polygons.size()));
      break;
    case ShipRegion::Kind::kCorridor: {
      int64_t points = 0;
      for (const auto& t : r.tracks) points += static_cast<int64_t>(t.size());
      w.Key("kind").String("corridor").Key("buffer_m").Double(r.buffer_m);
      w.Key("tracks").Int(static_cast<int64_t>(r.tracks.size())).Key("track_points").Int(points);
      break;
    }
  }
  if (!r.source.empty()) w.Key("source").String(r.source);
  w.EndObject();
  w.Key("surveys").BeginObject();
  w.Key("mode").String(o.min_surveys > 0 ? "stable" : (o.survey.empty() ? "latest" : "survey"));
  w.Key("base_survey").String(base.name);
  if (o.min_surveys > 0) {
    w.Key("min_surveys").Int(o.min_surveys);
    w.Key("stable_roads")
        .String(o.stable_roads ? "lineage ends or road consensus" : "lineage ends");
  }
  w.EndObject();
  w.Key("simplify_m").Double(o.simplify_m);
  w.EndObject();
  return w.str();
}

}  // namespace

void ShipRegion::Check() const {
  switch (kind) {
    case Kind::kBox:
      box.Check();
      return;
    case Kind::kPolygon:
      if (polygons.empty()) throw OptionError("ship region: no polygon");
      for (const auto& polygon : polygons) {
        if (polygon.empty() || polygon[0].size() < 3) {
          throw OptionError("ship region: a polygon ring needs at least 3 points");
        }
        for (const auto& ring : polygon) {
          for (const LonLat& p : ring) {
            if (!ValidLonLat(p)) throw OptionError("ship region: polygon point is not lon/lat");
          }
        }
      }
      return;
    case Kind::kCorridor:
      if (tracks.empty()) throw OptionError("ship corridor: no track");
      for (const auto& track : tracks) {
        if (track.size() < 2) throw OptionError("ship corridor: a track needs at least 2 points");
        for (const LonLat& p : track) {
          if (!ValidLonLat(p)) throw OptionError("ship corridor: track point is not lon/lat");
        }
      }
      if (!(buffer_m > 0.0 && buffer_m <= 50000.0)) {
        throw OptionError(StrCat("--buffer-m ", buffer_m, ": want (0, 50000] metres"));
      }
      return;
  }
}

LonLatBox ShipRegion::BoundingBox() const {
  if (kind == Kind::kBox) return box;
  LonLatBox b{180.0, 90.0, -180.0, -90.0};
  auto extend = [&](double lon, double lat) {
    b.lon_min_deg = std::min(b.lon_min_deg, lon);
    b.lon_max_deg = std::max(b.lon_max_deg, lon);
    b.lat_min_deg = std::min(b.lat_min_deg, lat);
    b.lat_max_deg = std::max(b.lat_max_deg, lat);
  };
  if (kind == Kind::kPolygon) {
    for (const auto& polygon : polygons) {
      for (const LonLat& p : polygon[0]) extend(p.lon_deg, p.lat_deg);
    }
    return b;
  }
  // Corridor: the tracks sampled every 500 m (a geodesic can leave the box of
  // its ends), each sample widened by the buffer and 1 m.
  for (const auto& track : tracks) {
    for (size_t k = 1; k < track.size(); ++k) {
      const auto line = Wgs84().InverseLine(
          track[k - 1].lat_deg, track[k - 1].lon_deg, track[k].lat_deg, track[k].lon_deg);
      const int steps = 1 + static_cast<int>(line.Distance() / 500.0);
      for (int s = 0; s <= steps; ++s) {
        double lat = 0.0, lon = 0.0;
        line.Position(line.Distance() * s / steps, lat, lon);
        const double dlat = (buffer_m + 1.0) / kMetresPerDegLat;
        const double coslat = std::max(1e-6, std::cos((std::abs(lat) + dlat) * kDegToRad));
        const double dlon = std::min(180.0, dlat / coslat);
        extend(lon - dlon, std::max(-90.0, lat - dlat));
        extend(lon + dlon, std::min(90.0, lat + dlat));
      }
    }
  }
  b.lon_min_deg = std::max(-180.0, b.lon_min_deg);
  b.lon_max_deg = std::min(180.0, b.lon_max_deg);
  return b;
}

std::vector<LonLatBox> ShipRegion::CandidateBoxes() const {
  if (kind != Kind::kCorridor) return {BoundingBox()};
  std::vector<LonLatBox> boxes;
  for (const auto& track : tracks) {
    for (size_t k = 1; k < track.size(); ++k) {
      boxes.push_back(SegmentBox(track[k - 1], track[k], buffer_m));
    }
  }
  return boxes;
}

bool ShipRegion::Contains(const LonLat& p) const {
  switch (kind) {
    case Kind::kBox:
      return box.Contains(p);
    case Kind::kPolygon:
      for (const auto& polygon : polygons) {
        if (InPolygon(polygon, p)) return true;
      }
      return false;
    case Kind::kCorridor:
      for (const auto& track : tracks) {
        for (size_t k = 1; k < track.size(); ++k) {
          if (NearSegmentBox(p, track[k - 1], track[k], buffer_m) &&
              DistanceToSegmentM(p, track[k - 1], track[k]) <= buffer_m) {
            return true;
          }
        }
      }
      return false;
  }
  return false;
}

bool ShipRegion::Touches(const std::vector<LonLat>& line) const {
  if (line.empty()) return false;
  if (kind == Kind::kBox) return store::PolylineTouchesBox(line, box);
  for (const LonLat& p : line) {
    if (Contains(p)) return true;
  }
  if (kind == Kind::kPolygon) {
    for (const auto& polygon : polygons) {
      for (const auto& ring : polygon) {
        for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
          for (size_t k = 1; k < line.size(); ++k) {
            if (SegmentsCross(line[k - 1], line[k], ring[j], ring[i])) return true;
          }
        }
      }
    }
  }
  return false;
}

double ShipRegion::AreaKm2() const {
  auto ring_area = [](const std::vector<LonLat>& ring) {
    GeographicLib::PolygonArea area(Wgs84());
    for (const LonLat& p : ring) area.AddPoint(p.lat_deg, p.lon_deg);
    double perimeter = 0.0, a = 0.0;
    area.Compute(false, true, perimeter, a);
    return std::abs(a) / 1e6;
  };
  switch (kind) {
    case Kind::kBox:
      return ring_area({{box.lon_min_deg, box.lat_min_deg},
                        {box.lon_max_deg, box.lat_min_deg},
                        {box.lon_max_deg, box.lat_max_deg},
                        {box.lon_min_deg, box.lat_max_deg}});
    case Kind::kPolygon: {
      double total = 0.0;
      for (const auto& polygon : polygons) {
        total += ring_area(polygon[0]);
        for (size_t k = 1; k < polygon.size(); ++k) total -= ring_area(polygon[k]);
      }
      return total;
    }
    case Kind::kCorridor: {
      double length_m = 0.0;
      for (const auto& track : tracks) {
        for (size_t k = 1; k < track.size(); ++k) {
          double s12 = 0.0;
          Wgs84().Inverse(
              track[k - 1].lat_deg, track[k - 1].lon_deg, track[k].lat_deg, track[k].lon_deg, s12);
          length_m += s12;
        }
      }
      return (length_m * 2.0 * buffer_m + M_PI * buffer_m * buffer_m) / 1e6;
    }
  }
  return 0.0;
}

void ShipOptions::Check() const {
  if (store_path.empty()) throw OptionError("ship needs --db STORE");
  if (output.empty()) throw OptionError("ship needs -o FILE");
  region.Check();
  if (!survey.empty() && latest)
    throw OptionError("ship: --survey and --latest exclude each other");
  if (survey.empty() && !latest && min_surveys == 0) {
    throw OptionError("ship: choose the surveys: --survey NAME, --latest or --stable K");
  }
  if (min_surveys < 0) throw OptionError(StrCat("--stable ", min_surveys, ": want K >= 1"));
  if (!(simplify_m >= 0.0 && simplify_m <= 10.0)) {
    throw OptionError(StrCat("ship simplify_m ", simplify_m, ": want [0, 10] metres"));
  }
  write.Check();
}

ShipSummary Ship(const ShipOptions& o) {
  o.Check();
  ShipSummary summary;
  const std::string manifest_path = store::ShipManifestPath(o.output);
  if (!o.overwrite && std::filesystem::exists(o.output)) {
    throw OutputError(StrCat(o.output, ": exists; pass --overwrite to replace it"));
  }
  // What a killed earlier run left (no live writer holds them).
  RemoveStaleTemporaries(o.output);
  RemoveStaleTemporaries(manifest_path);
  const store::Store source(o.store_path, store::OpenMode::kReadOnly);
  if (source.is_ship_file()) {
    throw InputError(StrCat(o.store_path, ": a ship file; ship from the full store"));
  }
  {
    std::error_code ec;
    summary.store_bytes = static_cast<int64_t>(std::filesystem::file_size(o.store_path, ec));
  }
  const store::SurveyRecord base = BaseSurvey(source, o);
  const int k = o.min_surveys;
  if (k > 0) {
    int up_to_base = 0;
    std::string names;
    for (const auto& s : source.Surveys()) {
      if (s.id > base.id) continue;
      ++up_to_base;
      names += (names.empty() ? "" : ", ") + s.name;
    }
    if (k > up_to_base) {
      throw OptionError(StrCat("--stable ",
                               k,
                               ": ",
                               o.store_path,
                               " holds ",
                               up_to_base,
                               " survey(s) up to '",
                               base.name,
                               "' (",
                               names,
                               "); K must be in [1, ",
                               up_to_base,
                               "]"));
    }
  }

  // --- Selection ------------------------------------------------------------
  // Candidates box by box (a corridor: one per track segment, so memory
  // follows the corridor's area, not its bounding box's), each feature
  // tested once.
  const std::vector<LonLatBox> boxes = o.region.CandidateBoxes();
  store::ShipContent content;
  content.store_schema_version = source.schema_version();
  std::map<store::IntersectionId, IntersectionRecord> shipped;
  std::set<store::IntersectionId> tested;
  for (const LonLatBox& box : boxes) {
    for (IntersectionRecord& x : source.QueryBox(box, base.id)) {
      if (!tested.insert(x.id).second) continue;
      if (k > 0 && x.persistence < k) continue;
      if (!o.region.Contains(x.position)) continue;
      shipped.emplace(x.id, std::move(x));
    }
    if (Stopped(o)) return Interrupted();
  }
  summary.region_intersections = static_cast<int64_t>(shipped.size());
  std::vector<RoadRecord> roads;
  std::set<store::IntersectionId> missing;
  std::set<store::RoadId> tested_roads;
  for (const LonLatBox& box : boxes) {
    for (RoadRecord& r : source.QueryRoadsBox(box, base.id)) {
      if (!tested_roads.insert(r.id).second) continue;
      if (!o.region.Touches(r.polyline)) continue;
      for (const auto& end : r.ends) {
        if (!end.empty() && shipped.count(end.stored_id) == 0) missing.insert(end.stored_id);
      }
      roads.push_back(std::move(r));
    }
  }
  std::sort(roads.begin(), roads.end(), [](const RoadRecord& a, const RoadRecord& b) {
    return a.id < b.id;
  });
  std::map<store::IntersectionId, IntersectionRecord> outside;
  for (IntersectionRecord& x : source.IntersectionsById(
           std::vector<store::IntersectionId>(missing.begin(), missing.end()))) {
    outside.emplace(x.id, std::move(x));
  }
  std::set<store::RoadId> consensus;
  if (k > 0 && o.stable_roads) {
    for (store::RoadId id : o.stable_roads(source, base, k)) consensus.insert(id);
  }
  for (RoadRecord& r : roads) {
    bool keep = true, any_end = false;
    for (const auto& end : r.ends) {
      if (end.empty()) continue;
      any_end = true;
      auto in = shipped.find(end.stored_id);
      const IntersectionRecord* x = nullptr;
      if (in != shipped.end()) {
        x = &in->second;
      } else if (auto out = outside.find(end.stored_id); out != outside.end()) {
        x = &out->second;
      }
      SURVEY_CHECK(x != nullptr) << o.store_path << ": road " << r.id << " ends at intersection "
                                 << end.stored_id << ", which is not stored";
      if (k > 0 && x->persistence < k) keep = false;
    }
    if (k > 0 && !any_end) keep = false;
    if (!keep && consensus.count(r.id) == 0) continue;
    for (const auto& end : r.ends) {
      if (end.empty() || shipped.count(end.stored_id)) continue;
      shipped.emplace(end.stored_id, outside.at(end.stored_id));
      ++summary.end_intersections;
    }
    r.polyline = Simplify(r.polyline, o.simplify_m);
    content.roads.push_back(std::move(r));
  }
  for (auto& [id, x] : shipped) content.intersections.push_back(std::move(x));
  if (content.intersections.empty() && content.roads.empty()) {
    throw InputError(StrCat("nothing to ship: no ",
                            k > 0 ? StrCat("stable (K = ", k, ") ") : std::string(),
                            "intersections or roads of survey '",
                            base.name,
                            "' in the region; no file written"));
  }
  content.surveys = {base};
  if (auto alignment = source.Alignment(base.id)) content.alignments = {*alignment};

  store::ShipManifest& m = summary.manifest;
  m.file_name = std::filesystem::path(o.output).filename().string();
  m.store_schema_version = source.schema_version();
  m.software_version = SURVEY_VERSION;
  m.created_utc = UtcNow();
  m.source_store = o.store_path;
  m.intersections = static_cast<int64_t>(content.intersections.size());
  m.roads = static_cast<int64_t>(content.roads.size());
  double road_m = 0.0;
  LonLatBox extent{180.0, 90.0, -180.0, -90.0};
  auto extend = [&](const LonLat& p) {
    extent.lon_min_deg = std::min(extent.lon_min_deg, p.lon_deg);
    extent.lon_max_deg = std::max(extent.lon_max_deg, p.lon_deg);
    extent.lat_min_deg = std::min(extent.lat_min_deg, p.lat_deg);
    extent.lat_max_deg = std::max(extent.lat_max_deg, p.lat_deg);
  };
  for (const auto& x : content.intersections) extend(x.position);
  for (const auto& r : content.roads) {
    road_m += r.length_m;
    for (const auto& p : r.polyline) extend(p);
    for (const auto& end : r.ends) m.road_ends += end.empty() ? 0 : 1;
  }
  m.extent = extent;
  m.road_length_km = road_m / 1000.0;
  if (o.region.kind == ShipRegion::Kind::kBox) {
    // The part of the box the file covers (a box may be given wider than
    // the store, e.g. the whole world).
    ShipRegion clipped = o.region;
    clipped.box = {std::max(o.region.box.lon_min_deg, extent.lon_min_deg),
                   std::max(o.region.box.lat_min_deg, extent.lat_min_deg),
                   std::min(o.region.box.lon_max_deg, extent.lon_max_deg),
                   std::min(o.region.box.lat_max_deg, extent.lat_max_deg)};
    m.region_area_km2 = clipped.AreaKm2();
  } else {
    m.region_area_km2 = o.region.AreaKm2();
  }
  m.surveys = {{base.id, base.name, base.acquisition_date}};
  m.selection_json = SelectionJson(o, base);
  if (Stopped(o)) return Interrupted();

  // --- Build, verify, publish ------------------------------------------------
  // One group (util/atomic_file.h): the manifest and the file are written to
  // hidden temporaries beside the target and renamed only when both are
  // complete and synced, the manifest first: a kill between the two renames
  // leaves no target file (a new file without its manifest would be refused
  // anyway). Any failure before that removes both temporaries.
  AtomicFileGroup files;
  AtomicFile& manifest_file = files.Add(manifest_path);
  AtomicFile& ship_file = files.Add(o.output);
  const std::string& partial = ship_file.temp_path();  // empty: WriteShipDatabase fills it
  store::WriteShipDatabase(partial, content, o.write);
  ship_file.Sync();
  if (Stopped(o)) return Interrupted();
  {
    const store::Store written(partial, store::OpenMode::kReadOnly);
    std::vector<std::string> problems = written.CheckIntegrity();
    const store::StoreInfo info = written.Info();
    int64_t ends = 0;
    for (const RoadRecord& r : written.Roads(base.id)) {
      for (const auto& end : r.ends) ends += end.empty() ? 0 : 1;
    }
    if (info.intersections != m.intersections || info.roads != m.roads || ends != m.road_ends) {
      problems.push_back(StrCat("counts ",
                                info.intersections,
                                "/",
                                info.roads,
                                "/",
                                ends,
                                " differ from the selection's ",
                                m.intersections,
                                "/",
                                m.roads,
                                "/",
                                m.road_ends));
    }
    if (!problems.empty()) {
      throw OutputError(
          StrCat(o.output, ": the written ship file failed verification: ", problems.front()));
    }
  }
  m.sha256 = Sha256OfFile(partial, &m.size_bytes);
  if (Stopped(o)) return Interrupted();
  manifest_file.Write(store::ShipManifestJson(m));
  if (o.overwrite) {
    // The old file must not meet the new manifest.
    RemoveFile(o.output);
    SyncFolder(std::filesystem::absolute(o.output).parent_path().string(), o.output);
  }
  try {
    files.Commit();
  } catch (const Error&) {
    if (!std::filesystem::exists(o.output)) RemoveFile(manifest_path);
    throw;
  }
  summary.manifest_path = manifest_path;
  return summary;
}

}  // namespace survey::exports
