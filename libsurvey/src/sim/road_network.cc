#include "road_network.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "survey/util/error.h"

namespace survey::sim::internal {
namespace {

struct Builder {
  Network net;

  int AddNode(const Vec2& p) {
    net.nodes_m.push_back(p);
    return static_cast<int>(net.nodes_m.size()) - 1;
  }
  int AddStreet(const Street& s) {
    net.streets.push_back(s);
    return static_cast<int>(net.streets.size()) - 1;
  }
  int AddEdge(int a, int b, Polyline points, int street) {
    if (points.empty()) points = {net.nodes_m[a], net.nodes_m[b]};
    SURVEY_CHECK(points.front() == net.nodes_m[a] && points.back() == net.nodes_m[b]);
    Edge e;
    e.from = a;
    e.to = b;
    e.points_m = std::move(points);
    e.street = street;
    e.first_epoch = net.streets[street].built_epoch;
    net.edges.push_back(std::move(e));
    return static_cast<int>(net.edges.size()) - 1;
  }
  int FindEdge(int a, int b) const {
    for (size_t i = 0; i < net.edges.size(); ++i) {
      const Edge& e = net.edges[i];
      if (e.removed) continue;
      if ((e.from == a && e.to == b) || (e.from == b && e.to == a)) return static_cast<int>(i);
    }
    return -1;
  }
  int Degree(int node) const {
    int d = 0;
    for (const Edge& e : net.edges) {
      if (e.removed) continue;
      d += (e.from == node) + (e.to == node);
    }
    return d;
  }
  // Splits edge `e` at arc length `s` measured from its end `from_node`;
  // returns the new node (a vertex of both halves).
  int SplitEdge(int e, int from_node, double s) {
    Edge& edge = net.edges[e];
    const double length = PolylineLength(edge.points_m);
    if (from_node == edge.to) s = length - s;
    Polyline points = edge.points_m;
    const int k = InsertVertexAt(&points, s);
    const int node = AddNode(points[k]);
    Edge second = net.edges[e];
    second.from = node;
    second.points_m.assign(points.begin() + k, points.end());
    Edge& first = net.edges[e];
    first.to = node;
    first.points_m.assign(points.begin(), points.begin() + k + 1);
    first.bulb_radius_m = 0.0;
    net.edges.push_back(second);
    return node;
  }
};

Vec2 EndDirection(const Polyline& line, bool from_start) {
  const double len = PolylineLength(line);
  const double s = std::min(kBranchDirectionLength_m, len);
  if (from_start) return Normalized(PointAt(line, s) - line.front());
  return Normalized(PointAt(line, len - s) - line.back());
}

double AzimuthDeg(const Vec2& d) { return survey::AzimuthDeg(d.x, d.y); }

Street MakeStreet(Rng& rng, double width_m, int built_epoch) {
  Street s;
  s.width_m = std::round(width_m * 10.0) / 10.0;
  s.built_epoch = built_epoch;
  s.asphalt_grey = rng.Uniform(88.0, 124.0);
  const double warm = rng.Uniform(-1.0, 1.0);
  s.asphalt_tint = cv::Vec3d(
      3.0 * warm + rng.Uniform(-1.5, 1.5), 0.8 * warm, -3.0 * warm + rng.Uniform(-1.5, 1.5));
  if (s.width_m >= 9.5) {
    s.markings = Markings::kCentreAndEdges;
  } else if (s.width_m >= 7.5) {
    s.markings = Markings::kCentreDashes;
  }
  s.yellow_centre = rng.Chance(0.3);
  s.sidewalks = rng.Chance(0.55);
  s.street_trees = rng.Chance(0.45);
  return s;
}

// Everything one layout attempt needs.
class LayoutAttempt {
 public:
  LayoutAttempt(const SceneOptions& o, uint64_t seed) : o_(o), rng_(seed) {}

  Network Run();

 private:
  Vec2 ToLocal(double u, double v) const { return centre_ + Rotate(Vec2(u, v), theta_); }
  bool InsideScene(const Vec2& p, double margin) const {
    return p.x >= margin && p.x <= o_.width_m - margin && p.y <= -margin &&
           p.y >= -o_.height_m + margin;
  }
  double LineU(int i, double v) const {
    double u = us_[i];
    if (i == wavy_line_) u += wave_amp_ * std::sin(2.0 * kPi * v / wave_len_ + wave_phase_);
    return u;
  }
  // Lattice node of (vertical line i, horizontal line j); on the dual line
  // `side` > 0 picks the north carriageway, < 0 the south one.
  int Node(int i, int j, int side) const {
    if (j == dual_line_) return side > 0 ? north_[i] : south_[i];
    return nodes_[static_cast<size_t>(i) * nv_ + j];
  }
  bool CellInside(int i, int j, int ni, int nj, double margin) const {
    for (int a = i; a <= i + ni; ++a) {
      for (int b = j; b <= j + nj; ++b) {
        if (a < 0 || b < 0 || a >= nu_ || b >= nv_) return false;
        if (!InsideScene(ToLocal(us_[a], vs_[b]), margin)) return false;
      }
    }
    return true;
  }
  Polygon CellPolygon(int i, int j, int ni, int nj) const {
    return {b_.net.nodes_m[Node(i, j, +1)],
            b_.net.nodes_m[Node(i + ni, j, +1)],
            b_.net.nodes_m[Node(i + ni, j + nj, -1)],
            b_.net.nodes_m[Node(i, j + nj, -1)]};
  }

  void ChooseRegions();
  void BuildLattice();
  void BuildCurvedQuarter();
  bool TryCurvedQuarter(int variant);
  void BuildPark();
  void RemoveRandomEdges();
  void AddStructuralChanges();
  void ClipToSurroundings();
  void CompactEdges();

