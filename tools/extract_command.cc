// survey extract: road network (intersections, centrelines) of an image.
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "survey/classify/classes.h"
#include "survey/classify/default_model.h"
#include "survey/features/extract.h"
#include "survey/raster/reduce.h"
#include "survey/util/atomic_file.h"
#include "survey/util/error.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {
namespace {

// Debug images as the paper's Fig. 8: (a) segmentation, (b) road components
// over the image, (c) skeleton, (d) network with centrelines and
// intersections.
void WriteDebugImages(const std::string& dir,
                      const raster::Image& image,
                      const features::ExtractResult& r) {
  const std::filesystem::path d(dir);
  raster::WritePng((d / "a_segmentation.png").string(), classify::ColourizeLabels(r.labels));
  // The stage rasters are at the working resolution: draw on the image
  // reduced to it, the network's (input) pixel coordinates scaled down.
  const raster::Image work = raster::ReduceImage(image, r.scale);
  auto at = [&](const cv::Point2d& p) {
    return cv::Point(cvRound((p.x + 0.5) / r.scale - 0.5), cvRound((p.y + 0.5) / r.scale - 0.5));
  };
  cv::Mat base;
  if (work.colour.channels() == 1) {
    cv::cvtColor(work.colour, base, cv::COLOR_GRAY2BGR);
  } else {
    base = work.colour.clone();
  }
  // (b): kept road components yellow, rejected compact ones magenta, too
  // small grey, blobs cut as too wide orange, glare moved to water cyan.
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
  raster::WritePng((d / "b_components.png").string(), comps);
  raster::WritePng((d / "c_skeleton.png").string(), r.skeleton);
  cv::Mat net = base.clone();
  for (const auto& road : r.network.roads) {
    std::vector<cv::Point> pts;
    for (const auto& p : road.centreline_px) pts.push_back(at(p));
    cv::polylines(net, std::vector<std::vector<cv::Point>>{pts}, false, cv::Scalar(0, 255, 255), 2);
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
  raster::WritePng((d / "d_network.png").string(), net);
  // Fig. 5: joining search regions (red) and the bridges made (green).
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
  raster::WritePng((d / "e_joining.png").string(), join);
  // Fig. 6: spline centrelines (yellow) and their curvature-based nodes (red).
  cv::Mat nodes = base.clone();
  for (const auto& road : r.network.roads) {
    std::vector<cv::Point> pts;
    for (const auto& p : road.centreline_px) pts.push_back(at(p));
    cv::polylines(
        nodes, std::vector<std::vector<cv::Point>>{pts}, false, cv::Scalar(0, 255, 255), 1);
    for (const auto& p : road.nodes_px) {
      cv::circle(nodes, at(p), 3, cv::Scalar(0, 0, 255), -1);
    }
  }
  raster::WritePng((d / "f_spline_nodes.png").string(), nodes);
}

}  // namespace

CLI::App* AddExtractCommand(CLI::App& app, ExtractOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "extract",
      "Extract the road network of an image: classification, road filtering (area,\n"
      "bounding-ellipse aspect ratio and road ratio, glare), thinning, road graph, spur\n"
      "pruning and descriptors. Writes GeoJSON (RFC 7946, WGS84 lon/lat when georeferenced):\n"
      "Point features for intersections (n_branches, branch_azimuths_deg clockwise from\n"
      "grid north, angle_gaps_deg, branch_widths_m) and LineString features for\n"
      "centrelines (width_m, length_m, intersection_ids).");
  sub->add_option("image", o->image, "Input raster")->required();
  sub->add_option("--model,-m",
                  o->model,
                  std::string("Classifier model from `survey train` (default: ") +
                      classify::kDefaultModelSummary + ")");
  sub->add_option("--output,-o", o->output, "GeoJSON to write")->required();
  sub->add_option(
      "--debug-dir",
      o->debug_dir,
      "Write the stage images: a-d as the paper's Fig. 8 (segmentation, components, skeleton, "
      "network), e its Fig. 5 (joining search regions), f its Fig. 6 (spline nodes)");
  sub->add_option("--window", o->window, "Only this pixel window: COL,ROW,WIDTH,HEIGHT")
      ->delimiter(',')
      ->expected(4);
  sub->add_option("--gsd", o->gsd_m, "Metres per pixel (overrides the georeferencing)");
  AddExtractionOptions(sub, &o->extract);
  AddTeachOptions(sub, &o->extract.teach);
  AddAdaptOptions(sub, &o->adapt, &o->adapt_options);
  sub->add_flag("--quiet,-q", o->quiet, "No summary on stderr");
  return sub;
}

