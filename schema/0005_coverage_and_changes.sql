-- Schema version 5: per-tile coverage (which parts of each tile had usable
-- pixels and road-class evidence, written by survey ingest in the tile's
-- transaction), and the change layers survey diff writes (one point and one
-- line layer, styled by kind in layer_styles).

CREATE TABLE tile_coverage (
  tile_id INTEGER PRIMARY KEY REFERENCES ingest_tiles(id) ON DELETE CASCADE,
  survey_id INTEGER NOT NULL REFERENCES surveys(id),
  cols INTEGER NOT NULL CHECK (cols >= 1),
  rows INTEGER NOT NULL CHECK (rows >= 1),
  cell_m REAL NOT NULL CHECK (cell_m > 0),
  origin_lon_deg REAL NOT NULL,
  origin_lat_deg REAL NOT NULL,
  col_dlon_deg REAL NOT NULL,
  col_dlat_deg REAL NOT NULL,
  row_dlon_deg REAL NOT NULL,
  row_dlat_deg REAL NOT NULL,
  min_lon_deg REAL NOT NULL,
  min_lat_deg REAL NOT NULL,
  max_lon_deg REAL NOT NULL,
  max_lat_deg REAL NOT NULL,
  cells BLOB NOT NULL
);
CREATE INDEX tile_coverage_survey ON tile_coverage (survey_id);

CREATE TABLE change_intersections (
  fid INTEGER PRIMARY KEY AUTOINCREMENT,
  geom POINT NOT NULL,
  from_store TEXT NOT NULL,
  from_survey TEXT NOT NULL,
  to_survey TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('unchanged', 'added', 'removed', 'changed', 'not_observed')),
  change TEXT,
  from_id INTEGER,
  to_id INTEGER,
  distance_m REAL,
  evidence TEXT NOT NULL
);
CREATE INDEX change_intersections_surveys ON change_intersections (from_store, from_survey, to_survey);

CREATE VIRTUAL TABLE rtree_change_intersections_geom USING rtree(id, minx, maxx, miny, maxy);

