#!/usr/bin/env bash
# HIL where the host kernel has no CAN: boots Debian's own kernel under QEMU/TCG with an initramfs holding busybox,
# iproute2, can-utils, rt-tests, the project's binaries and scripts/hil, runs the HIL checks on a real kernel vcan
# link inside, and brings their verdict and evidence back to the host. Design and results: docs/hil.md.
#
#   scripts/hil-vm.sh [--arch amd64|arm64] [--check NAME]... [--bin-dir DIR] [--host-bin-dir DIR] [--out DIR]
#                     [--smp N] [--mem MIB] [--timeout S] [--env HIL_NAME=VALUE]... [--no-host-reference]
#                     [--keep-work] [--list]
#
#   --arch ARCH          the guest: amd64 (default; qemu-system-x86_64, Debian's amd64 kernel) or arm64 (an
#                        emulated ARM ECU: qemu-system-aarch64 -M virt -cpu cortex-a53, Debian's arm64 kernel, the
#                        arm64 builds of busybox, bash, iproute2, can-utils and rt-tests, the aarch64 project build)
#   --check NAME         run this check (repeatable; default: every scripts/hil/checks.d/NN-NAME.sh, in order)
#   --bin-dir DIR        the project's binaries for the guest (default build/bin, for arm64 build-aarch64/bin);
#                        checks name the ones they need in '# hil-bin:'
#   --host-bin-dir DIR   the project's binaries for the host-side parts (the checks' analysis, the host reference
#                        run); default: --bin-dir for amd64, build/bin for arm64
#   --out DIR            results (default out/hil-vm): console.log, vm/ (what the guest wrote), host/, summary.json
#   --smp N, --mem MIB   guest vCPUs (default 1: measured faster than 2 on a busy 2-core host, docs/hil.md) and
#                        memory (default 512)
#   --timeout S          hard limit for the whole VM run (default: boot allowance + the checks' declared timeouts)
#   --env HIL_X=V        environment for the checks (HIL_* or LATCTL_*), in the guest, the host reference and post runs
#   --no-host-reference  skip running '# hil-host-reference: yes' checks (timing) on the host for comparison
#   --keep-work          keep the staging tree, initramfs and results disk (printed at the end)
# Environment: LATCTL_VM_CACHE (kernel cache; default ~/.cache/latctl/vm), LATCTL_VM_KERNEL_DEB (use this .deb).
# Exit: 0 all checks passed, 1 a check failed, 2 usage or a missing prerequisite, 3 the VM did not deliver a verdict.
# shellcheck source-path=SCRIPTDIR
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/lib/setup.sh"
source "$root/scripts/lib/vm/kernel.sh"
source "$root/scripts/lib/vm/initramfs.sh"
source "$root/scripts/hil/registry.sh"

t_start="$EPOCHREALTIME"
since() { awk -v a="$1" -v b="${2:-$EPOCHREALTIME}" 'BEGIN { printf "%.1f", b - a }'; }
usage_exit() { sed -n '6,26p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
die2() { echo "hil-vm: error: $*" >&2; VM_DIED=1; exit 2; }

checks=() arch=amd64 bin_dir="" host_bin_dir="" out="$root/out/hil-vm" smp=1 mem=512 timeout_s="" envs=() host_ref=1
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --arch) arch="${2:?--arch needs amd64 or arm64}"; shift 2 ;;
    --check) checks+=("${2:?--check needs a name}"); shift 2 ;;
    --bin-dir) bin_dir="${2:?}"; shift 2 ;;
    --host-bin-dir) host_bin_dir="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --smp) smp="${2:?}"; shift 2 ;;
    --mem) mem="${2:?}"; shift 2 ;;
    --timeout) timeout_s="${2:?}"; shift 2 ;;
    --env) envs+=("${2:?}"); shift 2 ;;
    --no-host-reference) host_ref=0; shift ;;
    --keep-work) keep=1; shift ;;
    --list) for n in $(hil_registry_all); do printf '%-12s %s\n' "$n" "$(hil_registry_meta "$(hil_registry_file "$n")" check)"; done; exit 0 ;;
    -h|--help) usage_exit ;;
    *) echo "hil-vm: unknown argument $1" >&2; usage_exit ;;
  esac
done
for v in "$smp" "$mem" ${timeout_s:+"$timeout_s"}; do
  case "$v" in ''|*[!0-9]*|0) die2 "--smp, --mem and --timeout take positive whole numbers, not '$v'" ;; esac
