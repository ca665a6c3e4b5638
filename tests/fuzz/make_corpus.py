#!/usr/bin/python3
"""Writes the seed corpora of the fuzz targets: corpus/<target>/seed_*.

Usage: make_corpus.py [CORPUS_DIR]   (default: corpus/ beside this script)

Every seed is made here from scratch (blobs with struct, after the layouts
of schema/README.md and schema/ship/README.md; small hand-written JSON, YAML,
TOML and GeoJSON), or taken from a file the project itself ships: the
bundled model (libsurvey/models/default_rgb.yaml), samples/flight/*.json and
samples/suburb/scene.toml. The flight_recording seeds come from
RecordingWriter: `SURVEY_FUZZ_WRITE_SEED=FILE flight_recording_fuzz` writes
one (see README.md). Crashing inputs found by fuzzing are committed beside
the seeds as crash_* and are not written by this script.
"""
import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def write(corpus, target, name, data):
    folder = os.path.join(corpus, target)
    os.makedirs(folder, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(folder, "seed_" + name), "wb") as f:
        f.write(data)


def copy(corpus, target, name, source):
    with open(os.path.join(ROOT, source), "rb") as f:
        write(corpus, target, name, f.read())


# --- blobs -----------------------------------------------------------------

def store_spline(degree, knots, control, origin=(-94.5, 37.07, 300.0)):
    out = struct.pack("<BBII", 1, degree, len(knots), len(control))
    out += struct.pack("<3d", *origin)
    out += struct.pack("<%dd" % len(knots), *knots)
    for e, n in control:
        out += struct.pack("<2d", e, n)
    return out


def ship_spline(degree, knots, control, origin=(-94.5, 37.07, 300.0)):
    out = struct.pack("<BBHH", 2, degree, len(knots), len(control))
    out += struct.pack("<2df", *origin)
    out += struct.pack("<%df" % len(knots), *knots)
    for e, n in control:
        out += struct.pack("<2f", e, n)
    return out


def clamped_cubic(n_control, length):
    inner = [length * i / (n_control - 3) for i in range(1, n_control - 3)]
    return [0.0] * 4 + inner + [length] * 4


def gp_header(flags=0x03, envelope=None, big=False):
    out = b"GP\x00" + bytes([flags & ~1 if big else flags])
    e = ">" if big else "<"
    out += struct.pack(e + "i", 4326)
    if envelope is not None:
        out += struct.pack(e + "%dd" % len(envelope), *envelope)
    return out


def wkb(type_, body, big=False):
    e = ">" if big else "<"
    return bytes([0 if big else 1]) + struct.pack(e + "I", type_) + body


def points(coords, big=False):
    e = ">" if big else "<"
    return b"".join(struct.pack(e + "%dd" % len(c), *c) for c in coords)


def linestring(coords, type_=2, big=False):
    e = ">" if big else "<"
    return wkb(type_, struct.pack(e + "I", len(coords)) + points(coords, big), big)


def branches(pairs):
    out = struct.pack("<BB", 1, len(pairs))
    for azimuth_centi, width_cm in pairs:
        out += struct.pack("<HH", azimuth_centi, width_cm)
    return out


