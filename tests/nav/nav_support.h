// A synthetic scene as the onboard side sees it: the scene's map CRS tied to
// a navigation NED frame at its centre, camera frames rendered from its
// orthoimage for a pose, its truth junctions in NED and a feature store
// written from its truth (as an ingest of a perfect map would).
#pragma once

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "survey/geo/camera.h"
#include "survey/raster/georef.h"
#include "survey/sim/scene.h"
#include "survey/store/store.h"

namespace survey::testing {

struct NedJunction {
  Eigen::Vector2d ne_m;
  std::vector<double> azimuths_deg;  // from NED north, sorted
};

// A survey record for a map written by a test.
inline store::SurveyRecord MapSurvey(const std::string& name, const std::string& crs) {
  store::SurveyRecord survey;
  survey.name = name;
  survey.acquisition_date = "2009-06-01";
  survey.gsd_m = 0.5;
  survey.crs_wkt = crs;
  survey.extraction_parameters_json = "{}";
  return survey;
}

class SceneWorld {
 public:
  explicit SceneWorld(const sim::SceneOptions& options)
      : scene_(sim::GenerateScene(options)),
        to_geo_(raster::WktFromEpsg(options.epsg), raster::Wgs84Wkt()),
        to_map_(raster::Wgs84Wkt(), raster::WktFromEpsg(options.epsg)) {
    const double cx = options.origin_easting_m + 0.5 * options.width_m;
    const double cy = options.origin_northing_m - 0.5 * options.height_m;
    ned_ = std::make_unique<geo::LocalNed>(GeodeticOfMap(cx, cy));
    // The map from NED is affine to well under a centimetre over a scene:
    // fitted through three exact points.
    Eigen::Matrix3d ned3, map3;
    const double d = 200.0;
    const Eigen::Vector2d pts[3] = {{0, 0}, {d, 0}, {0, d}};
    for (int k = 0; k < 3; ++k) {
      geo::Geodetic g = ned_->GeodeticFromNed({pts[k].x(), pts[k].y(), 0.0});
      double x = g.lon_deg, y = g.lat_deg;
      to_map_.Transform(&x, &y);
      ned3.col(k) << pts[k], 1.0;
      map3.col(k) << x, y, 1.0;
    }
    map_from_ned_ = map3 * ned3.inverse();
  }

  const sim::Scene& scene() const { return scene_; }
  const geo::LocalNed& ned() const { return *ned_; }

  geo::Geodetic GeodeticOfMap(double x, double y) const {
    to_geo_.Transform(&x, &y);
    return {x, y, 0.0};
  }
  Eigen::Vector2d NedOfMap(double x, double y) const {
    return ned_->NedFromGeodetic(GeodeticOfMap(x, y)).head<2>();
  }
  // Azimuth from NED north at (x, y) of a map-grid azimuth there.
  double NedAzimuthOfMap(double x, double y, double grid_azimuth_deg) const {
    const double a = grid_azimuth_deg * M_PI / 180.0;
    const Eigen::Vector2d p = NedOfMap(x, y);
    const Eigen::Vector2d q = NedOfMap(x + 10.0 * std::sin(a), y + 10.0 * std::cos(a));
    double az = std::atan2(q.y() - p.y(), q.x() - p.x()) * 180.0 / M_PI;
    return az < 0.0 ? az + 360.0 : az;
  }

  std::vector<NedJunction> Junctions(int epoch = 0) const {
    std::vector<NedJunction> out;
    for (const sim::TruthJunction& j : scene_.epochs[epoch].junctions) {
      NedJunction n;
      n.ne_m = NedOfMap(j.x_m, j.y_m);
      for (double a : j.branch_azimuths_deg)
        n.azimuths_deg.push_back(NedAzimuthOfMap(j.x_m, j.y_m, a));
      std::sort(n.azimuths_deg.begin(), n.azimuths_deg.end());
      out.push_back(std::move(n));
    }
    return out;
  }

