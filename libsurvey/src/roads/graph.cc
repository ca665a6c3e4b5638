#include "survey/roads/graph.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "survey/util/error.h"

#include "scan.h"

namespace survey::roads {
namespace {

// Neighbour order: N, NE, E, SE, S, SW, W, NW (as thinning.h's P2..P9).
constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

// Drops staircase corners (pixels whose neighbours in the chain touch each
// other), so diagonal runs measure sqrt(2) per step rather than 2.
void DropCorners(std::vector<cv::Point>* chain) {
  std::vector<cv::Point>& p = *chain;
  if (p.size() < 3) return;
  std::vector<cv::Point> out;
  out.reserve(p.size());
  out.push_back(p[0]);
  for (size_t i = 1; i + 1 < p.size(); ++i) {
    const cv::Point& a = out.back();
    const cv::Point& c = p[i + 1];
    if (std::abs(a.x - c.x) <= 1 && std::abs(a.y - c.y) <= 1) continue;
    out.push_back(p[i]);
  }
  out.push_back(p.back());
  p.swap(out);
}

// Frame-sized state of BuildRoadGraph: one byte of flags per pixel, clean
// (0) between calls, and node ids read only where kNode is set (so never
// reset). One byte per pixel keeps the state of a skeleton's neighbourhood
// in a few cache lines; a frame-sized int array per query missed the cache
// at nearly every skeleton pixel.
struct Scratch {
  static constexpr uint8_t kOn = 1, kJunction = 2, kVisited = 4, kNode = 8;
  int stride = 0, rows = 0;
  std::vector<uint8_t> state;
  std::vector<int> node_of, lit;
  void Reset(int new_stride, int new_rows) {
    if (new_stride == stride && new_rows == rows) return;
    stride = new_stride;
    rows = new_rows;
    const size_t n = static_cast<size_t>(stride) * rows;
    state.assign(n, 0);
    node_of.resize(n);
    lit.clear();
  }
  // Every pixel the graph touches is a skeleton pixel, in `lit`.
  void Clean() {
    for (int i : lit) state[i] = 0;
    lit.clear();
  }
};

}  // namespace

double PolylineLength(const std::vector<cv::Point>& p) {
  double len = 0.0;
  for (size_t i = 1; i < p.size(); ++i) len += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
  return len;
}

void FitLine(const std::vector<cv::Point2d>& points, cv::Point2d* mean, cv::Point2d* axis) {
  SURVEY_CHECK(!points.empty());
  cv::Point2d m(0, 0);
  for (const auto& q : points) m += q;
  m /= static_cast<double>(points.size());
  double sxx = 0, syy = 0, sxy = 0;
  for (const auto& q : points) {
    sxx += (q.x - m.x) * (q.x - m.x);
    syy += (q.y - m.y) * (q.y - m.y);
    sxy += (q.x - m.x) * (q.y - m.y);
  }
  const double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  *mean = m;
  *axis = cv::Point2d(std::cos(angle), std::sin(angle));
}

RoadGraph BuildRoadGraph(const cv::Mat& skeleton) {
  SURVEY_CHECK(skeleton.type() == CV_8UC1);
  const int w = skeleton.cols, h = skeleton.rows;
  const int stride = w + 2;
  // Per-pixel state over the skeleton with a one-pixel border. Kept per
  // thread and cleaned after each call on the pixels it touched (the
  // skeleton's): filling frame-sized arrays afresh cost more than the rest.
  thread_local Scratch scratch;
  scratch.Reset(stride, h + 2);
  struct Clean {
    Scratch& s;
    ~Clean() { s.Clean(); }
  } clean{scratch};
  uint8_t* const state = scratch.state.data();
  int* const node_ids = scratch.node_of.data();
  auto on = [state](int q) { return state[q] & Scratch::kOn; };  // 0 or 1
  auto is_junction = [state](int q) { return (state[q] & Scratch::kJunction) != 0; };
  auto visited = [state](int q) { return (state[q] & Scratch::kVisited) != 0; };
  auto node_of = [state, node_ids](int q) { return state[q] & Scratch::kNode ? node_ids[q] : -1; };
  auto set_node = [state, node_ids](int q, int id) {
    state[q] |= Scratch::kNode;
    node_ids[q] = id;
  };
  std::vector<int>& lit = scratch.lit;  // skeleton pixels in raster order
  for (int y = 0; y < h; ++y) {
    const uint8_t* s = skeleton.ptr<uint8_t>(y);
    for (int x = 0; (x = FirstNonZero(s, x, w)) < w; ++x) {
      const int i = (y + 1) * stride + x + 1;
      state[i] = Scratch::kOn;
      lit.push_back(i);
    }
  }
  int off[8];
  for (int k = 0; k < 8; ++k) off[k] = kDy[k] * stride + kDx[k];
  auto to_point = [&](int i) { return cv::Point(i % stride - 1, i / stride - 1); };

  // Remove redundant staircase pixels: a pixel whose neighbours form a single
  // run (A == 1) but are more than one (B >= 2) keeps connectivity without
  // it. Sequential (in raster order), so each removal sees the previous ones.
  for (int i : lit) {
    int b = 0, a = 0;
    for (int k = 0; k < 8; ++k) {
      b += on(i + off[k]);
      a += !on(i + off[k]) && on(i + off[(k + 1) % 8]);
    }
    if (a == 1 && b >= 2 && b <= 6) state[i] &= ~Scratch::kOn;
  }

  // Pixel kinds.
  std::vector<int> pixels;
  for (int i : lit) {
    if (on(i)) pixels.push_back(i);
  }
  RoadGraph g;
  for (int i : pixels) {
    int b = 0, a = 0;
    for (int k = 0; k < 8; ++k) {
      b += on(i + off[k]);
      a += !on(i + off[k]) && on(i + off[(k + 1) % 8]);
    }
    if (a >= 3) {
      state[i] |= Scratch::kJunction;
    } else if (b <= 1) {
      GraphNode n;
      n.kind = NodeKind::kEnd;
      n.position_px = to_point(i);
      set_node(i, static_cast<int>(g.nodes.size()));
      g.nodes.push_back(n);
    }
  }
  // Zhang-Suen leaves some crossings as a 2x2 block whose pixels all have
  // A == 2: walked through as two bends, the crossing would be lost. A
  // one-pixel line never holds such a block.
  for (int i : pixels) {
    if (on(i + 1) && on(i + stride) && on(i + stride + 1)) {
      for (int q : {i, i + 1, i + stride, i + stride + 1}) state[q] |= Scratch::kJunction;
    }
  }
  // Thinning leaves tiny 3-cycles at some junctions: pixels next to a
  // junction pixel that have three or more neighbours themselves. Walked as a
  // branch, such a cycle would take the pixel another branch goes on from;
  // as part of the cluster it cannot.
  std::vector<int> absorbed;
  for (int i : pixels) {
    if (is_junction(i) || node_of(i) >= 0) continue;
    int b = 0;
    bool touches = false;
    for (int k = 0; k < 8; ++k) {
      b += on(i + off[k]);
      touches = touches || is_junction(i + off[k]);
    }
    if (touches && b >= 3) absorbed.push_back(i);
  }
  for (int i : absorbed) state[i] |= Scratch::kJunction;
  // Junction clusters.
  std::vector<int> stack;
  for (int i : pixels) {
    if (!is_junction(i) || node_of(i) >= 0) continue;
    const int id = static_cast<int>(g.nodes.size());
    GraphNode n;
    n.kind = NodeKind::kJunction;
    cv::Point2d sum(0, 0);
    int count = 0;
    stack.assign(1, i);
    set_node(i, id);
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      const cv::Point pt = to_point(p);
      sum += cv::Point2d(pt.x, pt.y);
      ++count;
      for (int k = 0; k < 8; ++k) {
        const int q = p + off[k];
        if (is_junction(q) && node_of(q) < 0) {
          set_node(q, id);
          stack.push_back(q);
        }
      }
    }
    n.position_px = sum / count;
    g.nodes.push_back(n);
  }

