#include "survey/diff/change_map.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "survey/eval/geometry.h"
#include "survey/raster/georef.h"
#include "survey/raster/raster.h"
#include "survey/util/error.h"

namespace survey::diff {
namespace {

using eval::Vec2;

const cv::Scalar kAdded(65, 170, 26), kRemoved(28, 25, 215), kChanged(0, 140, 255),
    kNotObserved(160, 40, 140), kUnchanged(150, 150, 150), kFromNet(120, 120, 120),
    kToNet(230, 180, 120);

cv::Scalar KindColour(Kind k) {
  switch (k) {
    case Kind::kAdded:
      return kAdded;
    case Kind::kRemoved:
      return kRemoved;
    case Kind::kChanged:
      return kChanged;
    case Kind::kNotObserved:
      return kNotObserved;
    default:
      return kUnchanged;
  }
}

struct View {
  double min_x = 0, max_y = 0, m_per_px = 1;
  int width = 0, height = 0;
  cv::Point Px(const Vec2& p) const {
    return {static_cast<int>(std::lround((p.x() - min_x) / m_per_px)),
            static_cast<int>(std::lround((max_y - p.y()) / m_per_px))};
  }
  Vec2 En(double col, double row) const { return {min_x + col * m_per_px, max_y - row * m_per_px}; }
};

Vec2 Align(const ingest::Misregistration& a, const Vec2& p) {
  const cv::Point2d q = a.Apply({p.x(), p.y()});
  return {q.x, q.y};
}

// The raster resampled into the view; `aligned`: the raster belongs to the
// newer survey (view point q shows the raster at A^-1(q)).
cv::Mat Background(const std::string& path,
                   const View& view,
                   const eval::LocalFrame& frame,
                   const ingest::Misregistration* newer) {
  const raster::Image image = raster::ReadImage(path);
  if (!image.georef.valid) throw InputError(StrCat(path, ": no georeferencing"));
  const raster::CrsTransform to_map(raster::Wgs84Wkt(), image.georef.crs_wkt);
  // The view -> raster pixel mapping is affine to well under a pixel over a
  // map of a few km: from three view corners.
  std::vector<cv::Point2f> src, dst;
  for (const auto& [c, r] :
       {std::pair<double, double>{0, 0}, {1.0 * view.width, 0}, {0, 1.0 * view.height}}) {
    Vec2 q = view.En(c, r);
    if (newer) {
      const cv::Point2d u = newer->Invert({q.x(), q.y()});
      q = Vec2(u.x, u.y);
    }
    double lon = 0, lat = 0;
    frame.LonLatFromEnu(q, &lon, &lat);
    to_map.Transform(&lon, &lat);
    double px = 0, py = 0;
    image.georef.map_from_pixel.PixelFromMap(lon, lat, &px, &py);
    src.emplace_back(static_cast<float>(c), static_cast<float>(r));
    dst.emplace_back(static_cast<float>(px - 0.5), static_cast<float>(py - 0.5));
  }
  const cv::Mat view_to_raster = cv::getAffineTransform(src, dst);
  cv::Mat colour = image.colour;
  if (colour.channels() == 1) cv::cvtColor(colour, colour, cv::COLOR_GRAY2BGR);
  cv::Mat out;
  cv::warpAffine(colour,
                 out,
                 view_to_raster,
                 cv::Size(view.width, view.height),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT,
                 cv::Scalar(40, 40, 40));
  return out;
}

void DrawLegend(cv::Mat* img) {
  const struct {
    const char* name;
    cv::Scalar colour;
  } items[] = {{"added", kAdded},
               {"removed", kRemoved},
               {"changed", kChanged},
               {"not observed", kNotObserved},
               {"unchanged", kUnchanged},
               {"older network", kFromNet},
               {"newer network", kToNet}};
  const int h = 22 * 7 + 12;
  cv::rectangle(*img, cv::Rect(8, 8, 190, h), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(*img, cv::Rect(8, 8, 190, h), cv::Scalar(0, 0, 0), 1);
  int y = 28;
  for (const auto& it : items) {
    cv::line(*img, {18, y - 5}, {48, y - 5}, it.colour, 4, cv::LINE_AA);
    cv::putText(
        *img, it.name, {58, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    y += 22;
  }
}

}  // namespace

void ChangeMapOptions::Check() const {
  if (max_size_px < 200 || max_size_px > 8000)
    throw OptionError("--map-size must be in [200, 8000] pixels");
  if (side_by_side && (from_image.empty() || to_image.empty()))
    throw OptionError("--side-by-side needs --from-image and --to-image");
}

cv::Mat DrawChangeMap(const DiffResult& r,
                      const SurveyData& from,
                      const SurveyData& to,
                      const ChangeMapOptions& o) {
  o.Check();
  const eval::LocalFrame frame(r.frame_origin.lon_deg, r.frame_origin.lat_deg);
  auto en = [&](const store::LonLat& p) { return frame.EnuFromLonLat(p.lon_deg, p.lat_deg); };
  const ingest::Misregistration& a = r.misregistration;
  std::vector<eval::Polyline> from_lines, to_lines;
  double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
  auto extend = [&](const Vec2& p) {
    min_x = std::min(min_x, p.x()), max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y()), max_y = std::max(max_y, p.y());
  };
  for (const auto& road : from.roads) {
    eval::Polyline l;
    for (const auto& p : road.polyline) l.push_back(en(p)), extend(l.back());
    from_lines.push_back(std::move(l));
  }
  for (const auto& road : to.roads) {
    eval::Polyline l;
    for (const auto& p : road.polyline) l.push_back(Align(a, en(p))), extend(l.back());
    to_lines.push_back(std::move(l));
  }
  for (const auto& x : from.intersections) extend(en(x.position));
  if (min_x > max_x) min_x = max_x = min_y = max_y = 0;
  const double margin = 30.0;
  View view;
  view.min_x = min_x - margin;
  view.max_y = max_y + margin;
  const double w = max_x - min_x + 2 * margin, h = max_y - min_y + 2 * margin;
  view.m_per_px = std::max(0.25, std::max(w, h) / o.max_size_px);
  view.width = std::max(1, static_cast<int>(std::ceil(w / view.m_per_px)));
  view.height = std::max(1, static_cast<int>(std::ceil(h / view.m_per_px)));

  cv::Mat canvas(view.height, view.width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat second;  // the right panel, side by side
  const bool imagery = !o.from_image.empty() || !o.to_image.empty();
  if (imagery) {
    cv::Mat older, newer;
    if (!o.from_image.empty()) older = Background(o.from_image, view, frame, nullptr);
    if (!o.to_image.empty()) newer = Background(o.to_image, view, frame, &a);
    if (o.side_by_side) {
      canvas = older;
      second = newer;
    } else if (!older.empty() && !newer.empty()) {
      cv::addWeighted(older, 0.5, newer, 0.5, 0.0, canvas);
    } else {
      canvas = older.empty() ? newer : older;
    }
    // Pale the imagery so the vectors read.
    canvas = canvas * 0.75 + cv::Scalar(60, 60, 60);
    if (!second.empty()) second = second * 0.75 + cv::Scalar(60, 60, 60);
  }
  const int thin = std::max(1, static_cast<int>(std::lround(1.5 / view.m_per_px)));
  auto polyline = [&](cv::Mat& img, const eval::Polyline& l, const cv::Scalar& colour, int width) {
    std::vector<cv::Point> pts;
    for (const auto& p : l) pts.push_back(view.Px(p));
    cv::polylines(img, pts, false, colour, width, cv::LINE_AA);
  };
  for (cv::Mat* img : {&canvas, &second}) {
    if (img->empty()) continue;
    if (img == &canvas || second.empty()) {
      for (const auto& l : from_lines) polyline(*img, l, kFromNet, thin);
    }
    if (img == &second || second.empty()) {
      for (const auto& l : to_lines) polyline(*img, l, kToNet, thin);
    }
  }
  // The changes: each feature in the older survey's frame (newer features
  // through A).
  const int wide = std::max(3, 3 * thin);
  const int radius = std::max(4, static_cast<int>(std::lround(5.0 / view.m_per_px)));
  auto frame_point = [&](const Change& c, const store::LonLat& p) {
    return c.from_id ? en(p) : Align(a, en(p));
  };
  for (int pass = 0; pass < 2; ++pass) {  // roads below intersections
    for (const Change& c : r.changes) {
      if (c.road != (pass == 0)) continue;
      if (c.road && c.kind == Kind::kUnchanged) continue;
      cv::Mat* img = &canvas;
      if (!second.empty() && !c.from_id) img = &second;
      const cv::Scalar colour = KindColour(c.kind);
      if (c.road) {
        eval::Polyline l;
        for (const auto& p : c.geometry) l.push_back(frame_point(c, p));
        polyline(*img, l, colour, wide);
      } else if (c.kind == Kind::kUnchanged) {
        cv::circle(*img,
                   view.Px(frame_point(c, c.geometry[0])),
                   std::max(2, radius / 2),
                   colour,
                   cv::FILLED,
                   cv::LINE_AA);
      } else {
        const cv::Point at = view.Px(frame_point(c, c.geometry[0]));
        cv::circle(*img, at, radius, colour, cv::FILLED, cv::LINE_AA);
        cv::circle(*img, at, radius, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      }
    }
  }
  DrawLegend(&canvas);
  if (!second.empty()) {
    cv::Mat both;
    cv::hconcat(
        std::vector<cv::Mat>{canvas, cv::Mat(canvas.rows, 6, CV_8UC3, cv::Scalar(0, 0, 0)), second},
        both);
    return both;
  }
  return canvas;
}

}  // namespace survey::diff