CREATE TRIGGER rtree_change_intersections_geom_insert AFTER INSERT ON change_intersections
  WHEN (new.geom NOT NULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  INSERT OR REPLACE INTO rtree_change_intersections_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_change_intersections_geom_update1 AFTER UPDATE OF geom ON change_intersections
  WHEN OLD.fid = NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  INSERT OR REPLACE INTO rtree_change_intersections_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_change_intersections_geom_update2 AFTER UPDATE OF geom ON change_intersections
  WHEN OLD.fid = NEW.fid AND (NEW.geom ISNULL OR ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_change_intersections_geom WHERE id = OLD.fid;
END;

CREATE TRIGGER rtree_change_intersections_geom_update3 AFTER UPDATE ON change_intersections
  WHEN OLD.fid != NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_change_intersections_geom WHERE id = OLD.fid;
  INSERT OR REPLACE INTO rtree_change_intersections_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_change_intersections_geom_update4 AFTER UPDATE ON change_intersections
  WHEN OLD.fid != NEW.fid AND (NEW.geom ISNULL OR ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_change_intersections_geom WHERE id IN (OLD.fid, NEW.fid);
END;

CREATE TRIGGER rtree_change_intersections_geom_delete AFTER DELETE ON change_intersections
  WHEN old.geom NOT NULL
BEGIN
  DELETE FROM rtree_change_intersections_geom WHERE id = OLD.fid;
END;

CREATE TABLE change_roads (
  fid INTEGER PRIMARY KEY AUTOINCREMENT,
  geom LINESTRING NOT NULL,
  from_store TEXT NOT NULL,
  from_survey TEXT NOT NULL,
  to_survey TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('unchanged', 'added', 'removed', 'changed', 'not_observed')),
  change TEXT,
  from_id INTEGER,
  to_id INTEGER,
  distance_m REAL,
  evidence TEXT NOT NULL
);
CREATE INDEX change_roads_surveys ON change_roads (from_store, from_survey, to_survey);

CREATE VIRTUAL TABLE rtree_change_roads_geom USING rtree(id, minx, maxx, miny, maxy);

CREATE TRIGGER rtree_change_roads_geom_insert AFTER INSERT ON change_roads
  WHEN (new.geom NOT NULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  INSERT OR REPLACE INTO rtree_change_roads_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_change_roads_geom_update1 AFTER UPDATE OF geom ON change_roads
  WHEN OLD.fid = NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  INSERT OR REPLACE INTO rtree_change_roads_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_change_roads_geom_update2 AFTER UPDATE OF geom ON change_roads
  WHEN OLD.fid = NEW.fid AND (NEW.geom ISNULL OR ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_change_roads_geom WHERE id = OLD.fid;
END;

CREATE TRIGGER rtree_change_roads_geom_update3 AFTER UPDATE ON change_roads
  WHEN OLD.fid != NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_change_roads_geom WHERE id = OLD.fid;
  INSERT OR REPLACE INTO rtree_change_roads_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_change_roads_geom_update4 AFTER UPDATE ON change_roads
  WHEN OLD.fid != NEW.fid AND (NEW.geom ISNULL OR ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_change_roads_geom WHERE id IN (OLD.fid, NEW.fid);
END;

CREATE TRIGGER rtree_change_roads_geom_delete AFTER DELETE ON change_roads
  WHEN old.geom NOT NULL
BEGIN
  DELETE FROM rtree_change_roads_geom WHERE id = OLD.fid;
END;

INSERT INTO gpkg_contents (table_name, data_type, identifier, description, srs_id) VALUES
  ('change_intersections', 'features', 'change_intersections',
   'survey diff: intersections by kind of change between two surveys', 4326),
  ('change_roads', 'features', 'change_roads',
   'survey diff: road centrelines by kind of change between two surveys', 4326);
INSERT INTO gpkg_contents (table_name, data_type, identifier, description) VALUES
  ('tile_coverage', 'attributes', 'tile_coverage',
   'per tile: usable pixels and road-class evidence on a coarse grid');

INSERT INTO gpkg_geometry_columns VALUES
  ('change_intersections', 'geom', 'POINT', 4326, 0, 0),
  ('change_roads', 'geom', 'LINESTRING', 4326, 0, 0);

INSERT INTO gpkg_extensions VALUES
  ('change_intersections', 'geom', 'gpkg_rtree_index',
   'http://www.geopackage.org/spec120/#extension_rtree', 'write-only'),
  ('change_roads', 'geom', 'gpkg_rtree_index',
   'http://www.geopackage.org/spec120/#extension_rtree', 'write-only');

INSERT INTO layer_styles
  (f_table_catalog, f_table_schema, f_table_name, f_geometry_column, styleName, styleQML,
   styleSLD, useAsDefault, description, owner, ui)
VALUES
  ('', '', 'change_intersections', 'geom', 'change_intersections',
   '<!DOCTYPE qgis PUBLIC ''http://mrcc.com/qgis.dtd'' ''SYSTEM''>
<qgis version="3.28.0" styleCategories="Symbology">
  <renderer-v2 type="categorizedSymbol" attr="kind" symbollevels="0" enableorderby="0" forceraster="0">
    <categories>
      <category render="true" symbol="0" value="added" label="added"/>
      <category render="true" symbol="1" value="removed" label="removed"/>
      <category render="true" symbol="2" value="changed" label="changed"/>
      <category render="true" symbol="3" value="not_observed" label="not observed"/>
      <category render="true" symbol="4" value="unchanged" label="unchanged"/>
    </categories>
    <symbols>
      <symbol type="marker" name="0" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleMarker" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="color" type="QString" value="26,150,65,255"/>
            <Option name="name" type="QString" value="circle"/>
            <Option name="outline_color" type="QString" value="35,35,35,255"/>
            <Option name="size" type="QString" value="3"/>
            <Option name="size_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
      <symbol type="marker" name="1" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleMarker" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="color" type="QString" value="215,25,28,255"/>
            <Option name="name" type="QString" value="circle"/>
            <Option name="outline_color" type="QString" value="35,35,35,255"/>
            <Option name="size" type="QString" value="3"/>
            <Option name="size_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
      <symbol type="marker" name="2" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleMarker" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="color" type="QString" value="253,174,97,255"/>
            <Option name="name" type="QString" value="circle"/>
            <Option name="outline_color" type="QString" value="35,35,35,255"/>
            <Option name="size" type="QString" value="3"/>
            <Option name="size_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
      <symbol type="marker" name="3" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleMarker" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="color" type="QString" value="123,50,148,255"/>
            <Option name="name" type="QString" value="circle"/>
            <Option name="outline_color" type="QString" value="35,35,35,255"/>
            <Option name="size" type="QString" value="3"/>
            <Option name="size_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
      <symbol type="marker" name="4" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleMarker" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="color" type="QString" value="170,170,170,255"/>
            <Option name="name" type="QString" value="circle"/>
            <Option name="outline_color" type="QString" value="35,35,35,255"/>
            <Option name="size" type="QString" value="1.6"/>
            <Option name="size_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
    </symbols>
  </renderer-v2>
</qgis>
', '', 1,
   'Changed intersections: added green, removed red, changed orange, not observed purple, unchanged grey', '', ''),
  ('', '', 'change_roads', 'geom', 'change_roads',
   '<!DOCTYPE qgis PUBLIC ''http://mrcc.com/qgis.dtd'' ''SYSTEM''>
<qgis version="3.28.0" styleCategories="Symbology">
  <renderer-v2 type="categorizedSymbol" attr="kind" symbollevels="0" enableorderby="0" forceraster="0">
    <categories>
      <category render="true" symbol="0" value="added" label="added"/>
      <category render="true" symbol="1" value="removed" label="removed"/>
      <category render="true" symbol="2" value="changed" label="changed"/>
      <category render="true" symbol="3" value="not_observed" label="not observed"/>
      <category render="true" symbol="4" value="unchanged" label="unchanged"/>
    </categories>
    <symbols>
      <symbol type="line" name="0" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleLine" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="capstyle" type="QString" value="round"/>
            <Option name="line_color" type="QString" value="26,150,65,255"/>
            <Option name="line_style" type="QString" value="solid"/>
            <Option name="line_width" type="QString" value="1.2"/>
            <Option name="line_width_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
      <symbol type="line" name="1" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleLine" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="capstyle" type="QString" value="round"/>
            <Option name="line_color" type="QString" value="215,25,28,255"/>
            <Option name="line_style" type="QString" value="solid"/>
            <Option name="line_width" type="QString" value="1.2"/>
            <Option name="line_width_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
      <symbol type="line" name="2" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleLine" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="capstyle" type="QString" value="round"/>
            <Option name="line_color" type="QString" value="253,174,97,255"/>
            <Option name="line_style" type="QString" value="solid"/>
            <Option name="line_width" type="QString" value="1.2"/>
            <Option name="line_width_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
      <symbol type="line" name="3" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleLine" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="capstyle" type="QString" value="round"/>
            <Option name="line_color" type="QString" value="123,50,148,255"/>
            <Option name="line_style" type="QString" value="solid"/>
            <Option name="line_width" type="QString" value="1.2"/>
            <Option name="line_width_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
      <symbol type="line" name="4" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleLine" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="capstyle" type="QString" value="round"/>
            <Option name="line_color" type="QString" value="170,170,170,255"/>
            <Option name="line_style" type="QString" value="solid"/>
            <Option name="line_width" type="QString" value="0.4"/>
            <Option name="line_width_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
    </symbols>
  </renderer-v2>
</qgis>
', '', 1,
   'Changed roads: added green, removed red, changed orange, not observed purple, unchanged grey', '', '');
