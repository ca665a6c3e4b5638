-- Schema version 3: the misregistration estimated between a survey and the
-- earlier ones when its features were matched to them (survey ingest and
-- survey merge write one row per matched survey).

CREATE TABLE survey_alignments (
  survey_id INTEGER PRIMARY KEY REFERENCES surveys(id),
  offset_east_m REAL NOT NULL,
  offset_north_m REAL NOT NULL,
  pairs INTEGER NOT NULL,
  matched INTEGER NOT NULL,
  reference_intersections INTEGER NOT NULL
);

INSERT INTO gpkg_contents (table_name, data_type, identifier, description)
VALUES ('survey_alignments', 'attributes', 'survey_alignments',
        'offset of each survey relative to the earlier ones, and its lineage matches');