  // Trace branches from every node pixel.
  std::map<std::pair<int, int>, int> direct;  // node-node adjacency already linked
  auto trace = [&](int start, int first) {
    GraphBranch br;
    br.from = node_of(start);
    br.pixels.push_back(to_point(start));
    int prev = start, cur = first;
    while (true) {
      br.pixels.push_back(to_point(cur));
      if (node_of(cur) >= 0 && (cur != start || br.pixels.size() > 2)) {
        br.to = node_of(cur);
        break;
      }
      state[cur] |= Scratch::kVisited;
      int next = -1;
      // Another node's pixel next to us ends the branch.
      for (int k = 0; k < 8 && next < 0; ++k) {
        const int q = cur + off[k];
        if (on(q) && node_of(q) >= 0 && node_of(q) != br.from) next = q;
      }
      // Else the chain goes on, 4-neighbours first, then diagonals.
      for (int pass = 0; pass < 2 && next < 0; ++pass) {
        for (int k = pass; k < 8; k += 2) {
          const int q = cur + off[k];
          if (on(q) && q != prev && node_of(q) < 0 && !visited(q)) {
            next = q;
            break;
          }
        }
      }
      // Only then does it close on its own node, as a loop: a chain that
      // merely brushes its start cluster (thinning's tiny cycles) must not,
      // or it would strand the branch that goes on there.
      for (int k = 0; k < 8 && next < 0; ++k) {
        const int q = cur + off[k];
        if (on(q) && node_of(q) == br.from && q != prev && br.pixels.size() > 2) next = q;
      }
      if (next < 0) {
        // Closed back onto the start node or a dead end: end at the start
        // node if adjacent, else make an end node here.
        bool back = false;
        for (int k = 0; k < 8; ++k) back = back || (cur + off[k] == start && prev != start);
        if (back) {
          br.pixels.push_back(to_point(start));
          br.to = br.from;
        } else {
          GraphNode n;
          n.kind = NodeKind::kEnd;
          n.position_px = to_point(cur);
          set_node(cur, static_cast<int>(g.nodes.size()));
          g.nodes.push_back(n);
          br.to = node_of(cur);
        }
        break;
      }
      prev = cur;
      cur = next;
    }
    DropCorners(&br.pixels);
    br.length_px = PolylineLength(br.pixels);
    const int id = static_cast<int>(g.branches.size());
    g.nodes[br.from].branches.push_back(id);
    g.nodes[br.to].branches.push_back(id);
    g.branches.push_back(std::move(br));
  };
  auto trace_from_nodes = [&]() {
    for (int i : pixels) {
      if (node_of(i) < 0) continue;
      for (int k = 0; k < 8; ++k) {
        const int q = i + off[k];
        if (!on(q)) continue;
        if (node_of(q) >= 0) {
          if (node_of(q) == node_of(i)) continue;
          const std::pair<int, int> key = std::minmax(node_of(i), node_of(q));
          if (direct.count(key)) continue;
          direct[key] = 1;
          GraphBranch br;
          br.from = node_of(i);
          br.to = node_of(q);
          br.pixels = {to_point(i), to_point(q)};
          br.length_px = PolylineLength(br.pixels);
          const int id = static_cast<int>(g.branches.size());
          g.nodes[br.from].branches.push_back(id);
          g.nodes[br.to].branches.push_back(id);
          g.branches.push_back(std::move(br));
        } else if (!visited(q)) {
          trace(i, q);
        }
      }
    }
  };
  trace_from_nodes();
  // Loops with no node at all.
  for (int i : pixels) {
    if (visited(i) || node_of(i) >= 0) continue;
    GraphNode n;
    n.kind = NodeKind::kLoop;
    n.position_px = to_point(i);
    set_node(i, static_cast<int>(g.nodes.size()));
    g.nodes.push_back(n);
    for (int k = 0; k < 8; ++k) {
      const int q = i + off[k];
      if (on(q) && !visited(q) && node_of(q) < 0) {
        trace(i, q);
        break;
      }
    }
  }
  return g;
}

