# Chicago SPOT pan (10 m, 699 x 929 px): street-grid truth in the held-out north
# part (rows 0-559; tests/data/chicago_spot_grid.geojson, never used for
# training). Drawn by eye in pixel coordinates on crop.py views (a 3-band VRT of
# the gray band): the north part at 2x and 2.5x with 20-100 px grids, then
# checked on a 1.6x overlay. Only arterials seen as continuous light lines are
# drawn (the Eisenhower expressway at row ~451, the east-west streets at rows
# 60, 308 and 549, the north-south ones at columns 185 and 297-300); the
# 1-px side streets between them and the freeways (Kennedy) are not. Placement
# error about 1-2 px (10-20 m): score with a 15 m buffer and 20 m junctions.
ROADS = [
 ('row450_eisenhower', 20.0, [(0, 451), (245, 451)]),
 ('row549', 15.0, [(0, 549), (300, 549)]),
 ('row308', 15.0, [(0, 308), (225, 308)]),
 ('row60', 15.0, [(60, 60), (350, 60)]),
 ('col185', 15.0, [(185, 280), (185, 559)]),
 ('col300', 15.0, [(300, 400), (300, 559)]),
 ('col297', 15.0, [(297, 0), (297, 200)]),
]
