#!/usr/bin/python3
"""Generates the bad-input corpus of tests/cli/bad_input_test.cc (issue 15).

Usage: make_cases.py OUT_DIR

Writes one file (or folder) per case into OUT_DIR and OUT_DIR/cases.tsv, one
line per run: case name, the `survey` arguments, the exit code the README's
"Errors and exit codes" documents, and a fragment the single error line must
hold (the bad file's name unless said otherwise). In the arguments
  {case}   is OUT_DIR/<the case's file>,
  {out}    an empty folder the outputs go to (it must stay empty),
  {image} {labels} {model} {roads} {pred} {db}   good inputs the test makes
           (a synthetic scene, its labels, a model trained on it, its truth
           roads, an extraction of it, a store holding it),
  {damaged}  a copy of {db} with its intersections' b-tree root page
           overwritten (the test makes it: it needs a real store),
  {plan}   the sample's flight plan,
  {truncated_frame} {garbage_frame}  copies of a small recording over {image}
           with its first frame cut short or overwritten (the test makes them).
Nothing here is copied data: every case is made from scratch, rasters with
GDAL's Python bindings (python3-gdal, as tools/install_deps.sh installs).
"""
import os
import struct
import sys

from osgeo import gdal, osr

gdal.UseExceptions()


def write(path, data):
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(path, mode) as f:
        f.write(data)


