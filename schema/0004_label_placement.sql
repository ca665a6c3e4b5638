-- Schema version 4: intersection labels beside their point, all shown.
-- Version 1's style put each label over its point (placement 1) and let QGIS
-- drop labels that collide, so where a store holds several surveys of the same
-- place most labels were hidden (5 of 57 on the sample store, QGIS 3.22);
-- around the point (placement 0) with displayAll="1" all 57 show.

UPDATE layer_styles
SET styleQML = replace(
      replace(styleQML,
              '<placement placement="1" dist="1"/>',
              '<placement placement="0" dist="1"/>'),
      '<rendering scaleVisibility="1" scaleMin="1" scaleMax="20000"/>',
      '<rendering scaleVisibility="1" scaleMin="1" scaleMax="20000" displayAll="1"/>')
WHERE f_table_name = 'intersections';
