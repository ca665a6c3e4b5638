#!/usr/bin/env bash
# Leave-one-region-out measurement of the classifier's adaptation (README
# "Adaptation to new imagery"). For each real region with street truth
# (Joplin: both mosaics against tests/data/joplin_roads.geojson; Las Vegas:
# the SpaceNet centrelines), a model is trained as tools/train_default_model.sh
# trains the bundled one but without that region's labels, then `survey
# extract` runs on the region without and with --adapt, and `survey eval`
# scores it (junction P/R/F1 within 8 m, completeness/correctness within 3 m,
# APLS). The in-region row is the bundled model (trained with the region).
# Also --teach (structure as a teacher, features/teach.h) and --teach-retrain
# (self-training by structure, the same header) on both models, and
# weak labels: `survey train --centrelines` from the region's truth roads
# with the model trained without the region as the prior (it labels the
# other classes).
# And radiometric normalisation (classify/radiometry.h) to the model's
# training images, alone and before --adapt; its in-region rows use the
# bundled model with its training radiometry recorded (the bundled files
# predate it).
# Prints a Markdown table. Not run in CI. Usage, from anywhere:
#   bash tools/loro.sh [path/to/survey] [work-dir]
# LORO_ROWS=REGEX runs only the rows whose name matches (grep -E).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
survey="${1:-build/tools/survey}"
work="${2:-$(mktemp -d)}"
data="${SURVEY_DATA_DIR:-../shared/data}"
labels=libsurvey/models/labels
[[ -x "$survey" ]] || { echo "no survey binary at $survey (pass its path)" >&2; exit 2; }
[[ -d "$data/joplin" ]] || { echo "no imagery at $data (set SURVEY_DATA_DIR)" >&2; exit 3; }
mkdir -p "$work"

j09="$data/joplin/joplin_2009_utm15n.tif"
j11="$data/joplin/joplin_2011_utm15n.tif"
pr="$data/puerto_rico/pr_2017_pre_utm19n.tif"
vegas="$data/vegas/vegas_img0_rgb.tif"
joplin_truth=tests/data/joplin_roads.geojson
vegas_truth="$data/vegas/vegas_img0_roads.geojson"

# The bundled model's options (tools/train_default_model.sh).
[[ -f "$work/no_joplin.yml" ]] || "$survey" train -q --components 3 \
  -i "$pr" --vector-labels "$labels/puerto_rico_2017_pre.geojson" \
  -i "$vegas" --vector-labels "$labels/vegas_west.geojson" \
  -o "$work/no_joplin.yml"
[[ -f "$work/no_vegas.yml" ]] || "$survey" train -q --components 3 \
  -i "$j09" --vector-labels "$labels/joplin_2009_west.geojson" \
  -i "$j11" --vector-labels "$labels/joplin_2011_east.geojson" \
  -i "$pr" --vector-labels "$labels/puerto_rico_2017_pre.geojson" \
  -o "$work/no_vegas.yml"

# The bundled RGB model with its training images' radiometry recorded (its
# classes unchanged: `survey train --radiometry-of`).
[[ -f "$work/bundled.yml" ]] || "$survey" train -q --radiometry-of libsurvey/models/default_rgb.yaml \
  -i "$j09" -i "$j11" -i "$pr" -i "$vegas" -o "$work/bundled.yml"

# row NAME IMAGE TRUTH MODEL-ARGS...: extract, eval, one table row.
row() {
  local name="$1" image="$2" truth="$3"
  shift 3
  [[ -z "${LORO_ROWS:-}" ]] || grep -qE -- "$LORO_ROWS" <<< "$name" || return 0
  local out="$work/$(echo "$name" | tr -c 'A-Za-z0-9\n' '_')"
  "$survey" extract "$image" "$@" -o "$out.geojson" -q 2> "$out.log" || { cat "$out.log" >&2; exit 1; }
  "$survey" eval --pred "$out.geojson" --truth "$truth" -q --report "$out.json"
  /usr/bin/python3 - "$name" "$out.json" "$out.log" <<'EOF'
import json, sys
r = json.load(open(sys.argv[2]))
j, c, a = r["junctions"], r["centrelines"], r["apls"]
note = " (fell back)" if "warning" in open(sys.argv[3]).read() else ""
# A score is null (NaN) when nothing was predicted.
f = lambda v: "-" if v is None else "%.3f" % v
print("| %s%s | %d/%d/%d | %s | %s | %s | %s | %s | %s |" % (
    sys.argv[1], note, j["matched"], j["pred_count"], j["truth_count"], f(j["precision"]),
    f(j["recall"]), f(j["f1"]), f(c["completeness"]), f(c["correctness"]), f(a["apls"])))
EOF
}