def blobs(corpus):
    c = [(0.0, 0.0), (10.0, 1.0), (20.0, -1.0), (30.0, 0.5), (40.0, 0.0)]
    write(corpus, "spline_blob", "store_cubic", store_spline(3, clamped_cubic(5, 40.0), c))
    write(corpus, "spline_blob", "store_linear",
          store_spline(1, [0.0, 0.0, 25.0, 25.0], [(0.0, 0.0), (25.0, 0.0)]))
    write(corpus, "spline_blob", "ship_cubic", ship_spline(3, clamped_cubic(5, 40.0), c))
    write(corpus, "spline_blob", "ship_linear",
          ship_spline(1, [0.0, 0.0, 25.0, 25.0], [(0.0, 0.0), (25.0, 0.0)]))

    p = (-94.5, 37.07)
    line = [(-94.5, 37.07), (-94.4999, 37.0701), (-94.4998, 37.0701)]
    write(corpus, "geometry_blob", "point_envelope",
          gp_header(0x03, (p[0], p[0], p[1], p[1])) + wkb(1, points([p])))
    write(corpus, "geometry_blob", "point_bare", gp_header(0x01) + wkb(1, points([p])))
    write(corpus, "geometry_blob", "point_big_endian",
          gp_header(0x00, big=True) + wkb(1, points([p], big=True), big=True))
    write(corpus, "geometry_blob", "point_z", gp_header(0x01) + wkb(1001, points([p + (300.0,)])))
    write(corpus, "geometry_blob", "point_empty",
          gp_header(0x11) + wkb(1, points([(math.nan, math.nan)])))
    write(corpus, "geometry_blob", "line_envelope",
          gp_header(0x03, (-94.5, -94.4998, 37.07, 37.0701)) + linestring(line))
    write(corpus, "geometry_blob", "line_bare", gp_header(0x01) + linestring(line))
    write(corpus, "geometry_blob", "line_zm_xyzm_envelope",
          gp_header(0x09, (-94.5, -94.4998, 37.07, 37.0701, 0, 1, 0, 1)) +
          wkb(3002, struct.pack("<I", 2) + points([(-94.5, 37.07, 1, 2), (-94.4, 37.1, 3, 4)])))
    ring = [(0, 0), (1, 0), (1, 1), (0, 0)]
    write(corpus, "geometry_blob", "polygon",
          gp_header(0x01) + wkb(3, struct.pack("<I", 1) + struct.pack("<I", 4) + points(ring)))
    write(corpus, "geometry_blob", "multilinestring",
          gp_header(0x01) + wkb(5, struct.pack("<I", 2) + linestring(line) + linestring(line[:2])))
    write(corpus, "geometry_blob", "collection",
          gp_header(0x01) + wkb(7, struct.pack("<I", 2) + wkb(1, points([p])) + linestring(line)))

    write(corpus, "descriptor_blob", "branches_4", branches(
        [(0, 600), (9000, 700), (18000, 600), (27000, 800)]))
    write(corpus, "descriptor_blob", "branches_3", branches([(4550, 650), (16025, 600), (31099, 720)]))
    write(corpus, "descriptor_blob", "branches_0", branches([]))
    write(corpus, "descriptor_blob", "branches_equal_azimuths",
          branches([(0, 1), (0, 0), (0, 600), (27000, 800)]))
    write(corpus, "descriptor_blob", "json_azimuths", "[0,90.5,181.25,270]")
    write(corpus, "descriptor_blob", "json_widths", " [ 6.5 , 7e0,1.25E+1 ]\n")
    write(corpus, "descriptor_blob", "json_empty", "[]")


# --- text formats ----------------------------------------------------------

SHIP_MANIFEST = """{
  "format": "survey-ship-manifest",
  "format_version": 1,
  "file": "town.gpkg",
  "size_bytes": 65536,
  "sha256": "%s",
  "ship_format_version": 1,
  "store_schema_version": 5,
  "software_version": "0.1.0",
  "created_utc": "2026-01-01T00:00:00.000Z",
  "source_store": "town.gpkg",
  "counts": {"intersections": 3, "roads": 2, "road_ends": 4},
  "extent": {"lon_min_deg": -94.55, "lat_min_deg": 37.07,
             "lon_max_deg": -94.54, "lat_max_deg": 37.08},
  "surveys": [{"id": 1, "name": "year1", "acquisition_date": "2009-08-08"}],
  "selection": {"region": {"kind": "bbox", "bbox": [-180, -90, 180, 90]}},
  "sizes": {"road_length_km": 1.5, "region_area_km2": 0.25}
}
""" % ("0" * 64)

