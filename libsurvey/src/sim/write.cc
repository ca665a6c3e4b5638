// WriteScene: GeoTIFFs, GeoJSON truth (RFC 7946) and scene.json.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include "survey/raster/raster.h"
#include "survey/sim/scene.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

namespace survey::sim {
namespace {

constexpr int kLonLatDigits = 12;  // ~1e-7 m at these magnitudes

void WriteText(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError(StrCat(tmp.string(), ": cannot open for writing"));
    out << text;
    out.flush();
    if (!out) throw OutputError(StrCat(tmp.string(), ": write failed"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw OutputError(StrCat(path.string(), ": cannot rename: ", ec.message()));
}

struct LonLat {
  double lon, lat;
};

class ToWgs84 {
 public:
  explicit ToWgs84(const std::string& map_wkt) : transform_(map_wkt, raster::Wgs84Wkt()) {}
  LonLat operator()(const cv::Point2d& p) const {
    double x = p.x, y = p.y;
    transform_.Transform(&x, &y);
    return {x, y};
  }

 private:
  raster::CrsTransform transform_;
};

void Position(JsonWriter& w, const LonLat& p) {
  w.BeginArray().Double(p.lon, kLonLatDigits).Double(p.lat, kLonLatDigits).EndArray();
}

std::string RoadsGeoJson(const Epoch& e, const ToWgs84& to_wgs84, int epsg) {
  JsonWriter w(1);
  w.BeginObject().Key("type").String("FeatureCollection").Key("name").String(e.name + "_roads");
  w.Key("features").BeginArray();
  for (const TruthRoad& r : e.roads) {
    double length = 0.0;
    for (size_t i = 1; i < r.centreline_m.size(); ++i) {
      length += cv::norm(r.centreline_m[i] - r.centreline_m[i - 1]);
    }
    w.BeginObject().Key("type").String("Feature");
    w.Key("properties").BeginObject();
    w.Key("id").Int(r.id).Key("street_id").Int(r.street_id).Key("width_m").Double(r.width_m);
    w.Key("from_junction").Int(r.from_junction).Key("to_junction").Int(r.to_junction);
    w.Key("dual_carriageway").Bool(r.dual_carriageway);
    w.Key("bulb_radius_m").Double(r.bulb_radius_m).Key("length_m").Double(length, 9);
    w.Key("epsg").Int(epsg);
    w.EndObject();
    w.Key("geometry").BeginObject().Key("type").String("LineString").Key("coordinates");
    w.BeginArray();
    for (const cv::Point2d& p : r.centreline_m) Position(w, to_wgs84(p));
    w.EndArray().EndObject().EndObject();
  }
  w.EndArray().EndObject();
  return w.str() + "\n";
}

std::string JunctionsGeoJson(const Epoch& e, const ToWgs84& to_wgs84, int epsg) {
  JsonWriter w(1);
  w.BeginObject().Key("type").String("FeatureCollection").Key("name").String(e.name + "_junctions");
  w.Key("features").BeginArray();
  for (const TruthJunction& j : e.junctions) {
    w.BeginObject().Key("type").String("Feature");
    w.Key("properties").BeginObject();
    w.Key("id").Int(j.id).Key("kind").String(JunctionKindName(j.kind));
    w.Key("n_branches").Int(static_cast<int64_t>(j.branch_azimuths_deg.size()));
    w.Key("branch_azimuths_deg").DoubleArray(j.branch_azimuths_deg, 8);
    w.Key("branch_widths_m").DoubleArray(j.branch_widths_m, 6);
    w.Key("x_m").Double(j.x_m, 17).Key("y_m").Double(j.y_m, 17).Key("epsg").Int(epsg);
    w.EndObject();
    w.Key("geometry").BeginObject().Key("type").String("Point").Key("coordinates");
    Position(w, to_wgs84(cv::Point2d(j.x_m, j.y_m)));
    w.EndObject().EndObject();
  }
  w.EndArray().EndObject();
  return w.str() + "\n";
}

const char* LabelName(TruthLabel label) {
  switch (label) {
    case kTruthNodata:
      return "nodata";
    case kTruthRoad:
      return "road";
    case kTruthGreenery:
      return "greenery";
    case kTruthWater:
      return "water";
    case kTruthBackground:
      return "background";
    case kTruthParking:
      return "parking";
    case kTruthRoadLikeRoof:
      return "road_like_roof";
    case kTruthGlare:
      return "glare";
  }
  return "unknown";
}

std::string ObjectsGeoJson(const Epoch& e, const ToWgs84& to_wgs84, int epsg) {
  JsonWriter w(1);
  w.BeginObject().Key("type").String("FeatureCollection").Key("name").String(e.name + "_objects");
  w.Key("features").BeginArray();
  for (size_t k = 0; k < e.objects.size(); ++k) {
    const TruthObject& o = e.objects[k];
    std::vector<LonLat> ring;
    for (const cv::Point2d& p : o.outline_m) ring.push_back(to_wgs84(p));
    // RFC 7946: exterior rings counter-clockwise, closed.
    double area = 0.0;
    for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
      area += ring[j].lon * ring[i].lat - ring[i].lon * ring[j].lat;
    }
    if (area < 0.0) std::reverse(ring.begin(), ring.end());
    if (!ring.empty()) ring.push_back(ring.front());
    w.BeginObject().Key("type").String("Feature");
    w.Key("properties").BeginObject();
    w.Key("id").Int(static_cast<int64_t>(k)).Key("label").Int(o.label);
    w.Key("class").String(LabelName(o.label)).Key("epsg").Int(epsg);
    w.EndObject();
    w.Key("geometry").BeginObject().Key("type").String("Polygon").Key("coordinates");
    w.BeginArray().BeginArray();
    for (const LonLat& p : ring) Position(w, p);
    w.EndArray().EndArray().EndObject().EndObject();
  }
  w.EndArray().EndObject();
  return w.str() + "\n";
}

void OptionsJson(JsonWriter& w, const SceneOptions& o) {
  w.BeginObject();
  w.Key("seed").Int(static_cast<int64_t>(o.seed)).Key("gsd_m").Double(o.gsd_m);
  w.Key("width_m").Double(o.width_m).Key("height_m").Double(o.height_m);
  w.Key("epsg").Int(o.epsg);
  w.Key("origin_easting_m").Double(o.origin_easting_m, 15);
  w.Key("origin_northing_m").Double(o.origin_northing_m, 15);
  w.Key("years").Int(o.years).Key("block_size_m").Double(o.block_size_m);
  w.Key("misregistration_m").Double(o.misregistration_m);
  w.Key("curved_streets").Bool(o.curved_streets).Key("cul_de_sacs").Bool(o.cul_de_sacs);
  w.Key("dual_carriageway").Bool(o.dual_carriageway).Key("parking_lots").Bool(o.parking_lots);
  w.Key("water").Bool(o.water).Key("trees").Bool(o.trees).Key("shadows").Bool(o.shadows);
  w.Key("max_grid_rotation_deg").Double(o.max_grid_rotation_deg);
  w.Key("first_year").Int(o.first_year);
  w.EndObject();
}

}  // namespace

void WriteScene(const Scene& scene, const std::string& out_dir) {
  const std::filesystem::path dir(out_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw OutputError(StrCat(out_dir, ": cannot create folder", ec ? ": " + ec.message() : ""));
  }
  const int epsg = scene.options.epsg;
  JsonWriter js(2);
  js.BeginObject();
  js.Key("generator").String("survey sim " SURVEY_VERSION);
  js.Key("options");
  OptionsJson(js, scene.options);
  js.Key("misregistration_convention")
      .String(
          "georef is nominal for every epoch; content of an epoch is displaced by "
          "(shift_x_m, shift_y_m) in map coordinates: true = georef(pixel) - shift");
  js.Key("label_codes").BeginObject();
  for (int code = 0; code <= kTruthGlare; ++code) {
    js.Key(std::to_string(code)).String(LabelName(static_cast<TruthLabel>(code)));
  }
  js.EndObject();
  js.Key("epochs").BeginArray();
  for (const Epoch& e : scene.epochs) {
    const std::string image = e.name + ".tif", labels = e.name + "_labels.tif";
    const std::string roads = e.name + "_roads.geojson";
    const std::string junctions = e.name + "_junctions.geojson";
    const std::string objects = e.name + "_objects.geojson";
    raster::WriteOptions image_options;
    image_options.band_descriptions = {"red", "green", "blue"};
    if (!e.nodata_areas_m.empty() || e.rotation_deg != 0.0) image_options.nodata = 0.0;
    raster::WriteGeoTiff((dir / image).string(), e.image, e.georef, image_options);
    raster::WriteOptions label_options;
    label_options.nodata = 0.0;
    label_options.colour_table = LabelColourTable();
    label_options.band_descriptions = {"truth label (survey::sim::TruthLabel)"};
    raster::WriteGeoTiff((dir / labels).string(), e.labels, e.georef, label_options);
    ToWgs84 to_wgs84(e.georef.crs_wkt);
    WriteText(dir / roads, RoadsGeoJson(e, to_wgs84, epsg));
    WriteText(dir / junctions, JunctionsGeoJson(e, to_wgs84, epsg));
    WriteText(dir / objects, ObjectsGeoJson(e, to_wgs84, epsg));

    js.BeginObject();
    js.Key("name").String(e.name).Key("date").String(e.date);
    js.Key("shift_x_m").Double(e.shift_x_m).Key("shift_y_m").Double(e.shift_y_m);
    js.Key("sun_azimuth_deg").Double(e.sun_azimuth_deg, 6);
    js.Key("sun_elevation_deg").Double(e.sun_elevation_deg, 6);
    js.Key("width_px").Int(e.image.cols).Key("height_px").Int(e.image.rows);
    js.Key("geotransform").BeginArray();
    for (double g : e.georef.map_from_pixel.gt) js.Double(g, 15);
    js.EndArray();
    js.Key("image").String(image).Key("labels").String(labels).Key("roads").String(roads);
    js.Key("junctions").String(junctions).Key("objects").String(objects);
    js.Key("n_roads").Int(static_cast<int64_t>(e.roads.size()));
    js.Key("n_junctions").Int(static_cast<int64_t>(e.junctions.size()));
    js.Key("n_objects").Int(static_cast<int64_t>(e.objects.size()));
    if (e.rotation_deg != 0.0) js.Key("rotation_deg").Double(e.rotation_deg);
    if (&e != &scene.epochs.front()) {
      // Addition: the truth changes since the previous epoch.
      const Epoch& previous = *(&e - 1);
      const std::string changes = "changes_" + previous.name + "_" + e.name + ".geojson";
      WriteTruthChanges(previous, e, (dir / changes).string());
      js.Key("changes").String(changes);
    }
    js.EndObject();
  }
  js.EndArray().EndObject();
  WriteText(dir / "scene.json", js.str() + "\n");
}

}  // namespace survey::sim