# weak MODEL IMAGE CENTRELINES PRIOR: a weak-label model of the image.
weak() {
  [[ -z "${LORO_ROWS:-}" ]] || grep -qE -- "$LORO_ROWS" <<< "weak labels" || return 0
  [[ -f "$1" ]] || "$survey" train -q -i "$2" --centrelines "$3" --prior-model "$4" -o "$1"
}

echo "| region, model | matched/pred/truth | P | R | F1 | compl. 3 m | corr. 3 m | APLS |"
echo "|---|---|---|---|---|---|---|---|"
for year in 2009 2011; do
  img="$data/joplin/joplin_${year}_utm15n.tif"
  row "Joplin $year, bundled (trained with Joplin)" "$img" "$joplin_truth"
  row "Joplin $year, bundled --adapt" "$img" "$joplin_truth" --adapt
  row "Joplin $year, without Joplin" "$img" "$joplin_truth" -m "$work/no_joplin.yml"
  row "Joplin $year, without Joplin --adapt" "$img" "$joplin_truth" -m "$work/no_joplin.yml" --adapt
  for n in envelope match; do
    row "Joplin $year, bundled --normalise $n" "$img" "$joplin_truth" -m "$work/bundled.yml" --normalise $n
    row "Joplin $year, without Joplin --normalise $n" "$img" "$joplin_truth" -m "$work/no_joplin.yml" --normalise $n
    row "Joplin $year, without Joplin --normalise $n --adapt" "$img" "$joplin_truth" -m "$work/no_joplin.yml" --normalise $n --adapt
  done
  row "Joplin $year, bundled --teach" "$img" "$joplin_truth" --teach
  row "Joplin $year, without Joplin --teach" "$img" "$joplin_truth" -m "$work/no_joplin.yml" --teach
  row "Joplin $year, bundled --teach-retrain" "$img" "$joplin_truth" --teach-retrain
  row "Joplin $year, without Joplin --teach-retrain" "$img" "$joplin_truth" -m "$work/no_joplin.yml" --teach-retrain
  weak "$work/weak_joplin_$year.yml" "$img" "$joplin_truth" "$work/no_joplin.yml"
  row "Joplin $year, weak labels (truth centrelines)" "$img" "$joplin_truth" -m "$work/weak_joplin_$year.yml"
done
row "Vegas, bundled (trained with Vegas west)" "$vegas" "$vegas_truth"
row "Vegas, bundled --adapt" "$vegas" "$vegas_truth" --adapt
row "Vegas, without Vegas" "$vegas" "$vegas_truth" -m "$work/no_vegas.yml"
row "Vegas, without Vegas --adapt" "$vegas" "$vegas_truth" -m "$work/no_vegas.yml" --adapt
for n in envelope match; do
  row "Vegas, bundled --normalise $n" "$vegas" "$vegas_truth" -m "$work/bundled.yml" --normalise $n
  row "Vegas, without Vegas --normalise $n" "$vegas" "$vegas_truth" -m "$work/no_vegas.yml" --normalise $n
  row "Vegas, without Vegas --normalise $n --adapt" "$vegas" "$vegas_truth" -m "$work/no_vegas.yml" --normalise $n --adapt
done
row "Vegas, bundled --teach" "$vegas" "$vegas_truth" --teach
row "Vegas, without Vegas --teach" "$vegas" "$vegas_truth" -m "$work/no_vegas.yml" --teach
row "Vegas, bundled --teach-retrain" "$vegas" "$vegas_truth" --teach-retrain
row "Vegas, without Vegas --teach-retrain" "$vegas" "$vegas_truth" -m "$work/no_vegas.yml" --teach-retrain
weak "$work/weak_vegas.yml" "$vegas" "$vegas_truth" "$work/no_vegas.yml"
row "Vegas, weak labels (truth centrelines)" "$vegas" "$vegas_truth" -m "$work/weak_vegas.yml"
