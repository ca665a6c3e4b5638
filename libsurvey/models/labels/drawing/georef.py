"""Pixel (col, row) of an image -> WGS84 [lon, lat], shared by the drawing scripts."""
from osgeo import gdal, osr


def pixel_to_wgs84(image):
    """A function (col, row) -> [lon, lat] (8 decimals) for the georeferenced image."""
    ds = gdal.Open(image)
    gt = ds.GetGeoTransform()
    src = osr.SpatialReference(wkt=ds.GetProjection())
    src.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    dst = osr.SpatialReference()
    dst.ImportFromEPSG(4326)
    dst.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    tr = osr.CoordinateTransformation(src, dst)

    def geo(c, r):
        x = gt[0] + c * gt[1] + r * gt[2]
        y = gt[3] + c * gt[4] + r * gt[5]
        lon, lat, _ = tr.TransformPoint(x, y)
        return [round(lon, 8), round(lat, 8)]
    return geo