def geotiff(path, width=64, height=64, bands=3, dtype=gdal.GDT_Byte, georef=True, fill=100):
    ds = gdal.GetDriverByName("GTiff").Create(path, width, height, bands, dtype)
    if georef:
        ds.SetGeoTransform([362000.0, 0.5, 0.0, 4105000.0, 0.0, -0.5])
        srs = osr.SpatialReference()
        srs.ImportFromEPSG(32615)
        ds.SetProjection(srs.ExportToWkt())
    for b in range(1, bands + 1):
        ds.GetRasterBand(b).Fill(fill)
    ds = None


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    cases = []  # (name, args, exit code, fragment or None = the case file's name)

    def case(name, args, code, fragment=None):
        cases.append((name, args, code, fragment))

    # --- models: classify, extract and ingest read them ---------------------
    head = "%YAML:1.0\n---\nformat: survey-ml-classifier\n"
    models = {
        "model_empty.yml": ("", 3),
        "model_binary.yml": (bytes(range(256)) * 8, 3),
        "model_not_yaml.yml": ("this is: [not a model\n", 3),
        "model_deep_brackets.yml": (head + "classes: " + "[" * 50000 + "\n", 3),
        "model_deep_braces.yml": (head + "classes: " + "{" * 50000 + "\n", 3),
        "model_deep_dashes.yml": (head + "classes:\n" + "- " * 50000 + "1\n", 3),
        "model_deep_indent.yml": (head + "a:\n" + " " * 100000 + "b: 1\n", 3),
        "model_other_format.yml": ("%YAML:1.0\n---\nformat: something-else\n", 3),
        "model_newer.yml": (head + "format_version: 99\n", 4),
        # Parses, but is no consistent model: 4, as a model that does not fit.
        "model_no_classes.yml": (head + "format_version: 1\nband_layout: rgb\n", 4),
    }
    for name, (data, code) in models.items():
        write(os.path.join(out, name), data)
        case(name + "/classify", "classify {image} -m {case} -o {out}/c.tif", code)
        case(name + "/extract", "extract {image} -m {case} -o {out}/f.geojson", code)
        case(name + "/ingest", "ingest -q --db {db} --survey bad --date 2011-06-01 "
             "--model {case} {image}", code)
    case("model_missing.yml/classify", "classify {image} -m {case} -o {out}/c.tif", 3)
    os.makedirs(os.path.join(out, "model_folder.yml"), exist_ok=True)
    case("model_folder.yml/classify", "classify {image} -m {case} -o {out}/c.tif", 3)

    # --- rasters: classify, extract, train and ingest read them -------------
    write(os.path.join(out, "raster_empty.tif"), b"")
    write(os.path.join(out, "raster_text.tif"), "not a raster\n")
    good = os.path.join(out, "raster_good_source.tif.aux")  # helper, not a case
    geotiff(good, 256, 256)
    with open(good, "rb") as f:
        data = f.read()
    os.remove(good)
    write(os.path.join(out, "raster_truncated_header.tif"), data[:200])
    write(os.path.join(out, "raster_tiff_magic_only.tif"), b"II*\x00" + struct.pack("<I", 8))
    geotiff(os.path.join(out, "raster_no_georef.tif"), georef=False)
    geotiff(os.path.join(out, "raster_two_bands.tif"), bands=2)
    geotiff(os.path.join(out, "raster_five_bands.tif"), bands=5)
    for name, code, fragment in [
        ("raster_empty.tif", 3, None),
        ("raster_text.tif", 3, None),
        ("raster_truncated_header.tif", 3, None),
        ("raster_tiff_magic_only.tif", 3, None),
        ("raster_no_georef.tif", 3, None),
        ("raster_two_bands.tif", 3, None),
        ("raster_five_bands.tif", 3, None),
        ("raster_missing.tif", 3, None),
    ]:
        case(name + "/classify", "classify {case} -m {model} -o {out}/c.tif", code, fragment)
        case(name + "/extract", "extract {case} -m {model} -o {out}/f.geojson", code, fragment)
        case(name + "/train", "train -i {case} -l {labels} -o {out}/m.yml", code, fragment)
        case(name + "/ingest", "ingest -q --db {db} --survey bad --date 2011-06-01 "
             "--model {model} {case}", code, fragment)
    case("raster_text.tif/labels", "train -i {image} -l {case} -o {out}/m.yml", 3)
    case("raster_text.tif/truth", "classify {image} -m {model} -o {out}/c.tif --truth {case}", 3)
    # A folder with an unreadable *.tif beside a good one.
    folder = os.path.join(out, "folder_with_bad_tif")
    os.makedirs(folder, exist_ok=True)
    geotiff(os.path.join(folder, "a.tif"), 128, 128)
    write(os.path.join(folder, "b.tif"), "not a raster\n")
    case("folder_with_bad_tif/ingest", "ingest -q --db {db} --survey bad --date 2011-06-01 "
         "--model {model} {case}", 3, "b.tif")

    # --- vector files: eval and train read them -----------------------------
    vectors = {
        "vector_empty.geojson": "",
        "vector_not_json.geojson": "not json at all\n",
        "vector_truncated.geojson": '{"type":"FeatureCollection","features":[{"type":"Fe',
        "vector_binary.geojson": bytes(range(256)) * 4,
    }
    for name, data in vectors.items():
        write(os.path.join(out, name), data)
        case(name + "/eval-pred", "eval --pred {case} --truth {roads} --report {out}/r.json", 3)
        case(name + "/eval-truth", "eval --pred {pred} --truth {case} --report {out}/r.json", 3)
        case(name + "/train", "train -i {image} --vector-labels {case} -o {out}/m.yml", 3)
    write(os.path.join(out, "vector_no_features.geojson"),
          '{"type":"FeatureCollection","features":[]}\n')
    case("vector_no_features.geojson/eval-truth",
         "eval --pred {pred} --truth {case} --report {out}/r.json", 3)
    case("vector_no_features.geojson/train",
         "train -i {image} --vector-labels {case} -o {out}/m.yml", 3)
    case("vector_missing.geojson/eval-pred",
         "eval --pred {case} --truth {roads} --report {out}/r.json", 3)

    # --- recipes: synth reads them ------------------------------------------
    recipes = {
        "recipe_unknown_key.toml": ("seeds = 7\n", 2),
        "recipe_bad_value.toml": ("seed = seven\n", 2),
        "recipe_not_key_value.toml": ("just words\n", 2),
        "recipe_sets_out.toml": ("out = elsewhere\n", 2),
        "recipe_empty_value.toml": ("seed =\n", 2),
        "recipe_binary.toml": (b"\x00\x01\x02=\xff\xfe\n", 2),
    }
    for name, (data, code) in recipes.items():
        write(os.path.join(out, name), data)
        case(name + "/synth", "synth --recipe {case} --out {out}/scene", code)
    case("recipe_missing.toml/synth", "synth --recipe {case} --out {out}/scene", 3)

    # --- stores: info, query, export-geojson and ingest open them -----------
    write(os.path.join(out, "store_empty.gpkg"), b"")
    write(os.path.join(out, "store_text.gpkg"), "not a database\n")
    write(os.path.join(out, "store_sqlite_header_only.gpkg"), b"SQLite format 3\x00" + b"\x00" * 84)
    for name in ["store_empty.gpkg", "store_text.gpkg", "store_sqlite_header_only.gpkg"]:
        case(name + "/info", "info --db {case}", 3)
        case(name + "/query", "query --db {case} --bbox -180 -90 180 90 -o {out}/q.geojson", 3)
        case(name + "/export", "export-geojson --db {case} -o {out}/e.geojson", 3)
        if name != "store_empty.gpkg":  # ingest makes an empty file a new store, as SQLite
            case(name + "/ingest", "ingest -q --db {case} --survey bad --date 2011-06-01 "
                 "--model {model} {image}", 3)
    case("store_missing.gpkg/info", "info --db {case}", 3)

    # --- outputs that are inputs, option values -----------------------------
    case("same_file/export", "export-geojson --db {db} -o {db}", 2, "is the same file as")
    case("same_file/classify", "classify {image} -m {model} -o {image}", 2, "is the same file as")
    case("same_file/eval", "eval --pred {pred} --truth {roads} --report {pred}", 2,
         "is the same file as")
    for value in ["nan", "inf", "1e12"]:
        case("height_" + value + "/ingest", "ingest -q --db {db} --survey bad --date 2011-06-01 "
             "--model {model} --height-m " + value + " {image}", 2, "--height-m")
    case("majority_9/classify", "classify {image} -m {model} -o {out}/c.tif --majority-passes 9",
         2, "--majority-passes")

    # --- option values (issue 15: validation) -------------------------------
    ingest = "ingest -q --db {db} --survey bad --model {model} "
    for date in ["2011-02-30", "2011-02-29", "2011-13-01", "2011-00-10", "2011-04-31",
                 "2011-6-1", "20110601"]:
        case("date_" + date + "/ingest", ingest + "--date " + date + " {image}", 2, "--date")
    for shard in ["1/99999999999", "99999999999/2", "0/2", "3/2", "1/2x", "1/"]:
        case("shard_" + shard.replace("/", "_of_") + "/ingest",
             ingest + "--date 2011-06-01 --shard " + shard + " {image}", 2, "--shard")
    case("threads_999/ingest", ingest + "--date 2011-06-01 --threads 999 {image}", 2, "--threads")
    for gsd in ["nan", "inf", "-1"]:
        case("gsd_" + gsd + "/classify", "classify {image} -m {model} -o {out}/c.tif --gsd " + gsd,
             2, "--gsd")
        case("gsd_" + gsd + "/extract", "extract {image} -m {model} -o {out}/f.geojson --gsd " +
             gsd, 2, "--gsd")
        case("gsd_" + gsd + "/train", "train -i {image} -l {labels} -o {out}/m.yml --gsd " + gsd,
             2, "--gsd")

    # --- rasters too large to process whole, complex bands ------------------
    # 100000 x 100000 x 3 bytes (30 GB of pixels) in a sparse tiled GeoTIFF
    # of a few kB: classify, extract and train process an image in one piece
    # and must refuse it up front.
    ds = gdal.GetDriverByName("GTiff").Create(os.path.join(out, "raster_huge.tif"), 100000,
                                              100000, 3, gdal.GDT_Byte,
                                              ["SPARSE_OK=TRUE", "TILED=YES"])
    ds.SetGeoTransform([362000.0, 0.5, 0.0, 4105000.0, 0.0, -0.5])
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32615)
    ds.SetProjection(srs.ExportToWkt())
    ds = None
    case("raster_huge.tif/classify", "classify {case} -m {model} -o {out}/c.tif", 3)
    case("raster_huge.tif/extract", "extract {case} -m {model} -o {out}/f.geojson", 3)
    case("raster_huge.tif/train", "train -i {case} -l {labels} -o {out}/m.yml", 3)
    geotiff(os.path.join(out, "raster_complex.tif"), dtype=gdal.GDT_CFloat32)
    case("raster_complex.tif/classify", "classify {case} -m {model} -o {out}/c.tif", 3)
    case("raster_complex.tif/extract", "extract {case} -m {model} -o {out}/f.geojson", 3)
    case("raster_complex.tif/ingest", ingest + "--date 2011-06-01 {case}", 3)

    # --- a folder where a file is expected ----------------------------------
    for verb, args, code in [
        ("info", "info --db {out}", 3),
        ("query", "query --db {out} --bbox -180 -90 180 90 -o {out}/q.geojson", 3),
        ("export", "export-geojson --db {out} -o {out}/e.geojson", 3),
        ("ingest", "ingest -q --db {out} --survey bad --date 2011-06-01 --model {model} {image}",
         5),
        ("ship", "ship -q --latest --db {out} --bbox -180 -90 180 90 -o {out}/s.gpkg", 3),
        ("diff", "diff --quiet --db {out} --from s --to s -o {out}/d.geojson", 3),
        ("train", "train -i {image} -l {labels} -o {out}", 5),
    ]:
        case("folder_as_file/" + verb, args, code, "is a folder")

    # --- a damaged store: nothing is written into it ------------------------
    for verb, args in [
        ("ingest", "ingest -q --db {damaged} --survey bad --model {model} --date 2011-06-01 "
         "{image}"),
        ("info", "info --db {damaged}"),
        ("export", "export-geojson --db {damaged} -o {out}/e.geojson"),
        ("ship", "ship -q --latest --db {damaged} --bbox -180 -90 180 90 -o {out}/s.gpkg"),
    ]:
        case("damaged_store/" + verb, args, 3, "damaged.gpkg")

    # --- the newer verbs: diff, ship, verify, fly, navigate, flight-sim -----
    for name in ["store_empty.gpkg", "store_text.gpkg", "store_sqlite_header_only.gpkg",
                 "store_missing.gpkg"]:
        case(name + "/diff", "diff --quiet --db {case} --from s --to s -o {out}/d.geojson", 3)
        case(name + "/ship", "ship -q --latest --db {case} --bbox -180 -90 180 90 -o {out}/s.gpkg", 3)
        case(name + "/verify", "verify -q {case}", 3)
        case(name + "/fly", "fly --quiet --no-report --db {case} --ortho {image} --plan {plan} "
             "--out {out}/fly", 3)
        case(name + "/navigate", "navigate --quiet --no-report --db {case} --frames {out} "
             "--out {out}/nav", 3)
    case("diff_unknown_survey/diff", "diff --quiet --db {db} --from s --to nosuch "
         "-o {out}/d.geojson", 3, "nosuch")
    case("ship_unknown_survey/ship", "ship -q --db {db} --survey nosuch --bbox -180 -90 180 90 "
         "-o {out}/s.gpkg", 3, "nosuch")
    case("ship_inverted_bbox/ship", "ship -q --latest --db {db} --bbox 10 10 0 0 -o {out}/s.gpkg",
         2, "(10, 10, 0, 0)")
    case("same_file/ship", "ship -q --latest --overwrite --db {db} --bbox -180 -90 180 90 -o {db}", 2,
         "is the same file as")
    case("same_file/diff", "diff --quiet --overwrite --db {db} --from s --to s -o {db}", 2,
         "is the same file as")
    case("same_file/diff-summary", "diff --quiet --overwrite --db {db} --from s --to s "
         "--summary {db}", 2, "is the same file as")
    case("store_not_shipped/verify", "verify -q {db}", 3, "not a verified ship file")
    plans = {
        "plan_empty.json": "",
        "plan_not_json.json": "not json\n",
        "plan_truncated.json": '{"name": "x", "waypoints": [{"lon": -94.55',
        "plan_binary.json": bytes(range(256)),
        "plan_no_waypoints.json": '{"name": "x"}\n',
        "plan_one_waypoint.json": '{"name": "x", "waypoints": [{"lon": -94.55, "lat": 37.08}]}\n',
        "plan_nan_speed.json": '{"name": "x", "speed_m_s": NaN, "waypoints": [{"lon": -94.55, '
                               '"lat": 37.08}, {"lon": -94.54, "lat": 37.08}]}\n',
    }
    for name, data in plans.items():
        write(os.path.join(out, name), data)
        case(name + "/flight-sim", "flight-sim -q --ortho {image} --plan {case} -o {out}/rec", 3)
        case(name + "/fly", "fly --quiet --no-report --db {db} --ortho {image} --plan {case} "
             "--out {out}/fly", 3)
    case("plan_missing.json/flight-sim", "flight-sim -q --ortho {image} --plan {case} "
         "-o {out}/rec", 3)
    for name, data in {"camera_empty.json": "", "camera_not_json.json": "[1, 2\n",
                       "camera_binary.json": bytes(range(256))}.items():
        write(os.path.join(out, name), data)
        case(name + "/flight-sim", "flight-sim -q --ortho {image} --plan {plan} --camera {case} "
             "-o {out}/rec", 3)
    case("raster_text.tif/flight-sim", "flight-sim -q --ortho {case} --plan {plan} -o {out}/rec",
         3)
    case("raster_text.tif/fly", "fly --quiet --no-report --db {db} --ortho {case} --plan {plan} "
         "--out {out}/fly", 3)
    os.makedirs(os.path.join(out, "recording_empty"), exist_ok=True)
    case("recording_empty/navigate", "navigate --quiet --no-report --db {db} --frames {case} "
         "--out {out}/nav", 3)
    case("recording_missing/navigate", "navigate --quiet --no-report --db {db} --frames {case} "
         "--out {out}/nav", 3)

    # --- eval inputs with bad properties -------------------------------------
    write(os.path.join(out, "vector_many_branches.geojson"),
          '{"type":"FeatureCollection","features":[{"type":"Feature","id":7,'
          '"properties":{"n_branches":"many"},"geometry":{"type":"Point",'
          '"coordinates":[-94.55,37.08]}}]}\n')
    case("vector_many_branches.geojson/eval-pred",
         "eval --pred {case} --truth {roads} --report {out}/r.json", 3)

    # --- inputs the libraries complain about (issue 15: one handler for
    # GDAL's, PROJ's and OpenCV's diagnostics, so stderr has one line) ------
    case("recipe_unknown_epsg.toml/synth", "synth --recipe {case} --out {out}/scene", 2,
         "epsg = 999999")
    write(os.path.join(out, "recipe_unknown_epsg.toml"), "epsg = 999999\n")
    case("epsg_unknown/synth", "synth --epsg 999999 --out {out}/scene", 2, "epsg = 999999")
    # A GeoTIFF whose ProjectedCSTypeGeoKey is no EPSG code (327xx has no zone 00).
    path = os.path.join(out, "raster_unknown_epsg.tif")
    geotiff(path)
    with open(path, "rb") as f:
        data = f.read()
    key = struct.pack("<4H", 3072, 0, 1, 32615)
    assert data.count(key) == 1
    write(path, data.replace(key, struct.pack("<4H", 3072, 0, 1, 32700)))
    case("raster_unknown_epsg.tif/classify", "classify {case} -m {model} -o {out}/c.tif", 3)
    case("raster_unknown_epsg.tif/ingest", ingest + "--date 2011-06-01 {case}", 3)
    case("raster_unknown_epsg.tif/flight-sim", "flight-sim -q --ortho {case} --plan {plan} "
         "-o {out}/rec", 3)
    ds = gdal.GetDriverByName("GTiff").Create(os.path.join(out, "raster_local_cs.tif"), 64, 64, 3)
    ds.SetGeoTransform([0.0, 0.5, 0.0, 0.0, 0.0, -0.5])
    ds.SetProjection('LOCAL_CS["arbitrary",UNIT["metre",1]]')
    ds = None
    case("raster_local_cs.tif/flight-sim", "flight-sim -q --ortho {case} --plan {plan} "
         "-o {out}/rec", 3)
    fc = ('{"type":"FeatureCollection",%s"features":[{"type":"Feature","properties":{},'
          '"geometry":{"type":"%s","coordinates":%s}}]}\n')
    unknown = '"crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::999999"}},'
    line = "[[362010,4104990],[362200,4104800]]"
    polygon = "[[[362000,4104000],[363000,4104000],[363000,4105000],[362000,4104000]]]"
    write(os.path.join(out, "vector_unknown_crs.geojson"), fc % (unknown, "LineString", line))
    write(os.path.join(out, "polygon_unknown_crs.geojson"), fc % (unknown, "Polygon", polygon))
    write(os.path.join(out, "vector_metres.geojson"), fc % ("", "LineString", line))
    write(os.path.join(out, "polygon_metres.geojson"), fc % ("", "Polygon", polygon))
    ship = "ship -q --latest --db {db} -o {out}/s.gpkg "
    for name in ["vector_unknown_crs.geojson", "vector_metres.geojson"]:
        case(name + "/ship-corridor", ship + "--corridor {case} --buffer-m 50", 3)
    for name in ["polygon_unknown_crs.geojson", "polygon_metres.geojson"]:
        case(name + "/ship-polygon", ship + "--polygon {case}", 3)
    case("vector_unknown_crs.geojson/eval-pred",
         "eval --pred {case} --truth {roads} --report {out}/r.json", 3)
    case("vector_unknown_crs.geojson/train",
         "train -i {image} --vector-labels {case} -o {out}/m.yml", 3)
    # Frames of a recording the test makes: one cut short, one not a PNG
    # past its signature (libpng itself prints these unless GDAL reads them).
    case("frame_truncated/navigate", "navigate --quiet --no-report --db {db} --frames "
         "{truncated_frame} --out {out}/nav", 3, "000000.png")
    case("frame_garbage/navigate", "navigate --quiet --no-report --db {db} --frames "
         "{garbage_frame} --out {out}/nav", 3, "000000.png")

    # --- eval branch counts out of range -------------------------------------
    for name, value in [("vector_branches_negative.geojson", "-3"),
                        ("vector_branches_huge.geojson", "99999999999")]:
        write(os.path.join(out, name),
              '{"type":"FeatureCollection","features":[{"type":"Feature","id":7,'
              '"properties":{"n_branches":' + value + '},"geometry":{"type":"Point",'
              '"coordinates":[-94.55,37.08]}}]}\n')
        case(name + "/eval-pred", "eval --pred {case} --truth {roads} --report {out}/r.json", 3)

    with open(os.path.join(out, "cases.tsv"), "w") as f:
        for name, args, code, fragment in cases:
            file = name.split("/")[0]
            f.write("\t".join([name, args.replace("{case}", os.path.join(out, file)), str(code),
                               fragment if fragment is not None else file]) + "\n")
    print(f"{len(cases)} cases in {out}")


if __name__ == "__main__":
    main()
