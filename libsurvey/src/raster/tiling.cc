#include "survey/raster/tiling.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "survey/util/error.h"

namespace survey::raster {

TileGrid::TileGrid(int width_px, int height_px, int tile_size_px, int overlap_px, int align_px)
    : width_(width_px),
      height_(height_px),
      tile_size_px_(tile_size_px),
      overlap_px_(overlap_px),
      align_px_(align_px) {
  if (width_px <= 0 || height_px <= 0) {
    throw OptionError(StrCat("cannot tile an empty raster (", width_px, "x", height_px, ")"));
  }
  if (tile_size_px < 1)
    throw OptionError(StrCat("tile size must be >= 1 pixel, not ", tile_size_px));
  if (overlap_px < 0)
    throw OptionError(StrCat("tile overlap must be >= 0 pixels, not ", overlap_px));
  if (align_px < 1)
    throw OptionError(StrCat("tile window alignment must be >= 1 pixel, not ", align_px));
  cols_ = (width_px + tile_size_px - 1) / tile_size_px;
  rows_ = (height_px + tile_size_px - 1) / tile_size_px;
}

Tile TileGrid::At(int index) const {
  SURVEY_CHECK(index >= 0 && index < size()) << "tile " << index << " of " << size();
  Tile t;
  t.index = index;
  t.row = index / cols_;
  t.col = index % cols_;
  const cv::Rect raster(0, 0, width_, height_);
  t.core =
      cv::Rect(t.col * tile_size_px_, t.row * tile_size_px_, tile_size_px_, tile_size_px_) & raster;
  // The window's top-left corner on the alignment grid (inside the raster:
  // 0 is on it).
  auto down = [this](int v) { return std::max(0, v) / align_px_ * align_px_; };
  const int x0 = down(t.core.x - overlap_px_), y0 = down(t.core.y - overlap_px_);
  t.window =
      cv::Rect(x0, y0, t.core.br().x + overlap_px_ - x0, t.core.br().y + overlap_px_ - y0) & raster;
  return t;
}

int TileGrid::OwnerOf(const cv::Point2d& pixel) const {
  if (!(pixel.x >= 0.0 && pixel.x < width_ && pixel.y >= 0.0 && pixel.y < height_)) return -1;
  const int col = static_cast<int>(std::floor(pixel.x)) / tile_size_px_;
  const int row = static_cast<int>(std::floor(pixel.y)) / tile_size_px_;
  return row * cols_ + col;
}

Shard Shard::Parse(const std::string& text) {
  Shard s;
  // from_chars, not sscanf's %d, whose overflow is undefined (1/99999999999
  // became 1/1215752191): out-of-range numbers fail here.
  const char* const end = text.data() + text.size();
  const auto k = std::from_chars(text.data(), end, s.index);
  const bool slash = k.ec == std::errc() && k.ptr != end && *k.ptr == '/';
  const auto n = slash ? std::from_chars(k.ptr + 1, end, s.count) : k;
  if (!slash || n.ec != std::errc() || n.ptr != end || s.count < 1 || s.index < 1 ||
      s.index > s.count) {
    throw OptionError(StrCat("--shard must be K/N with 1 <= K <= N (e.g. 2/8), not '", text, "'"));
  }
  return s;
}

std::vector<int> Shard::Tiles(const TileGrid& grid) const {
  SURVEY_CHECK(count >= 1 && index >= 1 && index <= count) << "shard " << index << "/" << count;
  std::vector<int> tiles;
  for (int t = index - 1; t < grid.size(); t += count) tiles.push_back(t);
  return tiles;
}

}  // namespace survey::raster
