// Internal to store: the order in which a tile's features get their row ids.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "survey/store/records.h"

namespace survey::store::internal {

// Distance along the Hilbert curve of a 2^16 x 2^16 grid of the cell
// (x, y), x and y in [0, 65535].
uint32_t HilbertIndex(uint32_t x, uint32_t y);

// The indices of `points` ordered along a Hilbert curve over their bounding
// square (ties keep input order). Features written in this order get row ids,
// and so table pages, that follow the ground: a region query then reads a few
// neighbouring pages instead of one page per feature.
std::vector<size_t> HilbertOrder(const std::vector<LonLat>& points);

}  // namespace survey::store::internal