namespace {

// The line of branch `b` leaving node `n`: fitted to its pixels from
// skip_px to skip_px + reach_px of arc (all past skip_px when shorter), axis
// pointing away from the node. False when fewer than 3 pixels are left.
bool BranchLine(const RoadGraph& g,
                int b,
                int n,
                double skip_px,
                double reach_px,
                cv::Point2d* mean,
                cv::Point2d* axis) {
  const GraphBranch& br = g.branches[b];
  const bool forward = br.from == n;
  const size_t count = br.pixels.size();
  std::vector<cv::Point2d> points;
  double arc = 0.0;
  for (size_t k = 1; k < count; ++k) {
    const cv::Point& p = br.pixels[forward ? k : count - 1 - k];
    const cv::Point& q = br.pixels[forward ? k - 1 : count - k];
    arc += std::hypot(p.x - q.x, p.y - q.y);
    if (arc > skip_px + reach_px) break;
    if (arc >= skip_px) points.emplace_back(p.x, p.y);
  }
  if (points.size() < 3) return false;
  FitLine(points, mean, axis);
  if (axis->dot(*mean - g.nodes[n].position_px) < 0) *axis = -*axis;
  return true;
}

// Whether junctions j1 and j2 (three branches each, one of them `link`
// between them) are one crossing of width `width_px` that thinning split in
// two: their other branches pair up (one of j1's with one of j2's) as two
// straight roads through, each pair opposite within 30 deg, its lines
// passing the link's middle within a width each and within 0.75 widths of
// one another. Staggered T's: the stems' lines pass the middle on either
// side, as far apart as the link is long.
bool IsSplitCrossing(const RoadGraph& g, int j1, int j2, int link, double width_px) {
  if (g.Degree(j1) != 3 || g.Degree(j2) != 3) return false;
  std::vector<int> a, b;
  for (int x : g.nodes[j1].branches) {
    if (x != link) a.push_back(x);
  }
  for (int x : g.nodes[j2].branches) {
    if (x != link) b.push_back(x);
  }
  if (a.size() != 2 || b.size() != 2) return false;
  cv::Point2d am[2], aa[2], bm[2], ba[2];
  for (int i = 0; i < 2; ++i) {
    // Past the junction blob (half a width), over three widths of road.
    if (a[i] == b[0] || a[i] == b[1]) return false;  // a second link
    if (!BranchLine(g, a[i], j1, 0.5 * width_px, 3.0 * width_px, &am[i], &aa[i]) ||
        !BranchLine(g, b[i], j2, 0.5 * width_px, 3.0 * width_px, &bm[i], &ba[i])) {
      return false;
    }
  }
  const double max_offset_px = 0.75 * width_px;
  const GraphBranch& l = g.branches[link];
  const cv::Point2d centre(l.pixels[l.pixels.size() / 2].x, l.pixels[l.pixels.size() / 2].y);
  const double opposite = -std::cos(30.0 * CV_PI / 180.0);
  auto through = [&](int i, int k) {
    if (aa[i].dot(ba[k]) > opposite) return false;
    // Signed offsets of the link's middle from both lines, each across its
    // own line, the normals on the same side (the axes point apart).
    const cv::Point2d na(-aa[i].y, aa[i].x), nb(ba[k].y, -ba[k].x);
    const double da = na.dot(centre - am[i]), db = nb.dot(centre - bm[k]);
    return std::abs(da - db) <= max_offset_px && std::abs(da) <= width_px &&
           std::abs(db) <= width_px;
  };
  const bool r = (through(0, 0) && through(1, 1)) || (through(0, 1) && through(1, 0));
  return r;
}

// The size of the crossing a link between two junctions runs through: twice
// the largest distance transform along it (the largest disc inside the
// road mask there). The link's middle need not be the crossing's middle: a
// narrow street's X on a wide road is split along the narrow street, and
// its middle can lie on the narrow street's width.
double CrossingWidth(const GraphBranch& link, const cv::Mat& distance_px) {
  float widest = 0.0f;
  for (const cv::Point& p : link.pixels) widest = std::max(widest, distance_px.at<float>(p));
  return 2.0 * widest;
}

}  // namespace

