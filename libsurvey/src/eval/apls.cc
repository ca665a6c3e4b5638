#include "survey/eval/apls.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "survey/util/error.h"

namespace survey::eval {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A graph with points inserted into its edges, as adjacency lists in CSR
// form.
struct Augmented {
  int num_nodes = 0;
  std::vector<int> offsets;  // num_nodes + 1
  std::vector<int> targets;
  std::vector<double> weights;
  std::vector<int> point_node;  // per inserted point, its node; -1 if not inserted
};

// Inserts `points` (those with use[k] set) into `g`: each edge is cut at the
// distinct positions of its points into a chain of sub-edges whose weights
// are the arc-length differences.
Augmented Augment(const RoadGraph& g,
                  const std::vector<GraphPoint>& points,
                  const std::vector<char>& use) {
  Augmented a;
  a.num_nodes = static_cast<int>(g.nodes_m.size());
  a.point_node.assign(points.size(), -1);
  std::vector<std::vector<std::pair<double, int>>> on_edge(g.edges.size());
  for (size_t k = 0; k < points.size(); ++k) {
    if (!use[k]) continue;
    const GraphPoint& p = points[k];
    if (p.node >= 0) {
      a.point_node[k] = p.node;
      continue;
    }
    const RoadGraph::Edge& e = g.edges[p.edge];
    if (p.s_m <= 0.0) {
      a.point_node[k] = e.from;
    } else if (p.s_m >= e.length_m) {
      a.point_node[k] = e.to;
    } else {
      on_edge[p.edge].emplace_back(p.s_m, static_cast<int>(k));
    }
  }
  struct Arc {
    int u, v;
    double w;
  };
  std::vector<Arc> arcs;
  for (size_t e = 0; e < g.edges.size(); ++e) {
    const RoadGraph::Edge& edge = g.edges[e];
    auto& cuts = on_edge[e];
    std::sort(cuts.begin(), cuts.end());
    int prev = edge.from;
    double prev_s = 0.0;
    for (size_t c = 0; c < cuts.size(); ++c) {
      const auto [s, k] = cuts[c];
      if (c > 0 && s == cuts[c - 1].first) {
        a.point_node[k] = prev;  // same position as the previous cut
        continue;
      }
      const int node = a.num_nodes++;
      arcs.push_back({prev, node, s - prev_s});
      a.point_node[k] = node;
      prev = node;
      prev_s = s;
    }
    arcs.push_back({prev, edge.to, std::max(0.0, edge.length_m - prev_s)});
  }
  a.offsets.assign(a.num_nodes + 1, 0);
  for (const Arc& arc : arcs) {
    ++a.offsets[arc.u + 1];
    ++a.offsets[arc.v + 1];
  }
  for (int n = 0; n < a.num_nodes; ++n) a.offsets[n + 1] += a.offsets[n];
  a.targets.resize(a.offsets.back());
  a.weights.resize(a.offsets.back());
  std::vector<int> fill(a.offsets.begin(), a.offsets.end() - 1);
  for (const Arc& arc : arcs) {
    a.targets[fill[arc.u]] = arc.v;
    a.weights[fill[arc.u]++] = arc.w;
    a.targets[fill[arc.v]] = arc.u;
    a.weights[fill[arc.v]++] = arc.w;
  }
  return a;
}

// Shortest path lengths from `source` to every node (kInf if unreachable).
void Dijkstra(const Augmented& g, int source, std::vector<double>* dist) {
  dist->assign(g.num_nodes, kInf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  (*dist)[source] = 0.0;
  queue.emplace(0.0, source);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > (*dist)[u]) continue;
    for (int i = g.offsets[u]; i < g.offsets[u + 1]; ++i) {
      const double nd = d + g.weights[i];
      const int v = g.targets[i];
      if (nd < (*dist)[v]) {
        (*dist)[v] = nd;
        queue.emplace(nd, v);
      }
    }
  }
}

double PathScore(double l_source, double l_target) {
  // single_path_metric: a zero-length source path has difference 0.
  if (l_source <= 0.0) return 1.0;
  return 1.0 - std::min(1.0, std::abs(l_source - l_target) / l_source);
}

}  // namespace

void AplsOptions::Check() const {
  if (!(spacing_m > 0.0 && spacing_m <= 10000.0)) {
    throw OptionError(StrCat("--apls-spacing-m must be in (0, 10000] m, got ", spacing_m));
  }
  if (!(snap_m > 0.0 && snap_m <= 100.0)) {
    throw OptionError(StrCat("--apls-snap-m must be in (0, 100] m, got ", snap_m));
  }
  if (!(min_path_m >= 0.0 && min_path_m <= 10000.0)) {
    throw OptionError(StrCat("--apls-min-path-m must be in [0, 10000] m, got ", min_path_m));
  }
  if (max_control_points < 2 || max_control_points > 100000) {
    throw OptionError(StrCat("--apls-max-points must be in [2, 100000], got ", max_control_points));
  }
}

