#!/usr/bin/python3
"""refine.py IMAGE WIDTH_PX x0 y0 x1 y1 [step=100] [search=12]: snaps a hand-drawn straight road
centreline to the centre of the least-saturated band of WIDTH_PX (asphalt is grey, lawns and
trees are not), segment by segment; prints the refined vertices."""
import sys, numpy as np
from osgeo import gdal
a = sys.argv
ds = gdal.Open(a[1]); wpx = int(a[2]); x0, y0, x1, y1 = map(float, a[3:7])
step = float(a[7]) if len(a) > 7 else 100; search = int(a[8]) if len(a) > 8 else 12
img = np.dstack([ds.GetRasterBand(b).ReadAsArray() for b in (1,2,3)]).astype(float)
sat = img.max(2) - img.min(2)
alpha = ds.GetRasterBand(4).ReadAsArray() if ds.RasterCount >= 4 else np.full(sat.shape, 255)
sat[alpha == 0] = 255
H, W = sat.shape
d = np.array([x1-x0, y1-y0]); L = np.hypot(*d); d /= L; n = np.array([-d[1], d[0]])
pts = []
for t in list(np.arange(0, L, step)) + [L]:
    ts = np.arange(max(0, t-60), min(L, t+60), 1.0)
    prof = []
    offs = np.arange(-search - wpx, search + wpx + 1)
    for o in offs:
        px = x0 + ts*d[0] + o*n[0]; py = y0 + ts*d[1] + o*n[1]
        ok = (px >= 0) & (py >= 0) & (px < W) & (py < H)
        prof.append(np.median(sat[py[ok].astype(int), px[ok].astype(int)]) if ok.any() else 255)
    prof = np.array(prof)
    best, bo = 1e9, 0
    for k, o in enumerate(offs):
        if abs(o) > search: continue
        lo, hi = k - wpx//2, k + wpx//2 + 1
        m = prof[lo:hi].mean()
        if m < best - 1e-9: best, bo = m, o
    p = np.array([x0, y0]) + t*d + bo*n
    pts.append((round(p[0], 1), round(p[1], 1), bo, round(best, 1)))
print([(p[0], p[1]) for p in pts])
print('offsets', [p[2] for p in pts], 'sat', [p[3] for p in pts])
# Robust straight fit through the snapped points (roads here are straight between junctions).
P = np.array([(p[0], p[1]) for p in pts])
t = (P - [x0, y0]) @ d; o = (P - [x0, y0]) @ n
keep = np.ones(len(P), bool)
for _ in range(3):
    A = np.c_[t[keep], np.ones(keep.sum())]
    k, b = np.linalg.lstsq(A, o[keep], rcond=None)[0]
    r = np.abs(o - (k*t + b)); keep = r < max(3.0, np.median(r)*2.5)
e0 = np.array([x0, y0]) + b*n; e1 = np.array([x0, y0]) + L*d + (k*L + b)*n
print('FIT (%.1f,%.1f),(%.1f,%.1f)  resid %s' % (e0[0], e0[1], e1[0], e1[1], np.round(np.abs(o-(k*t+b)),1).tolist()))
