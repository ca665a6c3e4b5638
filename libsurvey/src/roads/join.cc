#include "survey/roads/join.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace survey::roads {
namespace {

struct Tip {
  int node = -1, branch = -1;
  cv::Point2d position, direction;  // unit, outwards
};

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
  // The joined tips now have degree 2: merge their branches (no pruning).
  if (report.joins > 0) PruneSpurs(graph, 0.0, 0.0);
  return report;
}

}  // namespace survey::roads
