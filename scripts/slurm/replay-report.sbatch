#!/usr/bin/env bash
# The report of a corpus replay: runs after every task of the array (submit.sh: --dependency=afterany) and merges
# $LATCTL_OUT/shard-0 .. shard-(K-1) into $LATCTL_OUT/report.json and report.md (latctl replay-report). Every
# shard folder is named, and the manifest is checked against the summaries, so a task that died without writing
# its part fails this job instead of shrinking the report.
# Environment: LATCTL_BIN, LATCTL_MANIFEST, LATCTL_OUT, LATCTL_SHARDS (K).
#SBATCH --job-name=latctl-replay-report
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=512M
#SBATCH --time=00:30:00
set -euo pipefail
: "${LATCTL_BIN:?}" "${LATCTL_MANIFEST:?}" "${LATCTL_OUT:?}" "${LATCTL_SHARDS:?}"
dirs=()
for ((i = 0; i < LATCTL_SHARDS; ++i)); do dirs+=("$LATCTL_OUT/shard-$i"); done
exec "$LATCTL_BIN" replay-report "${dirs[@]}" --manifest "$LATCTL_MANIFEST" --json "$LATCTL_OUT/report.json" \
  --markdown "$LATCTL_OUT/report.md"
