#!/usr/bin/python3
"""Optional check that QGIS opens a survey store styled: loads the store's
intersections and roads layers with QGIS's own GeoPackage provider, applies
each layer's default style from the store's layer_styles table (the QGIS
convention, schema/README.md) and renders both layers to a PNG.

Needs QGIS's Python bindings (Debian: apt-get install qgis python3-qgis; large,
so not part of tools/install_deps.sh or CI). Runs headless:

    QT_QPA_PLATFORM=offscreen /usr/bin/python3 tools/qgis_render.py \
        out/sample/suburb.gpkg out/sample/suburb_qgis.png

Prints per layer the feature count, whether the default style came from the
database and the renderer it built, and the labels placed; exits 1 if a layer
is invalid, its style does not load from the store, or the rendered image is
blank. Verified with QGIS 3.22 (Debian 12).
"""
import os
import sys

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from qgis.core import (  # noqa: E402 (after the platform is set)
    QgsApplication,
    QgsMapRendererParallelJob,
    QgsMapSettings,
    QgsRectangle,
    QgsVectorLayer,
)
from qgis.PyQt.QtCore import QSize  # noqa: E402
from qgis.PyQt.QtGui import QColor  # noqa: E402

LAYERS = ("roads", "intersections")  # drawing order: roads below


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: qgis_render.py STORE.gpkg OUT.png\n")
        return 2
    store, png = argv[1], argv[2]
    app = QgsApplication([], False)
    app.initQgis()
    ok = True
    layers = []
    for name in LAYERS:
        layer = QgsVectorLayer(f"{store}|layername={name}", name, "ogr")
        if not layer.isValid():
            print(f"{name}: invalid layer")
            ok = False
            continue
        # What QGIS does when a layer is added: the provider's default style
        # (the layer_styles row with useAsDefault) if the database has one;
        # QGIS then says "Loaded from Provider".
        message, loaded = layer.loadDefaultStyle()
        # (related count, ids, names, descriptions, error): the first
        # `related` names are this layer's.
        styles = layer.listStylesInDatabase()
        from_db = loaded and "provider" in message.lower() and styles[0] >= 1
        renderer = layer.renderer()
        symbol = renderer.symbol() if hasattr(renderer, "symbol") else None
        print(
            f"{name}: {layer.featureCount()} features, default style loaded={loaded} "
            f"({message!r}), styles in db={styles[0]} {list(styles[2])}, "
            f"renderer={renderer.type()}, symbol colour="
            f"{symbol.color().name() if symbol else None}, labels={layer.labelsEnabled()}"
        )
        if not (loaded and from_db):
            ok = False
        layers.append(layer)
    if not layers:
        return 1
    extent = QgsRectangle()
    for layer in layers:
        extent.combineExtentWith(layer.extent())
    extent.scale(1.05)
    settings = QgsMapSettings()
    settings.setLayers(list(reversed(layers)))  # first in the list is drawn on top
    settings.setDestinationCrs(layers[0].crs())
    settings.setExtent(extent)
    settings.setOutputSize(QSize(1024, 1024))
    settings.setBackgroundColor(QColor(255, 255, 255))
    job = QgsMapRendererParallelJob(settings)
    job.start()
    job.waitForFinished()
    image = job.renderedImage()
    image.save(png, "png")
    labels = job.takeLabelingResults()
    print(f"labels placed: {len(labels.allLabels()) if labels else 0}")
    # A styled render has non-white pixels; count them on a coarse grid.
    drawn = sum(
        1
        for x in range(0, image.width(), 4)
        for y in range(0, image.height(), 4)
        if QColor(image.pixel(x, y)).name() != "#ffffff"
    )
    print(f"rendered {image.width()}x{image.height()} to {png}: {drawn} non-white samples")
    if drawn == 0:
        ok = False
    # Layers and jobs must go before QGIS itself, or its teardown crashes.
    del job, settings, layers, layer
    app.exitQgis()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
