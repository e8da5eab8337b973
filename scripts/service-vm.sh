#!/usr/bin/env bash
# The Debian package and its service proven on a booted system: boots a Debian 12 image with systemd as PID 1 under
# QEMU/TCG (Debian's kernel, the one scripts/hil-vm.sh uses), installs the .deb with dpkg -i and runs the service
# checks in scripts/service-vm/guest-checks.sh (READY, user and capabilities, restarts on SIGKILL and on a stalled
# loop, the bus-fault watchdog, the release on SIGTERM, the configuration in /etc/latctl, dpkg -r). Design and
# times: docs/deploy.md.
#
#   scripts/service-vm.sh [--deb FILE] [--out DIR] [--smp N] [--mem MIB] [--timeout S] [--keep-work]
#
#   --deb FILE      the amd64 package (default: out/deb/latctl_<version>_amd64.deb of this tree's version)
#   --out DIR       results (default out/service-vm): console.log, vm/ (what the guest wrote), summary.json
#   --smp N         guest vCPUs (default 2: the shipped configuration pins the loop to CPU 1)
#   --mem MIB       guest memory (default 1024)
#   --timeout S     hard limit for the VM run (default 900)
#   --keep-work     keep the initramfs and the exchange disks (printed at the end)
# Environment: LATCTL_VM_CACHE (kernel and image cache, shared with hil-vm.sh; default ~/.cache/latctl/vm),
# LATCTL_VM_KERNEL_DEB (use this kernel package).
# Exit: 0 every check passed, 1 a check failed, 2 usage or a missing prerequisite, 3 the VM delivered no verdict.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/lib/setup.sh"
source "$root/scripts/lib/vm/kernel.sh"
source "$root/scripts/lib/vm/initramfs.sh"
source "$root/scripts/lib/vm/rootfs.sh"

t_start="$EPOCHREALTIME"
since() { awk -v a="$1" -v b="${2:-$EPOCHREALTIME}" 'BEGIN { printf "%.1f", b - a }'; }
usage_exit() { sed -n '8,15p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
die2() { echo "service-vm: error: $*" >&2; VM_DIED=1; exit 2; }

deb="" out="$root/out/service-vm" smp=2 mem=1024 timeout_s=900 keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --deb) deb="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --smp) smp="${2:?}"; shift 2 ;;
    --mem) mem="${2:?}"; shift 2 ;;
    --timeout) timeout_s="${2:?}"; shift 2 ;;
    --keep-work) keep=1; shift ;;
    -h|--help) usage_exit ;;
    *) echo "service-vm: unknown argument $1" >&2; usage_exit ;;
  esac
done
for v in "$smp" "$mem" "$timeout_s"; do
  case "$v" in ''|*[!0-9]*|0) die2 "--smp, --mem and --timeout take positive whole numbers, not '$v'" ;; esac
done
if [ -z "$deb" ]; then
  version="$(sed -n 's/^project(latctl VERSION \([0-9.]*\).*/\1/p' "$root/CMakeLists.txt")"
  deb="$root/out/deb/latctl_${version}_amd64.deb"
fi
[ -f "$deb" ] || die2 "no package $deb (build it with ./scripts/package.sh --arch amd64, or pass --deb)"
[ "$(dpkg-deb -f "$deb" Architecture)" = amd64 ] || die2 "$deb is not an amd64 package"
deb="$(cd "$(dirname "$deb")" && pwd)/$(basename "$deb")"

echo "== service-vm: packages"
latctl_install_packages qemu-system-x86 busybox-static mmdebstrap e2fsprogs binutils python3-can

if [ -e "$out" ] && [ -n "$(ls -A "$out" 2>/dev/null)" ] && [ ! -f "$out/.service-vm-output" ]; then
  die2 "--out $out exists, is not empty and was not made by service-vm.sh; refusing to empty it"
fi
rm -rf "$out"
mkdir -p "$out"
touch "$out/.service-vm-output"
out="$(cd "$out" && pwd)"
work="$(mktemp -d "${TMPDIR:-/tmp}/latctl-service-vm.XXXXXX")"
finished=0
# shellcheck disable=SC2317 # called by the trap
on_exit() {
  local rc=$?
  [ "$keep" -eq 1 ] || rm -rf "$work"
  if [ "$finished" -eq 0 ] && [ "$rc" -ne 0 ] && [ -z "${VM_DIED:-}" ]; then
    echo "service-vm: error: stopped by an unexpected failure (exit $rc); see the messages above" >&2
    exit 3
  fi
}
trap on_exit EXIT
trap 'echo "service-vm: error: failed at line $LINENO: $BASH_COMMAND" >&2' ERR

