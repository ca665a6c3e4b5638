#include "survey/eval/road_graph.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include "survey/util/error.h"

namespace survey::eval {
namespace {

// A point on polyline `line`: segment `seg` at parameter t in [0, 1]. Vertex
// i is (i, 0), except the last vertex, which is (n - 2, 1).
struct Candidate {
  int line = 0;
  int seg = 0;
  double t = 0.0;
  Vec2 p = Vec2::Zero();
};

bool ParamLess(const Candidate& a, const Candidate& b) {
  return std::tie(a.seg, a.t) < std::tie(b.seg, b.t);
}

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent_[b] = a;  // the root is the smallest member: deterministic ids
  }

 private:
  std::vector<int> parent_;
};

// Point buckets on a square grid.
class PointGrid {
 public:
  explicit PointGrid(double cell_m) : cell_m_(cell_m) {}
  void Add(const Vec2& p, int id) { cells_[GridCellKey(Cell(p.x()), Cell(p.y()))].push_back(id); }
  // Calls f(id) for every id in the 3x3 cells around p (a superset of those
  // within cell_m of p).
  template <typename F>
  void ForNear(const Vec2& p, F f) const {
    const int64_t cx = Cell(p.x()), cy = Cell(p.y());
    for (int64_t ix = cx - 1; ix <= cx + 1; ++ix) {
      for (int64_t iy = cy - 1; iy <= cy + 1; ++iy) {
        auto it = cells_.find(GridCellKey(ix, iy));
        if (it == cells_.end()) continue;
        for (int id : it->second) f(id);
      }
    }
  }

 private:
  int64_t Cell(double v) const { return static_cast<int64_t>(std::floor(v / cell_m_)); }
  double cell_m_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

// Per node, its edge ends: (edge, 0) where the edge starts, (edge, 1) where
// it ends.
std::vector<std::vector<std::pair<int, int>>> Incidence(const RoadGraph& g) {
  std::vector<std::vector<std::pair<int, int>>> inc(g.nodes_m.size());
  for (size_t e = 0; e < g.edges.size(); ++e) {
    inc[g.edges[e].from].emplace_back(static_cast<int>(e), 0);
    inc[g.edges[e].to].emplace_back(static_cast<int>(e), 1);
  }
  return inc;
}

// Merges chains through degree-2 nodes that are not `pinned` (road_graph.h,
// step 5).
RoadGraph Simplify(const RoadGraph& g, const std::vector<char>& pinned) {
  const auto inc = Incidence(g);
  const size_t n_nodes = g.nodes_m.size();
  std::vector<char> edge_done(g.edges.size(), 0);
  std::vector<int> new_id(n_nodes, -1);
  RoadGraph out;
  auto node_id = [&](int old) {
    if (new_id[old] < 0) {
      new_id[old] = static_cast<int>(out.nodes_m.size());
      out.nodes_m.push_back(g.nodes_m[old]);
    }
    return new_id[old];
  };
  // Walks from `start` along edge `e` (entered at its end `end`) through
  // degree-2 nodes until a node of another degree, or back to `start`.
  auto walk = [&](int start, int e, int end) {
    RoadGraph::Edge merged;
    merged.points_m.push_back(g.nodes_m[start]);
    int cur = start;
    int edge = e, at_end = end;
    while (true) {
      edge_done[edge] = 1;
      const RoadGraph::Edge& ge = g.edges[edge];
      const bool forward = at_end == 0;
      if (forward) {
        merged.points_m.insert(merged.points_m.end(), ge.points_m.begin() + 1, ge.points_m.end());
      } else {
        merged.points_m.insert(merged.points_m.end(), ge.points_m.rbegin() + 1, ge.points_m.rend());
      }
      cur = forward ? ge.to : ge.from;
      if (cur == start || inc[cur].size() != 2 || pinned[cur]) break;
      // The other edge end at this degree-2 node.
      const auto& ends = inc[cur];
      const auto& next = (ends[0].first == edge && ends[0].second != at_end) ? ends[1] : ends[0];
      if (next.first == edge || edge_done[next.first]) break;
      edge = next.first;
      at_end = next.second;
    }
    merged.from = node_id(start);
    merged.to = node_id(cur);
    merged.length_m = PolylineLength(merged.points_m);
    out.edges.push_back(std::move(merged));
  };
  for (size_t n = 0; n < n_nodes; ++n) {
    if ((inc[n].size() == 2 && !pinned[n]) || inc[n].empty()) continue;
    for (const auto& [e, end] : inc[n]) {
      if (!edge_done[e]) walk(static_cast<int>(n), e, end);
    }
  }
  // What is left are isolated cycles of degree-2 nodes: keep the node where
  // the lowest-numbered edge starts.
  for (size_t e = 0; e < g.edges.size(); ++e) {
    if (!edge_done[e]) walk(g.edges[e].from, static_cast<int>(e), 0);
  }
  return out;
}

}  // namespace

