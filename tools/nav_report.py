#!/usr/bin/python3
"""The report of a `survey navigate` / `survey fly` run: plots from nav.csv,
matches.csv and summary.json in DIR, written as PNGs into DIR.

  table2_features.png   Table 2 of the seed: features detected and matched
  table3_times.png      Table 3: time per module per frame (median, mean)
  fig13_match_errors.png  Fig. 13: distance and angle errors of accepted matches
  fig14_ned_errors.png  Fig. 14: north/east/down error over time, 3-sigma
                        envelope, aided and unaided
  fig15_features.png    Fig. 15: features detected and matched per frame
  track.png             the tracks (truth, aided, unaided) over the imagery

Usage: /usr/bin/python3 tools/nav_report.py DIR   (needs python3-matplotlib;
the track over the imagery also python3-gdal).
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(row, key):
    v = row.get(key, "")
    return float(v) if v not in ("", None) else math.nan


def table_figure(path, title, header, rows):
    fig, ax = plt.subplots(figsize=(7, 0.5 + 0.4 * (len(rows) + 1)))
    ax.axis("off")
    t = ax.table(cellText=rows, colLabels=header, loc="center", cellLoc="center")
    t.scale(1, 1.4)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(out_dir):
    rows = read_csv(os.path.join(out_dir, "nav.csv"))
    matches = read_csv(os.path.join(out_dir, "matches.csv"))
    with open(os.path.join(out_dir, "summary.json")) as f:
        summary = json.load(f)
    if not rows:
        print("nav_report: nav.csv has no rows", file=sys.stderr)
        return 1
    t = [num(r, "t_s") for r in rows]
    have_truth = not math.isnan(num(rows[0], "true_n_m"))

    # Table 2.
    by_thread = {}
    for r in rows:
        d = by_thread.setdefault(r["thread"], [0, 0, 0])
        d[0] += int(r["detected"])
        d[1] += int(r["matched"])
        d[2] += r["outcome"] == "accepted"
    table = []
    for name, (det, mat, acc) in sorted(by_thread.items()):
        table.append([name, det, mat, "%.0f%%" % (100.0 * mat / det if det else 0), acc])
    det, mat = summary["features_detected"], summary["features_matched"]
    table.append(["all", det, mat, "%.0f%%" % (100.0 * summary["matched_ratio"]), summary["fixes"]])
    table_figure(os.path.join(out_dir, "table2_features.png"),
                 "Table 2: features detected and matched (%d frames)" % summary["frames"],
                 ["thread", "detected", "matched", "ratio", "fixes fused"], table)

    # Table 3.
    times = summary["time_per_frame_ms"]
    total = times["total"]["mean"] or 1.0
    table = [[k, "%.2f" % v["median"], "%.2f" % v["mean"],
              "%.1f%%" % (100.0 * v["mean"] / total) if k != "total" else "100%"]
             for k, v in times.items()]
    table_figure(os.path.join(out_dir, "table3_times.png"),
                 "Table 3: time per module per frame, ms (one thread)",
                 ["module", "median", "mean", "share"], table)

    # Fig. 13.
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    dist = [num(m, "distance_m") for m in matches]
    ang = [num(r, "heading_correction_deg") for r in matches]
    ang = [a for a in ang if not math.isnan(a)]
    axes[0].hist(dist, bins=30, color="tab:blue")
    axes[0].set_xlabel("distance error dL of matched features, m")
    axes[0].set_ylabel("matched features")
    axes[1].hist(ang, bins=30, color="tab:orange")
    axes[1].set_xlabel("angle error (heading correction) of the fix, deg")
    fig.suptitle("Fig. 13: accepted matches (%d pairs)" % len(matches))
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "fig13_match_errors.png"), dpi=120)
    plt.close(fig)

    # Fig. 14.
    if have_truth:
        fig, axes = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
        for i, axis in enumerate("ned"):
            for j, (prefix, sig, name) in enumerate(
                    [("est", "sigma", "aided"), ("unaided", "unaided_sigma", "unaided")]):
                err = [num(r, "%s_%s_m" % (prefix, axis)) - num(r, "true_%s_m" % axis)
                       for r in rows]
                s3 = [3 * num(r, "%s_%s_m" % (sig, axis)) for r in rows]
                ax = axes[i][j]
                ax.fill_between(t, [-s for s in s3], s3, color="0.85", label="3 sigma")
                ax.plot(t, err, color="tab:blue" if j == 0 else "tab:red", lw=1, label="error")
                if j == 0:
                    fixed = [k for k, r in enumerate(rows) if r["outcome"] == "accepted"]
                    ax.plot([t[k] for k in fixed], [err[k] for k in fixed], ".", ms=3,
                            color="tab:green", label="fix fused")
                ax.set_ylabel("%s error, m" % {"n": "north", "e": "east", "d": "down"}[axis])
                if i == 0:
                    ax.set_title(name)
                    ax.legend(loc="upper left", fontsize=8)
        axes[2][0].set_xlabel("time, s")
        axes[2][1].set_xlabel("time, s")
        rmse = summary["horizontal_rmse_m"]
        fig.suptitle("Fig. 14: position error, aided (RMSE %s m after the first fix, max %s m) "
                     "and unaided (drift %.0f m)" %
                     ("%.2f" % rmse if rmse is not None else "-",
                      "%.2f" % summary["horizontal_max_error_m"]
                      if summary["horizontal_max_error_m"] is not None else "-",
                      summary["unaided_final_drift_m"]))
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "fig14_ned_errors.png"), dpi=120)
        plt.close(fig)

    # Fig. 15.
    frames = [int(r["frame"]) for r in rows]
    fig, ax = plt.subplots(figsize=(12, 4))
    ax.plot(frames, [int(r["detected"]) for r in rows], lw=1, label="detected")
    ax.plot(frames, [int(r["matched"]) for r in rows], lw=1, label="matched (fused)")
    rej = [k for k, r in enumerate(rows) if r["outcome"] == "rejected_gate"]
    if rej:
        ax.plot([frames[k] for k in rej], [0] * len(rej), "x", color="tab:red",
                label="fix rejected by the gate")
    ax.set_xlabel("frame")
    ax.set_ylabel("features")
    ax.legend()
    ax.set_title("Fig. 15: features detected and matched per frame")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "fig15_features.png"), dpi=120)
    plt.close(fig)

    track_over_imagery(out_dir, rows, summary)
    print("nav_report: plots written to %s" % out_dir)
    return 0


def track_over_imagery(out_dir, rows, summary):
    fig, ax = plt.subplots(figsize=(10, 8))
    tracks = [("true", "truth", "k"), ("est", "aided", "tab:blue"), ("unaided", "unaided", "tab:red")]
    lon_lat = {}
    for key, _, _ in tracks:
        lon_lat[key] = [(num(r, "%s_lon_deg" % key), num(r, "%s_lat_deg" % key)) for r in rows]
    ortho = summary.get("ortho", "")
    to_xy = None
    try:
        from osgeo import gdal, osr
        ds = gdal.Open(ortho) if ortho and os.path.exists(ortho) else None
    except ImportError:
        ds = None
    if ds is not None:
        gt = ds.GetGeoTransform()
        scale = max(1, int(max(ds.RasterXSize, ds.RasterYSize) / 2000))
        w, h = ds.RasterXSize // scale, ds.RasterYSize // scale
        bands = [ds.GetRasterBand(i + 1).ReadAsArray(buf_xsize=w, buf_ysize=h)
                 for i in range(min(3, ds.RasterCount))]
        import numpy as np
        img = np.dstack(bands) if len(bands) == 3 else bands[0]
        src = osr.SpatialReference()
        src.ImportFromEPSG(4326)
        src.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
        dst = osr.SpatialReference(wkt=ds.GetProjection())
        dst.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
        ct = osr.CoordinateTransformation(src, dst)
        inv = gdal.InvGeoTransform(gt)

        def to_xy(lon, lat):
            x, y, _ = ct.TransformPoint(lon, lat)
            px, py = gdal.ApplyGeoTransform(inv, x, y)
            return px / scale, py / scale

        ax.imshow(img, cmap="gray" if img.ndim == 2 else None)
    for key, name, colour in tracks:
        pts = [p for p in lon_lat[key] if not math.isnan(p[0])]
        if not pts:
            continue
        if to_xy is not None:
            pts = [to_xy(lon, lat) for lon, lat in pts]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color=colour, lw=1.2, label=name)
    if to_xy is None:
        ax.set_xlabel("longitude, deg")
        ax.set_ylabel("latitude, deg")
        ax.set_aspect("equal")
    else:
        ax.set_axis_off()
    ax.legend()
    ax.set_title("Track over the imagery: truth, aided, unaided")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "track.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
