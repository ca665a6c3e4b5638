#!/usr/bin/python3
"""pan.py IN.tif OUT.tif

Synthesises an 8-bit panchromatic image from an RGB(A) or RGB+NIR raster: the
Rec. 601 luma Y = 0.299 R + 0.587 G + 0.114 B of the first three bands, rounded,
with the input's georeferencing. Pixels that are invalid in the input (alpha 0,
or every colour band equal to its nodata value) get alpha 0 in a second band, so
`survey` reads them as nodata. Used by tools/train_default_model.sh to train the
bundled gray model on the RGB model's labels, and by the tests' pan scenes."""
import sys
import numpy as np
from osgeo import gdal

gdal.UseExceptions()
src_path, out_path = sys.argv[1], sys.argv[2]
ds = gdal.Open(src_path)
bands = [ds.GetRasterBand(i + 1) for i in range(ds.RasterCount)]
alpha = [b for b in bands if b.GetColorInterpretation() == gdal.GCI_AlphaBand]
colour = [b for b in bands if b.GetColorInterpretation() != gdal.GCI_AlphaBand]
if len(colour) < 3:
    sys.exit(f"{src_path}: needs at least 3 colour bands, has {len(colour)}")
r, g, b = (colour[i].ReadAsArray().astype(np.float64) for i in range(3))
valid = np.ones(r.shape, dtype=bool)
if alpha:
    valid &= alpha[0].ReadAsArray() > 0
nodata = [c.GetNoDataValue() for c in colour[:3]]
if all(v is not None for v in nodata):
    valid &= ~((r == nodata[0]) & (g == nodata[1]) & (b == nodata[2]))
y = np.clip(np.rint(0.299 * r + 0.587 * g + 0.114 * b), 0, 255).astype(np.uint8)
out = gdal.GetDriverByName("GTiff").Create(out_path, ds.RasterXSize, ds.RasterYSize, 2,
                                           gdal.GDT_Byte, ["COMPRESS=DEFLATE", "TILED=YES"])
out.SetGeoTransform(ds.GetGeoTransform())
out.SetProjection(ds.GetProjection())
out.GetRasterBand(1).WriteArray(y)
out.GetRasterBand(1).SetColorInterpretation(gdal.GCI_GrayIndex)
out.GetRasterBand(2).WriteArray(np.where(valid, 255, 0).astype(np.uint8))
out.GetRasterBand(2).SetColorInterpretation(gdal.GCI_AlphaBand)
out.FlushCache()