int MergeCloseJunctions(RoadGraph* graph,
                        const cv::Mat& distance_px,
                        double width_factor,
                        double crossing_width_factor) {
  SURVEY_CHECK(distance_px.type() == CV_32FC1);
  RoadGraph& g = *graph;
  int merges = 0;
  bool changed = true;
  while (changed) {
    changed = false;
    for (size_t b = 0; b < g.branches.size(); ++b) {
      GraphBranch& br = g.branches[b];
      if (br.from < 0 || br.from == br.to) continue;  // dead or a loop
      if (g.nodes[br.from].kind != NodeKind::kJunction ||
          g.nodes[br.to].kind != NodeKind::kJunction) {
        continue;
      }
      const cv::Point mid = br.pixels[br.pixels.size() / 2];
      const double width_px = 2.0 * distance_px.at<float>(mid);
      if (br.length_px >= width_factor * width_px) {
        const double crossing_px = CrossingWidth(br, distance_px);
        if (br.length_px >= crossing_width_factor * crossing_px ||
            !IsSplitCrossing(g, br.from, br.to, static_cast<int>(b), crossing_px)) {
          continue;
        }
      }
      // Contract: keep `from`, move `to`'s branches onto it.
      const int keep = br.from, gone = br.to;
      GraphNode& k = g.nodes[keep];
      GraphNode& o = g.nodes[gone];
      k.position_px = 0.5 * (k.position_px + o.position_px);
      auto drop = [&](std::vector<int>& v, int id) {
        v.erase(std::remove(v.begin(), v.end(), id), v.end());
      };
      drop(k.branches, static_cast<int>(b));
      drop(o.branches, static_cast<int>(b));
      for (int ob : o.branches) {
        GraphBranch& other = g.branches[ob];
        if (other.from == gone) other.from = keep;
        if (other.to == gone) other.to = keep;
        k.branches.push_back(ob);
      }
      o.branches.clear();
      o.kind = NodeKind::kEnd;  // orphaned; compacted below
      br.from = br.to = -1;     // dead branch
      // A second branch between the two nodes is now a short loop on `keep`:
      // it is the other side of the same junction blob, not a road.
      for (size_t ob = 0; ob < g.branches.size(); ++ob) {
        GraphBranch& other = g.branches[ob];
        if (other.from == keep && other.to == keep &&
            other.length_px < 2.0 * width_factor * width_px) {
          drop(k.branches, static_cast<int>(ob));
          other.from = other.to = -1;
        }
      }
      ++merges;
      changed = true;
    }
  }
  if (merges == 0) return 0;
  // Compact nodes and branches.
  RoadGraph out;
  std::vector<int> node_map(g.nodes.size(), -1);
  for (size_t n = 0; n < g.nodes.size(); ++n) {
    if (g.nodes[n].branches.empty()) continue;
    node_map[n] = static_cast<int>(out.nodes.size());
    GraphNode copy = g.nodes[n];
    copy.branches.clear();
    out.nodes.push_back(copy);
  }
  for (const GraphBranch& br : g.branches) {
    if (br.from < 0) continue;
    GraphBranch copy = br;
    copy.from = node_map[br.from];
    copy.to = node_map[br.to];
    const int id = static_cast<int>(out.branches.size());
    out.nodes[copy.from].branches.push_back(id);
    out.nodes[copy.to].branches.push_back(id);
    out.branches.push_back(std::move(copy));
  }
  *graph = std::move(out);
  return merges;
}

