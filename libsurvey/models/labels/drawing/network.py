#!/usr/bin/python3
"""network.py SPEC.py IMAGE OUT.geojson [--snap PX] [--width M]: a road centreline network drawn in image
pixel coordinates -> WGS84 GeoJSON LineStrings that share a vertex wherever two roads meet, as
`survey eval` builds its truth graph (eval/road_graph.h: crossings without a shared vertex are
bridges). SPEC defines ROADS = [(name, width_m, [(col, row), ...]), ...]. Where two polylines
cross, the crossing point is inserted into both; a polyline end within --snap pixels (default 25)
of another polyline is moved onto it (a T) and the point inserted there. Prints every junction
(pixel position and the roads meeting) so the drawing can be checked."""
import os, sys, json
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from georef import pixel_to_wgs84

args = [a for a in sys.argv[1:]]
snap = 25.0
width_override = None
if '--width' in args:
    i = args.index('--width'); width_override = float(args[i + 1]); del args[i:i + 2]
if '--snap' in args:
    i = args.index('--snap'); snap = float(args[i + 1]); del args[i:i + 2]
spec, image, out = args[:3]
ns = {}
exec(open(spec).read(), ns)
roads = [(n, w, [tuple(map(float, p)) for p in pts]) for n, w, pts in ns['ROADS']]


def seg_cross(p, q, r, s):
    """Proper crossing point of segments pq and rs (interiors), else None."""
    d = (q[0] - p[0]) * (s[1] - r[1]) - (q[1] - p[1]) * (s[0] - r[0])
    if abs(d) < 1e-12:
        return None
    t = ((r[0] - p[0]) * (s[1] - r[1]) - (r[1] - p[1]) * (s[0] - r[0])) / d
    u = ((r[0] - p[0]) * (q[1] - p[1]) - (r[1] - p[1]) * (q[0] - p[0])) / d
    if 1e-9 < t < 1 - 1e-9 and 1e-9 < u < 1 - 1e-9:
        return (p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), t, u)
    return None


def closest_on(pts, x):
    """(distance, segment index, point) of the closest point of polyline pts to x."""
    best = None
    for i in range(len(pts) - 1):
        a, b = pts[i], pts[i + 1]
        dx, dy = b[0] - a[0], b[1] - a[1]
        L2 = dx * dx + dy * dy
        t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((x[0] - a[0]) * dx + (x[1] - a[1]) * dy) / L2))
        c = (a[0] + t * dx, a[1] + t * dy)
        d = ((c[0] - x[0]) ** 2 + (c[1] - x[1]) ** 2) ** 0.5
        if best is None or d < best[0]:
            best = (d, i, c)
    return best


def insert(pts, i, c):
    """Inserts c into segment i of pts unless it is (nearly) one of its ends."""
    for k in (i, i + 1):
        if abs(pts[k][0] - c[0]) < 1e-6 and abs(pts[k][1] - c[1]) < 1e-6:
            return
    pts.insert(i + 1, c)


junctions = {}
# T's first: ends near another road move onto it.
for a in range(len(roads)):
    for end in (0, -1):
        pts = roads[a][2]
        best = None
        for b in range(len(roads)):
            if b == a:
                continue
            d, i, c = closest_on(roads[b][2], pts[end])
            if d <= snap and (best is None or d < best[0]):
                best = (d, b, i, c)
        if best:
            d, b, i, c = best
            c = (round(c[0], 2), round(c[1], 2))
            pts[end] = c
            insert(roads[b][2], i, c)
            junctions.setdefault(c, set()).update({roads[a][0], roads[b][0]})
# Crossings.
for a in range(len(roads)):
    for b in range(a + 1, len(roads)):
        changed = True
        while changed:
            changed = False
            pa, pb = roads[a][2], roads[b][2]
            for i in range(len(pa) - 1):
                for j in range(len(pb) - 1):
                    x = seg_cross(pa[i], pa[i + 1], pb[j], pb[j + 1])
                    if x:
                        c = (round(x[0], 2), round(x[1], 2))
                        pa.insert(i + 1, c)
                        pb.insert(j + 1, c)
                        junctions.setdefault(c, set()).update({roads[a][0], roads[b][0]})
                        changed = True
                        break
                if changed:
                    break

# Vertices drawn shared by two roads (a crossing placed by hand).
for a in range(len(roads)):
    for b in range(a + 1, len(roads)):
        for c in set(roads[a][2]) & set(roads[b][2]):
            junctions.setdefault(c, set()).update({roads[a][0], roads[b][0]})

geo = pixel_to_wgs84(image)

feats = [{'type': 'Feature', 'properties': {'class': 'road', 'name': n, 'width_m': width_override or w},
          'geometry': {'type': 'LineString', 'coordinates': [geo(c, r) for c, r in pts]}}
         for n, w, pts in roads]
with open(out, 'w') as fo:
    fo.write('{"type": "FeatureCollection",\n"name": %s,\n"features": [\n' % json.dumps(ns.get('NAME', 'roads')))
    fo.write(',\n'.join(json.dumps(x) for x in feats))
    fo.write('\n]}\n')
for c in sorted(junctions):
    print('junction %8.1f %7.1f  %s' % (c[0], c[1], ' '.join(sorted(junctions[c]))))
print(out, len(feats), 'roads,', len(junctions), 'meeting points')
