#!/usr/bin/python3
"""crop.py IMAGE COL ROW W H OUT.png [--scale S] [--grid G] [--labels L.geojson]
Writes an RGB PNG of a window with a labelled pixel grid (full-image pixel coords)
and optionally label overlay (rasterized with gdal)."""
import sys, numpy as np
from osgeo import gdal, ogr, osr
gdal.UseExceptions()
FONT = {'0':["111","101","101","101","111"],'1':["010","110","010","010","111"],
'2':["111","001","111","100","111"],'3':["111","001","111","001","111"],
'4':["101","101","111","001","001"],'5':["111","100","111","001","111"],
'6':["111","100","111","101","111"],'7':["111","001","001","001","001"],
'8':["111","101","111","101","111"],'9':["111","101","111","001","111"]}
def text(img, x, y, s, col, k=2):
    for ch in s:
        g = FONT[ch]
        for r in range(5):
            for c in range(3):
                if g[r][c]=='1':
                    y0, x0 = y+r*k, x+c*k
                    if 0<=y0<img.shape[0]-k and 0<=x0<img.shape[1]-k:
                        img[y0:y0+k, x0:x0+k] = col
        x += 4*k
args = sys.argv[1:]
opts = {}
pos = []
i = 0
while i < len(args):
    if args[i].startswith('--'):
        opts[args[i][2:]] = args[i+1]; i += 2
    else:
        pos.append(args[i]); i += 1
path, c0, r0, w, h, out = pos[0], int(pos[1]), int(pos[2]), int(pos[3]), int(pos[4]), pos[5]
scale = float(opts.get('scale', 1)); grid = int(opts.get('grid', 50))
ds = gdal.Open(path)
w = min(w, ds.RasterXSize - c0); h = min(h, ds.RasterYSize - r0)
img = np.dstack([ds.GetRasterBand(b).ReadAsArray(c0, r0, w, h) for b in (1,2,3)]).astype(np.float32)
if 'labels' in opts:
    gt = list(ds.GetGeoTransform())
    gt[0] = gt[0] + c0*gt[1] + r0*gt[2]; gt[3] = gt[3] + c0*gt[4] + r0*gt[5]
    mem = gdal.GetDriverByName('MEM').Create('', w, h, 1, gdal.GDT_Byte)
    mem.SetGeoTransform(gt); mem.SetProjection(ds.GetProjection())
    vds = ogr.Open(opts['labels'])
    lyr = vds.GetLayer(0)
    # paint in order background, greenery, water, road; lines buffered in image CRS
    srs_img = osr.SpatialReference(wkt=ds.GetProjection()); srs_img.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    srs_l = lyr.GetSpatialRef(); srs_l.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    tr = osr.CoordinateTransformation(srs_l, srs_img)
    code = {'road':1,'greenery':2,'water':3,'background':4}
    feats = []
    for f in lyr:
        g = f.GetGeometryRef().Clone(); g.Transform(tr)
        c = code[f.GetField('class')]
        if g.GetGeometryType() in (ogr.wkbLineString, ogr.wkbMultiLineString):
            g = g.Buffer(f.GetField('width_m')/2.0, 2)
        feats.append((c, g))
    mds = ogr.GetDriverByName('Memory').CreateDataSource('m')
    ml = mds.CreateLayer('l', srs_img)
    ml.CreateField(ogr.FieldDefn('c', ogr.OFTInteger))
    for c in (4,2,3,1):
        for cc, g in feats:
            if cc == c:
                nf = ogr.Feature(ml.GetLayerDefn()); nf.SetField('c', c); nf.SetGeometry(g); ml.CreateFeature(nf)
    gdal.RasterizeLayer(mem, [1], ml, options=['ATTRIBUTE=c'])
    lab = mem.GetRasterBand(1).ReadAsArray()
    cols = {1:(255,0,255),2:(0,255,0),3:(0,128,255),4:(255,160,0)}
    a = float(opts.get('alpha', 0.45))
    for c, col in cols.items():
        m = lab == c
        img[m] = img[m]*(1-a) + np.array(col, np.float32)*a
    # outline: mark label boundaries solid
    edge = np.zeros_like(lab, bool)
    edge[1:,:] |= lab[1:,:] != lab[:-1,:]; edge[:,1:] |= lab[:,1:] != lab[:,:-1]
    for c, col in cols.items():
        img[edge & (lab == c)] = col
img = img.clip(0,255).astype(np.uint8)
if scale != 1:
    H, W = int(h*scale), int(w*scale)
    ys = (np.arange(H)/scale).astype(int).clip(0,h-1); xs = (np.arange(W)/scale).astype(int).clip(0,w-1)
    img = img[ys][:, xs]
# grid
H, W = img.shape[:2]
for gx in range((c0//grid+1)*grid, c0+w, grid):
    x = int((gx-c0)*scale); img[::2, x] = (255,255,0); text(img, x+2, 2, str(gx), (255,255,0))
for gy in range((r0//grid+1)*grid, r0+h, grid):
    y = int((gy-r0)*scale); img[y, ::2] = (255,255,0); text(img, 2, y+2, str(gy), (255,255,0))
drv = gdal.GetDriverByName('MEM').Create('', W, H, 3, gdal.GDT_Byte)
for b in range(3): drv.GetRasterBand(b+1).WriteArray(img[:,:,b])
gdal.GetDriverByName('PNG').CreateCopy(out, drv)
print(out, W, H)