std::vector<GraphPoint> ControlPoints(const RoadGraph& graph, double spacing_m) {
  SURVEY_CHECK(spacing_m > 0.0);
  std::vector<GraphPoint> points;
  for (size_t n = 0; n < graph.nodes_m.size(); ++n) {
    GraphPoint p;
    p.node = static_cast<int>(n);
    p.position_m = graph.nodes_m[n];
    points.push_back(p);
  }
  for (size_t e = 0; e < graph.edges.size(); ++e) {
    const RoadGraph::Edge& edge = graph.edges[e];
    const double length = edge.length_m;
    std::vector<double> at;
    if (length < 0.75 * spacing_m) {
      // too short for a midpoint
    } else if (length <= spacing_m) {
      at.push_back(0.5 * length);
    } else {
      // len(np.arange(0, L, spacing)) == ceil(L / spacing).
      const int intervals = static_cast<int>(std::ceil(length / spacing_m));
      for (int k = 1; k < intervals; ++k) at.push_back(length * k / intervals);
    }
    for (double s : at) {
      GraphPoint p;
      p.edge = static_cast<int>(e);
      p.s_m = s;
      p.position_m = PointAlong(edge.points_m, s);
      points.push_back(p);
    }
  }
  return points;
}

AplsDirection AplsOneWay(const RoadGraph& source, const RoadGraph& target, const AplsOptions& o) {
  AplsDirection dir;
  std::vector<GraphPoint> cps = ControlPoints(source, o.spacing_m);
  if (static_cast<int>(cps.size()) > o.max_control_points) {
    std::vector<GraphPoint> kept;
    const size_t n = cps.size(), m = static_cast<size_t>(o.max_control_points);
    for (size_t k = 0; k < m; ++k) kept.push_back(cps[k * n / m]);
    cps = std::move(kept);
    dir.sampled = true;
  }
  const int n = static_cast<int>(cps.size());
  dir.control_points = n;
  if (n == 0) return dir;

  // Snap every control point onto the target's edges (insert_control_points).
  std::vector<Polyline> target_lines;
  std::vector<std::vector<double>> target_arc;
  for (const RoadGraph::Edge& e : target.edges) {
    target_lines.push_back(e.points_m);
    std::vector<double> arc(e.points_m.size(), 0.0);
    for (size_t i = 1; i < e.points_m.size(); ++i) {
      arc[i] = arc[i - 1] + (e.points_m[i] - e.points_m[i - 1]).norm();
    }
    target_arc.push_back(std::move(arc));
  }
  const SegmentIndex index(std::move(target_lines), o.snap_m);
  std::vector<GraphPoint> snapped(n);
  std::vector<char> is_snapped(n, 0);
  for (int i = 0; i < n; ++i) {
    const NearestSegment hit = index.Nearest(cps[i].position_m, o.snap_m);
    if (!hit.found) continue;
    const RoadGraph::Edge& e = target.edges[hit.polyline];
    const auto& arc = target_arc[hit.polyline];
    GraphPoint p;
    p.position_m = hit.point_m;
    const double s = arc[hit.segment] + hit.t * (arc[hit.segment + 1] - arc[hit.segment]);
    if (hit.segment == 0 && hit.t <= 0.0) {
      p.node = e.from;
    } else if (hit.segment + 2 == static_cast<int>(e.points_m.size()) && hit.t >= 1.0) {
      p.node = e.to;
    } else {
      p.edge = hit.polyline;
      p.s_m = s;
    }
    snapped[i] = p;
    is_snapped[i] = 1;
    ++dir.snapped;
  }

  const Augmented a = Augment(source, cps, std::vector<char>(n, 1));
  const Augmented b = Augment(target, snapped, is_snapped);
  std::vector<double> dist_a, dist_b;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    Dijkstra(a, a.point_node[i], &dist_a);
    if (is_snapped[i]) Dijkstra(b, b.point_node[i], &dist_b);
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const double la = dist_a[a.point_node[j]];
      if (!std::isfinite(la) || la < o.min_path_m) continue;
      ++dir.paths;
      if (!is_snapped[i] || !is_snapped[j]) continue;  // missing path: scores 0
      const double lb = dist_b[b.point_node[j]];
      if (std::isfinite(lb)) sum += PathScore(la, lb);
    }
  }
  dir.score = dir.paths > 0 ? sum / static_cast<double>(dir.paths) : 0.0;
  return dir;
}

AplsScores ComputeApls(const RoadGraph& truth, const RoadGraph& pred, const AplsOptions& options) {
  options.Check();
  AplsScores s;
  s.gt_to_prop = AplsOneWay(truth, pred, options);
  s.prop_to_gt = AplsOneWay(pred, truth, options);
  const double x = s.gt_to_prop.score, y = s.prop_to_gt.score;
  s.apls = (x > 0.0 && y > 0.0) ? 2.0 * x * y / (x + y) : 0.0;
  return s;
}

}  // namespace survey::eval
