-- Survey feature store, schema version 1: a GeoPackage 1.3 with the survey
-- layers. schema/README.md documents every table, unit, frame and blob.
-- Runs inside the store's migration transaction on an empty database.

PRAGMA application_id = 1196444487;  -- 0x47504B47 'GPKG'
PRAGMA user_version = 10300;         -- GeoPackage 1.3.0

-- GeoPackage core tables (OGC 12-128r17, sections 1.1.2, 1.1.3, 2.1.5, 2.3).

CREATE TABLE gpkg_spatial_ref_sys (
  srs_name TEXT NOT NULL,
  srs_id INTEGER NOT NULL PRIMARY KEY,
  organization TEXT NOT NULL,
  organization_coordsys_id INTEGER NOT NULL,
  definition TEXT NOT NULL,
  description TEXT
);

INSERT INTO gpkg_spatial_ref_sys VALUES
  ('Undefined cartesian SRS', -1, 'NONE', -1, 'undefined',
   'undefined cartesian coordinate reference system'),
  ('Undefined geographic SRS', 0, 'NONE', 0, 'undefined',
   'undefined geographic coordinate reference system'),
  ('WGS 84 geodetic', 4326, 'EPSG', 4326,
   'GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563,AUTHORITY["EPSG","7030"]],AUTHORITY["EPSG","6326"]],PRIMEM["Greenwich",0,AUTHORITY["EPSG","8901"]],UNIT["degree",0.0174532925199433,AUTHORITY["EPSG","9122"]],AXIS["Latitude",NORTH],AXIS["Longitude",EAST],AUTHORITY["EPSG","4326"]]',
   'longitude/latitude coordinates in decimal degrees on the WGS 84 spheroid');

CREATE TABLE gpkg_contents (
  table_name TEXT NOT NULL PRIMARY KEY,
  data_type TEXT NOT NULL,
  identifier TEXT UNIQUE,
  description TEXT DEFAULT '',
  last_change DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  min_x DOUBLE,
  min_y DOUBLE,
  max_x DOUBLE,
  max_y DOUBLE,
  srs_id INTEGER,
  CONSTRAINT fk_gc_r_srs_id FOREIGN KEY (srs_id) REFERENCES gpkg_spatial_ref_sys(srs_id)
);

CREATE TABLE gpkg_geometry_columns (
  table_name TEXT NOT NULL,
  column_name TEXT NOT NULL,
  geometry_type_name TEXT NOT NULL,
  srs_id INTEGER NOT NULL,
  z TINYINT NOT NULL,
  m TINYINT NOT NULL,
  CONSTRAINT pk_geom_cols PRIMARY KEY (table_name, column_name),
  CONSTRAINT uk_gc_table_name UNIQUE (table_name),
  CONSTRAINT fk_gc_tn FOREIGN KEY (table_name) REFERENCES gpkg_contents(table_name),
  CONSTRAINT fk_gc_srs FOREIGN KEY (srs_id) REFERENCES gpkg_spatial_ref_sys (srs_id)
);

CREATE TABLE gpkg_extensions (
  table_name TEXT,
  column_name TEXT,
  extension_name TEXT NOT NULL,
  definition TEXT NOT NULL,
  scope TEXT NOT NULL,
  CONSTRAINT ge_tce UNIQUE (table_name, column_name, extension_name)
);

-- The project's own schema version (one row), registered as an extension so
-- GeoPackage readers know the file follows rules beyond the standard.

CREATE TABLE survey_schema (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  version INTEGER NOT NULL
);
INSERT INTO survey_schema (id, version) VALUES (1, 1);

-- Surveys: one imagery year each, and the per-tile ingest log.

CREATE TABLE surveys (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  name TEXT NOT NULL UNIQUE,
  acquisition_date DATE NOT NULL,
  sensor TEXT NOT NULL DEFAULT '',
  source_files TEXT NOT NULL DEFAULT '[]',
  gsd_m REAL,
  crs_wkt TEXT NOT NULL DEFAULT '',
  extraction_parameters TEXT NOT NULL DEFAULT '{}',
  model_hash TEXT NOT NULL DEFAULT '',
  software_version TEXT NOT NULL DEFAULT '',
  created_utc DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  completed_utc DATETIME,
  status TEXT NOT NULL DEFAULT 'ingesting' CHECK (status IN ('ingesting', 'complete'))
);

CREATE TABLE ingest_tiles (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  survey_id INTEGER NOT NULL REFERENCES surveys(id),
  tile_key TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('done', 'failed')),
  n_intersections INTEGER NOT NULL DEFAULT 0,
  n_roads INTEGER NOT NULL DEFAULT 0,
  finished_utc DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  error_message TEXT,
  CONSTRAINT uk_tile UNIQUE (survey_id, tile_key)
);

-- Feature layers.