echo "== service-vm: kernel"
t0="$EPOCHREALTIME"
# virtio for the disks, ext4 (and the crc32c it asks the crypto API for by name, not as a module dependency) for
# the root, the CAN stack and vcan for can0. The initramfs loads them all: the image then needs no modules of its
# own and does not depend on the kernel version.
vm_kernel_fetch virtio_pci virtio_blk crc32c_generic ext4 can can-raw can-dev vcan
t_kernel="$(since "$t0")"

echo "== service-vm: root file system"
t0="$EPOCHREALTIME"
# The package's Depends, names only (the first of each alternative), go into the image: a board is prepared with them.
deps="$(dpkg-deb -f "$deb" Depends | tr ',' '\n' | sed 's/|.*//; s/(.*)//; s/[[:space:]]//g' | sed '/^$/d' |
  LC_ALL=C sort -u | paste -sd, -)"
vm_rootfs_image "$VM_CACHE_ROOT" "$deps"
t_rootfs="$(since "$t0")"

echo "== service-vm: initramfs and exchange disks"
t0="$EPOCHREALTIME"
token="$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')"
vm_ir_begin "$work/stage"
vm_ir_add_busybox
vm_ir_add_modules "${VM_KERNEL_MODULES[@]}"
vm_ir_add_file "$root/scripts/lib/vm/init-rootfs" /init 0755
echo "VM_TOKEN=$token" >"$work/latctl-vm.conf"
vm_ir_add_file "$work/latctl-vm.conf" /etc/latctl-vm.conf
vm_ir_finish "$work/initramfs.cpio"
# The input disk: a tar stream with the checks, the package and the scenario the plant drives.
mkdir -p "$work/in"
cp "$root/scripts/service-vm/guest-checks.sh" "$deb" "$work/in/"
# A steady 500 m arc at 25 m/s: the controller engages within seconds and stays ACTIVE.
scenario=arc_r500_25mps
cp "$root/tools/scenarios/$scenario.toml" "$work/in/"
printf 'VM_TOKEN=%s\nVM_DEB=%s\nVM_SCENARIO=%s\n' "$token" "$(basename "$deb")" "$scenario" >"$work/in/vm.conf"
tar -c -f "$work/input.tar" -C "$work/in" .
truncate -s %1M "$work/input.tar"   # whole sectors
truncate -s 256M "$work/results.img"
t_prepare="$(since "$t0")"

echo "== service-vm: booting $VM_KERNEL_PACKAGE with $(basename "$VM_ROOTFS_IMAGE") (TCG, $smp vCPU, $mem MiB; limit ${timeout_s}s)"
# shellcheck disable=SC2054 # the commas are QEMU's option syntax
qemu=(qemu-system-x86_64 -machine pc,accel=tcg -cpu max -smp "$smp" -m "$mem"
  -nodefaults -no-user-config -display none -serial stdio -monitor none -no-reboot
  -kernel "$VM_KERNEL_IMAGE" -initrd "$work/initramfs.cpio"
  -append "console=ttyS0 quiet panic=1 mitigations=off rw systemd.show_status=0 systemd.log_color=0"
  -drive "file=$VM_ROOTFS_IMAGE,format=raw,if=virtio,snapshot=on,cache=unsafe"
  -drive "file=$work/input.tar,format=raw,if=virtio,readonly=on"
  -drive "file=$work/results.img,format=raw,if=virtio,cache=unsafe")
echo "${qemu[*]}" >"$out/qemu-cmdline.txt"
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
vm_nice="${LATCTL_VM_NICE:--10}"
nice_cmd=()
if [ "$vm_nice" != 0 ] && [ "$(id -u)" = 0 ]; then nice_cmd=(nice -n "$vm_nice"); fi
t_boot0="$EPOCHREALTIME"
: >"$work/markers"
: >"$out/console.log"
{ q=0; ${nice_cmd[@]+"${nice_cmd[@]}"} timeout -k 10 "$timeout_s" "${qemu[@]}" </dev/null 2>&1 || q=$?
  echo "QEMU-EXIT $q" >"$work/qemu.rc"; } |
  while IFS= read -r line || [ -n "$line" ]; do
    line="${line//$'\r'/}"
    printf '%s\n' "$line" >>"$out/console.log"
    case "$line" in
      *"LATCTL-SVC-"*" $token"*)
        m="${line#*LATCTL-SVC-}"
        echo "${m%% *} $EPOCHREALTIME ${m#* $token }" >>"$work/markers" ;;
    esac
    printf '  vm| %s\n' "$line"
  done || true
t_vm="$(since "$t_boot0")"
qemu_rc="$(sed -n 's/^QEMU-EXIT //p' "$work/qemu.rc" 2>/dev/null)"

marker_t() { awk -v m="$1" '$1 == m { print $2; exit }' "$work/markers"; }
t_of() { local t; t="$(marker_t "$1")"; [ -z "$t" ] && echo null || since "$t_boot0" "$t"; }
boot_to_initramfs="$(t_of INITRAMFS)" boot_to_systemd="$(t_of SWITCHROOT)" boot_to_booted="$(t_of BOOTED)"
guest_rc="$(sed -n "s/^.*LATCTL-SVC-END $token rc=\([0-9]*\).*$/\1/p" "$out/console.log" | tail -n1)"