namespace {

// `is_spur(branch, junction)`: whether an end branch hanging off `junction`
// is to be removed. Loops on one node shorter than `max_loop_px` go too, and
// those `is_spur_loop(branch)` says are no road.
template <typename SpurTest, typename LoopTest>
void PruneSpursIf(RoadGraph* graph,
                  const SpurTest& is_spur,
                  const LoopTest& is_spur_loop,
                  double min_isolated_length_px,
                  double max_loop_px) {
  RoadGraph& g = *graph;
  std::vector<uint8_t> branch_alive(g.branches.size(), 1), node_alive(g.nodes.size(), 1);
  auto detach = [&](int b) {
    branch_alive[b] = 0;
    for (int n : {g.branches[b].from, g.branches[b].to}) {
      auto& v = g.nodes[n].branches;
      auto it = std::find(v.begin(), v.end(), b);
      if (it != v.end()) v.erase(it);
    }
  };
  bool changed = true;
  while (changed) {
    changed = false;
    // Spurs: end node -- junction, shortest first, and only while the
    // junction keeps three branches: a road that driveways split into short
    // pieces must lose the driveways, not be peeled piece by piece from its
    // end.
    std::vector<int> order;
    for (size_t b = 0; b < g.branches.size(); ++b) {
      if (branch_alive[b]) order.push_back(static_cast<int>(b));
    }
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
      return g.branches[x].length_px < g.branches[y].length_px;
    });
    for (int b : order) {
      if (!branch_alive[b]) continue;
      const GraphBranch& br = g.branches[b];
      const int df = g.Degree(br.from), dt = g.Degree(br.to);
      const bool spur = (df == 1) != (dt == 1) && br.from != br.to && std::max(df, dt) >= 3;
      const bool isolated = df == 1 && dt == 1;
      // A short loop on one node is thinning's ring around a small hole in
      // the road mask (a car, a misclassified patch), not a road.
      if (br.from == br.to && (br.length_px < max_loop_px || is_spur_loop(br))) {
        detach(b);
        changed = true;
        continue;
      }
      if ((spur && is_spur(br, df == 1 ? br.to : br.from)) ||
          (isolated && br.length_px < min_isolated_length_px)) {
        const int end = df == 1 ? br.from : br.to;
        detach(b);
        node_alive[end] = 0;
        if (isolated) node_alive[br.from == end ? br.to : br.from] = 0;
        changed = true;
      }
    }
    // Merge through degree-2 nodes (not loops on themselves).
    for (size_t n = 0; n < g.nodes.size(); ++n) {
      if (!node_alive[n] || g.Degree(static_cast<int>(n)) != 2) continue;
      const int b1 = g.nodes[n].branches[0], b2 = g.nodes[n].branches[1];
      if (b1 == b2) continue;
      GraphBranch a = g.branches[b1], c = g.branches[b2];
      // Orient a to end at n and c to start at n.
      if (a.to != static_cast<int>(n)) {
        std::reverse(a.pixels.begin(), a.pixels.end());
        std::swap(a.from, a.to);
      }
      if (c.from != static_cast<int>(n)) {
        std::reverse(c.pixels.begin(), c.pixels.end());
        std::swap(c.from, c.to);
      }
      if (a.from == static_cast<int>(n) || c.to == static_cast<int>(n)) continue;
      detach(b1);
      detach(b2);
      GraphBranch merged;
      merged.from = a.from;
      merged.to = c.to;
      merged.pixels = a.pixels;
      merged.pixels.insert(merged.pixels.end(), c.pixels.begin() + 1, c.pixels.end());
      merged.length_px = PolylineLength(merged.pixels);
      const int id = static_cast<int>(g.branches.size());
      g.branches.push_back(merged);
      branch_alive.push_back(1);
      g.nodes[merged.from].branches.push_back(id);
      g.nodes[merged.to].branches.push_back(id);
      node_alive[n] = 0;
      changed = true;
    }
  }
  // Compact.
  RoadGraph out;
  std::vector<int> node_map(g.nodes.size(), -1);
  for (size_t n = 0; n < g.nodes.size(); ++n) {
    if (!node_alive[n] || g.nodes[n].branches.empty()) continue;
    node_map[n] = static_cast<int>(out.nodes.size());
    GraphNode copy = g.nodes[n];
    copy.branches.clear();
    out.nodes.push_back(copy);
  }
  for (size_t b = 0; b < g.branches.size(); ++b) {
    if (!branch_alive[b]) continue;
    GraphBranch br = g.branches[b];
    br.from = node_map[br.from];
    br.to = node_map[br.to];
    SURVEY_CHECK(br.from >= 0 && br.to >= 0);
    const int id = static_cast<int>(out.branches.size());
    out.nodes[br.from].branches.push_back(id);
    out.nodes[br.to].branches.push_back(id);
    out.branches.push_back(std::move(br));
  }
  // Kinds follow degrees after pruning.
  for (auto& n : out.nodes) {
    if (n.kind == NodeKind::kLoop) continue;
    n.kind = n.branches.size() >= 3 ? NodeKind::kJunction : NodeKind::kEnd;
  }
  *graph = std::move(out);
}

}  // namespace

