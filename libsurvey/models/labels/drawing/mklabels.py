#!/usr/bin/python3
"""mklabels.py SPEC.py IMAGE OUT.geojson: label spec in image pixel coords -> WGS84 GeoJSON.
SPEC defines FEATURES = [(class, kind, coords, width_m or None)], kind 'line' or 'poly';
'rect' = (c0, r0, c1, r1)."""
import os, sys, json
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from georef import pixel_to_wgs84
spec, image, out = sys.argv[1:4]
ns = {}
exec(open(spec).read(), ns)
geo = pixel_to_wgs84(image)
feats = []
for f in ns['FEATURES']:
    cls, kind, coords = f[0], f[1], f[2]
    props = {'class': cls}
    if kind == 'rect':
        c0, r0, c1, r1 = coords
        coords = [(c0, r0), (c1, r0), (c1, r1), (c0, r1)]
        kind = 'poly'
    if kind == 'line':
        props['width_m'] = f[3]
        g = {'type': 'LineString', 'coordinates': [geo(c, r) for c, r in coords]}
    else:
        ring = [geo(c, r) for c, r in coords]
        # RFC 7946: exterior rings counter-clockwise (in lon/lat)
        a = sum(ring[i][0]*ring[(i+1)%len(ring)][1] - ring[(i+1)%len(ring)][0]*ring[i][1] for i in range(len(ring)))
        if a < 0: ring.reverse()
        ring.append(ring[0])
        g = {'type': 'Polygon', 'coordinates': [ring]}
    feats.append({'type': 'Feature', 'properties': props, 'geometry': g})
fc = {'type': 'FeatureCollection', 'name': ns.get('NAME', 'labels'), 'features': feats}
with open(out, 'w') as fo:
    fo.write('{"type": "FeatureCollection",\n"name": %s,\n"features": [\n' % json.dumps(fc['name']))
    fo.write(',\n'.join(json.dumps(x) for x in feats))
    fo.write('\n]}\n')
print(out, len(feats), 'features')
