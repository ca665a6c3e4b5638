#!/usr/bin/env bash
# Retrains the bundled default classifier models (libsurvey/models/default_*.yaml)
# from the committed labels in libsurvey/models/labels/ (see its README) over the
# real imagery in ../shared/data (or $SURVEY_DATA_DIR), then prints the held-out
# accuracy. Not run in CI. Usage, from anywhere:
#   bash tools/train_default_model.sh [path/to/survey] [rgb|gray|gray_coarse|rgbn|all|radiometry]
# (default all). Rebuild afterwards: the models are compiled into libsurvey.
# Training records each training image's radiometry in the model (per band
# quantiles, classify/radiometry.h: what --normalise brings an image to);
# `radiometry` records it into the committed models without retraining
# (`survey train --radiometry-of`, classes unchanged), from the same images
# each model was trained on (pan synthesised as below).
# The gray models train on pan synthesised from colour imagery
# (libsurvey/models/labels/drawing/pan.py, Rec. 601 luma), written to a
# temporary directory; it needs GDAL's Python bindings (/usr/bin/python3).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
survey="${1:-build/tools/survey}"
which="${2:-all}"
case "$which" in rgb | gray | gray_coarse | rgbn | all | radiometry) ;; *)
  echo "unknown model '$which' (rgb, gray, gray_coarse, rgbn, all or radiometry)" >&2
  exit 2
  ;;
esac
want() { [[ "$which" == all || "$which" == "$1" ]]; }
data="${SURVEY_DATA_DIR:-../shared/data}"
labels=libsurvey/models/labels
[[ -x "$survey" ]] || { echo "no survey binary at $survey (pass its path)" >&2; exit 2; }
[[ -d "$data/joplin" ]] || { echo "no imagery at $data (set SURVEY_DATA_DIR)" >&2; exit 3; }

j09="$data/joplin/joplin_2009_utm15n.tif"
j11="$data/joplin/joplin_2011_utm15n.tif"
pr="$data/puerto_rico/pr_2017_pre_utm19n.tif"
vegas="$data/vegas/vegas_img0_rgb.tif"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
drawing=$labels/drawing

if want rgb; then
  # Three Gaussians per class (road: asphalt, concrete, ...; see the README in
  # $labels for what 1-4 gave); otherwise default options: --uniform-priors and
  # --road-uses-frequency were tried and did not help on the held-out areas.
  "$survey" train --components 3 \
    -i "$j09" --vector-labels "$labels/joplin_2009_west.geojson" \
    -i "$j11" --vector-labels "$labels/joplin_2011_east.geojson" \
    -i "$pr" --vector-labels "$labels/puerto_rico_2017_pre.geojson" \
    -i "$vegas" --vector-labels "$labels/vegas_west.geojson" \
    -o libsurvey/models/default_rgb.yaml

fi

# Gray, fine (< 2.5 m): the RGB model's labels over pan synthesised from the
# same four images. Three Gaussians per class, uniform priors and a 16 m Gabor
# wavelength besides 4 and 8 m: on the whole Joplin mosaics against
# tests/data/joplin_roads.geojson (pan from the luma; the training areas are
# inside them) junction F1 0.35 / 0.39 (2009 / 2011), against 0.31 / 0.32
# with data priors, 0.19 / 0.25 with the RGB model's options (README of the
# labels has the table).
if want gray; then
  for img in "$j09" "$j11" "$pr" "$vegas"; do
    "$py" "$drawing/pan.py" "$img" "$tmp/$(basename "${img%.tif}")_pan.tif"
  done
  "$survey" train --components 3 --uniform-priors --gabor-wavelengths-m 4 8 16 \
    -i "$tmp/joplin_2009_utm15n_pan.tif" --vector-labels "$labels/joplin_2009_west.geojson" \
    -i "$tmp/joplin_2011_utm15n_pan.tif" --vector-labels "$labels/joplin_2011_east.geojson" \
    -i "$tmp/pr_2017_pre_utm19n_pan.tif" --vector-labels "$labels/puerto_rico_2017_pre.geojson" \
    -i "$tmp/vegas_img0_rgb_pan.tif" --vector-labels "$labels/vegas_west.geojson" \
    -o libsurvey/models/default_gray.yaml
fi

naip="$data/naip_nd/naip_nd_"
# RGB+NIR: hand-drawn labels over three NAIP years (2009, 2012, 2016; 2020
# held out), features for 5 m (15 m variance window, 15 and 30 m Gabor),
# two Gaussians per class, no likelihood rejection (the 1-2 px gravel road's
# mixed pixels were rejected: road recall 0.01 with it).
if want rgbn; then
  "$survey" train --components 2 --variance-window-m 15 --gabor-wavelengths-m 15 30 \
    --reject-probability 1 \
    -i "${naip}20090818.tif" --vector-labels "$labels/naip_nd_20090818.geojson" \
    -i "${naip}20120731.tif" --vector-labels "$labels/naip_nd_20120731.geojson" \
    -i "${naip}20160816.tif" --vector-labels "$labels/naip_nd_20160816.geojson" \
    -o libsurvey/models/default_rgbn.yaml