int RunExtract(const ExtractOptions& o) {
  o.extract.Check();
  CheckOutputsAreNotInputs({{"-o", o.output}, {"--debug-dir", o.debug_dir}},
                           {{"image", o.image}, {"--model", o.model}});
  // The outputs' temporaries first, so an unwritable output fails before
  // the extraction; the GeoJSON and the stage images are committed together
  // at the end, none of them on a failure.
  AtomicFile geojson(o.output);
  std::optional<StagedDirectory> stages;
  if (!o.debug_dir.empty()) stages.emplace(o.debug_dir);
  classify::Model model;
  if (!o.model.empty()) model = classify::Model::Load(o.model);
  raster::Image image = ReadInputImage(o.image, o.window, o.gsd_m);
  // Without --model, the bundled model of the image's band layout and GSD.
  if (o.model.empty()) model = classify::DefaultModel(image.layout, image.gsd_m, o.image);
  const std::string mapping = model.FitImage(&image, o.image);
  if (!mapping.empty() && !o.quiet) std::fprintf(stderr, "extract: %s\n", mapping.c_str());
  // Adaptation and diagnostics see the image at the working resolution the
  // extractor classifies at.
  const int scale = features::WorkingScale(o.extract, image.gsd_m);
  const raster::Image work = scale > 1 ? raster::ReduceImage(image, scale) : image;
  classify::AdaptReport adaptation;
  if (o.adapt) {
    o.adapt_options.Check();
    model = AdaptIfAsked(
        model, true, o.adapt_options, work, image.gsd_m * scale, "extract", o.quiet, &adaptation);
  }
  features::NetworkExtractor extractor(model, o.extract);
  features::ExtractResult result;
  extractor.Extract(image, image.gsd_m, &result);
  if (o.extract.teach.enabled && !result.teach.applied) {
    std::fprintf(stderr,
                 "survey: warning: extract: %s; classified with the untaught model\n",
                 result.teach.warning.c_str());
  } else if (o.extract.teach.enabled && !o.quiet) {
    std::fprintf(stderr, "extract: %s\n", result.teach.Summary().c_str());
  }
  const bool none = result.network.intersections.empty();
  std::optional<Diagnostics> diagnostics;
  if (!o.quiet || none) {
    diagnostics =
        Diagnose(model, work, image.gsd_m * scale, result.labels, o.adapt ? &adaptation : nullptr);
  }
  geojson.Write(features::NetworkToGeoJson(result.network, image.georef));
  if (stages) WriteDebugImages(stages->path(), image, result);
  geojson.Sync();
  if (stages) stages->Commit();
  geojson.Commit();
  if (!o.quiet) {
    const auto& t = result.times;
    std::fprintf(stderr,
                 "extract: %zu intersections, %zu roads in %.0f ms (classify %.0f, filter %.0f, "
                 "thin %.0f, graph %.0f, describe %.0f); wrote %s\n",
                 result.network.intersections.size(),
                 result.network.roads.size(),
                 t.total_ms(),
                 t.classify_ms,
                 t.filter_ms,
                 t.thin_ms,
                 t.graph_ms,
                 t.describe_ms,
                 o.output.c_str());
    std::fprintf(stderr, "extract: %s\n", diagnostics->Summary().c_str());
  }
  if (none) {
    const std::string warning =
        NothingFoundWarning(*diagnostics, result.labels.size(), o.adapt && adaptation.applied);
    if (!warning.empty()) std::fprintf(stderr, "survey: warning: extract: %s\n", warning.c_str());
  }
  return 0;
}

}  // namespace survey::tools
