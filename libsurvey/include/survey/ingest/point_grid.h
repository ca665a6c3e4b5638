// Points bucketed on a square grid, for radius searches (lineage matching,
// the misregistration estimator, survey diff). Keeps a copy of the points.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace survey::ingest {

class PointGrid {
 public:
  PointGrid(std::vector<cv::Point2d> points, double cell_m)
      : points_(std::move(points)), cell_m_(cell_m) {
    for (int i = 0; i < static_cast<int>(points_.size()); ++i) cells_[Key(points_[i])].push_back(i);
  }
  // Indices within radius_m of p, in index order.
  std::vector<int> Near(const cv::Point2d& p, double radius_m) const {
    std::vector<int> out;
    const auto [cx, cy] = Key(p);
    const int reach = static_cast<int>(std::ceil(radius_m / cell_m_));
    for (int dx = -reach; dx <= reach; ++dx) {
      for (int dy = -reach; dy <= reach; ++dy) {
        auto it = cells_.find({cx + dx, cy + dy});
        if (it == cells_.end()) continue;
        for (int i : it->second) {
          if (cv::norm(points_[i] - p) <= radius_m) out.push_back(i);
        }
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  const cv::Point2d& point(int i) const { return points_[i]; }

 private:
  std::pair<int64_t, int64_t> Key(const cv::Point2d& p) const {
    return {static_cast<int64_t>(std::floor(p.x / cell_m_)),
            static_cast<int64_t>(std::floor(p.y / cell_m_))};
  }
  std::vector<cv::Point2d> points_;
  double cell_m_;
  std::map<std::pair<int64_t, int64_t>, std::vector<int>> cells_;
};

}  // namespace survey::ingest
