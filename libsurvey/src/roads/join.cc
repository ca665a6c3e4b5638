#include "survey/roads/join.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace survey::roads {
namespace {

struct Tip {
  int node = -1, branch = -1;
  cv::Point2d position, direction;  // unit, outwards
};

// T revision (seed 3.3.3): a tip left unjoined that points at another road
// within tee_length_m (tee_half_width_m either side of its ray), crossing it
// at tee_min_angle_deg or more, ends on it: the road is split there at a new
// junction and a bridge joins the tip to it. A street stopping short of its
// cross street (the corner's kerb radius, a shadow, a car) becomes a T.
void JoinTees(RoadGraph* graph,
              const std::vector<Tip>& tips,
              double gsd_m,
              const JoinOptions& o,
              JoinReport* report) {
  RoadGraph& g = *graph;
  int w = 0, h = 0;
  for (const GraphBranch& br : g.branches) {
    for (const cv::Point& p : br.pixels) {
      w = std::max(w, p.x + 1);
      h = std::max(h, p.y + 1);
    }
  }
  if (w == 0) return;
  // The branch owning each pixel (-1: none), w x h. Kept per thread, -1
  // everywhere between calls and reset after each on the pixels of the
  // branches (every pixel written is one): filling a frame-sized buffer
  // afresh cost more than the search.
  thread_local std::vector<int> owner_buffer;
  if (owner_buffer.size() < static_cast<size_t>(w) * h) {
    owner_buffer.resize(static_cast<size_t>(w) * h, -1);
  }
  struct Reset {
    const RoadGraph& g;
    int w, h;
    int* owner;
    ~Reset() {
      for (const GraphBranch& br : g.branches) {
        for (const cv::Point& p : br.pixels) {
          if (p.x >= 0 && p.y >= 0 && p.x < w && p.y < h) owner[p.y * w + p.x] = -1;
        }
      }
    }
  } reset{g, w, h, owner_buffer.data()};
  cv::Mat owner(h, w, CV_32SC1, owner_buffer.data());
  for (size_t b = 0; b < g.branches.size(); ++b) {
    for (const cv::Point& p : g.branches[b].pixels) owner.at<int>(p) = static_cast<int>(b);
  }
  const double length_px = o.tee_length_m / gsd_m;
  const int half_px = std::max(1, static_cast<int>(std::lround(o.tee_half_width_m / gsd_m)));
  const double min_sin = std::sin(o.tee_min_angle_deg * M_PI / 180.0);
  for (const Tip& tip : tips) {
    const int own = g.nodes[tip.node].branches.empty() ? -1 : g.nodes[tip.node].branches[0];
    const cv::Point2d side(-tip.direction.y, tip.direction.x);
    int hit_branch = -1;
    cv::Point hit;
    for (double t = 1.0; t <= length_px && hit_branch < 0; t += 1.0) {
      for (int k = 0; k <= 2 * half_px && hit_branch < 0; ++k) {
        const int off = (k % 2 == 0 ? 1 : -1) * ((k + 1) / 2);  // 0, -1, 1, -2, 2 ...
        const cv::Point2d q = tip.position + tip.direction * t + side * off;
        const cv::Point qi(cvRound(q.x), cvRound(q.y));
        if (qi.x < 0 || qi.y < 0 || qi.x >= w || qi.y >= h) continue;
        const int b = owner.at<int>(qi);
        if (b >= 0 && b != own) {
          hit_branch = b;
          hit = qi;
        }
      }
    }
    if (hit_branch < 0) continue;
    GraphBranch& target = g.branches[hit_branch];
    const auto at = std::find(target.pixels.begin(), target.pixels.end(), hit);
    const size_t k = static_cast<size_t>(at - target.pixels.begin());
    // The target's direction there, over a few pixels either side.
    const size_t k0 = k >= 5 ? k - 5 : 0, k1 = std::min(target.pixels.size() - 1, k + 5);
    if (k1 == k0) continue;
    cv::Point2d along(target.pixels[k1] - target.pixels[k0]);
    along /= cv::norm(along);
    if (std::abs(along.x * tip.direction.y - along.y * tip.direction.x) < min_sin) continue;
    int node;
    if (k == 0 || k + 1 == target.pixels.size()) {
      node = k == 0 ? target.from : target.to;  // the hit is the target's node
    } else {
      node = static_cast<int>(g.nodes.size());
      GraphNode junction;
      junction.kind = NodeKind::kJunction;
      junction.position_px = cv::Point2d(hit.x, hit.y);
      g.nodes.push_back(junction);
      GraphBranch second;
      second.from = node;
      second.to = target.to;
      second.pixels.assign(target.pixels.begin() + static_cast<long>(k), target.pixels.end());
      second.length_px = PolylineLength(second.pixels);
      const int second_id = static_cast<int>(g.branches.size());
      auto& to_list = g.nodes[target.to].branches;
      std::replace(to_list.begin(), to_list.end(), hit_branch, second_id);
      target.to = node;
      target.pixels.resize(k + 1);
      target.length_px = PolylineLength(target.pixels);
      for (const cv::Point& p : second.pixels) owner.at<int>(p) = second_id;
      owner.at<int>(hit) = hit_branch;
      g.nodes[node].branches = {hit_branch, second_id};
      g.branches.push_back(std::move(second));
    }
    GraphBranch bridge;
    bridge.from = tip.node;
    bridge.to = node;
    const cv::Point a(cvRound(tip.position.x), cvRound(tip.position.y));
    cv::LineIterator it(a, hit, 8);
    for (int i = 0; i < it.count; ++i, ++it) bridge.pixels.push_back(it.pos());
    bridge.length_px = cv::norm(cv::Point2d(hit) - tip.position);
    const int id = static_cast<int>(g.branches.size());
    g.nodes[tip.node].branches.push_back(id);
    g.nodes[node].branches.push_back(id);
    g.nodes[node].kind = NodeKind::kJunction;
    g.branches.push_back(std::move(bridge));
    report->bridges.emplace_back(tip.position, cv::Point2d(hit.x, hit.y));
    ++report->tees;
  }
}

}  // namespace

