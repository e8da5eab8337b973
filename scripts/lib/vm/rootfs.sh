# shellcheck shell=bash
# Sourced by scripts/service-vm.sh. Owns the guest's Debian root file system: a lean Debian 12 with systemd as
# PID 1, built by mmdebstrap from the Debian archive and packed into an ext4 image (mke2fs -d: no loop mount, no
# root needed for the packing), cached by what it is built from.
#
# Lean, because under TCG every file and every unit costs boot time:
#   - variant "essential" (Essential:yes packages: dpkg, bash, coreutils, ...) plus only what the checks use:
#     systemd, systemd-sysv, udev (device units: latctl-can@.service waits for the CAN device), iproute2,
#     can-utils, procps; no apt, no recommends; mmdebstrap's merged-usr hook lays out the merged /usr itself and
#     installs usr-is-merged, so init-system-helpers' "usrmerge | usr-is-merged" does not pull in usrmerge and perl;
#   - no documentation, man pages or locales (dpkg path-exclude);
#   - units the test does not need are masked (getty, logind without dbus, hwdb and ldconfig updates: both are
#     done at build time instead);
#   - an ext4 image on virtio-blk, opened with snapshot=on: the guest's writes go to a temporary overlay, the cached
#     image is never modified. The kernel modules are not in the image (the initramfs loads them), so the image does
#     not depend on the kernel version.
# The image carries two test fixtures, not part of the package: latctl-vm-vcan.service (creates the vcan link
# can0, standing in for the board's CAN controller) and latctl-vm-test.service (runs the checks delivered on the
# input disk; see scripts/service-vm/guest-checks.sh).
#
# Cache layout: $VM_CACHE_ROOT/rootfs-<key>/{root.ext4, manifest.txt, build.log, seconds, complete}; the key is a hash
# of the suite, the package list (with the package's dependencies), the mmdebstrap options, the host's apt sources,
# mmdebstrap's version and this file. Older images are removed once a new one is complete.

VM_ROOTFS_SUITE=bookworm
VM_ROOTFS_PACKAGES=systemd,systemd-sysv,udev,iproute2,can-utils,procps
VM_ROOTFS_MMDEBSTRAP_OPTS=(--variant=essential --mode=root --hook-dir=/usr/share/mmdebstrap/hooks/merged-usr
  --dpkgopt='path-exclude=/usr/share/man/*' --dpkgopt='path-exclude=/usr/share/locale/*'
  --dpkgopt='path-exclude=/usr/share/doc/*' --dpkgopt='path-include=/usr/share/doc/*/copyright'
  --dpkgopt='path-exclude=/usr/share/info/*' --aptopt='Acquire::Retries "3"')

vm_rootfs_die() { echo "service-vm: rootfs: $*" >&2; VM_DIED=1; exit 2; }

# The guest's customisation, run by mmdebstrap's --customize-hook with the root's path as $1. Part of the cache key.
vm_rootfs_customize() {
  local r="$1"
  echo latctl-vm >"$r/etc/hostname"
  # A fixed machine id: no first-boot set-up (systemd-firstboot, presets) on every boot of the cached image.
  echo 4c6174637454657374566d0000000001 >"$r/etc/machine-id"
  printf '/dev/vda / ext4 rw,noatime,errors=remount-ro 0 1\n' >"$r/etc/fstab"
  mkdir -p "$r/etc/systemd/journald.conf.d" "$r/etc/systemd/system.conf.d"
  # The journal in RAM: nothing to flush or rotate on a disk that is thrown away after the run.
  printf '[Journal]\nStorage=volatile\nRuntimeMaxUse=32M\n' >"$r/etc/systemd/journald.conf.d/latctl-vm.conf"
  printf '[Manager]\nShowStatus=no\nDefaultTimeoutStartSec=60s\n' >"$r/etc/systemd/system.conf.d/latctl-vm.conf"
  local u
  for u in getty@tty1.service serial-getty@ttyS0.service getty.target systemd-logind.service \
    systemd-hwdb-update.service ldconfig.service systemd-update-utmp.service systemd-update-utmp-runlevel.service \
    systemd-timesyncd.service systemd-networkd.service systemd-networkd-wait-online.service \
    systemd-pstore.service systemd-journal-catalog-update.service e2scrub_reap.service \
    systemd-binfmt.service sys-kernel-debug.mount sys-kernel-tracing.mount dev-hugepages.mount dev-mqueue.mount \
    sys-fs-fuse-connections.mount kmod-static-nodes.service modprobe@.service systemd-modules-load.service \
    systemd-tmpfiles-clean.timer; do
    ln -sf /dev/null "$r/etc/systemd/system/$u"
  done
  # What those masked updates would do at the first boot, done once here.
  chroot "$r" systemd-hwdb update
  chroot "$r" ldconfig
  cat >"$r/etc/systemd/system/latctl-vm-vcan.service" <<'UNIT'
# Test fixture: the vcan link can0 stands in for the board's CAN controller (the kernel modules are loaded by the
# initramfs). latctl-can@can0.service then brings it up as it would a real one.
[Unit]
Description=latctl VM: create the vcan link can0
DefaultDependencies=no
After=systemd-udevd.service
Before=sysinit.target

[Service]
Type=oneshot
RemainAfterExit=yes
ExecStart=/usr/sbin/ip link add dev can0 type vcan

[Install]
WantedBy=sysinit.target
UNIT
  cat >"$r/etc/systemd/system/latctl-vm-test.service" <<'UNIT'
# Test fixture: runs the checks delivered on the input disk (/dev/vdb, a tar stream) and powers the VM off.
# Type=simple: the boot transaction must not wait for it (the checks wait for the end of the boot).
[Unit]
Description=latctl VM: service checks

[Service]
Type=simple
StandardOutput=journal+console
StandardError=journal+console
ExecStart=/bin/sh -c 'mkdir -p /run/latctl-vm && tar -x -f /dev/vdb -C /run/latctl-vm && exec /bin/bash /run/latctl-vm/guest-checks.sh'

[Install]
WantedBy=multi-user.target
UNIT
  chroot "$r" systemctl enable latctl-vm-vcan.service latctl-vm-test.service
  chroot "$r" systemctl set-default multi-user.target
  # The package's postinst must find these where Debian puts them; the test checks them, not the image.
  [ -x "$r/usr/bin/deb-systemd-helper" ] || { echo "no deb-systemd-helper in the image" >&2; return 1; }
}

