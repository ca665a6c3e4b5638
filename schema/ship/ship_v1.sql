-- Ship file, format version 1 (survey ship; schema/ship/README.md documents
-- every table, column and blob). A GeoPackage 1.3 with the two feature
-- layers the onboard matcher reads, compact columns and the R-trees. Written
-- once into a new file by store::WriteShipDatabase, never migrated.
--
-- The GeoPackage core tables (gpkg_spatial_ref_sys with its three rows,
-- gpkg_contents, gpkg_geometry_columns, gpkg_extensions) and the R-trees with
-- their six triggers each are taken from the store's schema/0001_init.sql by
-- the writer: the core tables before this file, the R-trees after it.

PRAGMA application_id = 1196444487;  -- 0x47504B47 'GPKG'
PRAGMA user_version = 10300;         -- GeoPackage 1.3.0

-- The ship format version and the schema version of the source store.
CREATE TABLE ship_schema (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  version INTEGER NOT NULL,
  store_schema_version INTEGER NOT NULL
);

-- The store's survey records of the shipped features (same columns as the
-- store's, so the same reader serves both), their alignments, and an empty
-- tile log (ship files have no tiles; kept so the store API answers).
CREATE TABLE surveys (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  acquisition_date DATE NOT NULL,
  sensor TEXT NOT NULL,
  source_files TEXT NOT NULL,
  gsd_m REAL,
  crs_wkt TEXT NOT NULL,
  extraction_parameters TEXT NOT NULL,
  model_hash TEXT NOT NULL,
  software_version TEXT NOT NULL,
  created_utc DATETIME NOT NULL,
  completed_utc DATETIME,
  status TEXT NOT NULL
);

CREATE TABLE survey_alignments (
  survey_id INTEGER PRIMARY KEY,
  offset_east_m REAL NOT NULL,
  offset_north_m REAL NOT NULL,
  pairs INTEGER NOT NULL,
  matched INTEGER NOT NULL,
  reference_intersections INTEGER NOT NULL
);

CREATE TABLE ingest_tiles (
  id INTEGER PRIMARY KEY,
  survey_id INTEGER NOT NULL,
  tile_key TEXT NOT NULL,
  status TEXT NOT NULL,
  n_intersections INTEGER NOT NULL,
  n_roads INTEGER NOT NULL,
  finished_utc DATETIME NOT NULL,
  error_message TEXT
);

-- Feature layers, fids as in the source store.

CREATE TABLE intersections (
  fid INTEGER PRIMARY KEY,
  geom POINT NOT NULL,
  survey_id INTEGER NOT NULL,
  lineage_id INTEGER NOT NULL,
  persistence INTEGER NOT NULL,
  height_mm INTEGER NOT NULL,
  n_branches INTEGER NOT NULL,
  branches BLOB NOT NULL
);

CREATE TABLE roads (
  fid INTEGER PRIMARY KEY,
  geom LINESTRING NOT NULL,
  survey_id INTEGER NOT NULL,
  lineage_id INTEGER NOT NULL,
  persistence INTEGER NOT NULL,
  width_cm INTEGER NOT NULL,
  length_cm INTEGER NOT NULL,
  spline BLOB,
  start_intersection INTEGER,
  end_intersection INTEGER
);

-- Registration: contents (extents set by the writer), geometry columns,
-- extensions.

INSERT INTO gpkg_contents (table_name, data_type, identifier, description, srs_id) VALUES
  ('intersections', 'features', 'intersections',
   'Road intersection descriptors for the onboard matcher', 4326),
  ('roads', 'features', 'roads', 'Road centrelines (simplified) with their B-splines', 4326),
  ('surveys', 'attributes', 'surveys', 'The imagery surveys the features come from', NULL);

INSERT INTO gpkg_geometry_columns VALUES
  ('intersections', 'geom', 'POINT', 4326, 0, 0),
  ('roads', 'geom', 'LINESTRING', 4326, 0, 0);

INSERT INTO gpkg_extensions VALUES
  ('intersections', 'geom', 'gpkg_rtree_index',
   'http://www.geopackage.org/spec120/#extension_rtree', 'write-only'),
  ('roads', 'geom', 'gpkg_rtree_index',
   'http://www.geopackage.org/spec120/#extension_rtree', 'write-only'),
  ('ship_schema', NULL, 'survey_ship_format',
   'survey project schema/ship/README.md: a read-only ship file; ship_schema.version is its format version; software must refuse a version newer than it knows',
   'read-write');
