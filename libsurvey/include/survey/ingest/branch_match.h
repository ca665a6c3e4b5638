// Comparing the branch azimuths of two intersections (degrees clockwise from
// north, each list sorted ascending): shared by lineage matching (lineage.h)
// and survey diff.
#pragma once

#include <cstddef>
#include <vector>

#include "survey/util/angles.h"

namespace survey::ingest {

// |a - b| on the circle, degrees in [0, 180] (util/angles.h).
inline double AngleDiffDeg(double a, double b) { return AngleDifferenceDeg(a, b); }

// Largest branch azimuth difference under the best cyclic alignment of two
// lists of equal length (360 for empty lists).
double BranchMismatchDeg(const std::vector<double>& a, const std::vector<double>& b);

// As above when one list is shorter: its branches are matched to an
// order-preserving subset of the other's (the azimuths are sorted, so a
// subset under a cyclic shift), the best such subset taken. 360 when the
// shorter is empty or the longer has more than 16 branches.
double BranchSubsetMismatchDeg(const std::vector<double>& a, const std::vector<double>& b);

// The best order-preserving matching of `k` branches of `a` to `k` of `b`
// (k <= both sizes): the largest azimuth difference of the best choice.
// Lists longer than 8 are not searched (360 returned).
double CommonBranchesMismatchDeg(const std::vector<double>& a,
                                 const std::vector<double>& b,
                                 size_t k);

}  // namespace survey::ingest
