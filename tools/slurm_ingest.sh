#!/bin/bash
# One shard of a sharded `survey ingest` per Slurm array task; the array's
# size is the shard count (ids 1..N). Arguments: SURVEY DATE [ingest options] IMAGE...
#SBATCH --array=1-16 --cpus-per-task=4
set -euo pipefail
survey ingest --quiet --threads "$SLURM_CPUS_PER_TASK" --db "shard$SLURM_ARRAY_TASK_ID.gpkg" \
  --survey "$1" --date "$2" --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" "${@:3}"
