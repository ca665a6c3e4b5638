# Chicago SPOT pan (10 m), training labels in its south part (rows 560-929)
# only; the north part (rows 0-559, the Loop, the Kennedy and the north side
# grid) is held out. Drawn by eye on a 2x crop (crop.py over a 3-band VRT of
# the gray band), pixel coordinates as read from its 20 px grid. Freeway bands
# are drawn narrower than the carriageways (20-25 m on 30-60 m freeways).
NAME = 'chicago_spot_south'
FEATURES = [
 # the Dan Ryan (north-south, col ~247) and the expressway at col ~297
 ('road', 'line', [(247, 780), (247, 928)], 25.0),
 ('road', 'line', [(297, 660), (297, 760)], 15.0),
 # the Stevenson, south-west from the junction at (185, 772)
 ('road', 'line', [(178, 774), (120, 795), (60, 828), (12, 858)], 20.0),
 # the east-west expressway at row ~771 towards the lakeshore
 ('road', 'line', [(255, 771), (330, 772), (420, 768)], 20.0),
 # an east-west arterial at row 622 and a north-south one at col 181
 ('road', 'line', [(0, 622), (175, 622)], 15.0),
 ('road', 'line', [(181, 565), (181, 740)], 15.0),
 # Lake Michigan
 ('water', 'rect', (482, 720, 498, 925)),
 # dense residential blocks and industrial roofs
 ('background', 'rect', (40, 880, 100, 920)),
 ('background', 'rect', (300, 870, 340, 920)),
 ('background', 'rect', (30, 645, 90, 700)),
 ('background', 'rect', (200, 880, 235, 925)),
 ('background', 'rect', (405, 680, 425, 720)),
]
