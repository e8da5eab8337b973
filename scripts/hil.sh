#!/usr/bin/env bash
# HIL on a Linux machine whose kernel has vcan: the same checks scripts/hil-vm.sh runs inside its VM, run here on a
# real kernel link. Creates the link if needed, loads the kernel modules the checks declare, and runs
# scripts/hil/run-checks.sh --phase all (bus part, then host analysis, per check). Design and results: docs/hil.md.
#
#   scripts/hil.sh [--scenario NAME]... [--check NAME]... [--iface vcan0] [--bin-dir DIR] [--out DIR] [--list]
#
#   --scenario NAME   closed-loop HIL of this scenario (repeatable): candump -l, latctl-fw and latctl plant on the
#                     link, stopped cleanly, judged against `latctl sim` of the same scenario (the closed-loop check
#                     with HIL_SCENARIOS=NAME...). Without --scenario and --check: every check
#   --check NAME      run this check (repeatable; see --list)
#   --iface IF        the vcan link (default vcan0; created with `ip link add dev IF type vcan` when missing)
#   --bin-dir DIR     the project's binaries (default build/bin)
#   --out DIR         results (default out/hil): per check its logs, candump -l files, plant trace and summary
#   HIL_* variables in the environment reach the checks (e.g. HIL_TIMING_DURATION_S=60, HIL_FW_PRIO=90).
# Needs root (or CAP_NET_ADMIN + CAP_SYS_NICE) to create the link, load modules and get SCHED_FIFO.
# Exit: 0 every check passed, 1 a check failed, 2 usage or a missing prerequisite (named).
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/hil/registry.sh"

usage() { sed -n '6,17p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
die() { echo "hil: error: $*" >&2; exit 2; }

scenarios=() checks=() iface=vcan0 bin_dir="$root/build/bin" out="$root/out/hil"
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenarios+=("${2:?--scenario needs a name}"); shift 2 ;;
    --check) checks+=("${2:?--check needs a name}"); shift 2 ;;
    --iface) iface="${2:?}"; shift 2 ;;
    --bin-dir) bin_dir="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --list) for n in $(hil_registry_all); do printf '%-18s %s\n' "$n" "$(hil_registry_meta "$(hil_registry_file "$n")" check)"; done; exit 0 ;;
    -h|--help) usage ;;
    *) echo "hil: unknown argument $1" >&2; usage ;;
  esac
done
case "$bin_dir" in /*) ;; *) bin_dir="$PWD/$bin_dir" ;; esac
for s in ${scenarios[@]+"${scenarios[@]}"}; do
  [ -f "$root/tools/scenarios/$s.toml" ] || die "no scenario '$s' (tools/scenarios/$s.toml); have: $(cd "$root/tools/scenarios" && ls *.toml | sed 's/\.toml$//' | tr '\n' ' ')"
done
if [ ${#scenarios[@]} -gt 0 ]; then
  export HIL_SCENARIOS="${scenarios[*]}"
  checks+=(closed-loop)
fi
[ ${#checks[@]} -gt 0 ] || mapfile -t checks < <(hil_registry_all)
for n in "${checks[@]}"; do hil_registry_file "$n" >/dev/null || exit 2; done
mapfile -t checks < <(printf '%s\n' "${checks[@]}" | awk '!seen[$0]++')
# Checks that read the shared real CAN data (opendbc's DBCs) get its folder, and are skipped, saying so, without it.
export LATCTL_CAN_DATA="${LATCTL_CAN_DATA:-$root/../shared/data/can}"
can_data="$(cd "$LATCTL_CAN_DATA" 2>/dev/null && pwd || true)"
mapfile -t checks < <(hil_registry_keep_with_can_data "$can_data" "${checks[@]}")
[ -z "$can_data" ] || LATCTL_CAN_DATA="$can_data"
[ ${#checks[@]} -gt 0 ] || die "no check left to run"

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"

# The link. A kernel without CAN answers "Unknown device type": that machine needs scripts/hil-vm.sh instead.
if ! ip link show dev "$iface" >/dev/null 2>&1; then
  $sudo modprobe vcan 2>/dev/null || true   # built in, or already loaded, on many kernels
  err="$($sudo ip link add dev "$iface" type vcan 2>&1)" ||
    die "cannot create $iface: $err (a kernel without CONFIG_CAN/CONFIG_CAN_VCAN: use scripts/hil-vm.sh)"
  echo "== hil: created $iface"
fi
ip -details link show dev "$iface" | grep -qw vcan || die "$iface exists but is not a vcan link"
$sudo ip link set up "$iface" || die "cannot bring $iface up"

# Kernel modules the selected checks declare (socketcan-kernel: sch_tbf for its queue-limit test).
for n in "${checks[@]}"; do
  for m in $(hil_registry_meta "$(hil_registry_file "$n")" modules); do
    [ -d "/sys/module/$m" ] || $sudo modprobe "$m" 2>/dev/null || [ -d "/sys/module/$m" ] ||
      die "check '$n' needs the kernel module $m: modprobe $m failed"
  done
done

mkdir -p "$out"
echo "== hil: checks ${checks[*]} on $iface (binaries $bin_dir, results $out)"
rc=0
"$root/scripts/hil/run-checks.sh" --phase all --iface "$iface" --root "$root" --bin-dir "$bin_dir" --out "$out" \
  "${checks[@]}" || rc=$?

# The summary: each closed-loop table and where the bus logs are.
for t in "$out"/*/table.md; do
  [ -f "$t" ] || continue
  echo "== hil: $(basename "$(dirname "$t")")"
  cat "$t"
done
logs="$(cd "$out" && find . -name 'candump*.log' | sort | sed 's|^\./||' | tr '\n' ' ')"
[ -z "$logs" ] || echo "== hil: candump logs kept in $out: $logs"
case "$rc" in
  0) echo "== hil: PASS (${checks[*]})" ;;
  1) echo "== hil: FAIL: a check failed; see $out/<check>/bus.log and post.log" >&2 ;;
  *) echo "== hil: the check runner failed (exit $rc)" >&2 ;;
esac
exit "$rc"