  const SceneOptions& o_;
  Rng rng_;
  Builder b_;
  Vec2 centre_;
  double theta_ = 0.0;
  double block_ = 0.0;
  int nu_ = 0, nv_ = 0;
  std::vector<double> us_, vs_;
  std::vector<int> nodes_, north_, south_;
  std::vector<int> vertical_street_, horizontal_street_;
  std::vector<bool> median_crossing_;
  int dual_line_ = -1;
  int dual_north_street_ = -1, dual_south_street_ = -1;
  double dual_sep_m_ = 0.0;
  int wavy_line_ = -1;
  double wave_amp_ = 0.0, wave_len_ = 1.0, wave_phase_ = 0.0;
  int quarter_i_ = -1, quarter_j_ = -1;  // 2x2 cells of curved streets
  int park_i_ = -1, park_j_ = -1, park_ni_ = 0, park_nj_ = 0;
  std::vector<int> special_nodes_;  // not to be removed or split
  std::vector<std::pair<int, int>> used_cells_;
};

void LayoutAttempt::ChooseRegions() {
  // Curved quarter: 2x2 cells inside the scene.
  std::vector<std::pair<int, int>> quarters;
  if (o_.curved_streets || o_.cul_de_sacs) {
    for (int i = 0; i + 2 < nu_; ++i) {
      for (int j = 0; j + 2 < nv_; ++j) {
        if (CellInside(i, j, 2, 2, 12.0)) quarters.emplace_back(i, j);
      }
    }
  }
  // Dual carriageway: a horizontal line crossing the scene, not inside the
  // quarter.
  std::vector<int> duals;
  if (o_.dual_carriageway) {
    for (int j = 0; j < nv_; ++j) {
      if (InsideScene(ToLocal(0.0, vs_[j]), 45.0)) duals.push_back(j);
    }
  }
  std::vector<std::pair<int, std::pair<int, int>>> combos;
  for (const auto& q : quarters) {
    for (int d : duals) {
      if (d != q.second + 1) combos.push_back({d, q});
    }
  }
  if (!combos.empty()) {
    // Prefer a dual line off the quarter's boundary.
    std::vector<std::pair<int, std::pair<int, int>>> off;
    for (const auto& c : combos) {
      if (c.first != c.second.second && c.first != c.second.second + 2) off.push_back(c);
    }
    const auto& pool = !off.empty() && rng_.Chance(0.8) ? off : combos;
    const auto& c = pool[rng_.Int(0, static_cast<int>(pool.size()) - 1)];
    dual_line_ = c.first;
    quarter_i_ = c.second.first;
    quarter_j_ = c.second.second;
  } else if (!quarters.empty()) {
    const auto& q = quarters[rng_.Int(0, static_cast<int>(quarters.size()) - 1)];
    quarter_i_ = q.first;
    quarter_j_ = q.second;
  } else if (!duals.empty()) {
    dual_line_ = duals[rng_.Int(0, static_cast<int>(duals.size()) - 1)];
  }
  if (quarter_i_ >= 0) {
    for (int a = 0; a < 2; ++a) {
      for (int c = 0; c < 2; ++c) used_cells_.emplace_back(quarter_i_ + a, quarter_j_ + c);
    }
  }
  auto cell_used = [&](int i, int j) {
    return std::find(used_cells_.begin(), used_cells_.end(), std::make_pair(i, j)) !=
           used_cells_.end();
  };
  // Park with the lake: two cells (not split by the dual line), else one.
  if (o_.water) {
    struct Candidate {
      int i, j, ni, nj;
    };
    std::vector<Candidate> two, one;
    for (int i = 0; i < nu_; ++i) {
      for (int j = 0; j < nv_; ++j) {
        if (cell_used(i, j)) continue;
        if (CellInside(i, j, 1, 1, 12.0)) one.push_back({i, j, 1, 1});
        if (!cell_used(i + 1, j) && CellInside(i, j, 2, 1, 12.0)) two.push_back({i, j, 2, 1});
        if (!cell_used(i, j + 1) && j + 1 != dual_line_ && CellInside(i, j, 1, 2, 12.0)) {
          two.push_back({i, j, 1, 2});
        }
      }
    }
    const auto& pool = !two.empty() ? two : one;
    if (!pool.empty()) {
      const Candidate& c = pool[rng_.Int(0, static_cast<int>(pool.size()) - 1)];
      park_i_ = c.i;
      park_j_ = c.j;
      park_ni_ = c.ni;
      park_nj_ = c.nj;
      for (int a = 0; a < c.ni; ++a) {
        for (int d = 0; d < c.nj; ++d) used_cells_.emplace_back(c.i + a, c.j + d);
      }
    }
  }
  // A gently waving street: a vertical line clear of the quarter and park.
  if (o_.curved_streets) {
    std::vector<int> lines;
    for (int i = 0; i < nu_; ++i) {
      if (quarter_i_ >= 0 && i >= quarter_i_ && i <= quarter_i_ + 2) continue;
      if (park_i_ >= 0 && i >= park_i_ && i <= park_i_ + park_ni_) continue;
      if (InsideScene(ToLocal(us_[i], 0.0), 40.0)) lines.push_back(i);
    }
    if (!lines.empty()) {
      wavy_line_ = lines[rng_.Int(0, static_cast<int>(lines.size()) - 1)];
      wave_amp_ = rng_.Uniform(6.0, 10.0);
      wave_len_ = rng_.Uniform(1.8, 2.6) * block_;
      wave_phase_ = rng_.Uniform(0.0, 2.0 * kPi);
    }
  }
}

void LayoutAttempt::BuildLattice() {
  const double min_w = 6.5;
  // Street widths: one collector in each direction, the rest local streets.
  // Vertical streets meet the dual carriageway and stay <= 10 m so that the
  // median (and the junction spacing across it) stays moderate.
  const int collector_v = rng_.Int(0, nu_ - 1);
  const int collector_h = rng_.Int(0, nv_ - 1);
  double max_vertical_w = 0.0;
  for (int i = 0; i < nu_; ++i) {
    const double w = i == collector_v ? rng_.Uniform(9.5, 10.0) : rng_.Uniform(min_w, 9.0);
    Street s = MakeStreet(rng_, w, 0);
    s.curved = i == wavy_line_;
    vertical_street_.push_back(b_.AddStreet(s));
    max_vertical_w = std::max(max_vertical_w, s.width_m);
  }
  for (int j = 0; j < nv_; ++j) {
    const double w = j == collector_h ? rng_.Uniform(10.0, 12.0) : rng_.Uniform(min_w, 9.0);
    horizontal_street_.push_back(b_.AddStreet(MakeStreet(rng_, w, 0)));
  }
  if (dual_line_ >= 0) {
    const double w = rng_.Uniform(7.0, 8.0);
    for (int k = 0; k < 2; ++k) {
      Street s = MakeStreet(rng_, w, 0);
      s.width_m = std::round(w * 10.0) / 10.0;
      s.dual_carriageway = true;
      s.markings = Markings::kCarriageway;
      s.sidewalks = false;
      s.street_trees = false;
      s.yellow_centre = false;
      (k == 0 ? dual_north_street_ : dual_south_street_) = b_.AddStreet(s);
    }
    const double wd = b_.net.streets[dual_north_street_].width_m;
    dual_sep_m_ = std::max({2.0 * max_vertical_w + 1.0,
                            max_vertical_w + kStreetClearance_m + 1.5,
                            wd + kStreetClearance_m + 1.5});
    const double reach = us_.back() - us_.front();
    b_.net.median_m = {ToLocal(us_.front() - reach, vs_[dual_line_]),
                       ToLocal(us_.back() + reach, vs_[dual_line_])};
    b_.net.median_width_m = dual_sep_m_ - wd;
  }
  // Nodes.
  nodes_.assign(static_cast<size_t>(nu_) * nv_, -1);
  north_.assign(nu_, -1);
  south_.assign(nu_, -1);
  for (int i = 0; i < nu_; ++i) {
    for (int j = 0; j < nv_; ++j) {
      if (j == dual_line_) {
        const double vn = vs_[j] + 0.5 * dual_sep_m_, vsouth = vs_[j] - 0.5 * dual_sep_m_;
        north_[i] = b_.AddNode(ToLocal(LineU(i, vn), vn));
        south_[i] = b_.AddNode(ToLocal(LineU(i, vsouth), vsouth));
        continue;
      }
      double du = 0.0, dv = 0.0;
      if (i != wavy_line_) {
        du = rng_.Uniform(-2.5, 2.5);
        dv = rng_.Uniform(-2.5, 2.5);
      }
      nodes_[static_cast<size_t>(i) * nv_ + j] =
          b_.AddNode(ToLocal(LineU(i, vs_[j] + dv) + du, vs_[j] + dv));
    }
  }
  // Horizontal edges.
  for (int j = 0; j < nv_; ++j) {
    for (int i = 0; i + 1 < nu_; ++i) {
      if (j == dual_line_) {
        b_.AddEdge(north_[i], north_[i + 1], {}, dual_north_street_);
        b_.AddEdge(south_[i], south_[i + 1], {}, dual_south_street_);
      } else {
        b_.AddEdge(Node(i, j, 0), Node(i + 1, j, 0), {}, horizontal_street_[j]);
      }
    }
  }
  // Vertical edges, through the median where the street crosses.
  median_crossing_.assign(nu_, false);
  for (int i = 0; i < nu_; ++i) median_crossing_[i] = rng_.Chance(0.55);
  auto vertical_points = [&](int a, int c) -> Polyline {
    if (wavy_line_ < 0) return {};
    const Vec2 pa = b_.net.nodes_m[a], pc = b_.net.nodes_m[c];
    // v of the two ends in the grid frame.
    const double va = Rotate(pa - centre_, -theta_).y, vc = Rotate(pc - centre_, -theta_).y;
    const int n = std::max(2, static_cast<int>(std::ceil(std::abs(vc - va) / 2.0)));
    Polyline line{pa};
    for (int k = 1; k < n; ++k) {
      const double v = va + (vc - va) * k / n;
      line.push_back(ToLocal(LineU(wavy_line_, v), v));
    }
    line.push_back(pc);
    return line;
  };
  for (int i = 0; i < nu_; ++i) {
    std::vector<int> stations;
    std::vector<bool> is_median;  // edge from stations[k] to stations[k+1]
    for (int j = 0; j < nv_; ++j) {
      if (j == dual_line_) {
        stations.push_back(south_[i]);
        stations.push_back(north_[i]);
      } else {
        stations.push_back(Node(i, j, 0));
      }
    }
    for (size_t k = 0; k + 1 < stations.size(); ++k) {
      const int a = stations[k], c = stations[k + 1];
      const bool median = dual_line_ >= 0 && a == south_[i] && c == north_[i];
      if (median && !median_crossing_[i]) continue;
      b_.AddEdge(a, c, i == wavy_line_ ? vertical_points(a, c) : Polyline{}, vertical_street_[i]);
    }
  }
  if (dual_line_ >= 0) {
    for (int i = 0; i < nu_; ++i) {
      special_nodes_.push_back(north_[i]);
      special_nodes_.push_back(south_[i]);
    }
  }
}

bool LayoutAttempt::TryCurvedQuarter(int variant) {
  const int i = quarter_i_, j = quarter_j_;
  // Corners SW, SE, NE, NW and side midpoints S, E, N, W (grid frame).
  const int c[4] = {Node(i, j, +1), Node(i + 2, j, +1), Node(i + 2, j + 2, -1), Node(i, j + 2, -1)};
  const int m[4] = {
      Node(i + 1, j, +1), Node(i + 2, j + 1, 0), Node(i + 1, j + 2, -1), Node(i, j + 1, 0)};
  const int centre = Node(i + 1, j + 1, 0);
  const auto& nodes = b_.net.nodes_m;
  Vec2 region_centre(0, 0);
  for (int k = 0; k < 4; ++k) region_centre += 0.25 * nodes[c[k]];
  for (int k = 0; k < 4; ++k) {
    const int e = b_.FindEdge(centre, m[k]);
    if (e >= 0) b_.net.edges[e].removed = true;
  }
  auto inward = [&](int node_a, int node_b, const Vec2& at) {
    Vec2 n = LeftNormal(Normalized(nodes[node_b] - nodes[node_a]));
    if (Dot(n, region_centre - at) < 0.0) n = -n;
    return n;
  };
  auto split = [&](int node_a, int node_b, double t, Vec2* at, Vec2* normal) -> int {
    const int e = b_.FindEdge(node_a, node_b);
    if (e < 0) return -1;
    const double len = PolylineLength(b_.net.edges[e].points_m);
    const int n = b_.SplitEdge(e, node_a, t * len);
    *at = b_.net.nodes_m[n];
    *normal = inward(node_a, node_b, *at);
    return n;
  };
  const int west = (3 + variant) % 4, north = (2 + variant) % 4;
  const int bulge_corner = c[(1 + variant) % 4];
  const bool dual_s = dual_line_ == j, dual_n = dual_line_ == j + 2;
  auto side_is_dual = [&](int side) { return (side == 0 && dual_s) || (side == 2 && dual_n); };
  if (side_is_dual(west) || side_is_dual(north)) return false;

  Vec2 p, np, q, nq;
  const int node_p = split(m[west], c[(west + 1) % 4], rng_.Uniform(0.3, 0.6), &p, &np);
  const int node_q = split(c[north], m[north], rng_.Uniform(0.4, 0.7), &q, &nq);
  if (node_p < 0 || node_q < 0) return false;
  // Without curved streets the "crescent" is a straight diagonal.
  const double dist = o_.curved_streets ? Norm(q - p) : 0.0;
  Street crescent_street = MakeStreet(rng_, rng_.Uniform(6.5, 8.0), 0);
  crescent_street.curved = o_.curved_streets;
  const int crescent_street_id = b_.AddStreet(crescent_street);
  const int crescent = b_.AddEdge(node_p,
                                  node_q,
                                  CubicBezier(p,
                                              p + rng_.Uniform(0.45, 0.6) * dist * np,
                                              q + rng_.Uniform(0.45, 0.6) * dist * nq,
                                              q,
                                              2.0),
                                  crescent_street_id);
  if (o_.cul_de_sacs) {
    // Cul-de-sac off the crescent, towards the corner it bulges to.
    const Polyline& arc = b_.net.edges[crescent].points_m;
    const double len = PolylineLength(arc);
    // Snap to a vertex so the junction is one of the arc's samples.
    const double s_target = rng_.Uniform(0.4, 0.6) * len;
    double s = 0.0, best_s = 0.0;
    for (size_t k = 1; k + 1 < arc.size(); ++k) {
      s += Norm(arc[k] - arc[k - 1]);
      if (std::abs(s - s_target) < std::abs(best_s - s_target)) best_s = s;
    }
    const Vec2 at = PointAt(arc, best_s);
    Vec2 dir = LeftNormal(TangentAt(arc, best_s));
    if (Dot(dir, nodes[bulge_corner] - at) < 0.0) dir = -dir;
    dir = Rotate(dir, rng_.Uniform(-12.0, 12.0) * kRadPerDeg);
    const int node_a = b_.SplitEdge(crescent, node_p, best_s);
    const Vec2 end = b_.net.nodes_m[node_a] + rng_.Uniform(38.0, 55.0) * dir;
    const int node_end = b_.AddNode(end);
    const int street = b_.AddStreet(MakeStreet(rng_, rng_.Uniform(6.0, 7.0), 0));
    const int e = b_.AddEdge(node_a, node_end, {}, street);
    b_.net.edges[e].bulb_radius_m = std::round(rng_.Uniform(8.0, 10.5) * 10.0) / 10.0;

    // Y-fork: a stem from the far sides, splitting into two cul-de-sacs.
    Vec2 st, ns;
    int node_s = -1;
    if (rng_.Chance(0.5) && !side_is_dual(north)) {
      node_s = split(m[north], c[(north + 1) % 4], rng_.Uniform(0.35, 0.6), &st, &ns);
    } else if (!side_is_dual(west)) {
      node_s = split(c[west], m[west], rng_.Uniform(0.4, 0.65), &st, &ns);
    }
    if (node_s < 0) return false;
    const int fork_street = b_.AddStreet(MakeStreet(rng_, rng_.Uniform(6.0, 7.2), 0));
    const Vec2 fork = st + rng_.Uniform(26.0, 36.0) * ns;
    const int node_f = b_.AddNode(fork);
    b_.AddEdge(node_s, node_f, {}, fork_street);
    for (int k = 0; k < 2; ++k) {
      const double angle = (k == 0 ? 1.0 : -1.0) * rng_.Uniform(36.0, 48.0) * kRadPerDeg;
      const Vec2 tip = fork + rng_.Uniform(28.0, 42.0) * Rotate(ns, angle);
      const int node_t = b_.AddNode(tip);
      const int eb = b_.AddEdge(node_f, node_t, {}, fork_street);
      b_.net.edges[eb].bulb_radius_m = std::round(rng_.Uniform(8.0, 10.0) * 10.0) / 10.0;
    }
  }
  return true;
}

void LayoutAttempt::BuildCurvedQuarter() {
  if (quarter_i_ < 0) return;
  for (int attempt = 0; attempt < 40; ++attempt) {
    const Builder saved = b_;
    // Variants whose used sides are not on the dual carriageway.
    std::vector<int> variants;
    for (int v = 0; v < 4; ++v) {
      const int west = (3 + v) % 4, north = (2 + v) % 4;
      const bool dual_s = dual_line_ == quarter_j_, dual_n = dual_line_ == quarter_j_ + 2;
      if ((west == 0 && dual_s) || (west == 2 && dual_n) || (north == 0 && dual_s) ||
          (north == 2 && dual_n)) {
        continue;
      }
      variants.push_back(v);
    }
    const bool built =
        TryCurvedQuarter(variants[rng_.Int(0, static_cast<int>(variants.size()) - 1)]);
    if (built && CheckNetwork(b_.net, o_.years).empty()) {
      const int i = quarter_i_, j = quarter_j_;
      b_.net.special_areas.push_back(CellPolygon(i, j, 2, 2));
      for (int a = 0; a <= 2; ++a) {
        for (int c = 0; c <= 2; ++c) {
          special_nodes_.push_back(Node(i + a, j + c, c == 0 ? +1 : -1));
        }
      }
      return;
    }
    b_ = saved;
  }
  // No valid quarter: keep the plain grid cells.
  quarter_i_ = -1;
}

void LayoutAttempt::BuildPark() {
  if (park_i_ < 0) return;
  const Polygon area = CellPolygon(park_i_, park_j_, park_ni_, park_nj_);
  if (park_ni_ == 2) {
    const int e = b_.FindEdge(Node(park_i_ + 1, park_j_, +1), Node(park_i_ + 1, park_j_ + 1, -1));
    if (e >= 0) b_.net.edges[e].removed = true;
  } else if (park_nj_ == 2) {
    const int e = b_.FindEdge(Node(park_i_, park_j_ + 1, 0), Node(park_i_ + 1, park_j_ + 1, 0));
    if (e >= 0) b_.net.edges[e].removed = true;
  }
  b_.net.water_area = area;
  b_.net.no_house_areas.push_back(area);
  b_.net.special_areas.push_back(area);
  for (int a = 0; a <= park_ni_; ++a) {
    for (int c = 0; c <= park_nj_; ++c) {
      special_nodes_.push_back(Node(park_i_ + a, park_j_ + c, c == 0 ? +1 : -1));
    }
  }
}

void LayoutAttempt::RemoveRandomEdges() {
  auto plain = [&](int node) {
    return std::find(special_nodes_.begin(), special_nodes_.end(), node) == special_nodes_.end() &&
           InsideScene(b_.net.nodes_m[node], 5.0);
  };
  std::vector<int> candidates;
  for (size_t e = 0; e < b_.net.edges.size(); ++e) {
    const Edge& edge = b_.net.edges[e];
    if (edge.removed || b_.net.streets[edge.street].dual_carriageway) continue;
    if (!plain(edge.from) || !plain(edge.to)) continue;
    candidates.push_back(static_cast<int>(e));
  }
  // Fisher-Yates with our generator.
  for (int k = static_cast<int>(candidates.size()) - 1; k > 0; --k) {
    std::swap(candidates[k], candidates[rng_.Int(0, k)]);
  }
  // One grid street removed from the second epoch on (chosen first, so that
  // there always is one), then a few removed for good (X becomes T).
  size_t next = 0;
  if (o_.years >= 2) {
    for (; next < candidates.size(); ++next) {
      Edge& edge = b_.net.edges[candidates[next]];
      if (b_.Degree(edge.from) == 4 && b_.Degree(edge.to) == 4) {
        edge.last_epoch = 0;
        special_nodes_.push_back(edge.from);
        special_nodes_.push_back(edge.to);
        ++next;
        break;
      }
    }
  }
  const double cells = o_.width_m * o_.height_m / (block_ * block_);
  const int n_remove = static_cast<int>(std::round(cells / 6.0));
  int removed = 0;
  for (; next < candidates.size() && removed < n_remove; ++next) {
    Edge& edge = b_.net.edges[candidates[next]];
    if (edge.last_epoch < kForever) continue;
    if (std::find(special_nodes_.begin(), special_nodes_.end(), edge.from) !=
            special_nodes_.end() ||
        std::find(special_nodes_.begin(), special_nodes_.end(), edge.to) != special_nodes_.end()) {
      continue;
    }
    if (b_.Degree(edge.from) == 4 && b_.Degree(edge.to) == 4) {
      edge.removed = true;
      special_nodes_.push_back(edge.from);
      special_nodes_.push_back(edge.to);
      ++removed;
    }
  }
}

void LayoutAttempt::AddStructuralChanges() {
  if (o_.years < 2) return;
  auto cell_used = [&](int i, int j) {
    return std::find(used_cells_.begin(), used_cells_.end(), std::make_pair(i, j)) !=
           used_cells_.end();
  };
  std::vector<std::pair<int, int>> cells;
  for (int i = 0; i + 1 < nu_; ++i) {
    for (int j = 0; j + 1 < nv_; ++j) {
      if (!cell_used(i, j) && CellInside(i, j, 1, 1, 15.0)) cells.emplace_back(i, j);
    }
  }
  for (int k = static_cast<int>(cells.size()) - 1; k > 0; --k) {
    std::swap(cells[k], cells[rng_.Int(0, k)]);
  }
  size_t next = 0;
  for (int epoch = 1; epoch < o_.years; ++epoch) {
    for (; next < cells.size(); ++next) {
      const int i = cells[next].first, j = cells[next].second;
      const Builder saved = b_;
      // Sides as (from, to) node pairs: south, north, west, east.
      const int sw = Node(i, j, +1), se = Node(i + 1, j, +1);
      const int ne = Node(i + 1, j + 1, -1), nw = Node(i, j + 1, -1);
      // A north-south connector joins the south and north sides, an east-west
      // one the west and east sides; a cul-de-sac starts from side a.
      const bool north_south = rng_.Chance(0.5);
      const int a0 = sw, a1 = north_south ? se : nw;
      const int b0 = north_south ? nw : se, b1 = ne;
      const int ea = b_.FindEdge(a0, a1), eb = b_.FindEdge(b0, b1);
      auto permanent = [&](int e) {
        return e >= 0 && b_.net.edges[e].first_epoch == 0 && b_.net.edges[e].last_epoch == kForever;
      };
      if (!permanent(ea) || !permanent(eb)) continue;
      const bool through = rng_.Chance(0.5) || !o_.cul_de_sacs;
      const int street = b_.AddStreet(MakeStreet(rng_, rng_.Uniform(6.0, 7.5), epoch));
      const double la = PolylineLength(b_.net.edges[ea].points_m);
      const int na = b_.SplitEdge(ea, a0, rng_.Uniform(0.4, 0.6) * la);
      if (through) {
        const double lb = PolylineLength(b_.net.edges[eb].points_m);
        const int nb = b_.SplitEdge(eb, b0, rng_.Uniform(0.4, 0.6) * lb);
        b_.AddEdge(na, nb, {}, street);
      } else {
        const Vec2 pa = b_.net.nodes_m[na];
        Vec2 dir = LeftNormal(Normalized(b_.net.nodes_m[a1] - b_.net.nodes_m[a0]));
        const Vec2 cell_centre = 0.25 * (b_.net.nodes_m[sw] + b_.net.nodes_m[se] +
                                         b_.net.nodes_m[ne] + b_.net.nodes_m[nw]);
        if (Dot(dir, cell_centre - pa) < 0.0) dir = -dir;
        const double depth = 2.0 * Norm(cell_centre - pa);
        const int nt = b_.AddNode(pa + rng_.Uniform(0.5, 0.6) * depth * dir);
        const int e = b_.AddEdge(na, nt, {}, street);
        b_.net.edges[e].bulb_radius_m = std::round(rng_.Uniform(8.0, 10.0) * 10.0) / 10.0;
      }
      if (CheckNetwork(b_.net, o_.years).empty()) {
        used_cells_.emplace_back(i, j);
        ++next;
        break;
      }
      b_ = saved;
    }
  }
}

void LayoutAttempt::ClipToSurroundings() {
  const Box box{-kOutsideMargin_m,
                -o_.height_m - kOutsideMargin_m,
                o_.width_m + kOutsideMargin_m,
                kOutsideMargin_m};
  const size_t n = b_.net.edges.size();
  for (size_t k = 0; k < n; ++k) {
    if (b_.net.edges[k].removed) continue;
    const Edge edge = b_.net.edges[k];
    const std::vector<Polyline> pieces = ClipPolylineToBox(edge.points_m, box);
    if (pieces.size() == 1 && pieces[0] == edge.points_m) continue;
    b_.net.edges[k].removed = true;
    for (const Polyline& piece : pieces) {
      Edge e = edge;
      e.points_m = piece;
      e.from = piece.front() == edge.points_m.front() ? edge.from : b_.AddNode(piece.front());
      const bool keeps_end = piece.back() == edge.points_m.back();
      e.to = keeps_end ? edge.to : b_.AddNode(piece.back());
      if (!keeps_end) e.bulb_radius_m = 0.0;
      b_.net.edges.push_back(e);
    }
  }
}

void LayoutAttempt::CompactEdges() {
  // Keep the order (and so determinism); list the edges removed later.
  std::vector<Edge> kept;
  for (const Edge& e : b_.net.edges) {
    if (!e.removed) kept.push_back(e);
  }
  b_.net.edges = std::move(kept);
  b_.net.removed_edges.clear();
  for (size_t k = 0; k < b_.net.edges.size(); ++k) {
    if (b_.net.edges[k].last_epoch < kForever) b_.net.removed_edges.push_back(static_cast<int>(k));
  }
}

Network LayoutAttempt::Run() {
  block_ = o_.block_size_m;
  centre_ = Vec2(0.5 * o_.width_m, -0.5 * o_.height_m);
  theta_ = rng_.Uniform(-1.0, 1.0) * o_.max_grid_rotation_deg * kRadPerDeg;
  if (rng_.Chance(0.5)) theta_ += 0.5 * kPi;  // dual carriageway east-west or north-south
  const double reach =
      0.5 * std::hypot(o_.width_m + 2.0 * kOutsideMargin_m, o_.height_m + 2.0 * kOutsideMargin_m) +
      block_;
  const int n = static_cast<int>(std::ceil(2.0 * reach / block_)) + 1;
  nu_ = nv_ = n;
  const double phase_u = rng_.Uniform(0.0, block_), phase_v = rng_.Uniform(0.0, block_);
  for (int i = 0; i < n; ++i) {
    us_.push_back(-reach + phase_u + i * block_ + rng_.Uniform(-0.05, 0.05) * block_);
    vs_.push_back(-reach + phase_v + i * block_ + rng_.Uniform(-0.05, 0.05) * block_);
  }
  ChooseRegions();
  BuildLattice();
  ClipToSurroundings();
  BuildPark();
  BuildCurvedQuarter();
  RemoveRandomEdges();
  AddStructuralChanges();
  CompactEdges();
  b_.net.grid_rotation_rad = theta_;
  return b_.net;
}

// Which required features an epoch-0 graph has, one bit each.
int FeatureMask(const Network& net, const SceneOptions& o) {
  const EpochGraph g = BuildEpochGraph(net, 0, o);
  int mask = 0;
  for (const TruthJunction& j : g.junctions) {
    if (j.kind == JunctionKind::kT) mask |= 1;
    if (j.kind == JunctionKind::kX) mask |= 2;
    if (j.kind == JunctionKind::kY) mask |= 4;
  }
  for (const TruthRoad& r : g.roads) {
    if (r.bulb_radius_m > 0.0) mask |= 8;
    if (r.dual_carriageway) mask |= 16;
    if (net.streets[r.street_id].curved) mask |= 32;
  }
  return mask;
}

}  // namespace

JunctionKind ClassifyJunction(const std::vector<double>& az) {
  if (az.size() == 4) return JunctionKind::kX;
  if (az.size() != 3) return JunctionKind::kOther;
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      if (AngleDifferenceDeg(az[a], az[b]) >= 180.0 - kCollinearTolerance_deg)
        return JunctionKind::kT;
    }
  }
  return JunctionKind::kY;
}