done
for e in ${envs[@]+"${envs[@]}"}; do
  [[ "$e" =~ ^(HIL|LATCTL)_[A-Z0-9_]+=[^\']*$ ]] || die2 "--env '$e': expected HIL_NAME=VALUE or LATCTL_NAME=VALUE (no single quotes)"
done
case "$arch" in
  amd64) : "${bin_dir:=$root/build/bin}" "${host_bin_dir:=$bin_dir}" ;;
  arm64) : "${bin_dir:=$root/build-aarch64/bin}" "${host_bin_dir:=$root/build/bin}" ;;
  *) die2 "--arch '$arch': expected amd64 or arm64" ;;
esac
case "$bin_dir" in /*) ;; *) bin_dir="$PWD/$bin_dir" ;; esac   # the guest mirrors absolute paths
case "$host_bin_dir" in /*) ;; *) host_bin_dir="$PWD/$host_bin_dir" ;; esac
[ ${#checks[@]} -gt 0 ] || mapfile -t checks < <(hil_registry_all)
[ ${#checks[@]} -gt 0 ] || die2 "no checks in $HIL_REGISTRY_DIR"
for n in "${checks[@]}"; do hil_registry_file "$n" >/dev/null || exit 2; done
# A check that reads the shared real CAN data ('# hil-can-data:' paths under LATCTL_CAN_DATA, e.g. opendbc's DBCs)
# is skipped, and says so, where that folder lacks them, as the ctests that read it are.
can_data="$(cd "$LATCTL_CAN_DATA" 2>/dev/null && pwd || true)"
mapfile -t checks < <(hil_registry_keep_with_can_data "$can_data" "${checks[@]}")
[ ${#checks[@]} -gt 0 ] || die2 "no check left to run"

echo "== hil-vm: packages"
# The host side always needs the host's own can-utils, rt-tests, iproute2 (an arm64 guest gets the same programs,
# found through the host packages that ship them) and busybox-static (its cpio packs the archives).
latctl_install_packages busybox-static can-utils rt-tests iproute2 binutils coreutils util-linux python3 python3-can
VM_ARCH="$arch"
if [ "$arch" = amd64 ]; then
  latctl_install_packages qemu-system-x86
else
  latctl_add_architecture "$arch"
  latctl_install_packages qemu-system-arm binutils-aarch64-linux-gnu
  VM_OBJCOPY=aarch64-linux-gnu-objcopy VM_IR_STRIP=aarch64-linux-gnu-strip
  source "$root/scripts/lib/vm/foreign.sh"
  vm_fr_init "$arch" "$VM_CACHE_ROOT"
fi

# What the checks declare decides what goes into the VM; anything missing stops here, before the slow part.
base_tools=(bash timeout ip candump cansend canplayer cangen cansequence cyclictest)
# vcan and its CAN stack, and virtio for the results disk; checks add more in '# hil-modules:'.
modules=(can can-raw can-dev vcan virtio_pci virtio_blk)
tools=("${base_tools[@]}") bins=() data=(scripts/hil) ref_checks=() sum_timeouts=0
for n in "${checks[@]}"; do
  f="$(hil_registry_file "$n")" || exit 2
  t="$(hil_registry_timeout "$f")" || exit 2
  sum_timeouts=$((sum_timeouts + t))
  for b in $(hil_registry_meta "$f" bin); do
    [ -x "$bin_dir/$b" ] || die2 "check '$n' needs the project binary $bin_dir/$b, which does not exist (build it, or pass --bin-dir)"
    bins+=("$bin_dir/$b")
  done
  # The analysis and the host reference run the host's build of the same source.
  if [ "$host_bin_dir" != "$bin_dir" ] && { [ -n "$(hil_registry_file "$n" post)" ] ||
    [ "$(hil_registry_meta "$f" host-reference)" = yes ]; }; then
    for b in $(hil_registry_meta "$f" bin) latctl; do
      [ -x "$host_bin_dir/$b" ] || die2 "check '$n' analyses on the host with $host_bin_dir/$b, which does not exist (build the release preset, or pass --host-bin-dir)"
    done
  fi
  for x in $(hil_registry_meta "$f" tools); do
    command -v "$x" >/dev/null || die2 "check '$n' needs the tool '$x', which is not installed"
    tools+=("$x")
  done
  for x in $(hil_registry_meta "$f" can-data); do data+=("$can_data/$x"); done
  for d in $(hil_registry_meta "$f" data); do
    case "$d" in /*) p="$d" ;; *) p="$root/$d" ;; esac
    [ -e "$p" ] || die2 "check '$n' needs the project data '$p', which does not exist"
    data+=("$d")
  done
  for m in $(hil_registry_meta "$f" modules); do modules+=("$m"); done
  [ "$(hil_registry_meta "$f" host-reference)" != yes ] || ref_checks+=("$n")
done
mapfile -t tools < <(printf '%s\n' "${tools[@]}" | awk '!seen[$0]++')
mapfile -t bins < <(printf '%s\n' ${bins[@]+"${bins[@]}"} | awk 'NF && !seen[$0]++')
mapfile -t data < <(printf '%s\n' "${data[@]}" | awk '!seen[$0]++')
mapfile -t modules < <(printf '%s\n' "${modules[@]}" | awk '!seen[$0]++')

# The output folder is emptied on every run: only accept one this script made (or a new one).
if [ -e "$out" ] && [ -n "$(ls -A "$out" 2>/dev/null)" ] && [ ! -f "$out/.hil-vm-output" ]; then
  die2 "--out $out exists, is not empty and was not made by hil-vm.sh; refusing to empty it"
fi
rm -rf "$out"
mkdir -p "$out"
touch "$out/.hil-vm-output"
out="$(cd "$out" && pwd)"
work="$(mktemp -d "${TMPDIR:-/tmp}/latctl-hil-vm.XXXXXX")"
# From here on, anything failing that the script did not expect is an infrastructure failure (3), never "a check
# failed" (1); the prerequisites it checks for exit 2 through die2/vm_die/vm_ir_die, which set VM_DIED.
finished=0
# shellcheck disable=SC2317 # called by the trap
on_exit() {
  local rc=$?
  [ "$keep" -eq 1 ] || rm -rf "$work"
  if [ "$finished" -eq 0 ] && [ "$rc" -ne 0 ] && [ -z "${VM_DIED:-}" ]; then
    echo "hil-vm: error: stopped by an unexpected failure (exit $rc); see the messages above" >&2
    exit 3
  fi
}
trap on_exit EXIT
trap 'echo "hil-vm: error: failed at line $LINENO: $BASH_COMMAND" >&2' ERR

# The host reference runs first, so that QEMU's two busy threads do not disturb what it measures.
host_rc=0 t_host=0
if [ "$host_ref" -eq 1 ] && [ ${#ref_checks[@]} -gt 0 ]; then
  echo "== hil-vm: host reference run: ${ref_checks[*]}"
  t0="$EPOCHREALTIME"
  env ${envs[@]+"${envs[@]}"} "$root/scripts/hil/run-checks.sh" --phase all --root "$root" --bin-dir "$host_bin_dir" \
    --out "$out/host/checks" "${ref_checks[@]}" || host_rc=$?
  t_host="$(since "$t0")"
fi

echo "== hil-vm: kernel"
t0="$EPOCHREALTIME"
vm_kernel_fetch "${modules[@]}"
t_kernel="$(since "$t0")"

echo "== hil-vm: initramfs (tools: ${tools[*]}; binaries: ${bins[*]:-none}; data: ${data[*]})"
t0="$EPOCHREALTIME"
token="$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')"
vm_ir_base "$VM_CACHE_ROOT" "${tools[*]}" "${VM_KERNEL_MODULES[*]}"
vm_ir_begin "$work/stage" "$VM_IR_BASE_STAGE"
[ ${#bins[@]} -eq 0 ] || vm_ir_add_project_bin "${bins[@]}"
vm_ir_add_data "$root" "${data[@]}" scripts/lib/cyclictest_stats.py
vm_ir_add_file "$root/scripts/lib/vm/init" /init 0755
{
  echo "VM_TOKEN=$token"
  echo "VM_IFACE=vcan0"
  echo "VM_ROOT='$root'"
  echo "VM_BIN='$bin_dir'"
  echo "VM_CHECKS='${checks[*]}'"
  echo "export HIL_IN_VM=1"
  [ -z "$can_data" ] || echo "export LATCTL_CAN_DATA='$can_data'"
  for e in ${envs[@]+"${envs[@]}"}; do echo "export ${e%%=*}='${e#*=}'"; done
} >"$work/latctl-vm.conf"
vm_ir_add_file "$work/latctl-vm.conf" /etc/latctl-vm.conf
vm_ir_finish "$work/project.cpio"
cat "$VM_IR_BASE_CPIO" "$work/project.cpio" >"$work/initramfs.cpio"
echo "== hil-vm: initramfs $(du -h "$work/initramfs.cpio" | cut -f1) (project part $(du -h "$work/project.cpio" | cut -f1))"
t_initramfs="$(since "$t0")"

# A sparse raw disk the guest writes one tar stream onto (see scripts/lib/vm/init).
truncate -s 512M "$work/results.img"

boot_allowance_s=120
[ -n "$timeout_s" ] || timeout_s=$((boot_allowance_s + sum_timeouts + 60))
echo "== hil-vm: booting $VM_KERNEL_PACKAGE (TCG, ${smp} vCPU, ${mem} MiB; hard limit ${timeout_s}s)"
# shellcheck disable=SC2054 # the commas are QEMU's option syntax
if [ "$arch" = amd64 ]; then
  qemu=(qemu-system-x86_64 -machine pc,accel=tcg -cpu max -smp "$smp" -m "$mem"
    -nodefaults -no-user-config -display none -serial stdio -monitor none -no-reboot
    -kernel "$VM_KERNEL_IMAGE" -initrd "$work/initramfs.cpio"
    -append "console=ttyS0 quiet panic=1 mitigations=off"
    -drive "file=$work/results.img,format=raw,if=virtio,cache=unsafe")
else
  # The ECU-class board: QEMU's generic ARM machine with Cortex-A53 cores (the core of i.MX 8M, S32G's application
  # cluster, Raspberry Pi 3), its PL011 UART as the console, the results disk on virtio-pci as on amd64.
  qemu=(qemu-system-aarch64 -machine virt,accel=tcg -cpu cortex-a53 -smp "$smp" -m "$mem"
    -nodefaults -no-user-config -display none -serial stdio -monitor none -no-reboot
    -kernel "$VM_KERNEL_IMAGE" -initrd "$work/initramfs.cpio"
    -append "console=ttyAMA0 quiet panic=1 mitigations=off"
    -drive "file=$work/results.img,format=raw,if=none,id=results,cache=unsafe" -device virtio-blk-pci,drive=results)
fi
echo "${qemu[*]}" >"$out/qemu-cmdline.txt"
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"   # TCG timing means little without knowing how busy the host was
t_boot0="$EPOCHREALTIME"
: >"$work/markers"
: >"$out/console.log"
# timeout -k: QEMU gets SIGTERM at the limit and SIGKILL 10 s later; nothing here can wait for ever.
# Under TCG the guest's clock runs on while the host deschedules QEMU's vCPU thread, so every process on a busy host
# adds to the guest's wake-up latency. As root, QEMU runs at a higher CPU share (nice; LATCTL_VM_NICE, default -10,
# 0 = off) so that the VM's timing is less the other host processes' than its own; an idle host sees no difference.
vm_nice="${LATCTL_VM_NICE:--10}"
nice_cmd=()
if [ "$vm_nice" != 0 ] && [ "$(id -u)" = 0 ]; then nice_cmd=(nice -n "$vm_nice"); fi
{ q=0; ${nice_cmd[@]+"${nice_cmd[@]}"} timeout -k 10 "$timeout_s" "${qemu[@]}" </dev/null 2>&1 || q=$?
  echo "QEMU-EXIT $q" >"$work/qemu.rc"; } |
  while IFS= read -r line || [ -n "$line" ]; do
    line="${line//$'\r'/}"
    printf '%s\n' "$line" >>"$out/console.log"
    case "$line" in
      "LATCTL-VM-"*" $token "*) echo "${line%% *} $EPOCHREALTIME" >>"$work/markers" ;;
    esac
    printf '  vm| %s\n' "$line"
  done || true   # QEMU's own status is in qemu.rc; the verdict is decided below, not by set -e
t_vm="$(since "$t_boot0")"
qemu_rc="$(sed -n 's/^QEMU-EXIT //p' "$work/qemu.rc" 2>/dev/null)"

marker_t() { awk -v m="$1" '$1 == m { print $2; exit }' "$work/markers"; }
t_start_m="$(marker_t LATCTL-VM-START)" t_ready_m="$(marker_t LATCTL-VM-READY)"
boot_s=null ready_s=null   # JSON null when the marker never came
[ -z "$t_start_m" ] || boot_s="$(since "$t_boot0" "$t_start_m")"
[ -z "$t_ready_m" ] || ready_s="$(since "$t_boot0" "$t_ready_m")"
guest_rc="$(sed -n "s/^LATCTL-VM-END $token rc=\([0-9]*\)$/\1/p" "$out/console.log" | tail -n1)"

verdict_problem=""
if [ "$qemu_rc" = 124 ] || [ "$qemu_rc" = 137 ]; then
  verdict_problem="TIMEOUT: the VM was still running after ${timeout_s}s and was killed"
elif [ -z "$guest_rc" ]; then
  verdict_problem="the guest never printed its end marker (QEMU exit status ${qemu_rc:-unknown})"
elif [ "$guest_rc" -ge 90 ]; then
  verdict_problem="the guest could not run the checks (rc=$guest_rc; see the console above)"
fi

mkdir -p "$out/vm"
if ! tar -x -f "$work/results.img" -C "$out/vm" 2>"$work/tar.err"; then
  verdict_problem="${verdict_problem:+$verdict_problem; }the results disk holds no readable tar: $(cat "$work/tar.err")"
fi
if [ -z "$verdict_problem" ] && [ ! -f "$out/vm/checks/summary.json" ]; then
  verdict_problem="the guest returned no checks/summary.json"
fi

post_rc=0
if [ -d "$out/vm/checks" ]; then
  echo "== hil-vm: host part of the checks (post)"
  env ${envs[@]+"${envs[@]}"} "$root/scripts/hil/run-checks.sh" --phase post --root "$root" --bin-dir "$host_bin_dir" \
    --out "$out/vm/checks" "${checks[@]}" || post_rc=$?
fi

# Host and VM wake-up latency (cyclictest and latctl-fw) and the TCG slowdown side by side, when measured.
py=/usr/bin/python3
if [ -f "$out/vm/checks/timing/timing-verdict.json" ]; then
  host_arg=()
  [ ! -f "$out/host/checks/timing/timing-verdict.json" ] || host_arg=(--host "$out/host/checks/timing")
  echo "== hil-vm: wake-up latency, 100 Hz SCHED_FIFO, cyclictest and latctl-fw in the same run"
  "$py" "$root/scripts/hil/timing_report.py" ${host_arg[@]+"${host_arg[@]}"} --vm "$out/vm/checks/timing" \
    --md "$out/timing.md" --json "$out/timing.json" || true   # a report, not a verdict: the checks decided that
fi

t_total="$(since "$t_start")"
rc=0
if [ -n "$verdict_problem" ]; then
  rc=3
  echo "hil-vm: FAILED: $verdict_problem" >&2
  echo "hil-vm: last console lines ($out/console.log):" >&2
  tail -n 25 "$out/console.log" >&2 || true
elif [ "$guest_rc" -ne 0 ] || [ "$post_rc" -ne 0 ] || [ "$host_rc" -ne 0 ]; then
  rc=1
fi
problem_json="${verdict_problem//\\/\\\\}"; problem_json="${problem_json//\"/\\\"}"; problem_json="${problem_json//$'\n'/ }"
cat >"$out/summary.json" <<EOF
{"rc": $rc, "guest_rc": ${guest_rc:-null}, "post_rc": $post_rc, "host_reference_rc": $host_rc,
 "problem": "$problem_json",
 "arch": "$arch", "kernel": "$VM_KERNEL_PACKAGE", "smp": $smp, "mem_mib": $mem, "checks": "${checks[*]}",
 "seconds": {"host_reference": $t_host, "kernel_fetch": $t_kernel, "initramfs": $t_initramfs,
             "boot_to_init": $boot_s, "boot_to_vcan_ready": $ready_s, "vm_total": $t_vm, "stage_total": $t_total},
 "host_loadavg": {"before_vm": "$load_before", "after_vm": "$(cut -d' ' -f1-3 /proc/loadavg)"}}
EOF
secs() { [ "$1" = null ] && echo "n/a" || echo "${1}s"; }
echo "== hil-vm: boot to /init $(secs "$boot_s"), to vcan ready $(secs "$ready_s"), VM run ${t_vm}s, stage total ${t_total}s" \
  "(host reference ${t_host}s, kernel ${t_kernel}s, initramfs ${t_initramfs}s; host load $load_before)"
[ "$keep" -eq 0 ] || echo "== hil-vm: work files kept in $work"
case "$rc" in
  0) echo "== hil-vm: PASS (${checks[*]}); results in $out" ;;
  1) echo "== hil-vm: FAIL: a check failed (guest rc=$guest_rc, host post rc=$post_rc, host reference rc=$host_rc); results in $out" >&2 ;;
esac
finished=1
exit "$rc"
