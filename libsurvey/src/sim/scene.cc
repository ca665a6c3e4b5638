#include "survey/sim/scene.h"

#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "survey/util/error.h"

#include "changes.h"
#include "geometry.h"
#include "render.h"
#include "road_network.h"
#include "scene_edit.h"
#include "site_plan.h"

namespace survey::sim {

using internal::MixSeed;
using internal::Rng;

namespace {

void RequireRange(const char* name, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {  // also rejects NaN
    throw OptionError(
        StrCat("scene option ", name, " = ", value, " is out of range [", lo, ", ", hi, "]"));
  }
}

// Streams of the scene seed: each part of the generator has its own, so that
// e.g. the rendering noise never shifts the layout.
enum Stream : uint64_t {
  kStreamNetwork = 1,
  kStreamSite = 2,
  kStreamLooks = 3,
  kStreamEdit = 4,
  kStreamGlare = 100,
};

// Season, sun and sensor of every epoch, and its date.
std::vector<internal::EpochLook> MakeLooks(const SceneOptions& o, std::vector<std::string>* dates) {
  Rng rng(MixSeed(o.seed, kStreamLooks));
  std::vector<internal::EpochLook> looks;
  const double scene_dryness = rng.Uniform(-0.08, 0.08);
  for (int k = 0; k < o.years; ++k) {
    internal::EpochLook look;
    look.epoch = k;
    const int month = rng.Int(5, 9);
    const int day = rng.Int(1, 28);
    char date[16];
    std::snprintf(date, sizeof(date), "%04d-%02d-%02d", o.first_year + 2 * k, month, day);
    dates->push_back(date);
    // Grass browns over the summer.
    static const double kMonthDryness[] = {0.08, 0.2, 0.36, 0.52, 0.62};
    double dry = kMonthDryness[month - 5] + scene_dryness + rng.Uniform(-0.08, 0.08);
    if (k > 0 && std::abs(dry - looks.back().dryness) < 0.2) {
      // Keep consecutive years visibly different.
      dry = looks.back().dryness + (looks.back().dryness < 0.4 ? 0.25 : -0.25);
    }
    look.dryness = std::clamp(dry, 0.02, 0.85);
    look.sun_elevation_deg =
        52.0 + 10.0 * std::cos(2.0 * internal::kPi * (month - 6.5) / 12.0) + rng.Uniform(-8, 8);
    look.sun_azimuth_deg = rng.Uniform(120.0, 215.0);
    look.shadow_strength = rng.Uniform(0.36, 0.5);
    const double common = rng.Uniform(-0.06, 0.06);
    for (int c = 0; c < 3; ++c) look.gain[c] = 1.0 + common + rng.Uniform(-0.025, 0.025);
    look.contrast = rng.Uniform(0.9, 1.1);
    look.offset = rng.Uniform(-6.0, 6.0);
    look.haze = rng.Uniform(0.0, 0.08);
    look.water_shift = rng.Uniform(-1.0, 1.0);
    look.foliage_shift = std::clamp(look.dryness - 0.3 + rng.Uniform(-0.3, 0.3), -1.0, 1.0);
    look.asphalt_shift = 3.0 * k + rng.Uniform(-4.0, 4.0);
    look.car_fill = rng.Uniform(0.35, 0.75);
    look.sensor_noise = rng.Uniform(1.4, 2.2);
    look.noise_seed = rng.Next();
    looks.push_back(look);
  }
  return looks;
}

std::vector<cv::Point2d> ToMap(const SceneOptions& o, const internal::Polygon& local) {
  std::vector<cv::Point2d> out;
  out.reserve(local.size());
  for (const auto& p : local) out.emplace_back(o.origin_easting_m + p.x, o.origin_northing_m + p.y);
  return out;
}

}  // namespace

void SceneOptions::Check() const {
  RequireRange("gsd_m", gsd_m, 0.3, 1.0);
  RequireRange("width_m", width_m, 200.0, 5000.0);
  RequireRange("height_m", height_m, 200.0, 5000.0);
  RequireRange("years", years, 1, 8);
  RequireRange("block_size_m", block_size_m, 70.0, 250.0);
  RequireRange("misregistration_m", misregistration_m, 0.0, 10.0);
  RequireRange("later_shift_east_m", later_shift_east_m, -10.0, 10.0);
  RequireRange("later_shift_north_m", later_shift_north_m, -10.0, 10.0);
  RequireRange("later_rotation_deg", later_rotation_deg, -2.0, 2.0);
  if (later_nodata_m != 0.0) RequireRange("later_nodata_m", later_nodata_m, 40.0, 200.0);
  if (later_cloud_m != 0.0) RequireRange("later_cloud_m", later_cloud_m, 40.0, 200.0);
  RequireRange("max_grid_rotation_deg", max_grid_rotation_deg, 0.0, 45.0);
  RequireRange("first_year", first_year, 1950, 2100);
  if (!std::isfinite(origin_easting_m) || !std::isfinite(origin_northing_m)) {
    throw OptionError("scene options origin_easting_m/origin_northing_m must be finite");
  }
  if (width_m / gsd_m > 16384.0 || height_m / gsd_m > 16384.0) {
    throw OptionError(StrCat("scene of ",
                             width_m,
                             " m x ",
                             height_m,
                             " m at gsd_m = ",
                             gsd_m,
                             " exceeds 16384 pixels per side"));
  }
  OGRSpatialReference srs;
  if (epsg <= 0 || srs.importFromEPSG(epsg) != OGRERR_NONE) {
    throw OptionError(StrCat("scene option epsg = ", epsg, " is not a known EPSG code"));
  }
  if (!srs.IsProjected() || std::abs(srs.GetLinearUnits() - 1.0) > 1e-9) {
    throw OptionError(StrCat("scene option epsg = ",
                             epsg,
                             " must be a projected CRS in metres (e.g. a UTM zone, 326xx)"));
  }
}

const char* JunctionKindName(JunctionKind kind) {
  switch (kind) {
    case JunctionKind::kT:
      return "T";
    case JunctionKind::kX:
      return "X";
    case JunctionKind::kY:
      return "Y";
    case JunctionKind::kOther:
      return "other";
  }
  return "other";
}

cv::Point2d PixelOfMapPoint(const Epoch& epoch, double x_m, double y_m) {
  cv::Point2d px;
  cv::Point2d p(x_m + epoch.shift_x_m, y_m + epoch.shift_y_m);
  if (epoch.rotation_deg != 0.0)
    p = internal::RotateAbout(p, epoch.rotation_centre_m, epoch.rotation_deg);
  epoch.georef.map_from_pixel.PixelFromMap(p.x, p.y, &px.x, &px.y);
  return px;
}

std::vector<std::array<unsigned char, 4>> LabelColourTable() {
  return {
      {0, 0, 0, 0},          // nodata
      {64, 64, 64, 255},     // road: dark grey
      {34, 139, 34, 255},    // greenery: green
      {30, 90, 220, 255},    // water: blue
      {210, 180, 140, 255},  // background: tan
      {255, 140, 0, 255},    // parking: orange
      {255, 0, 255, 255},    // road-like roof: magenta
      {0, 255, 255, 255},    // glare: cyan
  };
}

Scene GenerateScene(const SceneOptions& options) {
  return internal::GenerateEditedScene(options, {});
}

Scene internal::GenerateEditedScene(const SceneOptions& options, const SiteEdit& edit) {
  options.Check();
  Scene scene;
  scene.options = options;
  internal::Network network =
      internal::GenerateNetwork(options, MixSeed(options.seed, kStreamNetwork));
  if (options.later_reroute && options.years >= 2) internal::AddReroute(options, &network);
  if (options.later_branch && options.years >= 2) internal::AddBranch(options, &network);
  internal::SitePlan plan =
      internal::PlanSite(network, options, MixSeed(options.seed, kStreamSite));
  if (edit) edit(&network, &plan, MixSeed(options.seed, kStreamEdit));
  std::vector<std::string> dates;
  const std::vector<internal::EpochLook> looks = MakeLooks(options, &dates);
  Rng shifts(MixSeed(options.seed, kStreamLooks + 7));
  const raster::GeoRef georef = raster::GeoRef::FromEpsg(
      options.epsg, options.origin_easting_m, options.origin_northing_m, options.gsd_m);
  for (int k = 0; k < options.years; ++k) {
    Epoch e;
    e.name = StrCat("year", k + 1);
    e.date = dates[k];
    e.georef = georef;
    e.sun_azimuth_deg = looks[k].sun_azimuth_deg;
    e.sun_elevation_deg = looks[k].sun_elevation_deg;
    if (k > 0) {
      const double angle = shifts.Uniform(0.0, 2.0 * internal::kPi);
      const double length = shifts.Uniform(0.4, 1.0) * options.misregistration_m;
      e.shift_x_m = length * std::cos(angle);
      e.shift_y_m = length * std::sin(angle);
      internal::ExactMisregistration(options, &e);
    }
    internal::EpochGraph graph = internal::BuildEpochGraph(network, k, options);
    const std::vector<internal::Polygon> glare =
        internal::PlanGlare(plan, MixSeed(options.seed, kStreamGlare + k));
    internal::EpochRender render = internal::RenderEpoch(
        network, graph, plan, glare, options, looks[k], e.shift_x_m, e.shift_y_m);
    e.image = render.image;
    e.labels = render.labels;
    e.roads = std::move(graph.roads);
    e.junctions = std::move(graph.junctions);
    for (const internal::ParkingLot& lot : plan.parking) {
      e.objects.push_back({kTruthParking, ToMap(options, lot.outline_m)});
    }
    for (const internal::House& h : plan.houses) {
      if (h.road_like && h.first_epoch <= k) {
        e.objects.push_back({kTruthRoadLikeRoof, ToMap(options, h.footprint_m)});
      }
    }
    for (const internal::Polygon& g : glare) e.objects.push_back({kTruthGlare, ToMap(options, g)});
    if (k > 0) internal::ApplyLaterEpochEdits(options, scene.epochs.front(), &e);
    scene.epochs.push_back(std::move(e));
  }
  return scene;
}

raster::Image ImageOfEpoch(const Epoch& epoch, double gsd_m) {
  raster::Image image;
  image.layout = raster::BandLayout::kRgb;
  image.colour = epoch.image;
  image.valid = cv::Mat(epoch.image.size(), CV_8UC1, cv::Scalar(255));
  image.georef = epoch.georef;
  image.gsd_m = gsd_m;
  return image;
}

}  // namespace survey::sim