std::string CheckNetwork(const Network& net, int epochs) {
  const auto& edges = net.edges;
  const auto& nodes = net.nodes_m;
  for (size_t k = 0; k < edges.size(); ++k) {
    const Edge& e = edges[k];
    if (e.removed) continue;
    if (e.points_m.size() > 2 && MinRadiusOfCurvature(e.points_m) < kMinRadiusOfCurvature_m) {
      return StrCat("edge ", k, ": radius of curvature below ", kMinRadiusOfCurvature_m, " m");
    }
  }
  // Clearances between edges that exist together and do not meet.
  std::vector<Box> boxes(edges.size());
  for (size_t k = 0; k < edges.size(); ++k) boxes[k] = BoundsOf(edges[k].points_m);
  for (size_t a = 0; a < edges.size(); ++a) {
    const Edge& ea = edges[a];
    if (ea.removed) continue;
    const Street& sa = net.streets[ea.street];
    for (size_t b = a + 1; b < edges.size(); ++b) {
      const Edge& eb = edges[b];
      if (eb.removed) continue;
      if (ea.last_epoch < eb.first_epoch || eb.last_epoch < ea.first_epoch) continue;
      const Street& sb = net.streets[eb.street];
      const double reach = 0.5 * (sa.width_m + sb.width_m) + kStreetClearance_m +
                           std::max(ea.bulb_radius_m, eb.bulb_radius_m);
      if (!boxes[a].Overlaps(boxes[b], reach)) continue;
      const bool share =
          ea.from == eb.from || ea.from == eb.to || ea.to == eb.from || ea.to == eb.to;
      if (!share && !(sa.dual_carriageway && sb.dual_carriageway)) {
        const double d = DistancePolylinePolyline(ea.points_m, eb.points_m);
        if (d < 0.5 * (sa.width_m + sb.width_m) + kStreetClearance_m) {
          return StrCat("edges ", a, " and ", b, " too close (", d, " m)");
        }
      }
      for (int pass = 0; pass < 2; ++pass) {
        const Edge& bulb = pass == 0 ? ea : eb;
        const Edge& other = pass == 0 ? eb : ea;
        const Street& so = net.streets[other.street];
        if (bulb.bulb_radius_m <= 0.0) continue;
        const Vec2 c = nodes[bulb.to];
        double d = DistancePointPolyline(c, other.points_m) - bulb.bulb_radius_m;
        double need = 0.5 * so.width_m + kStreetClearance_m;
        if (other.bulb_radius_m > 0.0) {
          d = std::min(d, Norm(c - nodes[other.to]) - bulb.bulb_radius_m - other.bulb_radius_m);
        }
        if (d < need) return StrCat("cul-de-sac of edge ", (pass == 0 ? a : b), " too close");
      }
    }
  }
  // Junction rules per epoch.
  for (int epoch = 0; epoch < epochs; ++epoch) {
    std::vector<std::vector<int>> incident(nodes.size());
    for (size_t k = 0; k < edges.size(); ++k) {
      if (!edges[k].ActiveIn(epoch)) continue;
      incident[edges[k].from].push_back(static_cast<int>(k));
      incident[edges[k].to].push_back(static_cast<int>(k));
    }
    std::vector<int> junctions;
    std::vector<double> max_width(nodes.size(), 0.0);
    for (size_t n = 0; n < nodes.size(); ++n) {
      const auto& inc = incident[n];
      if (inc.size() == 2) {
        const Street& s0 = net.streets[edges[inc[0]].street];
        const Street& s1 = net.streets[edges[inc[1]].street];
        if (s0.width_m != s1.width_m || s0.dual_carriageway != s1.dual_carriageway) {
          return StrCat("node ", n, ": two streets meet end to end in epoch ", epoch);
        }
      }
      if (inc.size() < 3) continue;
      junctions.push_back(static_cast<int>(n));
      std::vector<double> az;
      for (int k : inc) {
        const Edge& e = edges[k];
        max_width[n] = std::max(max_width[n], net.streets[e.street].width_m);
        if (e.from == static_cast<int>(n)) az.push_back(AzimuthDeg(EndDirection(e.points_m, true)));
        if (e.to == static_cast<int>(n)) az.push_back(AzimuthDeg(EndDirection(e.points_m, false)));
      }
      for (size_t a = 0; a < az.size(); ++a) {
        for (size_t b = a + 1; b < az.size(); ++b) {
          if (AngleDifferenceDeg(az[a], az[b]) < kMinBranchSeparation_deg) {
            return StrCat("node ", n, ": branches too close in angle");
          }
        }
      }
    }
    for (size_t a = 0; a < junctions.size(); ++a) {
      for (size_t b = a + 1; b < junctions.size(); ++b) {
        const int na = junctions[a], nb = junctions[b];
        const double need = 2.0 * std::max(max_width[na], max_width[nb]);
        if (Norm(nodes[na] - nodes[nb]) < need) {
          return StrCat("junctions ", na, " and ", nb, " closer than 2 road widths");
        }
      }
    }
  }
  return "";
}

