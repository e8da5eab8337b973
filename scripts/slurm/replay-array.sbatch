#!/usr/bin/env bash
# One array task of a corpus replay: task I of K replays manifest entries I, I+K, I+2K, ... into
# $LATCTL_OUT/shard-I (latctl replay --manifest --shard, docs/fleet.md). Submitted by scripts/slurm/submit.sh,
# which sets --array=0-(K-1) and the environment below; a site adds its options on the sbatch command line
# (submit.sh passes them through) or in #SBATCH lines here:
#   --partition, --account, --qos    where the tasks run
#   --time                           per task: (traces per shard) / (traces/s per core, docs/fleet.md) + margin
#   --mem-per-cpu                    per task: about 10 MB plus the output buffers (measured in docs/fleet.md)
#   --cpus-per-task                  replay threads per task (latctl replay --jobs)
# Environment: LATCTL_BIN (the latctl binary, on a file system every node sees), LATCTL_MANIFEST (the manifest,
# traces and configurations readable from every node), LATCTL_OUT (a shared output folder).
#SBATCH --job-name=latctl-replay
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=256M
#SBATCH --time=01:00:00
set -euo pipefail
: "${LATCTL_BIN:?set LATCTL_BIN to the latctl binary}"
: "${LATCTL_MANIFEST:?set LATCTL_MANIFEST to the corpus manifest}"
: "${LATCTL_OUT:?set LATCTL_OUT to the output folder}"
: "${SLURM_ARRAY_TASK_ID:?not an array task (submit with --array=0-K-1)}"
: "${SLURM_ARRAY_TASK_COUNT:?not an array task}"
# Exit 1 when a trace failed (recorded in its summary); the report job runs after every task either way.
exec "$LATCTL_BIN" replay --manifest "$LATCTL_MANIFEST" --out-dir "$LATCTL_OUT/shard-$SLURM_ARRAY_TASK_ID" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
