# Truth of the NAIP North Dakota images (tests/data/naip_nd_roads.geojson), not
# a training label: the east-west section-line road, one line across the
# whole image with the curved bypass north of the lake at columns 444-520
# (the straight line through the lake is under water from 2012 on). Crest
# rows read column by column as the brightest row of the visible bands (every
# 4 columns on the bypass, where all four years agree within 2 px), +0.5 for
# pixel centres. No intersections: the north-south lines (columns ~320 and
# ~560) are field edges and a track seen in 2016 only.
NAME = 'naip_nd_roads'
_bypass = [(444, 624), (452, 621), (460, 617), (468, 610), (476, 603), (484, 600), (492, 599),
           (500, 600), (504, 604), (508, 613), (512, 620), (516, 623), (520, 624)]
FEATURES = [
 ('road', 'line', [(0.0, 623.8), (300.0, 624.7)] + [(c + 0.5, r + 0.5) for c, r in _bypass] +
  [(700.0, 625.8), (933.9, 626.5)], 10.0),
]