  // The frame a camera at `pose` sees of epoch `epoch` (flat ground at NED
  // down 0); pixels outside the scene are invalid.
  raster::Image Render(const geo::PinholeCamera& camera,
                       const geo::CameraPose& pose,
                       int epoch = 0) const {
    const sim::Epoch& e = scene_.epochs[epoch];
    const auto& gt = e.georef.map_from_pixel.gt;
    // scene pixel (OpenCV) from map: inverse of the north-up geotransform.
    Eigen::Matrix3d px_from_map;
    px_from_map << 1.0 / gt[1], 0.0, -gt[0] / gt[1] - 0.5, 0.0, 1.0 / gt[5], -gt[3] / gt[5] - 0.5,
        0, 0, 1;
    // Content displaced by the epoch's shift: true (x, y) appears at (x + shift).
    Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
    shift(0, 2) = e.shift_x_m;
    shift(1, 2) = e.shift_y_m;
    const Eigen::Matrix3d scene_from_frame =
        px_from_map * shift * map_from_ned_ *
        geo::PixelFromGroundHomography(camera, pose, 0.0).inverse();
    cv::Matx33d m;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m(i, j) = scene_from_frame(i, j);
    raster::Image f;
    f.layout = raster::BandLayout::kRgb;
    const cv::Size size(camera.width_px, camera.height_px);
    cv::warpPerspective(e.image,
                        f.colour,
                        m,
                        size,
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        cv::BORDER_CONSTANT,
                        cv::Scalar::all(0));
    cv::Mat ones(e.image.size(), CV_8UC1, cv::Scalar(255));
    cv::warpPerspective(ones,
                        f.valid,
                        m,
                        size,
                        cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                        cv::BORDER_CONSTANT,
                        cv::Scalar(0));
    return f;
  }

  // Writes epoch `epoch`'s truth junctions and roads as one survey of a new
  // store at `path` (positions shifted by `offset_ne_m` in NED).
  void WriteTruthStore(const std::string& path,
                       int epoch = 0,
                       const Eigen::Vector2d& offset_ne_m = Eigen::Vector2d::Zero()) const {
    store::Store s(path, store::OpenMode::kCreate);
    const store::SurveyId id = s.CreateSurvey(MapSurvey("truth", "EPSG:32615"));
    const sim::Epoch& e = scene_.epochs[epoch];
    auto lon_lat = [&](double x, double y) {
      const Eigen::Vector2d ne = NedOfMap(x, y) + offset_ne_m;
      const geo::Geodetic g = ned_->GeodeticFromNed({ne.x(), ne.y(), 0.0});
      return store::LonLat{g.lon_deg, g.lat_deg};
    };
    std::vector<store::IntersectionRecord> xs;
    std::vector<int> index_of_junction;
    for (const sim::TruthJunction& j : e.junctions) {
      store::IntersectionRecord r;
      r.position = lon_lat(j.x_m, j.y_m);
      std::vector<double> az;
      for (double a : j.branch_azimuths_deg) az.push_back(NedAzimuthOfMap(j.x_m, j.y_m, a));
      std::sort(az.begin(), az.end());
      for (size_t k = 0; k < az.size(); ++k) {
        r.branch_azimuths_deg.push_back(az[k]);
        r.angle_gaps_deg.push_back(k + 1 < az.size() ? az[k + 1] - az[k] : az[0] + 360.0 - az[k]);
        r.branch_widths_m.push_back(j.branch_widths_m[k]);
      }
      if (j.id >= static_cast<int>(index_of_junction.size()))
        index_of_junction.resize(j.id + 1, -1);
      index_of_junction[j.id] = static_cast<int>(xs.size());
      xs.push_back(std::move(r));
    }
    std::vector<store::RoadRecord> roads;
    for (const sim::TruthRoad& t : e.roads) {
      store::RoadRecord r;
      for (const auto& p : t.centreline_m) r.polyline.push_back(lon_lat(p.x, p.y));
      if (r.polyline.size() < 2) continue;
      r.width_m = t.width_m;
      double len = 0.0;
      for (size_t k = 1; k < t.centreline_m.size(); ++k)
        len += cv::norm(t.centreline_m[k] - t.centreline_m[k - 1]);
      r.length_m = len;
      auto end = [&](int junction) {
        store::IntersectionRef ref;
        if (junction >= 0 && junction < static_cast<int>(index_of_junction.size()))
          ref.tile_index = index_of_junction[junction];
        return ref;
      };
      r.ends = {end(t.from_junction), end(t.to_junction)};
      roads.push_back(std::move(r));
    }
    s.WriteTile(id, "t0", xs, roads);
    s.FinishSurvey(id);
  }

 private:
  sim::Scene scene_;
  raster::CrsTransform to_geo_;
  raster::CrsTransform to_map_;
  std::unique_ptr<geo::LocalNed> ned_;
  Eigen::Matrix3d map_from_ned_;
};

// A nadir camera pose at `ne_m`, `altitude_m` above the ground (down 0),
// heading `heading_deg`, level.
// With `roll_deg` and `pitch_deg`, the attitude yaw-pitch-roll (ZYX) of a
// banked aircraft.
inline geo::CameraPose NadirPose(const Eigen::Vector2d& ne_m,
                                 double altitude_m,
                                 double heading_deg,
                                 double roll_deg = 0.0,
                                 double pitch_deg = 0.0) {
  const double k = M_PI / 180.0;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(heading_deg * k, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch_deg * k, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll_deg * k, Eigen::Vector3d::UnitX()));
  return geo::CameraPoseFromBody({ne_m.x(), ne_m.y(), -altitude_m}, q);
}

}  // namespace survey::testing
