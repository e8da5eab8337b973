#!/usr/bin/env bash
# Submits a corpus replay to Slurm: an array of K tasks (scripts/slurm/replay-array.sbatch, task I replays
# shard I/K) and a report job that runs after all of them (scripts/slurm/replay-report.sbatch). Prints the two job
# ids ("ARRAY_ID REPORT_ID"); the report lands in OUT/report.json and OUT/report.md.
#
#   scripts/slurm/submit.sh --manifest FILE --out DIR --shards K [--bin LATCTL] [-- SBATCH_OPTIONS...]
#
# Everything after "--" goes to both sbatch calls: the site's --partition, --account, --time, --mem-per-cpu,
# --cpus-per-task. Paths are made absolute; they must be visible from every node.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
manifest="" out="" shards="" bin="$here/../../build/bin/latctl"
while (($#)); do
  case "$1" in
    --manifest) manifest="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --shards) shards="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "submit.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -n "$manifest" ] && [ -n "$out" ] && [ -n "$shards" ] ||
  { echo "usage: $0 --manifest FILE --out DIR --shards K [--bin LATCTL] [-- SBATCH_OPTIONS...]" >&2; exit 2; }
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: --shards $shards: expected an integer >= 1" >&2; exit 2; }
[ -f "$manifest" ] || { echo "submit.sh: --manifest $manifest: no such file" >&2; exit 2; }
[ -x "$bin" ] || { echo "submit.sh: --bin $bin: not an executable" >&2; exit 2; }
mkdir -p "$out"
env_vars="ALL,LATCTL_BIN=$(realpath "$bin"),LATCTL_MANIFEST=$(realpath "$manifest"),LATCTL_OUT=$(realpath "$out"),LATCTL_SHARDS=$shards"
logs="$(realpath "$out")"
array=$(sbatch --parsable --array="0-$((shards - 1))" --export="$env_vars" --output="$logs/task-%a.out" "$@" \
  "$here/replay-array.sbatch")
array="${array%%;*}"
report=$(sbatch --parsable --dependency="afterany:$array" --export="$env_vars" --output="$logs/report.out" "$@" \
  "$here/replay-report.sbatch")
echo "$array ${report%%;*}"
