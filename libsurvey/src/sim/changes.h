// Internal to sim: the later epochs' exact misregistration (shift and
// rotation) and nodata areas, for survey diff's synthetic truth
// (SceneOptions::later_*; scene.h documents them).
#pragma once

#include <opencv2/core.hpp>

#include "survey/sim/scene.h"

#include "road_network.h"

namespace survey::sim::internal {

// p rotated counter-clockwise by angle_deg about c (map coordinates).
cv::Point2d RotateAbout(const cv::Point2d& p, const cv::Point2d& c, double angle_deg);

// Sets the epoch's shift (and rotation) from the later_* options when any
// is non-zero; else leaves the drawn shift.
void ExactMisregistration(const SceneOptions& options, Epoch* epoch);

// After rendering epoch k >= 1: rotates its image and labels about the
// scene centre (rotation_deg) and paints the nodata area.
void ApplyLaterEpochEdits(const SceneOptions& options, const Epoch& first, Epoch* epoch);

// SceneOptions::later_reroute: the detour edge (epochs >= 1) replacing one
// straight grid-street edge between two junctions (epoch 0 only). Nothing
// changes when no edge fits.
void AddReroute(const SceneOptions& options, Network* network);

// SceneOptions::later_branch: a 40 m dead-end edge (epochs >= 1) opposite
// the stem of one T junction. Nothing changes when no junction fits.
void AddBranch(const SceneOptions& options, Network* network);

}  // namespace survey::sim::internal
