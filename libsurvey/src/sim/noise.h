// Internal to sim: seeded, GSD-aware noise fields for textures.
#pragma once

#include <opencv2/core.hpp>

namespace survey::sim::internal {

// Zero-mean, unit-variance Gaussian noise correlated over about `scale_px`
// pixels (Gaussian kernel sigma). Large scales are generated at a reduced
// resolution and interpolated up, so the cost stays ~linear in pixels.
// Deterministic in the state of `rng`.
cv::Mat1f NoiseField(cv::RNG& rng, cv::Size size, double scale_px);

}  // namespace survey::sim::internal
