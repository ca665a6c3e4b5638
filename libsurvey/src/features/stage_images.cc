#include "survey/features/stage_images.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>

#include "survey/classify/classes.h"
#include "survey/raster/reduce.h"

namespace survey::features {
namespace {

// (b): every component in the colour of its verdict, blobs cut as too wide
// and glare moved to water drawn over them.
cv::Mat DrawComponents(const cv::Mat& base, const ExtractResult& r) {
  cv::Mat comps = base.clone();
  std::vector<cv::Vec3b> colour_of(r.filter.components.size() + 1, cv::Vec3b(0, 0, 0));
  for (const auto& c : r.filter.components) {
    switch (c.verdict) {
      case roads::ComponentVerdict::kRoad:
        colour_of[c.label] = {0, 230, 255};
        break;
      case roads::ComponentVerdict::kCompact:
        colour_of[c.label] = {255, 0, 255};
        break;
      default:
        colour_of[c.label] = {128, 128, 128};
    }
  }
  for (int y = 0; y < comps.rows; ++y) {
    const int* cc = r.filter.components_image.ptr<int>(y);
    for (int x = 0; x < comps.cols; ++x) {
      cv::Vec3b& px = comps.at<cv::Vec3b>(y, x);
      if (cc[x] > 0) px = px * 0.4 + colour_of[cc[x]] * 0.6;
      if (r.filter.blob_mask.at<uint8_t>(y, x)) px = px * 0.4 + cv::Vec3b(0, 140, 255) * 0.6;
      if (r.filter.labels.at<uint8_t>(y, x) == classify::kWater &&
          r.labels.at<uint8_t>(y, x) == classify::kRoad) {
        px = cv::Vec3b(255, 255, 0);
      }
    }
  }
  return comps;
}

// (e): the graph's branch pixels yellow, the joining search regions red and
// the bridges made green (all in working pixels already).
cv::Mat DrawJoining(const cv::Mat& base, const ExtractResult& r) {
  cv::Mat join = base.clone();
  for (const auto& b : r.graph.branches) {
    for (const auto& p : b.pixels) join.at<cv::Vec3b>(p) = cv::Vec3b(0, 255, 255);
  }
  for (const auto& region : r.join.regions) {
    std::vector<cv::Point> poly;
    for (const auto& c : region.corners) poly.emplace_back(cvRound(c.x), cvRound(c.y));
    cv::polylines(join, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(0, 0, 255), 1);
  }
  for (const auto& [a, b] : r.join.bridges) {
    cv::line(join,
             cv::Point(cvRound(a.x), cvRound(a.y)),
             cv::Point(cvRound(b.x), cvRound(b.y)),
             cv::Scalar(0, 255, 0),
             2);
  }
  return join;
}

}  // namespace

std::vector<StageImage> RenderStageImages(const raster::Image& image, const ExtractResult& r) {
  std::vector<StageImage> out;
  out.push_back({"a_segmentation.png", classify::ColourizeLabels(r.labels)});
  // The stage rasters are at the working resolution: draw on the image
  // reduced to it, the network's (input) pixel coordinates scaled down.
  const raster::Image work = raster::ReduceImage(image, r.scale);
  auto at = [&](const cv::Point2d& p) {
    return cv::Point(cvRound((p.x + 0.5) / r.scale - 0.5), cvRound((p.y + 0.5) / r.scale - 0.5));
  };
  auto centreline = [&](const Road& road) {
    std::vector<cv::Point> pts;
    for (const auto& p : road.centreline_px) pts.push_back(at(p));
    return std::vector<std::vector<cv::Point>>{pts};
  };
  cv::Mat base;
  if (work.colour.channels() == 1) {
    cv::cvtColor(work.colour, base, cv::COLOR_GRAY2BGR);
  } else {
    base = work.colour.clone();
  }
  out.push_back({"b_components.png", DrawComponents(base, r)});
  out.push_back({"c_skeleton.png", r.skeleton});
  // (d): centrelines yellow, intersections red with a stroke per branch.
  cv::Mat net = base.clone();
  for (const auto& road : r.network.roads) {
    cv::polylines(net, centreline(road), false, cv::Scalar(0, 255, 255), 2);
  }
  for (const auto& in : r.network.intersections) {
    const cv::Point c = at(in.position_px);
    cv::circle(net, c, 6, cv::Scalar(0, 0, 255), 2);
    for (double az : in.branch_azimuths_deg) {
      // Branch direction in the image (north up for north-up rasters).
      const double a = az * CV_PI / 180.0;
      cv::line(net,
               c,
               c + cv::Point(cvRound(18 * std::sin(a)), cvRound(-18 * std::cos(a))),
               cv::Scalar(0, 0, 255),
               1);
    }
  }
  out.push_back({"d_network.png", net});
  out.push_back({"e_joining.png", DrawJoining(base, r)});
  // (f): spline centrelines yellow, their curvature-based nodes red.
  cv::Mat nodes = base.clone();
  for (const auto& road : r.network.roads) {
    cv::polylines(nodes, centreline(road), false, cv::Scalar(0, 255, 255), 1);
    for (const auto& p : road.nodes_px) cv::circle(nodes, at(p), 3, cv::Scalar(0, 0, 255), -1);
  }
  out.push_back({"f_spline_nodes.png", nodes});
  return out;
}

void WriteStageImages(const std::string& dir,
                      const raster::Image& image,
                      const ExtractResult& result) {
  const std::filesystem::path d(dir);
  for (const StageImage& s : RenderStageImages(image, result)) {
    raster::WritePng((d / s.name).string(), s.image);
  }
}

}  // namespace survey::features
