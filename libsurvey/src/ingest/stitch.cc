#include "survey/ingest/stitch.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "survey/util/error.h"

namespace survey::ingest {
namespace {

// Local east/north metres of b relative to a; the joins are a few metres
// long, where an equirectangular plane is far inside the tolerances.
cv::Point2d EnM(const store::LonLat& a, const store::LonLat& b) {
  const double lat = (a.lat_deg + b.lat_deg) * 0.5 * CV_PI / 180.0;
  return {(b.lon_deg - a.lon_deg) * 111320.0 * std::cos(lat), (b.lat_deg - a.lat_deg) * 110574.0};
}

const store::LonLat& EndPoint(const store::RoadRecord& r, int end) {
  return end == 0 ? r.polyline.front() : r.polyline.back();
}

// Unit outward direction of a piece at `end`, over about span_m of it.
cv::Point2d OutwardDirection(const store::RoadRecord& r, int end, double span_m) {
  const int n = static_cast<int>(r.polyline.size());
  const store::LonLat& tip = EndPoint(r, end);
  cv::Point2d d(0, 0);
  for (int k = 1; k < n; ++k) {
    const store::LonLat& p = r.polyline[end == 0 ? k : n - 1 - k];
    d = EnM(p, tip);
    if (cv::norm(d) >= span_m) break;
  }
  const double len = cv::norm(d);
  return len > 0 ? d / len : d;
}

}  // namespace

void StitchOptions::Check() const {
  if (!(max_gap_m > 0 && max_gap_m <= 50))
    throw OptionError(StrCat("stitch max_gap_m must be in (0, 50], not ", max_gap_m));
  if (!(max_turn_deg > 0 && max_turn_deg <= 90))
    throw OptionError(StrCat("stitch max_turn_deg must be in (0, 90], not ", max_turn_deg));
  if (!(direction_span_m > 0))
    throw OptionError(StrCat("stitch direction_span_m must be > 0, not ", direction_span_m));
}

SeamStitcher::SeamStitcher(int rows, int cols, const StitchOptions& options)
    : rows_(rows), cols_(cols), options_(options) {
  options_.Check();
  SURVEY_CHECK(rows >= 1 && cols >= 1) << rows << "x" << cols;
  stored_ids_.resize(static_cast<size_t>(rows) * cols);
}

int SeamStitcher::LastNeighbour(int tile) const {
  const int r = std::min(tile / cols_ + 1, rows_ - 1), c = std::min(tile % cols_ + 1, cols_ - 1);
  return r * cols_ + c;
}

void SeamStitcher::SetStoredIds(int index, const std::vector<store::IntersectionId>& ids) {
  SURVEY_CHECK(index >= 0 && index < next_tile_) << index;
  stored_ids_[index] = ids;
}

// Dead ends this close across a seam are the two halves of one cut road.
constexpr double kCoincidentM = 1.0;

std::vector<store::RoadRecord> SeamStitcher::Add(const TileFeatures& tile) {
  SURVEY_CHECK(tile.index == next_tile_) << "tile " << tile.index << ", expected " << next_tile_;
  const int first_new = static_cast<int>(pieces_.size());
  for (const store::RoadRecord& r : tile.pieces) {
    SURVEY_CHECK(r.polyline.size() >= 2) << "piece of tile " << tile.index;
    Piece p;
    p.tile = tile.index;
    p.record = r;
    open_.push_back(static_cast<int>(pieces_.size()));
    pieces_.push_back(std::move(p));
  }
  // Candidate joins of new dead ends to earlier neighbours' dead ends.
  const int row = tile.index / cols_, col = tile.index % cols_;
  std::vector<std::tuple<double, int, int, int, int>> pairs;  // gap, new, end, old, end
  const double cos_limit = std::cos(options_.max_turn_deg * CV_PI / 180.0);
  for (int n = first_new; n < static_cast<int>(pieces_.size()); ++n) {
    for (int ne = 0; ne < 2; ++ne) {
      if (!pieces_[n].record.ends[ne].empty()) continue;
      const store::LonLat& a = EndPoint(pieces_[n].record, ne);
      const cv::Point2d da = OutwardDirection(pieces_[n].record, ne, options_.direction_span_m);
      for (int o : open_) {
        const Piece& op = pieces_[o];
        if (o == n) continue;
        if (std::abs(op.tile / cols_ - row) > 1 || std::abs(op.tile % cols_ - col) > 1) continue;
        for (int oe = 0; oe < 2; ++oe) {
          if (!op.record.ends[oe].empty() || op.link[oe] >= 0) continue;
          const double gap = cv::norm(EnM(a, EndPoint(op.record, oe)));
          if (gap > options_.max_gap_m) continue;
          // Two pieces of this tile meet only where a road running along the
          // seam left the core for less than the neighbour keeps (a sliver).
          if (op.tile == tile.index && gap > kCoincidentM) continue;
          const cv::Point2d db = OutwardDirection(op.record, oe, options_.direction_span_m);
          // They must point at each other, unless they (nearly) coincide: a
          // road cut where it runs along the seam has unreliable directions.
          if (gap > kCoincidentM && -(da.dot(db)) < cos_limit) continue;
          pairs.emplace_back(gap, n, ne, o, oe);
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [gap, n, ne, o, oe] : pairs) {
    if (pieces_[n].link[ne] >= 0 || pieces_[o].link[oe] >= 0) continue;
    pieces_[n].link[ne] = (o << 1) | oe;
    pieces_[o].link[oe] = (n << 1) | ne;
  }
  ++next_tile_;
  return TakeReadyChains(tile.index);
}

std::vector<store::RoadRecord> SeamStitcher::TakeReadyChains(int current_tile) {
  std::vector<store::RoadRecord> out;
  for (int start : open_) {
    if (pieces_[start].written) continue;
    // The chain's members (a path or a cycle of pieces).
    std::vector<int> members{start};
    for (size_t k = 0; k < members.size(); ++k) {
      for (int link : pieces_[members[k]].link) {
        if (link >= 0 && std::find(members.begin(), members.end(), link >> 1) == members.end())
          members.push_back(link >> 1);
      }
    }
    bool ready = true;
    for (int m : members) ready = ready && LastNeighbour(pieces_[m].tile) <= current_tile;
    if (!ready) continue;
    std::sort(members.begin(), members.end());
    // Start at the lowest piece's free end; a cycle is opened at piece 0, end 0.
    int sp = -1, se = 0;
    for (int m : members) {
      for (int e = 0; e < 2 && sp < 0; ++e) {
        if (pieces_[m].link[e] < 0) sp = m, se = e;
      }
      if (sp >= 0) break;
    }
    if (sp < 0) sp = members.front(), se = 0;
    std::vector<int> walked;
    out.push_back(BuildChain(sp, se, &walked));
    for (int m : members) pieces_[m].written = true;
  }
  std::vector<int> still_open;
  for (int o : open_) {
    if (pieces_[o].written) {
      pieces_[o].record = store::RoadRecord();  // free the geometry
    } else {
      still_open.push_back(o);
    }
  }
  open_.swap(still_open);
  pending_ = static_cast<int>(open_.size());
  return out;
}

store::RoadRecord SeamStitcher::BuildChain(int sp, int se, std::vector<int>* walked) {
  const int current_tile = next_tile_ - 1;
  store::RoadRecord chain;
  auto resolve = [&](const Piece& p, int end) {
    store::IntersectionRef ref = p.record.ends[end];
    if (ref.tile_index >= 0 && p.tile != current_tile) {
      const auto& ids = stored_ids_[p.tile];
      SURVEY_CHECK(ref.tile_index < static_cast<int>(ids.size()))
          << "stored ids of tile " << p.tile << " not set";
      ref.stored_id = ids[ref.tile_index];
      ref.tile_index = -1;
    }
    return ref;
  };
  double weighted_width = 0.0, total_length = 0.0;
  int p = sp, e = se;
  chain.ends[0] = resolve(pieces_[p], e);
  chain.spline.origin_height_m = pieces_[p].record.spline.origin_height_m;
  while (true) {
    walked->push_back(p);
    const store::RoadRecord& r = pieces_[p].record;
    std::vector<store::LonLat> pts = r.polyline;
    if (e == 1) std::reverse(pts.begin(), pts.end());
    if (chain.polyline.empty()) {
      chain.polyline = pts;
    } else {
      // Both tiles cut the road on the same border: meet halfway.
      store::LonLat& joint = chain.polyline.back();
      joint.lon_deg = 0.5 * (joint.lon_deg + pts.front().lon_deg);
      joint.lat_deg = 0.5 * (joint.lat_deg + pts.front().lat_deg);
      chain.polyline.insert(chain.polyline.end(), pts.begin() + 1, pts.end());
    }
    weighted_width += r.width_m * r.length_m;
    total_length += r.length_m;
    const int other = 1 - e;
    const int link = pieces_[p].link[other];
    if (link < 0 || (link >> 1) == sp ||
        std::find(walked->begin(), walked->end(), link >> 1) != walked->end()) {
      chain.ends[1] = link < 0 ? resolve(pieces_[p], other) : store::IntersectionRef();
      break;
    }
    p = link >> 1;
    e = link & 1;
  }
  chain.width_m = total_length > 0 ? weighted_width / total_length : pieces_[sp].record.width_m;
  chain.length_m = PolylineLengthM(chain.polyline);
  chain.spline = CubicSplineOf(chain.polyline, chain.spline.origin_height_m);
  return chain;
}

}  // namespace survey::ingest