CREATE TABLE intersections (
  fid INTEGER PRIMARY KEY AUTOINCREMENT,
  geom POINT NOT NULL,
  survey_id INTEGER NOT NULL REFERENCES surveys(id),
  tile_id INTEGER NOT NULL REFERENCES ingest_tiles(id),
  lineage_id INTEGER NOT NULL,
  persistence INTEGER NOT NULL DEFAULT 1 CHECK (persistence >= 1),
  height_m REAL NOT NULL,
  ecef_x_m REAL NOT NULL,
  ecef_y_m REAL NOT NULL,
  ecef_z_m REAL NOT NULL,
  n_branches INTEGER NOT NULL CHECK (n_branches >= 0),
  branch_azimuths_deg TEXT NOT NULL,
  angle_gaps_deg TEXT NOT NULL,
  branch_widths_m TEXT NOT NULL
);
CREATE INDEX intersections_survey ON intersections (survey_id);

CREATE TABLE roads (
  fid INTEGER PRIMARY KEY AUTOINCREMENT,
  geom LINESTRING NOT NULL,
  survey_id INTEGER NOT NULL REFERENCES surveys(id),
  tile_id INTEGER NOT NULL REFERENCES ingest_tiles(id),
  lineage_id INTEGER NOT NULL,
  persistence INTEGER NOT NULL DEFAULT 1 CHECK (persistence >= 1),
  width_m REAL NOT NULL,
  length_m REAL NOT NULL,
  spline BLOB
);
CREATE INDEX roads_survey ON roads (survey_id);

CREATE TABLE road_intersections (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  road_id INTEGER NOT NULL REFERENCES roads(fid) ON DELETE CASCADE,
  road_end INTEGER NOT NULL CHECK (road_end IN (0, 1)),
  intersection_id INTEGER NOT NULL REFERENCES intersections(fid) ON DELETE CASCADE,
  CONSTRAINT uk_road_end UNIQUE (road_id, road_end)
);
CREATE INDEX road_intersections_intersection ON road_intersections (intersection_id);

-- R-tree spatial indexes (GeoPackage extension F.3, 1.3 triggers). The
-- triggers call ST_IsEmpty/ST_MinX/ST_MaxX/ST_MinY/ST_MaxY, which every
-- writer must register on its connection.

CREATE VIRTUAL TABLE rtree_intersections_geom USING rtree(id, minx, maxx, miny, maxy);

