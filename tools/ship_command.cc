// survey ship and survey verify: ship files for the aircraft
// (export/ship.h, store/ship_file.h).
#include "ship_command.h"

#include <ogrsf_frmts.h>
#include <signal.h>

#include <cstdio>
#include <memory>

#include "survey/diff/stable.h"
#include "survey/store/ship_file.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {
namespace {

struct DatasetCloser {
  void operator()(GDALDataset* ds) const { GDALClose(ds); }
};

std::vector<store::LonLat> Points(const OGRLineString& line) {
  std::vector<store::LonLat> out;
  for (int k = 0; k < line.getNumPoints(); ++k) out.push_back({line.getX(k), line.getY(k)});
  return out;
}

// Every geometry of every layer, in lon/lat (transformed when the layer has
// another CRS), passed to `take`.
template <typename Take>
void ForEachGeometry(const std::string& path, const Take& take) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset, DatasetCloser> ds(static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
  if (!ds) throw InputError(StrCat(path, ": cannot open as a vector file"));
  OGRSpatialReference wgs84;
  wgs84.importFromEPSG(4326);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  for (OGRLayer* layer : ds->GetLayers()) {
    std::unique_ptr<OGRCoordinateTransformation> to_wgs84;
    if (const OGRSpatialReference* srs = layer->GetSpatialRef()) {
      OGRSpatialReference source(*srs);
      source.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
      if (!source.IsSame(&wgs84)) {
        to_wgs84.reset(OGRCreateCoordinateTransformation(&source, &wgs84));
        if (!to_wgs84) throw InputError(StrCat(path, ": cannot transform its CRS to WGS84"));
      }
    }
    for (auto& feature : *layer) {
      const OGRGeometry* g = feature->GetGeometryRef();
      if (g == nullptr) continue;
      std::unique_ptr<OGRGeometry> copy(g->clone());
      if (to_wgs84 && copy->transform(to_wgs84.get()) != OGRERR_NONE) {
        throw InputError(StrCat(path, ": cannot transform a geometry to WGS84"));
      }
      OGREnvelope box;
      copy->getEnvelope(&box);
      if (!(box.MinX >= -180.0 && box.MaxX <= 180.0 && box.MinY >= -90.0 && box.MaxY <= 90.0)) {
        throw InputError(StrCat(path,
                                ": feature ",
                                feature->GetFID(),
                                ": coordinates (",
                                box.MinX,
                                ", ",
                                box.MinY,
                                ") are not longitude/latitude: the file names no CRS, or one "
                                "GDAL cannot read"));
      }
      take(*copy);
    }
  }
}

}  // namespace

std::vector<std::vector<std::vector<store::LonLat>>> ReadPolygons(const std::string& path) {
  std::vector<std::vector<std::vector<store::LonLat>>> out;
  auto add = [&](const OGRPolygon& p) {
    std::vector<std::vector<store::LonLat>> rings;
    if (p.getExteriorRing() == nullptr) return;
    rings.push_back(Points(*p.getExteriorRing()));
    for (int k = 0; k < p.getNumInteriorRings(); ++k)
      rings.push_back(Points(*p.getInteriorRing(k)));
    out.push_back(std::move(rings));
  };
  ForEachGeometry(path, [&](const OGRGeometry& g) {
    const auto type = wkbFlatten(g.getGeometryType());
    if (type == wkbPolygon) add(*g.toPolygon());
    if (type == wkbMultiPolygon) {
      for (const OGRPolygon* p : *g.toMultiPolygon()) add(*p);
    }
  });
  if (out.empty()) throw InputError(StrCat(path, ": holds no polygon"));
  return out;
}

std::vector<std::vector<store::LonLat>> ReadLines(const std::string& path) {
  std::vector<std::vector<store::LonLat>> out;
  ForEachGeometry(path, [&](const OGRGeometry& g) {
    const auto type = wkbFlatten(g.getGeometryType());
    if (type == wkbLineString) out.push_back(Points(*g.toLineString()));
    if (type == wkbMultiLineString) {
      for (const OGRLineString* l : *g.toMultiLineString()) out.push_back(Points(*l));
    }
  });
  if (out.empty()) throw InputError(StrCat(path, ": holds no line (the flight track)"));
  return out;
}