const char* DuplicateEdgesName(DuplicateEdges d) {
  static const char* const kNames[] = {"keep-all", "keep-one", "remove-all"};  // enum order
  return kNames[static_cast<int>(d)];
}

int RoadGraph::Degree(int node) const {
  int d = 0;
  for (const Edge& e : edges) d += (e.from == node) + (e.to == node);
  return d;
}

double RoadGraph::TotalLengthM() const {
  double total = 0.0;
  for (const Edge& e : edges) total += e.length_m;
  return total;
}

Vec2 PointAlong(const Polyline& line, double s_m) {
  SURVEY_CHECK(!line.empty());
  if (s_m <= 0.0) return line.front();
  double walked = 0.0;
  for (size_t i = 1; i < line.size(); ++i) {
    const double len = (line[i] - line[i - 1]).norm();
    if (walked + len >= s_m && len > 0.0) {
      return line[i - 1] + (line[i] - line[i - 1]) * ((s_m - walked) / len);
    }
    walked += len;
  }
  return line.back();
}

// Removes edges of identical `sources` (either direction) as `mode` says
// (road_graph.h, step 4); marks the end nodes of every duplicated edge in
// `pinned`. Returns the number removed.
int RemoveDuplicateEdges(DuplicateEdges mode,
                         const std::vector<Polyline>& sources,
                         RoadGraph* g,
                         std::vector<char>* pinned) {
  if (mode == DuplicateEdges::kKeepAll) return 0;
  auto same = [](const Polyline& a, const Polyline& b) {
    if (a.size() != b.size()) return false;
    return std::equal(a.begin(), a.end(), b.begin()) || std::equal(a.begin(), a.end(), b.rbegin());
  };
  // Copies join the same two nodes: group by node pair first.
  std::unordered_map<int64_t, std::vector<int>> by_pair;
  for (size_t e = 0; e < g->edges.size(); ++e) {
    const int a = std::min(g->edges[e].from, g->edges[e].to);
    const int b = std::max(g->edges[e].from, g->edges[e].to);
    by_pair[(static_cast<int64_t>(a) << 32) | static_cast<uint32_t>(b)].push_back(
        static_cast<int>(e));
  }
  std::vector<char> drop(g->edges.size(), 0);
  for (const auto& [pair, ids] : by_pair) {
    for (size_t i = 0; i < ids.size(); ++i) {
      if (drop[ids[i]]) continue;
      bool duplicated = false;
      for (size_t j = i + 1; j < ids.size(); ++j) {
        if (!drop[ids[j]] && same(sources[ids[i]], sources[ids[j]])) {
          drop[ids[j]] = 1;
          duplicated = true;
        }
      }
      if (!duplicated) continue;
      if (mode == DuplicateEdges::kRemoveAll) drop[ids[i]] = 1;
      (*pinned)[g->edges[ids[i]].from] = 1;
      (*pinned)[g->edges[ids[i]].to] = 1;
    }
  }
  std::vector<RoadGraph::Edge> kept;
  int removed = 0;
  for (size_t e = 0; e < g->edges.size(); ++e) {
    if (drop[e]) {
      ++removed;
    } else {
      kept.push_back(std::move(g->edges[e]));
    }
  }
  g->edges = std::move(kept);
  return removed;
}

