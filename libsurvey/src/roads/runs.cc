#include "survey/roads/runs.h"

#include <cstring>

#include "survey/util/error.h"

#include "scan.h"

namespace survey::roads {
namespace {

// Union-find with the smaller index as root, so parent[i] <= i always.
inline int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

inline void Unite(std::vector<int>& parent, int a, int b) {
  a = Find(parent, a);
  b = Find(parent, b);
  if (a < b) {
    parent[b] = a;
  } else if (b < a) {
    parent[a] = b;
  }
}

}  // namespace

void LabelRuns(const cv::Mat& mask, bool foreground, int connectivity, RunComponents* out) {
  SURVEY_CHECK(out != nullptr);
  SURVEY_CHECK(mask.type() == CV_8UC1);
  SURVEY_CHECK(connectivity == 4 || connectivity == 8) << "connectivity " << connectivity;
  const int w = mask.cols, h = mask.rows;
  // Runs of the row above touch a run [b, e) if they overlap [b - k, e + k).
  const int k = connectivity == 8 ? 1 : 0;
  std::vector<PixelRun>& runs = out->runs;
  std::vector<int>& parent = out->label;  // union-find parents, then labels
  runs.clear();
  parent.clear();
  out->row_begin.assign(h + 1, 0);
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    const int first = static_cast<int>(runs.size());
    out->row_begin[y] = first;
    for (int x = 0; x < w;) {
      const int b = foreground ? FirstNonZero(row, x, w) : FirstZero(row, x, w);
      if (b >= w) break;
      const int e = foreground ? FirstZero(row, b, w) : FirstNonZero(row, b, w);
      parent.push_back(static_cast<int>(runs.size()));
      runs.push_back({y, b, e});
      x = e;
    }
    if (y == 0) continue;
    // Both rows are sorted: skip the runs above that end before this one
    // (they end before every later one too), then join those that overlap.
    int j = out->row_begin[y - 1];
    for (int i = first; i < static_cast<int>(runs.size()); ++i) {
      const PixelRun& r = runs[i];
      while (j < first && runs[j].x_end + k <= r.x_begin) ++j;
      for (int a = j; a < first && runs[a].x_begin < r.x_end + k; ++a) Unite(parent, i, a);
    }
  }
  out->row_begin[h] = static_cast<int>(runs.size());
  // Flatten: a run's parent precedes it and already holds its final label;
  // roots, met in raster order, take the next one.
  int count = 0;
  for (size_t i = 0; i < parent.size(); ++i) {
    parent[i] = parent[i] == static_cast<int>(i) ? ++count : parent[parent[i]];
  }
  out->count = count;
}

void PaintRuns(const RunComponents& components,
               const std::vector<uint8_t>& select,
               uint8_t value,
               cv::Mat* image) {
  SURVEY_CHECK(image != nullptr && image->type() == CV_8UC1);
  SURVEY_CHECK(select.size() == static_cast<size_t>(components.count) + 1);
  for (size_t i = 0; i < components.runs.size(); ++i) {
    if (!select[components.label[i]]) continue;
    const PixelRun& r = components.runs[i];
    std::memset(image->ptr<uint8_t>(r.y) + r.x_begin, value, r.x_end - r.x_begin);
  }
}

}  // namespace survey::roads
