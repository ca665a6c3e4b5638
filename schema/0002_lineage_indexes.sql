-- Schema version 2: indexes for lineage look-ups. Matching a new survey to the
-- previous ones reads and updates features by lineage (one physical feature
-- across years), which without these is a full table scan per lineage.

CREATE INDEX intersections_lineage ON intersections (lineage_id);
CREATE INDEX roads_lineage ON roads (lineage_id);
