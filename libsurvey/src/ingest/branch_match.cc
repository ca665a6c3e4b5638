#include "survey/ingest/branch_match.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace survey::ingest {
namespace {

// Calls fn(subset) for every k-element subset of v (at most 32 long), order
// kept, in one reused buffer.
template <typename Fn>
void ForEachSubset(const std::vector<double>& v, size_t k, std::vector<double>* subset, Fn fn) {
  for (uint32_t mask = 0; mask < (1u << v.size()); ++mask) {
    if (static_cast<size_t>(__builtin_popcount(mask)) != k) continue;
    subset->clear();
    for (size_t i = 0; i < v.size(); ++i) {
      if (mask & (1u << i)) subset->push_back(v[i]);
    }
    fn(*subset);
  }
}

}  // namespace

// Largest branch azimuth difference under the best cyclic alignment.
double BranchMismatchDeg(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = a.size();
  double best = 360.0;
  for (size_t shift = 0; shift < n; ++shift) {
    double worst = 0.0;
    for (size_t i = 0; i < n; ++i) worst = std::max(worst, AngleDiffDeg(a[i], b[(i + shift) % n]));
    best = std::min(best, worst);
  }
  return best;
}

// As above when one list is shorter: its branches are matched to an
// order-preserving subset of the other's (the azimuths are sorted, so a
// subset under a cyclic shift), the best such subset taken.
double BranchSubsetMismatchDeg(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() == b.size()) return BranchMismatchDeg(a, b);
  const std::vector<double>& small = a.size() < b.size() ? a : b;
  const std::vector<double>& large = a.size() < b.size() ? b : a;
  if (small.empty() || large.size() > 16) return 360.0;
  double best = 360.0;
  std::vector<double> subset;
  ForEachSubset(large, small.size(), &subset, [&](const std::vector<double>& s) {
    best = std::min(best, BranchMismatchDeg(small, s));
  });
  return best;
}

// The best order-preserving matching of `k` branches of `a` to `k` of `b`
// (k <= both sizes): the largest azimuth difference of the best choice.
// Lists longer than 8 are not searched (360 returned).
double CommonBranchesMismatchDeg(const std::vector<double>& a,
                                 const std::vector<double>& b,
                                 size_t k) {
  if (k == 0 || k > a.size() || k > b.size() || a.size() > 8 || b.size() > 8) return 360.0;
  double best = 360.0;
  std::vector<double> from_a, from_b;
  ForEachSubset(a, k, &from_a, [&](const std::vector<double>& x) {
    ForEachSubset(b, k, &from_b, [&](const std::vector<double>& y) {
      best = std::min(best, BranchMismatchDeg(x, y));
    });
  });
  return best;
}

}  // namespace survey::ingest
