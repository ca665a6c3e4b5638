#!/usr/bin/python3
"""naip_nd_select.py NAIP_DIR OUT_DIR

Writes the label specs drawing/naip_nd_<date>.py (for mklabels.py) of the four
NAIP years from the hand-drawn candidates of naip_nd_rects.py and the road
lines below. The rectangles were drawn by eye on views of the 2009, 2012 and
2016 images (RGB and NDVI, 1x and 1.6x crops from crop.py); the land cover of a
field changes between years (crops, stubble, flooding), so each rectangle's
class is confirmed per year on its pixels, and a rectangle that is mixed in a
year (a pond in a field, a half-harvested field) is dropped for that year:
  water       95th percentile of NDVI < 0, mean visible brightness < 115
              (bright bare soil also has NDVI < 0 in these 8-bit bands)
  greenery    5th percentile of NDVI > 0.1 and median > 0.25
  background  median NDVI < 0.15, 5th percentile > -0.2, 95th < 0.3, mean
              visible brightness > 120 (bare soil, stubble, fallow)
A greenery or background rectangle that passes the other class's test in a
year is used as that class (a field harvested that year).

Shorelines: the mixed water/land pixels and the bright mud and salt rims of
the prairie lakes look like gravel road at 5 m and were the main false roads
of the first model (completeness 0.71-0.84 but correctness 0.16-0.18 against
tests/data/naip_nd_roads.geojson). So each year also gets background lines
along its lake shores, traced semi-automatically: the 0.5 contour
(gdal.ContourGenerate) of that year's water mask (NDVI < -0.1 and visible
brightness < 115), contours of at least 40 px, every third vertex, cut where
they come within 6 px of the road; 10 m wide (the shore pixel and its
neighbours). NDVI = (NIR - R) /
(NIR + R + 1) on the 8-bit bands, as classify/features.h computes it."""
import os
import sys
import numpy as np
from osgeo import gdal, ogr

here = os.path.dirname(os.path.abspath(__file__))
ns = {}
exec(open(os.path.join(here, "naip_nd_rects.py")).read(), ns)
naip_dir, out_dir = sys.argv[1], sys.argv[2]

# The east-west section-line road, a gravel road about 2 px (10 m) wide: its
# crest row was read column by column (brightest row of the visible bands),
# 623.3 at column 0 to 626.0 at column 934 (+0.5 for pixel centres), the
# same in all four years. Labelled as a 5 m band (its central pixels) where it
# is dry; the stretches under water that year are left out, and so is the
# curved bypass north of the lake at columns 444-520 (a truth line, not a
# training label).
def road_row(c):
    return 623.8 + 2.7 * c / 934.0

DRY = {"20090818": [(0, 440), (524, 934)],
       "20120731": [(0, 440), (524, 660), (790, 934)],
       "20160816": [(0, 440), (524, 934)],
       "20200831": [(0, 440), (524, 934)]}


def classify_rect(ndvi, lum):
    p5, med, p95 = np.percentile(ndvi, 5), np.median(ndvi), np.percentile(ndvi, 95)
    if p95 < 0.0 and lum.mean() < 115:
        return "water"
    if p5 > 0.1 and med > 0.25:
        return "greenery"
    if med < 0.15 and p5 > -0.2 and p95 < 0.3 and lum.mean() > 120:
        return "background"
    return None


def shore_lines(ndvi, lum):
    water = ((ndvi < -0.1) & (lum < 115)).astype(np.float32)
    h, w = water.shape
    mem = gdal.GetDriverByName("MEM").Create("", w, h, 1, gdal.GDT_Float32)
    mem.SetGeoTransform([0, 1, 0, 0, 0, 1])  # map = pixel coordinates
    mem.GetRasterBand(1).WriteArray(water)
    vds = ogr.GetDriverByName("Memory").CreateDataSource("shore")
    lyr = vds.CreateLayer("c", geom_type=ogr.wkbLineString)
    gdal.ContourGenerate(mem.GetRasterBand(1), 0, 0, [0.5], 0, 0, lyr, -1, -1)
    lines = []
    for f in lyr:
        g = f.GetGeometryRef()
        pts = [(g.GetX(i), g.GetY(i)) for i in range(g.GetPointCount())]
        if len(pts) < 40:
            continue
        run = []
        for x, y in pts[::3]:
            if abs(y - road_row(x)) < 6:
                if len(run) >= 2:
                    lines.append(run)
                run = []
            else:
                run.append((x, y))
        if len(run) >= 2:
            lines.append(run)
    return lines


for date, dry in DRY.items():
    a = gdal.Open(os.path.join(naip_dir, f"naip_nd_{date}.tif")).ReadAsArray().astype(float)
    ndvi = (a[3] - a[0]) / (a[3] + a[0] + 1.0)
    lum = a[:3].mean(0)
    feats, log = [], []
    for drawn, rects in (("water", ns["WATER"]), ("greenery", ns["GREEN"]),
                         ("background", ns["BACK"])):
        for name, (c0, r0, c1, r1) in rects.items():
            got = classify_rect(ndvi[r0:r1, c0:c1], lum[r0:r1, c0:c1])
            if got is None or (drawn == "water") != (got == "water"):
                log.append(f"{name} dropped")
                continue
            feats.append((got, "rect", (c0, r0, c1, r1), name))
            if got != drawn:
                log.append(f"{name} used as {got}")
    for line in shore_lines(ndvi, lum):
        feats.append(("background", "line", line, 10.0))
    for c0, c1 in dry:
        feats.append(("road", "line", [(c0, road_row(c0)), (c1, road_row(c1))], 10.0))
    with open(os.path.join(out_dir, f"naip_nd_{date}.py"), "w") as f:
        f.write(f"# Generated by naip_nd_select.py from naip_nd_rects.py: {'; '.join(log) or 'all kept'}\n")
        f.write(f"NAME = 'naip_nd_{date}'\nFEATURES = [\n")
        for cls, kind, coords, *rest in feats:
            if kind == "rect":
                f.write(f" ('{cls}', 'rect', {coords}),  # {rest[0]}\n")
            else:
                pts = ", ".join(f"({x:.1f}, {y:.1f})" for x, y in coords)
                f.write(f" ('{cls}', 'line', [{pts}], {rest[0]}),\n")
        f.write("]\n")
    print(date, len(feats), "features;", "; ".join(log))