problem=""
if [ "$qemu_rc" = 124 ] || [ "$qemu_rc" = 137 ]; then
  problem="TIMEOUT: the VM was still running after ${timeout_s}s and was killed"
elif [ -z "$guest_rc" ]; then
  problem="the guest never printed its end marker (QEMU exit status ${qemu_rc:-unknown})"
elif [ "$guest_rc" -ge 90 ]; then
  problem="the guest could not run the checks (rc=$guest_rc; see the console above)"
fi
mkdir -p "$out/vm"
if ! tar -x -f "$work/results.img" -C "$out/vm" 2>"$work/tar.err"; then
  problem="${problem:+$problem; }the results disk holds no readable tar: $(cat "$work/tar.err")"
fi

# The host's half of the SIGTERM check: decode the bus log with python-can and the DBC layout written out again.
post_rc=0
if [ -f "$out/vm/sigterm-candump.log" ]; then
  echo "== service-vm: host check of the release frame (python-can)"
  if /usr/bin/python3 "$root/scripts/service-vm/release_check.py" "$out/vm/sigterm-candump.log" \
    >"$out/release-check.txt" 2>&1; then
    echo "PASS release-frame: $(tail -n 1 "$out/release-check.txt")" | tee -a "$out/vm/checks.txt"
  else
    post_rc=1
    echo "FAIL release-frame: $(tail -n 3 "$out/release-check.txt" | tr '\n' ' ')" | tee -a "$out/vm/checks.txt"
  fi
elif [ -z "$problem" ]; then
  post_rc=1
  echo "FAIL release-frame: the guest returned no sigterm-candump.log" | tee -a "$out/vm/checks.txt"
fi

# Per-check times from the markers: each check's end minus the previous marker.
checks_json="$(awk -v t0="$t_boot0" '
  { name = $1; t = $2 }
  name == "BOOTED" || name == "STARTED" { prev = t; next }
  name == "CHECK" { split($0, f, " "); printf "%s{\"name\": \"%s\", \"result\": \"%s\", \"seconds\": %.1f}", sep, f[3], f[4], t - prev; sep = ", "; prev = t }
' "$work/markers")"

t_total="$(since "$t_start")"
rc=0
if [ -n "$problem" ]; then
  rc=3
  echo "service-vm: FAILED: $problem" >&2
  tail -n 25 "$out/console.log" >&2 || true
elif [ "$guest_rc" -ne 0 ] || [ "$post_rc" -ne 0 ]; then
  rc=1
fi
problem_json="${problem//\\/\\\\}"; problem_json="${problem_json//\"/\\\"}"
cat >"$out/summary.json" <<EOF
{"rc": $rc, "guest_rc": ${guest_rc:-null}, "post_rc": $post_rc, "problem": "$problem_json",
 "kernel": "$VM_KERNEL_PACKAGE", "image": "$(basename "$(dirname "$VM_ROOTFS_IMAGE")")", "image_built_now": $VM_ROOTFS_BUILT,
 "smp": $smp, "mem_mib": $mem, "package": "$(basename "$deb")",
 "seconds": {"kernel_fetch": $t_kernel, "rootfs": $t_rootfs, "rootfs_build": ${VM_ROOTFS_SECONDS:-null},
             "prepare": $t_prepare, "boot_to_initramfs": $boot_to_initramfs, "boot_to_systemd": $boot_to_systemd,
             "boot_to_startup_finished": $boot_to_booted, "vm_total": $t_vm, "stage_total": $t_total},
 "checks": [${checks_json}],
 "host_loadavg": {"before_vm": "$load_before", "after_vm": "$(cut -d' ' -f1-3 /proc/loadavg)"}}
EOF
[ ! -f "$out/vm/checks.txt" ] || { echo "== service-vm: checks"; sed 's/^/  /' "$out/vm/checks.txt"; }
secs() { [ "$1" = null ] && echo "n/a" || echo "${1}s"; }
echo "== service-vm: kernel ${t_kernel}s, root fs ${t_rootfs}s ($( [ "$VM_ROOTFS_BUILT" = 1 ] && echo "built now" || echo cached))," \
  "boot to systemd $(secs "$boot_to_systemd"), start-up finished $(secs "$boot_to_booted"), VM ${t_vm}s, stage ${t_total}s" \
  "(host load $load_before)"
[ "$keep" -eq 0 ] || echo "== service-vm: work files kept in $work"
case "$rc" in
  0) echo "== service-vm: PASS; results in $out" ;;
  1) echo "== service-vm: FAIL: a check failed (guest rc=$guest_rc, host post rc=$post_rc); results in $out" >&2 ;;
esac
finished=1
exit "$rc"