# vm_rootfs_image CACHE_ROOT [EXTRA_PACKAGES]: the cached image for the current key, built now if missing.
# EXTRA_PACKAGES (comma-separated) go into the image too: the runtime dependencies of the package under test, so that
# `dpkg -i` finds them installed as on a prepared board (the image has no apt and no network). Sets VM_ROOTFS_IMAGE,
# VM_ROOTFS_BUILT (1 when built by this call) and VM_ROOTFS_SECONDS (build time of the image, cached or now).
vm_rootfs_image() {
  local cache="$1" extra="${2:-}" key sources packages
  packages="$VM_ROOTFS_PACKAGES${extra:+,$extra}"
  command -v mmdebstrap >/dev/null || vm_rootfs_die "mmdebstrap not found (package mmdebstrap)"
  command -v mke2fs >/dev/null || vm_rootfs_die "mke2fs not found (package e2fsprogs)"
  [ "$(id -u)" -eq 0 ] || vm_rootfs_die "building the root file system needs root (mmdebstrap --mode=root)"
  sources="$(cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources 2>/dev/null || true)"
  key="$({ echo "$VM_ROOTFS_SUITE $packages"; printf '%s\n' "${VM_ROOTFS_MMDEBSTRAP_OPTS[@]}"
           mmdebstrap --version; echo "$sources"; cat "${BASH_SOURCE[0]}"; } | sha256sum | cut -c1-16)"
  local dir="$cache/rootfs-$key"
  VM_ROOTFS_IMAGE="$dir/root.ext4"
  VM_ROOTFS_BUILT=0
  mkdir -p "$cache"
  exec {rootfs_lock}>"$cache/.rootfs.lock"
  flock "$rootfs_lock"
  if [ -f "$dir/complete" ] && [ -f "$VM_ROOTFS_IMAGE" ]; then
    VM_ROOTFS_SECONDS="$(cat "$dir/seconds" 2>/dev/null || echo null)"
    echo "== service-vm: root file system from cache $dir ($(du -h --apparent-size "$VM_ROOTFS_IMAGE" | cut -f1))"
  else
    echo "== service-vm: building the root file system (mmdebstrap $VM_ROOTFS_SUITE: $packages); log in $dir.tmp/build.log"
    local t0="$EPOCHREALTIME" tmp="$dir.tmp"
    rm -rf "$tmp"
    mkdir -p "$tmp/root"
    # The hook runs in a fresh shell that has none of this file's functions: hand it the function as a script.
    { echo 'set -eu'; declare -f vm_rootfs_customize; echo 'vm_rootfs_customize "$1"'; } >"$tmp/customize.sh"
    if ! mmdebstrap "${VM_ROOTFS_MMDEBSTRAP_OPTS[@]}" --include="$packages" \
      --customize-hook="bash $tmp/customize.sh \"\$1\"" "$VM_ROOTFS_SUITE" "$tmp/root" >"$tmp/build.log" 2>&1; then
      tail -n 30 "$tmp/build.log" >&2
      rm -rf "$tmp/root"
      vm_rootfs_die "mmdebstrap failed (log: $tmp/build.log)"
    fi
    (cd "$tmp/root" && dpkg-query --admindir=var/lib/dpkg -W -f '${Package} ${Version}\n') >"$tmp/manifest.txt"
    # Room for the package, the journal and the checks' files: the used size plus 256 MiB, as a sparse file.
    local used_mib
    used_mib="$(du -sm "$tmp/root" | cut -f1)"
    truncate -s "$((used_mib + 256))M" "$tmp/root.ext4"
    mke2fs -q -t ext4 -L latctl-vm -E root_owner=0:0 -d "$tmp/root" "$tmp/root.ext4" >>"$tmp/build.log" 2>&1 ||
      vm_rootfs_die "mke2fs -d failed (log: $tmp/build.log)"
    rm -rf "$tmp/root"
    awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f\n", b - a }' >"$tmp/seconds"
    touch "$tmp/complete"
    rm -rf "$dir"
    mv -T "$tmp" "$dir"
    VM_ROOTFS_BUILT=1
    VM_ROOTFS_SECONDS="$(cat "$dir/seconds")"
    echo "== service-vm: built the root file system in ${VM_ROOTFS_SECONDS}s: $(wc -l <"$dir/manifest.txt") packages," \
      "${used_mib} MiB of files"
    local old
    for old in "$cache"/rootfs-*; do
      [ "$old" = "$dir" ] || [ ! -d "$old" ] || rm -rf "$old"
    done
  fi
  exec {rootfs_lock}>&-
}
