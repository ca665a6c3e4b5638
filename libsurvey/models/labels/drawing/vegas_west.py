#!/usr/bin/python3
# SpaceNet centrelines of the Vegas image clipped to its west half (pixel columns 0-649),
# as road lines 4 m wide, plus hand-drawn background polygons (desert soil, roofs).
import json, sys
from osgeo import gdal, ogr
D = (sys.argv[2] if len(sys.argv) > 2 else '../shared/data') + '/vegas/'
ds = gdal.Open(D + 'vegas_img0_rgb.tif'); gt = ds.GetGeoTransform()
def geo(c, r): return [round(gt[0] + c*gt[1] + r*gt[2], 8), round(gt[3] + c*gt[4] + r*gt[5], 8)]
west = ogr.CreateGeometryFromJson(json.dumps({'type': 'Polygon', 'coordinates': [[geo(0,0), geo(0,1300), geo(650,1300), geo(650,0), geo(0,0)]]}))
feats = []
src = ogr.Open(D + 'vegas_img0_roads.geojson'); lyr = src.GetLayer(0)
for f in lyr:
    g = f.GetGeometryRef().Intersection(west)
    if g is None or g.IsEmpty() or g.Length() == 0: continue
    feats.append({'type': 'Feature', 'properties': {'class': 'road', 'width_m': 4.0}, 'geometry': json.loads(g.ExportToJson())})
def rect(cls, c0, r0, c1, r1):
    feats.append({'type': 'Feature', 'properties': {'class': cls}, 'geometry': {'type': 'Polygon', 'coordinates': [[geo(c0,r0), geo(c1,r0), geo(c1,r1), geo(c0,r1), geo(c0,r0)]]}})
rect('background', 0, 20, 180, 280)     # desert soil
rect('background', 360, 20, 640, 280)   # desert soil
rect('background', 250, 575, 340, 810)  # flat roof
rect('background', 0, 540, 40, 580)     # roof
print(len(feats))
with open(sys.argv[1] if len(sys.argv) > 1 else 'vegas_west.geojson', 'w') as fo:
    fo.write('{"type": "FeatureCollection",\n"name": "vegas_west",\n"features": [\n' + ',\n'.join(json.dumps(x) for x in feats) + '\n]}\n')
