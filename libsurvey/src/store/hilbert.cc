#include "hilbert.h"

#include <algorithm>
#include <cmath>

namespace survey::store::internal {

uint32_t HilbertIndex(uint32_t x, uint32_t y) {
  // The classic xy -> d walk (Hacker's Delight; Wikipedia "Hilbert curve"),
  // from the coarsest quadrant down.
  uint32_t d = 0;
  for (uint32_t s = 1u << 15; s > 0; s >>= 1) {
    const uint32_t rx = (x & s) ? 1 : 0;
    const uint32_t ry = (y & s) ? 1 : 0;
    d += s * s * ((3 * rx) ^ ry);
    if (ry == 0) {
      if (rx == 1) {
        x = s - 1 - (x & (s - 1));
        y = s - 1 - (y & (s - 1));
      }
      std::swap(x, y);
    }
    x &= s - 1;
    y &= s - 1;
  }
  return d;
}

std::vector<size_t> HilbertOrder(const std::vector<LonLat>& points) {
  std::vector<size_t> order(points.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  if (points.size() < 2) return order;
  double lon_min = points[0].lon_deg, lat_min = points[0].lat_deg;
  double side = 0.0;
  for (const LonLat& p : points) {
    lon_min = std::min(lon_min, p.lon_deg);
    lat_min = std::min(lat_min, p.lat_deg);
  }
  for (const LonLat& p : points) {
    side = std::max({side, p.lon_deg - lon_min, p.lat_deg - lat_min});
  }
  const double scale = side > 0.0 ? 65535.0 / side : 0.0;
  std::vector<uint32_t> keys(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    const auto cell = [&](double v) {
      return static_cast<uint32_t>(std::clamp(std::floor(v * scale), 0.0, 65535.0));
    };
    keys[k] = HilbertIndex(cell(points[k].lon_deg - lon_min), cell(points[k].lat_deg - lat_min));
  }
  std::stable_sort(
      order.begin(), order.end(), [&](size_t a, size_t b) { return keys[a] < keys[b]; });
  return order;
}

}  // namespace survey::store::internal
