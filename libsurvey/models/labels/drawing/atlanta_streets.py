# Atlanta 16-bit pan (SpaceNet 4, 0.5 m, 900 x 900 px): the streets that can be
# seen, as evaluation truth (tests/data/atlanta_streets.geojson; never used for
# training). Drawn by eye in image pixel coordinates on crop.py views of the pan
# scaled to 8 bits as survey reads it (0 to 1393 -> 0 to 255): the whole tile at
# 1x, its north-west and east quarters at 1.6x, then checked on the 1x overlay.
# The diagonal street runs from the west edge to the clearing at (462, 448),
# where it goes under the canopy and is not drawn further; the west street
# follows the west edge (parked cars at rows 650-700) from the diagonal down to
# the south-west corner; the north-east street runs along the east edge. Tracks
# under the trees (col ~605 and ~830) and driveways are not drawn.
ROADS = [
 ('diagonal', 7.0, [(0, 130), (60, 160), (119, 188), (206, 231), (275, 300), (340, 352), (400, 400), (462, 448)]),
 ('west', 6.0, [(119, 188), (100, 230), (81, 262), (44, 325), (25, 370), (12, 420), (8, 500), (10, 560), (13, 650), (24, 740), (45, 790), (90, 845), (155, 897)]),
 ('northeast', 6.0, [(852, 0), (868, 60), (882, 130), (899, 220)]),
]
