// Tiling of a raster for per-tile processing, and the deterministic subsets
// of tiles that `--shard K/N` processes.
//
// Cores are the squares of side tile_size_px on a grid anchored at pixel
// (0, 0), clipped to the raster (the last row and column may be narrower):
// they partition the raster, so every pixel belongs to exactly one tile's
// core, and a feature belongs to the tile whose core holds its position.
// A tile's window, what is read and processed, is its core grown by
// overlap_px on every side, clipped to the raster. Choose the overlap wider
// than the largest road width plus the junction context, so a feature inside
// a core is seen whole in that tile's window.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace survey::raster {

struct Tile {
  int index = 0;  // position in the tiling order: row-major from the top left
  int row = 0;
  int col = 0;
  cv::Rect core;    // pixels this tile owns
  cv::Rect window;  // core plus overlap, clipped to the raster
};

class TileGrid {
 public:
  // Throws OptionError unless the raster is non-empty, tile_size_px >= 1,
  // 0 <= overlap_px and align_px >= 1. Windows start on multiples of
  // align_px (grown up to align_px - 1 pixels at the top and left), so that
  // what the extraction computes on a decimated grid (the classifier's
  // pyramid, the working resolution's blocks) samples the same source pixels
  // in every tile whatever the tile size.
  TileGrid(int width_px, int height_px, int tile_size_px, int overlap_px, int align_px = 1);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int size() const { return rows_ * cols_; }
  int tile_size_px() const { return tile_size_px_; }
  int overlap_px() const { return overlap_px_; }

  // Tile `index` in [0, size()); throws CheckError otherwise.
  Tile At(int index) const;

  // Index of the tile whose core holds the pixel position (pixel (i, j)
  // covers [i, i + 1) x [j, j + 1)), or -1 outside the raster.
  int OwnerOf(const cv::Point2d& pixel) const;

 private:
  int width_ = 0, height_ = 0;
  int tile_size_px_ = 0, overlap_px_ = 0, align_px_ = 1;
  int rows_ = 0, cols_ = 0;
};

// Shard `index` of `count` (1 <= index <= count), as `--shard K/N` names it.
struct Shard {
  int index = 1;
  int count = 1;

  // Parses "K/N"; throws OptionError naming --shard and the allowed range.
  static Shard Parse(const std::string& text);

  // The tiles of this shard in tiling order: every count-th tile starting at
  // index - 1, so shards share out dense and sparse areas alike and the
  // shards of one N partition the tiles.
  std::vector<int> Tiles(const TileGrid& grid) const;
};

}  // namespace survey::raster