CLI::App* AddShipCommand(CLI::App& app, ShipCommandOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "ship",
      "Write a compact ship file of a region of the store for the onboard matcher: a\n"
      "read-only GeoPackage with the intersection descriptors, road splines, widths and\n"
      "connectivity, its R-trees, and FILE.manifest.json (SHA-256, counts, versions).\n"
      "Region: --bbox, --polygon or --corridor with --buffer-m (geodesic). Surveys:\n"
      "--survey NAME or --latest; --stable K keeps the features seen in at least K\n"
      "surveys: intersections by lineage persistence >= K; roads whose intersection\n"
      "ends all are, or that the road consensus finds in K surveys (each earlier\n"
      "survey diffed with the base one: misregistration removed, centrelines matched\n"
      "over --stable-overlap of the road's length), shipped with their ends.\n"
      "Built aside, verified, then renamed: a failure leaves no file. Exit codes: 2 bad\n"
      "option (also --stable K over the survey count), 3 no such store/survey or an\n"
      "empty selection, 5 target exists (without --overwrite) or cannot be written.");
  sub->add_option("--db", o->ship.store_path, "Feature store to ship from")->required();
  sub->add_option("--output,-o", o->ship.output, "Ship file to write (.gpkg)")->required();
  auto* bbox = sub->add_option("--bbox", o->bbox, "Region box W S E N, degrees")->expected(4);
  auto* polygon = sub->add_option("--polygon", o->polygon, "Region polygons (GeoJSON)");
  auto* corridor =
      sub->add_option("--corridor", o->corridor, "Flight track (GeoJSON lines) to buffer");
  sub->add_option("--buffer-m", o->buffer_m, "Corridor half-width, metres (geodesic)");
  bbox->excludes(polygon)->excludes(corridor);
  polygon->excludes(corridor);
  auto* survey = sub->add_option("--survey", o->ship.survey, "Base survey by name");
  auto* latest = sub->add_flag("--latest", o->ship.latest, "Base survey: the latest complete one");
  survey->excludes(latest);
  sub->add_option("--stable",
                  o->ship.min_surveys,
                  "Only features seen in at least K surveys up to the base survey (default\n"
                  "base: the latest)");
  sub->add_option("--stable-overlap",
                  o->stable_overlap,
                  "--stable: share of a road's length another survey must match, (0, 1]")
      ->capture_default_str();
  sub->add_flag("!--no-road-consensus",
                o->road_consensus,
                "--stable: roads by their intersection ends' lineage only");
  sub->add_flag("--overwrite", o->ship.overwrite, "Replace an existing ship file");
  sub->add_option("--simplify-m",
                  o->ship.simplify_m,
                  "Road geometry simplified to within this many metres (splines exact)")
      ->capture_default_str();
  sub->add_option("--page-size", o->ship.write.page_size_bytes, "SQLite page size, bytes")
      ->capture_default_str();
  sub->add_flag("--quiet,-q", o->quiet, "No summary on stderr");
  return sub;
}