fi

# Gray, coarse (>= 2.5 m): pan synthesised from NAIP (2009 and 2016 at 5 m,
# 2012 averaged to 10 m) with the NAIP labels, and the south part of the
# Chicago SPOT tile (rows 560-928, its north part held out) labelled by hand;
# 30 m variance window, 30 and 60 m Gabor (>= 2.5 px at 12 m), three
# Gaussians, uniform priors, no rejection.
if want gray_coarse; then
  for d in 20090818 20120731 20160816; do
    "$py" "$drawing/pan.py" "${naip}$d.tif" "$tmp/naip_$d.tif"
  done
  gdalwarp -q -tr 10 10 -r average "$tmp/naip_20120731.tif" "$tmp/naip10_20120731.tif"
  "$survey" train --components 3 --uniform-priors --variance-window-m 30 \
    --gabor-wavelengths-m 30 60 --reject-probability 1 \
    -i "$tmp/naip_20090818.tif" --vector-labels "$labels/naip_nd_20090818.geojson" \
    -i "$tmp/naip_20160816.tif" --vector-labels "$labels/naip_nd_20160816.geojson" \
    -i "$tmp/naip10_20120731.tif" --vector-labels "$labels/naip_nd_20120731.geojson" \
    -i "$data/chicago_spot/chicago_spot_nad27_utm16n.tif" \
    --vector-labels "$labels/chicago_spot_south.geojson" \
    -o libsurvey/models/default_gray_coarse.yaml
fi

# The committed models' training radiometry, classes unchanged (2026-12-25:
# rgb's block so recorded reproduces the committed quantiles; gray,
# gray_coarse and rgbn recorded the first time). The images are those each
# model was trained on, read as training reads them.
if [[ "$which" == radiometry ]]; then
  record() {
    local model="libsurvey/models/default_$1.yaml"
    shift
    "$survey" train -q --radiometry-of "$model" "$@" -o "$tmp/radiometry.yaml"
    mv "$tmp/radiometry.yaml" "$model"
    echo "recorded the radiometry of $(( $# / 2 )) images into $model"
  }
  record rgb -i "$j09" -i "$j11" -i "$pr" -i "$vegas"
  for img in "$j09" "$j11" "$pr" "$vegas"; do
    "$py" "$drawing/pan.py" "$img" "$tmp/$(basename "${img%.tif}")_pan.tif"
  done
  record gray -i "$tmp/joplin_2009_utm15n_pan.tif" -i "$tmp/joplin_2011_utm15n_pan.tif" \
    -i "$tmp/pr_2017_pre_utm19n_pan.tif" -i "$tmp/vegas_img0_rgb_pan.tif"
  for d in 20090818 20120731 20160816; do
    "$py" "$drawing/pan.py" "${naip}$d.tif" "$tmp/naip_$d.tif"
  done
  gdalwarp -q -tr 10 10 -r average "$tmp/naip_20120731.tif" "$tmp/naip10_20120731.tif"
  record gray_coarse -i "$tmp/naip_20090818.tif" -i "$tmp/naip_20160816.tif" \
    -i "$tmp/naip10_20120731.tif" -i "$data/chicago_spot/chicago_spot_nad27_utm16n.tif"
  record rgbn -i "${naip}20090818.tif" -i "${naip}20120731.tif" -i "${naip}20160816.tif"
  exit 0
fi

# Held-out road accuracy (areas and protocol as tests/classify/default_model_test.cc).
model=libsurvey/models/default_rgb.yaml
score() {
  "$survey" classify "$@" -m "$model" -o "$tmp/labels.tif" -q --report "$tmp/report.json"
  "$py" -c 'import json, sys
r = json.load(open(sys.argv[1]))["classes"]["road"]
print("  road precision %.3f recall %.3f IoU %.3f (%d truth px)" % (r["precision"], r["recall"], r["iou"], r["truth_pixels"]))' \
    "$tmp/report.json"
}
if want rgb; then
  echo "Joplin 2009, held-out window 1000,0,420,520:"
  score "$j09" --window 1000,0,420,520 --truth-vector "$labels/holdout_joplin_2009_middle.geojson" \
    --background-beyond-m 10
  echo "Joplin 2011, held-out window 1000,0,420,520:"
  score "$j11" --window 1000,0,420,520 --truth-vector "$labels/holdout_joplin_2011_middle.geojson" \
    --background-beyond-m 10
  echo "Vegas east half (SpaceNet centrelines, 6 m buffer, background beyond 12 m):"
  score "$vegas" --window 650,0,650,1300 --truth-vector "$data/vegas/vegas_img0_roads.geojson" \
    --line-width-m 6 --background-beyond-m 12
fi
if want rgbn; then
  model=libsurvey/models/default_rgbn.yaml
  echo "NAIP 2020 (held-out year), its hand-drawn labels:"
  score "${naip}20200831.tif" --truth-vector "$labels/naip_nd_20200831.geojson"
fi
