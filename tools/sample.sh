#!/usr/bin/env bash
# The main job on the bundled sample: installs and builds survey, generates the
# sample scene from samples/suburb/scene.toml, trains the classifier on the
# first year, classifies the second year, prints the accuracy and writes the
# preview images, extracts the second year's road network and scores it
# against the truth, then ingests both years into one versioned feature store
# and writes its ship files (latest survey, and the two-year consensus), diffs the
# years, and last flies over year 2's imagery navigating against year 1's ship file.
# Outputs go to out/sample/ (never into git).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
survey=build/tools/survey
out=out/sample
mkdir -p "$out"
echo "== survey synth: the sample scene (samples/suburb/scene.toml)"
"$survey" synth --recipe samples/suburb/scene.toml --out "$out/scene"
echo "== survey train: classifier from year1 and its truth labels"
"$survey" train --image "$out/scene/year1.tif" --labels "$out/scene/year1_labels.tif" \
  -o "$out/model.yml"
echo "== survey classify: year2 (another season, shifted), against its truth"
"$survey" classify "$out/scene/year2.tif" --model "$out/model.yml" -o "$out/year2_classes.tif" \
  --truth "$out/scene/year2_labels.tif" --report "$out/year2_accuracy.json"
cat "$out/year2_accuracy.json"
echo "== survey extract: year2's road network (intersections, centrelines), stage images"
"$survey" extract "$out/scene/year2.tif" --model "$out/model.yml" -o "$out/year2_features.geojson" \
  --debug-dir "$out/year2_stages"
echo "== survey eval: against year2's truth centrelines and junctions"
"$survey" eval --pred "$out/year2_features.geojson" --truth "$out/scene/year2_roads.geojson" \
  --truth-junctions "$out/scene/year2_junctions.geojson" --report "$out/year2_network_eval.json"
echo "== survey ingest: both years into one versioned feature store (GeoPackage)"
rm -f "$out/suburb.gpkg" "$out/suburb.gpkg-wal" "$out/suburb.gpkg-shm"
"$survey" ingest --db "$out/suburb.gpkg" --survey year1 --date 2009-08-08 --model "$out/model.yml" \
  --tile-size 512 "$out/scene/year1.tif"
"$survey" ingest --db "$out/suburb.gpkg" --survey year2 --date 2011-07-15 --model "$out/model.yml" \
  --tile-size 512 "$out/scene/year2.tif"
"$survey" info --db "$out/suburb.gpkg" > "$out/suburb_info.json"
"$survey" export-geojson --db "$out/suburb.gpkg" --layer intersections --survey year2 \
  -o "$out/suburb_year2_intersections.geojson"
echo "== survey ship: the sample's ship file for the aircraft (latest survey), and its check"
"$survey" ship --db "$out/suburb.gpkg" -o "$out/suburb_ship.gpkg" --overwrite --latest \
  --bbox -180 -90 180 90
"$survey" verify --quiet "$out/suburb_ship.gpkg"
echo "== survey ship --stable 2: only the features seen in both years (intersection lineage, road consensus)"
"$survey" ship --db "$out/suburb.gpkg" -o "$out/suburb_ship_stable.gpkg" --overwrite --stable 2 \
  --bbox -180 -90 180 90
"$survey" verify --quiet "$out/suburb_ship_stable.gpkg"
echo "== survey diff: year1 -> year2 (changes, summary, change map, change layers in the store)"
"$survey" diff --db "$out/suburb.gpkg" --from year1 --to year2 --overwrite --write-layer \
  -o "$out/suburb_changes.geojson" --summary "$out/suburb_changes.json" \
  --map "$out/suburb_change.png" --from-image "$out/scene/year1.tif" --to-image "$out/scene/year2.tif"
echo "== survey ship + survey fly: year 1's ship file for the aircraft, then a 2 km flight over"
echo "   year 2's imagery navigated against it (camera, IMU, no GNSS; samples/suburb/flight_plan.json)"
"$survey" ship --db "$out/suburb.gpkg" -o "$out/suburb_ship_year1.gpkg" --overwrite --survey year1 \
  --bbox -180 -90 180 90
"$survey" verify --quiet "$out/suburb_ship_year1.gpkg"
rm -rf "$out/flight"
"$survey" fly --db "$out/suburb_ship_year1.gpkg" --immutable --ortho "$out/scene/year2.tif" \
  --plan samples/suburb/flight_plan.json --model "$out/model.yml" --out "$out/flight" --quiet --json \
  > "$out/flight_summary.json"
/usr/bin/python3 - "$out/flight_summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
print("flight: %.1f km, %d frames; after the first fix horizontal RMSE %.2f m, max %.2f m; "
      "%d fixes, %d false; features matched/detected %.0f%%; unaided drift up to %.0f m"
      % (d["flight_length_m"] / 1000, d["frames"], d["horizontal_rmse_m"],
         d["horizontal_max_error_m"], d["fixes"], d["false_fixes"], 100 * d["matched_ratio"],
         d["unaided_max_drift_m"]))
PY
echo "== outputs in $out: year2_classes.tif (labels), year2_classes.png (colours),"
echo "   year2_classes_overlay.png (over the image), year2_accuracy.json, model.yml,"
echo "   year2_features.geojson, year2_stages/*.png (Figs. 8, 5, 6), year2_network_eval.json,"
echo "   suburb.gpkg (feature store: open it in QGIS), suburb_info.json,"
echo "   suburb_year2_intersections.geojson, suburb_ship.gpkg and suburb_ship_stable.gpkg"
echo "   (ship files, each with its .manifest.json), suburb_changes.geojson, suburb_changes.json,"
echo "   suburb_change.png (added green, removed red, changed orange, not observed purple),"
echo "   suburb_ship_year1.gpkg, flight/ (nav.csv, summary.json, Tables 2-3 and Figs. 13-15 as PNG,"
echo "   track.png; flight/recording/ holds the simulated camera frames, IMU and truth)"