void JoinOptions::Check() const {
  if (!(fit_length_m > 0.0 && fit_length_m <= 200.0)) {
    throw OptionError(StrCat("fit_length_m must be in (0, 200], got ", fit_length_m));
  }
  if (!(search_length_m > 0.0 && search_length_m <= 500.0)) {
    throw OptionError(StrCat("search_length_m must be in (0, 500], got ", search_length_m));
  }
  if (!(search_half_width_m > 0.0 && search_half_width_m <= 50.0)) {
    throw OptionError(StrCat("search_half_width_m must be in (0, 50], got ", search_half_width_m));
  }
  if (!(tee_length_m >= 0.0 && tee_length_m <= 200.0)) {
    throw OptionError(StrCat("tee_length_m must be in [0, 200], got ", tee_length_m));
  }
  if (!(tee_half_width_m > 0.0 && tee_half_width_m <= 20.0)) {
    throw OptionError(StrCat("tee_half_width_m must be in (0, 20], got ", tee_half_width_m));
  }
  if (!(tee_min_angle_deg >= 0.0 && tee_min_angle_deg <= 90.0)) {
    throw OptionError(StrCat("tee_min_angle_deg must be in [0, 90], got ", tee_min_angle_deg));
  }
}

JoinReport JoinBranches(RoadGraph* graph, double gsd_m, const JoinOptions& o) {
  o.Check();
  SURVEY_CHECK(gsd_m > 0.0);
  RoadGraph& g = *graph;
  JoinReport report;
  const double fit_px = o.fit_length_m / gsd_m;
  const double length_px = o.search_length_m / gsd_m;
  const double half_px = o.search_half_width_m / gsd_m;

  std::vector<Tip> tips;
  for (size_t n = 0; n < g.nodes.size(); ++n) {
    if (g.nodes[n].kind != NodeKind::kEnd || g.nodes[n].branches.size() != 1) continue;
    const GraphBranch& br = g.branches[g.nodes[n].branches[0]];
    if (br.from == br.to) continue;
    std::vector<cv::Point> p = br.pixels;
    if (br.from != static_cast<int>(n)) std::reverse(p.begin(), p.end());  // p[0] = tip
    std::vector<cv::Point2d> window;
    double arc = 0.0;
    window.emplace_back(p[0].x, p[0].y);
    for (size_t i = 1; i < p.size() && arc < fit_px; ++i) {
      arc += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
      window.emplace_back(p[i].x, p[i].y);
    }
    if (window.size() < 3) continue;
    cv::Point2d mean, dir;
    FitLine(window, &mean, &dir);
    const cv::Point2d tip(p[0].x, p[0].y);
    if (dir.dot(tip - mean) < 0.0) dir = -dir;
    tips.push_back({static_cast<int>(n), g.nodes[n].branches[0], tip, dir});
    const cv::Point2d side(-dir.y, dir.x);
    SearchRegion region;
    region.node = static_cast<int>(n);
    region.corners = {cv::Point2f(tip + side * half_px),
                      cv::Point2f(tip - side * half_px),
                      cv::Point2f(tip + dir * length_px - side * half_px),
                      cv::Point2f(tip + dir * length_px + side * half_px)};
    report.regions.push_back(region);
  }
  auto inside = [&](const Tip& from, const cv::Point2d& q) {
    const cv::Point2d d = q - from.position;
    const double along = d.dot(from.direction);
    const double across = std::abs(d.x * from.direction.y - d.y * from.direction.x);
    return along > 0.0 && along <= length_px && across <= half_px;
  };
  struct Pair {
    double distance;
    int a, b;
  };
  std::vector<Pair> pairs;
  for (size_t i = 0; i < tips.size(); ++i) {
    for (size_t j = i + 1; j < tips.size(); ++j) {
      if (tips[i].branch == tips[j].branch) continue;  // both ends of one piece
      if (inside(tips[i], tips[j].position) && inside(tips[j], tips[i].position)) {
        pairs.push_back({cv::norm(tips[i].position - tips[j].position),
                         static_cast<int>(i),
                         static_cast<int>(j)});
      }
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.distance != y.distance ? x.distance < y.distance
                                    : std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
  });
  std::vector<uint8_t> used(tips.size(), 0);
  for (const Pair& pr : pairs) {
    if (used[pr.a] || used[pr.b]) continue;
    used[pr.a] = used[pr.b] = 1;
    const Tip& a = tips[pr.a];
    const Tip& b = tips[pr.b];
    GraphBranch bridge;
    bridge.from = a.node;
    bridge.to = b.node;
    cv::LineIterator it(cv::Point(cvRound(a.position.x), cvRound(a.position.y)),
                        cv::Point(cvRound(b.position.x), cvRound(b.position.y)),
                        8);
    for (int k = 0; k < it.count; ++k, ++it) bridge.pixels.push_back(it.pos());
    bridge.length_px = cv::norm(a.position - b.position);
    const int id = static_cast<int>(g.branches.size());
    g.nodes[a.node].branches.push_back(id);
    g.nodes[b.node].branches.push_back(id);
    g.branches.push_back(std::move(bridge));
    report.bridges.emplace_back(a.position, b.position);
    ++report.joins;
  }
  if (o.tee_length_m > 0.0) {
    std::vector<Tip> left;
    for (size_t i = 0; i < tips.size(); ++i) {
      if (!used[i]) left.push_back(tips[i]);
    }
    JoinTees(graph, left, gsd_m, o, &report);
  }
  // The joined tips now have degree 2: merge their branches (no pruning).
  if (report.joins + report.tees > 0) PruneSpurs(graph, 0.0, 0.0);
  return report;
}

}  // namespace survey::roads
