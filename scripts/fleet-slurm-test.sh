#!/usr/bin/env bash
# The corpus replay through a real Slurm cluster, on this machine: starts a private single-node cluster from
# Debian's slurm-wlm and munge (its own munge key and socket, slurm.conf, state and spool folders under one
# temporary folder, non-default ports; nothing in /etc, /run or /var is touched and a site's own Slurm keeps
# running), generates the corpus (scripts/fleet-corpus.sh), replays it locally with --jobs 1 and --jobs 2 (equal
# reports, and replay-diff finds no difference), submits it as an array of K tasks and a dependent report job
# (scripts/slurm/submit.sh), waits, and requires the Slurm report and every per-trace file to be byte-identical to
# the local run's. Then stops the daemons it started (by pid) and removes its folder. Prints the wall times
# (docs/fleet.md). Needs root (slurmd runs the jobs).
#
#   scripts/fleet-slurm-test.sh [--bin-dir DIR] [--out DIR] [--shards K] [--seeds N] [--keep]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$root/build/bin" out="$root/out/fleet" shards=4 seeds=2 keep=0
while (($#)); do
  case "$1" in
    --bin-dir) bin="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --shards) shards="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "fleet-slurm-test: unknown option $1" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "fleet-slurm-test: needs root (slurmd starts the jobs)" >&2; exit 2; }
for p in slurmctld slurmd sbatch scontrol sinfo munged; do
  command -v "$p" >/dev/null || { echo "fleet-slurm-test: $p missing (apt-get install slurm-wlm munge)" >&2; exit 2; }
done
[ -x "$bin/latctl" ] || { echo "fleet-slurm-test: $bin/latctl not found" >&2; exit 2; }
bin="$(realpath "$bin")"
now() { date +%s%N; }
secs() { local ms=$((($2 - $1) / 1000000)); printf '%d.%03d' $((ms / 1000)) $((ms % 1000)); }

rm -rf "$out"
mkdir -p "$out"
out="$(realpath "$out")"
# The cluster's folder: short (munge's socket path has a length limit) and private.
work="$(mktemp -d /tmp/latctl-slurm.XXXXXX)"
chmod 711 "$work"  # munged wants its socket's folders searchable; nothing in it is readable by others
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  if ((keep)); then echo "fleet-slurm-test: cluster folder kept: $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT

echo "== corpus"
t=$(now)
"$root/scripts/fleet-corpus.sh" "$out/corpus" --seeds "$seeds" --bin-dir "$bin"
t_corpus=$(secs "$t" "$(now)")
manifest="$out/corpus/corpus.csv"

echo "== local replay, --jobs 1 and --jobs 2"
t=$(now)
"$bin/latctl" replay --manifest "$manifest" --out-dir "$out/local-j1" --jobs 1
t_j1=$(secs "$t" "$(now)")
t=$(now)
"$bin/latctl" replay --manifest "$manifest" --out-dir "$out/local-j2" --jobs 2
t_j2=$(secs "$t" "$(now)")
"$bin/latctl" replay-report "$out/local-j2" --manifest "$manifest" --json "$out/local.json" --markdown "$out/local.md"
"$bin/latctl" replay-report "$out/local-j1" --manifest "$manifest" --json "$out/local-j1.json" \
  --markdown "$out/local-j1.md"
cmp "$out/local.json" "$out/local-j1.json" || { echo "FAIL: --jobs 1 and --jobs 2 reports differ" >&2; exit 1; }
"$bin/latctl" replay-diff "$out/local-j1" "$out/local-j2" --markdown "$out/diff-j1-j2.md" ||
  { echo "FAIL: replay-diff finds --jobs 1 and --jobs 2 different ($out/diff-j1-j2.md)" >&2; exit 1; }
rm -rf "$out/local-j1"  # compared; about 125 MB of logs and inputs CSVs

echo "== private Slurm cluster in $work"
host="$(hostname -s)"
cpus="$(nproc)"
mem_mb=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2))
mkdir -p "$work/state" "$work/spool" "$work/log"
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge.key"
munged --foreground --force --key-file="$work/munge.key" --socket="$work/munge.sock" \
  --pid-file="$work/munged.pid" --log-file="$work/log/munged.log" --seed-file="$work/munged.seed" \
  > "$work/log/munged.stdout" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$work/munge.sock" ] && break; sleep 0.1; done
[ -S "$work/munge.sock" ] || { echo "FAIL: munged did not start (log: $work/log/munged.log)" >&2; exit 1; }
# Ports 16817/16818, not the default 6817/6818, so a site's Slurm on this host is never contacted.
cat > "$work/slurm.conf" <<CONF
ClusterName=latctl-test
SlurmctldHost=$host
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge.sock
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=600
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=latctl Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -D -f "$SLURM_CONF" > "$work/log/slurmctld.stdout" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/log/slurmd.stdout" 2>&1 &
pids+=($!)
up=0
for _ in $(seq 150); do
  if sinfo -h -N -o '%T' 2>/dev/null | grep -q -E '^(idle|mixed|allocated)'; then up=1; break; fi
  sleep 0.2
done
if ((!up)); then
  echo "FAIL: the node did not come up; logs in $work/log" >&2
  tail -n 20 "$work/log/slurmctld.log" "$work/log/slurmd.log" >&2 || true
  keep=1
  exit 1
fi
sinfo

echo "== Slurm: $shards array tasks and the report job"
t=$(now)
read -r array_id report_id < <("$root/scripts/slurm/submit.sh" --manifest "$manifest" --out "$out/slurm" \
  --shards "$shards" --bin "$bin/latctl" -- --partition=latctl)
echo "array job $array_id, report job $report_id"
state=""
for _ in $(seq 1500); do
  state="$(scontrol show job "$report_id" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n1)"
  case "$state" in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) break ;; esac
  sleep 0.2
done
t_slurm=$(secs "$t" "$(now)")
scontrol show job "$array_id" 2>/dev/null | grep -E 'JobId=|JobState=' | sed 's/^ */  /' || true
if [ "$state" != COMPLETED ]; then
  echo "FAIL: the report job ended $state (logs: $out/slurm/*.out, $work/log)" >&2
  tail -n 5 "$out"/slurm/*.out >&2 || true
  keep=1
  exit 1
fi
cmp "$out/slurm/report.json" "$out/local.json" || { echo "FAIL: the Slurm report differs from the local one" >&2; exit 1; }
cmp "$out/slurm/report.md" "$out/local.md" || { echo "FAIL: the Slurm Markdown differs from the local one" >&2; exit 1; }
# And every per-trace file: each is in exactly one shard folder, with the local run's bytes.
for f in "$out"/local-j2/*; do
  name="${f##*/}"
  copies=("$out"/slurm/shard-*/"$name")
  [ "${#copies[@]}" -eq 1 ] && [ -f "${copies[0]}" ] || { echo "FAIL: $name is not in exactly one shard" >&2; exit 1; }
  cmp -s "$f" "${copies[0]}" || { echo "FAIL: ${copies[0]} differs from $f" >&2; exit 1; }
done
traces=$(grep -c -v -e '^#' -e '^id,' "$manifest")
echo "== fleet: $traces traces; corpus $t_corpus s; replay --jobs 1 $t_j1 s, --jobs 2 $t_j2 s; Slurm ($shards tasks +" \
  "report, submit to report done) $t_slurm s; Slurm report and every per-trace file == local (byte-identical)"