int RunShip(const ShipCommandOptions& c) {
  exports::ShipOptions o = c.ship;
  // -o --overwrite naming the store replaced it with the ship file (exit 0).
  CheckOutputsAreNotInputs(
      {{"-o", o.output}, {"-o's manifest", o.output + ".manifest.json"}},
      {{"--db", o.store_path}, {"--polygon", c.polygon}, {"--corridor", c.corridor}});
  const int regions = !c.bbox.empty() + !c.polygon.empty() + !c.corridor.empty();
  if (regions != 1) throw OptionError("ship needs one region: --bbox, --polygon or --corridor");
  if (!c.bbox.empty()) {
    o.region.kind = exports::ShipRegion::Kind::kBox;
    o.region.box = {c.bbox[0], c.bbox[1], c.bbox[2], c.bbox[3]};
  } else if (!c.polygon.empty()) {
    o.region.kind = exports::ShipRegion::Kind::kPolygon;
    o.region.polygons = ReadPolygons(c.polygon);
    o.region.source = c.polygon;
  } else {
    if (!(c.buffer_m > 0)) throw OptionError("--corridor needs --buffer-m M > 0");
    o.region.kind = exports::ShipRegion::Kind::kCorridor;
    o.region.tracks = ReadLines(c.corridor);
    o.region.buffer_m = c.buffer_m;
    o.region.source = c.corridor;
  }
  if (c.buffer_m != 0 && c.corridor.empty()) throw OptionError("--buffer-m goes with --corridor");
  if (o.min_surveys > 0 && o.survey.empty()) o.latest = true;  // --stable K alone: latest base
  diff::StableRoadsOptions stable;
  stable.min_overlap = c.stable_overlap;
  stable.Check();
  if (o.min_surveys > 0 && c.road_consensus) {
    o.stable_roads = [&](const store::Store& st, const store::SurveyRecord& base, int k) {
      const diff::StableRoads r = diff::FindStableRoads(st, base, k, stable);
      if (!c.quiet) {
        for (const std::string& n : r.notes) std::fprintf(stderr, "ship: stable: %s\n", n.c_str());
        std::fprintf(stderr,
                     "ship: stable: %zu of %d roads of '%s' seen in at least %d surveys\n",
                     r.road_ids.size(),
                     r.base_roads,
                     base.name.c_str(),
                     k);
      }
      return r.road_ids;
    };
  }
  const StopSignals signals;
  o.stop = signals.flag();
  const exports::ShipSummary s = exports::Ship(o);
  if (s.interrupted) {
    const int sig = signals.signal();
    std::fprintf(stderr,
                 "survey: error: ship interrupted by %s; no file written\n",
                 sig == SIGTERM ? "SIGTERM" : "SIGINT");
    return 128 + sig;
  }
  if (!c.quiet) {
    const store::ShipManifest& m = s.manifest;
    std::fprintf(stderr,
                 "ship: %lld intersections (%lld in the region, %lld road ends beyond it), %lld "
                 "roads (%.3f km), %lld bytes (%.1f%% of the %lld-byte store): %.0f B per "
                 "intersection, %.0f B per km of road, %.0f B per km^2 (%.3f km^2); wrote %s "
                 "and %s\n",
                 static_cast<long long>(m.intersections),
                 static_cast<long long>(s.region_intersections),
                 static_cast<long long>(s.end_intersections),
                 static_cast<long long>(m.roads),
                 m.road_length_km,
                 static_cast<long long>(m.size_bytes),
                 s.store_bytes > 0 ? 100.0 * m.size_bytes / s.store_bytes : 0.0,
                 static_cast<long long>(s.store_bytes),
                 m.intersections > 0 ? double(m.size_bytes) / m.intersections : 0.0,
                 m.road_length_km > 0 ? m.size_bytes / m.road_length_km : 0.0,
                 m.region_area_km2 > 0 ? m.size_bytes / m.region_area_km2 : 0.0,
                 m.region_area_km2,
                 c.ship.output.c_str(),
                 s.manifest_path.c_str());
  }
  return 0;
}

CLI::App* AddVerifyCommand(CLI::App& app, VerifyOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "verify",
      "Verify a ship file as the aircraft opens it (store::OpenShipFile): its manifest\n"
      "(FILE.manifest.json) must match its size, SHA-256, ship format and store schema\n"
      "versions and feature counts, and it must pass PRAGMA quick_check. Prints the\n"
      "manifest as JSON on stdout. Exit codes: 0 verified, 3 missing, modified, truncated\n"
      "or mismatched (one line says which), 4 a newer ship or manifest format.");
  sub->add_option("ship_file", o->ship_file, "Ship file")->required();
  sub->add_flag("--quiet,-q", o->quiet, "Nothing on stdout");
  return sub;
}

int RunVerify(const VerifyOptions& o) {
  const store::ShipManifest m = store::VerifyShipFile(o.ship_file);
  if (!o.quiet) std::fputs(store::ShipManifestJson(m).c_str(), stdout);
  return 0;
}

}  // namespace survey::tools