CREATE TRIGGER rtree_intersections_geom_insert AFTER INSERT ON intersections
  WHEN (new.geom NOT NULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  INSERT OR REPLACE INTO rtree_intersections_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_intersections_geom_update1 AFTER UPDATE OF geom ON intersections
  WHEN OLD.fid = NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  INSERT OR REPLACE INTO rtree_intersections_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_intersections_geom_update2 AFTER UPDATE OF geom ON intersections
  WHEN OLD.fid = NEW.fid AND (NEW.geom ISNULL OR ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_intersections_geom WHERE id = OLD.fid;
END;

CREATE TRIGGER rtree_intersections_geom_update3 AFTER UPDATE ON intersections
  WHEN OLD.fid != NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_intersections_geom WHERE id = OLD.fid;
  INSERT OR REPLACE INTO rtree_intersections_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_intersections_geom_update4 AFTER UPDATE ON intersections
  WHEN OLD.fid != NEW.fid AND (NEW.geom ISNULL OR ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_intersections_geom WHERE id IN (OLD.fid, NEW.fid);
END;

CREATE TRIGGER rtree_intersections_geom_delete AFTER DELETE ON intersections
  WHEN old.geom NOT NULL
BEGIN
  DELETE FROM rtree_intersections_geom WHERE id = OLD.fid;
END;

CREATE VIRTUAL TABLE rtree_roads_geom USING rtree(id, minx, maxx, miny, maxy);

CREATE TRIGGER rtree_roads_geom_insert AFTER INSERT ON roads
  WHEN (new.geom NOT NULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  INSERT OR REPLACE INTO rtree_roads_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_roads_geom_update1 AFTER UPDATE OF geom ON roads
  WHEN OLD.fid = NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  INSERT OR REPLACE INTO rtree_roads_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_roads_geom_update2 AFTER UPDATE OF geom ON roads
  WHEN OLD.fid = NEW.fid AND (NEW.geom ISNULL OR ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_roads_geom WHERE id = OLD.fid;
END;

CREATE TRIGGER rtree_roads_geom_update3 AFTER UPDATE ON roads
  WHEN OLD.fid != NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_roads_geom WHERE id = OLD.fid;
  INSERT OR REPLACE INTO rtree_roads_geom VALUES (
    NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom));
END;

CREATE TRIGGER rtree_roads_geom_update4 AFTER UPDATE ON roads
  WHEN OLD.fid != NEW.fid AND (NEW.geom ISNULL OR ST_IsEmpty(NEW.geom))
BEGIN
  DELETE FROM rtree_roads_geom WHERE id IN (OLD.fid, NEW.fid);
END;

CREATE TRIGGER rtree_roads_geom_delete AFTER DELETE ON roads
  WHEN old.geom NOT NULL
BEGIN
  DELETE FROM rtree_roads_geom WHERE id = OLD.fid;
END;

-- QGIS layer styles (the table QGIS itself creates in a GeoPackage).

CREATE TABLE layer_styles (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  f_table_catalog TEXT(256),
  f_table_schema TEXT(256),
  f_table_name TEXT(256),
  f_geometry_column TEXT(256),
  styleName TEXT(30),
  styleQML TEXT,
  styleSLD TEXT,
  useAsDefault BOOLEAN,
  description TEXT,
  owner TEXT(30),
  ui TEXT(30),
  update_time DATETIME DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now'))
);

INSERT INTO layer_styles
  (f_table_catalog, f_table_schema, f_table_name, f_geometry_column, styleName, styleQML,
   styleSLD, useAsDefault, description, owner, ui)
VALUES
  ('', '', 'intersections', 'geom', 'intersections',
   '<!DOCTYPE qgis PUBLIC ''http://mrcc.com/qgis.dtd'' ''SYSTEM''>
<qgis version="3.28.0" styleCategories="Symbology|Labeling">
  <renderer-v2 type="singleSymbol" symbollevels="0" enableorderby="0" forceraster="0">
    <symbols>
      <symbol type="marker" name="0" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleMarker" enabled="1" locked="0" pass="1">
          <Option type="Map">
            <Option name="color" type="QString" value="230,85,13,255"/>
            <Option name="name" type="QString" value="circle"/>
            <Option name="outline_color" type="QString" value="35,35,35,255"/>
            <Option name="outline_style" type="QString" value="solid"/>
            <Option name="outline_width" type="QString" value="0.3"/>
            <Option name="outline_width_unit" type="QString" value="MM"/>
            <Option name="size" type="QString" value="2.6"/>
            <Option name="size_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
    </symbols>
  </renderer-v2>
  <labeling type="simple">
    <settings calloutType="simple">
      <text-style fieldName="n_branches" fontSize="8" textColor="35,35,35,255"/>
      <placement placement="1" dist="1"/>
      <rendering scaleVisibility="1" scaleMin="1" scaleMax="20000"/>
    </settings>
  </labeling>
</qgis>
', '', 1, 'Intersections: orange circles labelled with their branch count', '', ''),
  ('', '', 'roads', 'geom', 'roads',
   '<!DOCTYPE qgis PUBLIC ''http://mrcc.com/qgis.dtd'' ''SYSTEM''>
<qgis version="3.28.0" styleCategories="Symbology">
  <renderer-v2 type="singleSymbol" symbollevels="0" enableorderby="0" forceraster="0">
    <symbols>
      <symbol type="line" name="0" alpha="1" clip_to_extent="1" force_rhr="0">
        <layer class="SimpleLine" enabled="1" locked="0" pass="0">
          <Option type="Map">
            <Option name="capstyle" type="QString" value="round"/>
            <Option name="joinstyle" type="QString" value="round"/>
            <Option name="line_color" type="QString" value="49,130,189,255"/>
            <Option name="line_style" type="QString" value="solid"/>
            <Option name="line_width" type="QString" value="0.8"/>
            <Option name="line_width_unit" type="QString" value="MM"/>
          </Option>
        </layer>
      </symbol>
    </symbols>
  </renderer-v2>
</qgis>
', '', 1, 'Road centrelines: blue lines', '', '');

-- Registration: contents, geometry columns, extensions.

INSERT INTO gpkg_contents (table_name, data_type, identifier, description, srs_id) VALUES
  ('intersections', 'features', 'intersections',
   'Road intersections, one row per survey (imagery year)', 4326),
  ('roads', 'features', 'roads', 'Road centrelines densified from their B-splines', 4326),
  ('road_intersections', 'attributes', 'road_intersections',
   'Which intersection each road end touches', NULL),
  ('surveys', 'attributes', 'surveys', 'One row per ingested imagery survey', NULL),
  ('ingest_tiles', 'attributes', 'ingest_tiles', 'Per-tile ingest log', NULL),
  ('layer_styles', 'attributes', 'layer_styles', 'QGIS layer styles', NULL);

INSERT INTO gpkg_geometry_columns VALUES
  ('intersections', 'geom', 'POINT', 4326, 0, 0),
  ('roads', 'geom', 'LINESTRING', 4326, 0, 0);

INSERT INTO gpkg_extensions VALUES
  ('intersections', 'geom', 'gpkg_rtree_index',
   'http://www.geopackage.org/spec120/#extension_rtree', 'write-only'),
  ('roads', 'geom', 'gpkg_rtree_index',
   'http://www.geopackage.org/spec120/#extension_rtree', 'write-only'),
  ('survey_schema', NULL, 'survey_schema_version',
   'survey project schema/README.md: survey_schema.version is the store schema version; software must refuse a version newer than it knows',
   'read-write');
