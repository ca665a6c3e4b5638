#!/usr/bin/env bash
# Retrains the bundled default classifier model (libsurvey/models/default_rgb.yaml)
# from the committed labels in libsurvey/models/labels/ (see its README) over the
# real imagery in ../shared/data (or $SURVEY_DATA_DIR), then prints the held-out
# road accuracy. Not run in CI. Usage, from anywhere:
#   bash tools/train_default_model.sh [path/to/survey]
# Rebuild afterwards: the model is compiled into libsurvey.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
survey="${1:-build/tools/survey}"
data="${SURVEY_DATA_DIR:-../shared/data}"
labels=libsurvey/models/labels
[[ -x "$survey" ]] || { echo "no survey binary at $survey (pass its path)" >&2; exit 2; }
[[ -d "$data/joplin" ]] || { echo "no imagery at $data (set SURVEY_DATA_DIR)" >&2; exit 3; }

j09="$data/joplin/joplin_2009_utm15n.tif"
j11="$data/joplin/joplin_2011_utm15n.tif"
pr="$data/puerto_rico/pr_2017_pre_utm19n.tif"
vegas="$data/vegas/vegas_img0_rgb.tif"

# Three Gaussians per class (road: asphalt, concrete, ...; see the README in
# $labels for what 1-4 gave); otherwise default options: --uniform-priors and
# --road-uses-frequency were tried and did not help on the held-out areas.
"$survey" train --components 3 \
  -i "$j09" --vector-labels "$labels/joplin_2009_west.geojson" \
  -i "$j11" --vector-labels "$labels/joplin_2011_east.geojson" \
  -i "$pr" --vector-labels "$labels/puerto_rico_2017_pre.geojson" \
  -i "$vegas" --vector-labels "$labels/vegas_west.geojson" \
  -o libsurvey/models/default_rgb.yaml

# Held-out road accuracy (areas and protocol as tests/classify/default_model_test.cc).
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
model=libsurvey/models/default_rgb.yaml
score() {
  "$survey" classify "$@" -m "$model" -o "$tmp/labels.tif" -q --report "$tmp/report.json"
  python3 -c 'import json, sys
r = json.load(open(sys.argv[1]))["classes"]["road"]
print("  road precision %.3f recall %.3f IoU %.3f (%d truth px)" % (r["precision"], r["recall"], r["iou"], r["truth_pixels"]))' \
    "$tmp/report.json"
}
echo "Joplin 2009, held-out window 1000,0,420,520:"
score "$j09" --window 1000,0,420,520 --truth-vector "$labels/holdout_joplin_2009_middle.geojson" \
  --background-beyond-m 10
echo "Joplin 2011, held-out window 1000,0,420,520:"
score "$j11" --window 1000,0,420,520 --truth-vector "$labels/holdout_joplin_2011_middle.geojson" \
  --background-beyond-m 10
echo "Vegas east half (SpaceNet centrelines, 6 m buffer, background beyond 12 m):"
score "$vegas" --window 650,0,650,1300 --truth-vector "$data/vegas/vegas_img0_roads.geojson" \
  --line-width-m 6 --background-beyond-m 12
