#!/usr/bin/env bash
# The main job on the bundled sample: installs and builds survey, generates the
# sample scene from samples/suburb/scene.toml, trains the classifier on the
# first year, classifies the second year, prints the accuracy and writes the
# preview images. Outputs go to out/sample/ (never into git).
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
echo "== outputs in $out: year2_classes.tif (labels), year2_classes.png (colours),"
echo "   year2_classes_overlay.png (over the image), year2_accuracy.json, model.yml"