ROADS_GEOJSON = """{"type": "FeatureCollection", "features": [
 {"type": "Feature", "properties": {"class": "road", "width_m": 7},
  "geometry": {"type": "LineString", "coordinates": [[-94.5, 37.07], [-94.4999, 37.0701]]}},
 {"type": "Feature", "properties": {"n_branches": 3, "branch_azimuths_deg": "[10, 100.5, 250]"},
  "geometry": {"type": "Point", "coordinates": [-94.5, 37.07]}},
 {"type": "Feature", "properties": {"branch_azimuths_deg": [0, 90, 180, 270]},
  "geometry": {"type": "MultiPoint", "coordinates": [[-94.5, 37.07, 3]]}},
 {"type": "Feature", "properties": {},
  "geometry": {"type": "MultiLineString", "coordinates": [[[-94.5, 37.0], [-94.4, 37.1]]]}},
 {"type": "Feature", "properties": {}, "geometry": null}
]}
"""

LABELS_GEOJSON = """{"type": "FeatureCollection",
 "crs": {"type": "name", "properties": {"name": "EPSG:32615"}},
 "features": [
 {"type": "Feature", "properties": {"class": "water"}, "geometry": {"type": "Polygon",
  "coordinates": [[[362005, 4104995], [362010, 4104995], [362010, 4104990],
                   [362005, 4104990], [362005, 4104995]]]}},
 {"type": "Feature", "properties": {"class": "road", "width_m": 4}, "geometry": {
  "type": "LineString", "coordinates": [[362000, 4104980], [362030, 4104980]]}},
 {"type": "Feature", "properties": {"class": 2}, "geometry": {"type": "MultiPolygon",
  "coordinates": [[[[362020, 4104995], [362025, 4104995], [362025, 4104990],
                    [362020, 4104995]]]]}},
 {"type": "Feature", "properties": {}, "geometry": {"type": "MultiLineString",
  "coordinates": [[[362001, 4104970], [362020, 4104975]]]}}
]}
"""

LABELS_WGS84 = """{"type": "FeatureCollection", "features": [
 {"type": "Feature", "properties": {"class": "background"}, "geometry": {"type": "Polygon",
  "coordinates": [[[-93.0, 37.07], [-92.9, 37.07], [-92.9, 37.08], [-93.0, 37.07]]]}}]}
"""


def text(corpus):
    copy(corpus, "model_yaml", "default_rgb", "libsurvey/models/default_rgb.yaml")
    write(corpus, "model_yaml", "not_a_model", "%YAML:1.0\n---\nformat: other\n")
    write(corpus, "model_yaml", "nested", "%YAML:1.0\n---\nformat: survey-ml-classifier\n"
          "classes:\n  - { code: 1, mean: [ [1, 2] ] }\n")

    copy(corpus, "flight_json", "plan", "samples/flight/plan.json")
    copy(corpus, "flight_json", "joplin_plan", "samples/flight/joplin_plan.json")
    copy(corpus, "flight_json", "suburb_plan", "samples/suburb/flight_plan.json")
    copy(corpus, "flight_json", "camera", "samples/flight/camera.json")
    write(corpus, "flight_json", "camera_pinhole",
          '{"width_px": 64, "height_px": 48, "fx_px": 50, "fy_px": 50.5, "cx_px": 31.5, '
          '"cy_px": 23.5}')

    copy(corpus, "synth_recipe", "suburb", "samples/suburb/scene.toml")
    write(corpus, "synth_recipe", "quoted",
          "# comment\nworld = \"town\"\nseed = '7'\nyears=1\n\nlater-reroute = true  # flag\n")

    write(corpus, "ship_manifest", "manifest", SHIP_MANIFEST)
    write(corpus, "eval_vector", "roads_junctions", ROADS_GEOJSON)
    write(corpus, "eval_vector", "numbers", "[1, 2.5, -3e2]")
    write(corpus, "labels", "utm", LABELS_GEOJSON)
    write(corpus, "labels", "wgs84", LABELS_WGS84)


def main():
    corpus = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "corpus")
    blobs(corpus)
    text(corpus)


if __name__ == "__main__":
    main()