RoadGraph BuildRoadGraph(const std::vector<Polyline>& input,
                         double snap_m,
                         DuplicateEdges duplicates) {
  SURVEY_CHECK(snap_m > 0.0 && snap_m <= 10.0) << "snap distance " << snap_m;
  // Drop repeated points and degenerate lines.
  std::vector<Polyline> lines;
  for (const Polyline& in : input) {
    Polyline line;
    for (const Vec2& p : in) {
      if (!p.allFinite()) continue;
      if (line.empty() || (p - line.back()).norm() > 1e-9) line.push_back(p);
    }
    if (line.size() >= 2) lines.push_back(std::move(line));
  }
  // Arc length at every vertex.
  std::vector<std::vector<double>> arc(lines.size());
  for (size_t l = 0; l < lines.size(); ++l) {
    arc[l].assign(lines[l].size(), 0.0);
    for (size_t i = 1; i < lines[l].size(); ++i) {
      arc[l][i] = arc[l][i - 1] + (lines[l][i] - lines[l][i - 1]).norm();
    }
  }

  // Step 1: node candidates.
  std::vector<Candidate> cands;
  auto add_vertex = [&](int l, int i) {
    const int n = static_cast<int>(lines[l].size());
    Candidate c;
    c.line = l;
    c.seg = i == n - 1 ? n - 2 : i;
    c.t = i == n - 1 ? 1.0 : 0.0;
    c.p = lines[l][i];
    cands.push_back(c);
  };
  PointGrid vertices(snap_m);
  std::vector<std::pair<int, int>> vertex_ids;
  for (size_t l = 0; l < lines.size(); ++l) {
    for (size_t i = 0; i < lines[l].size(); ++i) {
      vertices.Add(lines[l][i], static_cast<int>(vertex_ids.size()));
      vertex_ids.emplace_back(static_cast<int>(l), static_cast<int>(i));
    }
  }
  // Whether vertex i of line l is within snap_m of a vertex of another line,
  // or of its own line more than 2 snap_m away along it.
  auto near_vertex = [&](size_t l, int i) {
    bool shared = false;
    vertices.ForNear(lines[l][i], [&](int id) {
      const auto [l2, j] = vertex_ids[id];
      if ((lines[l2][j] - lines[l][i]).norm() > snap_m) return;
      if (l2 == static_cast<int>(l) && std::abs(arc[l][j] - arc[l][i]) <= 2.0 * snap_m) return;
      shared = true;
    });
    return shared;
  };
  for (size_t l = 0; l < lines.size(); ++l) {
    const int n = static_cast<int>(lines[l].size());
    add_vertex(static_cast<int>(l), 0);
    add_vertex(static_cast<int>(l), n - 1);
    for (int i = 1; i + 1 < n; ++i) {
      if (near_vertex(l, i)) add_vertex(static_cast<int>(l), i);
    }
  }
  // Ends on the interior of another segment (T junctions). An end near a
  // vertex already joins that vertex's node; projecting it as well would
  // only pull the node off the other line.
  {
    const SegmentIndex segments(lines, snap_m);
    for (size_t l = 0; l < lines.size(); ++l) {
      const int n = static_cast<int>(lines[l].size());
      for (int i : {0, n - 1}) {
        if (near_vertex(l, i)) continue;
        const double s_end = arc[l][i];
        auto accept = [&](int l2, int k) {
          if (l2 != static_cast<int>(l)) return true;
          // Own segments only if far along the line from this end.
          const double lo = arc[l][k], hi = arc[l][k + 1];
          const double gap = s_end < lo ? lo - s_end : (s_end > hi ? s_end - hi : 0.0);
          return gap > 2.0 * snap_m;
        };
        const NearestSegment hit = segments.Nearest(lines[l][i], snap_m, accept);
        if (!hit.found) continue;
        Candidate c;
        c.line = hit.polyline;
        c.seg = hit.segment;
        c.t = hit.t;
        c.p = hit.point_m;
        if (c.t >= 1.0 && c.seg + 2 < static_cast<int>(lines[c.line].size())) {
          c.seg += 1;  // a vertex is (i, 0) unless it is the last one
          c.t = 0.0;
        }
        cands.push_back(c);
      }
    }
  }

  // Step 2: merge candidates within snap_m.
  UnionFind uf(cands.size());
  {
    PointGrid grid(snap_m);
    for (size_t c = 0; c < cands.size(); ++c) grid.Add(cands[c].p, static_cast<int>(c));
    for (size_t c = 0; c < cands.size(); ++c) {
      grid.ForNear(cands[c].p, [&](int d) {
        if (d > static_cast<int>(c) && (cands[d].p - cands[c].p).norm() <= snap_m) {
          uf.Union(static_cast<int>(c), d);
        }
      });
    }
  }
  RoadGraph raw;
  std::vector<int> node_of_root(cands.size(), -1);
  std::vector<int> node_of(cands.size());
  std::vector<int> members;
  for (size_t c = 0; c < cands.size(); ++c) {
    const int root = uf.Find(static_cast<int>(c));
    if (node_of_root[root] < 0) {
      node_of_root[root] = static_cast<int>(raw.nodes_m.size());
      raw.nodes_m.push_back(Vec2::Zero());
      members.push_back(0);
    }
    node_of[c] = node_of_root[root];
    raw.nodes_m[node_of[c]] += cands[c].p;
    ++members[node_of[c]];
  }
  for (size_t n = 0; n < raw.nodes_m.size(); ++n) raw.nodes_m[n] /= members[n];

  // Step 3: split every line at its candidates.
  // Per edge, its input geometry (before the ends were moved onto their
  // nodes), for step 4.
  std::vector<Polyline> sources;
  std::vector<std::vector<int>> by_line(lines.size());
  for (size_t c = 0; c < cands.size(); ++c) by_line[cands[c].line].push_back(static_cast<int>(c));
  for (size_t l = 0; l < lines.size(); ++l) {
    auto& ids = by_line[l];
    std::sort(ids.begin(), ids.end(), [&](int a, int b) {
      return ParamLess(cands[a], cands[b]) || (!ParamLess(cands[b], cands[a]) && a < b);
    });
    for (size_t k = 0; k + 1 < ids.size(); ++k) {
      const Candidate& a = cands[ids[k]];
      const Candidate& b = cands[ids[k + 1]];
      RoadGraph::Edge e;
      e.from = node_of[ids[k]];
      e.to = node_of[ids[k + 1]];
      e.points_m.push_back(raw.nodes_m[e.from]);
      for (int j = a.seg + 1; j < b.seg || (j == b.seg && b.t > 0.0); ++j) {
        e.points_m.push_back(lines[l][j]);
      }
      e.points_m.push_back(raw.nodes_m[e.to]);
      e.length_m = PolylineLength(e.points_m);
      if (e.length_m <= 1e-9) continue;
      if (e.from == e.to && e.length_m <= 2.0 * snap_m) continue;
      Polyline source(e.points_m.begin(), e.points_m.end());
      source.front() = a.p;
      source.back() = b.p;
      sources.push_back(std::move(source));
      raw.edges.push_back(std::move(e));
    }
  }

  // Steps 4 and 5.
  std::vector<char> pinned(raw.nodes_m.size(), 0);
  const int removed = RemoveDuplicateEdges(duplicates, sources, &raw, &pinned);
  RoadGraph out = Simplify(raw, pinned);
  out.removed_duplicates = removed;
  return out;
}

std::vector<Junction> DeriveJunctions(const RoadGraph& graph, double branch_length_m) {
  SURVEY_CHECK(branch_length_m > 0.0);
  const auto inc = Incidence(graph);
  std::vector<Junction> out;
  for (size_t n = 0; n < graph.nodes_m.size(); ++n) {
    if (inc[n].size() < 3) continue;
    Junction j;
    j.position_m = graph.nodes_m[n];
    j.n_branches = static_cast<int>(inc[n].size());
    for (const auto& [e, end] : inc[n]) {
      const RoadGraph::Edge& edge = graph.edges[e];
      const double s = std::min(branch_length_m, edge.length_m);
      const Vec2 q =
          end == 0 ? PointAlong(edge.points_m, s) : PointAlong(edge.points_m, edge.length_m - s);
      j.branch_azimuths_deg.push_back(AzimuthDeg(q - j.position_m));
    }
    std::sort(j.branch_azimuths_deg.begin(), j.branch_azimuths_deg.end());
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace survey::eval