EpochGraph BuildEpochGraph(const Network& net, int epoch, const SceneOptions& o) {
  EpochGraph g;
  const auto& edges = net.edges;
  const size_t n_nodes = net.nodes_m.size();
  std::vector<std::vector<int>> incident(n_nodes);
  for (size_t k = 0; k < edges.size(); ++k) {
    if (!edges[k].ActiveIn(epoch)) continue;
    incident[edges[k].from].push_back(static_cast<int>(k));
    incident[edges[k].to].push_back(static_cast<int>(k));
  }
  auto far_end = [&](int e, int node) {
    return edges[e].from == node ? edges[e].to : edges[e].from;
  };
  // Chains through degree-2 nodes.
  std::vector<bool> used(edges.size(), false);
  for (size_t k0 = 0; k0 < edges.size(); ++k0) {
    if (!edges[k0].ActiveIn(epoch) || used[k0]) continue;
    // Walk back to the chain's start.
    int edge = static_cast<int>(k0);
    int node = edges[k0].from;
    while (incident[node].size() == 2) {
      const int other = incident[node][0] == edge ? incident[node][1] : incident[node][0];
      if (other == static_cast<int>(k0) || other == edge) break;  // closed loop
      edge = other;
      node = far_end(other, node);
    }
    Chain chain;
    chain.from_node = node;
    chain.street = edges[edge].street;
    int start_edge = edge;
    for (;;) {
      used[edge] = true;
      const Edge& e = edges[edge];
      const bool forward = e.from == node;
      Polyline pts = forward ? e.points_m : Reversed(e.points_m);
      chain.points_m.insert(
          chain.points_m.end(), pts.begin() + (chain.points_m.empty() ? 0 : 1), pts.end());
      if (!forward && e.bulb_radius_m > 0.0 && chain.points_m.size() == pts.size()) {
        // The bulb is at this (first) edge's `to`, the chain start; fixed below.
        chain.bulb_radius_m = -e.bulb_radius_m;
      }
      if (forward && e.bulb_radius_m > 0.0) chain.bulb_radius_m = e.bulb_radius_m;
      node = forward ? e.to : e.from;
      if (incident[node].size() != 2) break;
      const int other = incident[node][0] == edge ? incident[node][1] : incident[node][0];
      if (other == start_edge || used[other]) break;
      edge = other;
    }
    chain.to_node = node;
    if (chain.bulb_radius_m < 0.0) {
      chain.points_m = Reversed(chain.points_m);
      std::swap(chain.from_node, chain.to_node);
      chain.bulb_radius_m = -chain.bulb_radius_m;
    }
    g.chains.push_back(std::move(chain));
  }
  // Junctions: degree >= 3, strictly inside the scene.
  const Box scene{0.0, -o.height_m, o.width_m, 0.0};
  auto strictly_inside = [&](const Vec2& p) {
    return p.x > scene.x0 && p.x < scene.x1 && p.y > scene.y0 && p.y < scene.y1;
  };
  std::vector<int> junction_id(n_nodes, -1);
  std::vector<double> node_max_width(n_nodes, 0.0);
  for (const Chain& c : g.chains) {
    const double w = net.streets[c.street].width_m;
    node_max_width[c.from_node] = std::max(node_max_width[c.from_node], w);
    node_max_width[c.to_node] = std::max(node_max_width[c.to_node], w);
  }
  for (size_t n = 0; n < n_nodes; ++n) {
    if (incident[n].size() >= 3 && strictly_inside(net.nodes_m[n])) {
      junction_id[n] = static_cast<int>(g.junctions.size());
      TruthJunction j;
      j.id = junction_id[n];
      j.x_m = o.origin_easting_m + net.nodes_m[n].x;
      j.y_m = o.origin_northing_m + net.nodes_m[n].y;
      g.junctions.push_back(j);
    }
  }
  // Branches, marking clearances.
  std::vector<std::vector<std::pair<double, double>>> branches(g.junctions.size());
  for (Chain& c : g.chains) {
    const double w = net.streets[c.street].width_m;
    if (incident[c.from_node].size() >= 3) c.clear_from_m = 0.5 * node_max_width[c.from_node] + 2.0;
    if (incident[c.to_node].size() >= 3) c.clear_to_m = 0.5 * node_max_width[c.to_node] + 2.0;
    if (c.bulb_radius_m > 0.0) c.clear_to_m = c.bulb_radius_m;
    if (junction_id[c.from_node] >= 0) {
      branches[junction_id[c.from_node]].push_back({AzimuthDeg(EndDirection(c.points_m, true)), w});
    }
    if (junction_id[c.to_node] >= 0) {
      branches[junction_id[c.to_node]].push_back({AzimuthDeg(EndDirection(c.points_m, false)), w});
    }
  }
  for (size_t k = 0; k < g.junctions.size(); ++k) {
    auto& br = branches[k];
    std::sort(br.begin(), br.end());
    for (const auto& [az, w] : br) {
      g.junctions[k].branch_azimuths_deg.push_back(az);
      g.junctions[k].branch_widths_m.push_back(w);
    }
    g.junctions[k].kind = ClassifyJunction(g.junctions[k].branch_azimuths_deg);
  }
  // Roads: chains clipped to the scene.
  for (const Chain& c : g.chains) {
    const Street& street = net.streets[c.street];
    for (const Polyline& piece : ClipPolylineToBox(c.points_m, scene)) {
      if (PolylineLength(piece) <= 0.0) continue;
      TruthRoad r;
      r.id = static_cast<int>(g.roads.size());
      for (const Vec2& p : piece) {
        r.centreline_m.emplace_back(o.origin_easting_m + p.x, o.origin_northing_m + p.y);
      }
      r.width_m = street.width_m;
      r.dual_carriageway = street.dual_carriageway;
      r.street_id = c.street;
      if (piece.front() == c.points_m.front()) r.from_junction = junction_id[c.from_node];
      if (piece.back() == c.points_m.back()) {
        r.to_junction = junction_id[c.to_node];
        r.bulb_radius_m = c.bulb_radius_m;
      }
      g.roads.push_back(std::move(r));
    }
  }
  return g;
}

Network GenerateNetwork(const SceneOptions& options, uint64_t seed) {
  Rng attempts(seed);
  const int wanted = (options.curved_streets ? 32 : 0) | (options.cul_de_sacs ? 8 | 4 : 0) |
                     (options.dual_carriageway ? 16 : 0) | 1 | 2;
  Network fallback;
  bool have_fallback = false;
  std::string last_error;
  for (int attempt = 0; attempt < 30; ++attempt) {
    LayoutAttempt layout(options, attempts.Next());
    Network net = layout.Run();
    last_error = CheckNetwork(net, options.years);
    if (!last_error.empty()) continue;
    if ((FeatureMask(net, options) & wanted) == wanted) return net;
    if (!have_fallback) {
      fallback = std::move(net);
      have_fallback = true;
    }
  }
  SURVEY_CHECK(have_fallback) << "no valid street layout: " << last_error;
  return fallback;
}

}  // namespace survey::sim::internal