void PruneSpurs(RoadGraph* graph, double min_length_px, double min_isolated_length_px) {
  PruneSpursIf(
      graph,
      [&](const GraphBranch& br, int) { return br.length_px < min_length_px; },
      [](const GraphBranch&) { return false; },
      min_isolated_length_px,
      2.0 * min_length_px);
}

void PruneSpurs(RoadGraph* graph,
                const cv::Mat& distance_px,
                const SpurRule& rule,
                double min_isolated_length_px) {
  SURVEY_CHECK(distance_px.type() == CV_32FC1);
  std::vector<float> widths;
  auto is_spur = [&](const GraphBranch& br, int junction) {
    // The junction's distance to the road edge: the part of the branch
    // inside the road it leaves is not its own.
    const cv::Point2d& j = graph->nodes[junction].position_px;
    const cv::Point jp(std::clamp(static_cast<int>(std::lround(j.x)), 0, distance_px.cols - 1),
                       std::clamp(static_cast<int>(std::lround(j.y)), 0, distance_px.rows - 1));
    const double inside = distance_px.at<float>(jp);
    const double reach = br.length_px - inside;
    if (reach < rule.min_length_px) return true;
    const bool may_be_narrow = reach < rule.max_narrow_length_px;
    if (!may_be_narrow && rule.lane_width_px <= 0.0) return false;
    widths.clear();
    int censored = 0;
    const bool forward = br.from == junction;
    double arc = 0.0;
    for (size_t k = 1; k < br.pixels.size(); ++k) {
      const cv::Point& p = br.pixels[forward ? k : br.pixels.size() - 1 - k];
      const cv::Point& q = br.pixels[forward ? k - 1 : br.pixels.size() - k];
      arc += std::hypot(p.x - q.x, p.y - q.y);
      if (arc <= inside + 1.0) continue;
      // Where the frame's border is within a road width, the road may go on
      // beyond it (a street along the border shows only part of its width,
      // and thinning centres the branch on the part inside): no width
      // reading there.
      const float d = distance_px.at<float>(p);
      const int border = std::min(std::min(p.x, distance_px.cols - 1 - p.x),
                                  std::min(p.y, distance_px.rows - 1 - p.y));
      if (border > 2.0f * d + 1.0f) {
        widths.push_back(2.0f * d);
      } else {
        ++censored;
      }
    }
    // A branch seen only along the frame's border has no width: not narrow.
    if (widths.empty()) return may_be_narrow && censored == 0;
    if (rule.lane_width_px > 0.0) {
      std::nth_element(widths.begin(), widths.begin() + widths.size() / 2, widths.end());
      if (widths[widths.size() / 2] < rule.lane_width_px) return true;
    }
    if (!may_be_narrow) return false;
    // The lower quartile, not the median: a driveway's neck still counts
    // when it opens onto a road-coloured roof or yard.
    std::nth_element(widths.begin(), widths.begin() + widths.size() / 4, widths.end());
    return widths[widths.size() / 4] < rule.min_width_px;
  };
  // A loop on one node narrower than a lane over most of its length: a
  // driveway or yard path circling a house or a roof, not a road.
  auto is_spur_loop = [&](const GraphBranch& br) {
    if (rule.lane_width_px <= 0.0 || br.pixels.empty()) return false;
    widths.clear();
    for (const cv::Point& p : br.pixels) widths.push_back(2.0f * distance_px.at<float>(p));
    std::nth_element(widths.begin(), widths.begin() + widths.size() / 2, widths.end());
    return widths[widths.size() / 2] < rule.lane_width_px;
  };
  PruneSpursIf(graph, is_spur, is_spur_loop, min_isolated_length_px, 2.0 * rule.min_length_px);
}

}  // namespace survey::roads
