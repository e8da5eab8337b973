#!/usr/bin/env bash
# Builds the Debian packages of latctl: out/deb/latctl_<version>_<arch>.deb for amd64 (from the release build in
# build/) and arm64 (from the aarch64 cross build in build-aarch64/), then runs lintian on each. What goes where,
# and why dpkg-deb from a staged tree rather than CPack: docs/deploy.md.
#
#   scripts/package.sh [--arch amd64|arm64]... [--out DIR] [--no-build] [--no-lintian] [--keep-tree]
#
#   --arch A      build this architecture's package (repeatable; default: amd64 and arm64)
#   --out DIR     where the .deb files go (default out/deb)
#   --no-build    package what the build folder holds (default: build the targets the package needs first)
#   --no-lintian  skip lintian
#   --keep-tree   keep the staged file tree (out/deb/tree-<arch>/) for inspection
# Exit: 0 every package built (and lintian reported no error), 1 lintian reported errors, 2 usage or a missing
# prerequisite (named). A failed run leaves no .deb behind: each is written to a temporary name, then renamed.
set -euo pipefail
source "$(dirname "$0")/lib/setup.sh"
cd "$LATCTL_ROOT"

usage() { sed -n '6,12p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
die() { echo "package.sh: error: $*" >&2; exit 2; }

archs=() out="out/deb" build=1 lint=1 keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --arch) archs+=("${2:?--arch needs amd64 or arm64}"); shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --no-build) build=0; shift ;;
    --no-lintian) lint=0; shift ;;
    --keep-tree) keep=1; shift ;;
    -h|--help) usage ;;
    *) echo "package.sh: unknown argument $1" >&2; usage ;;
  esac
done
[ ${#archs[@]} -gt 0 ] || archs=(amd64 arm64)
for a in "${archs[@]}"; do
  case "$a" in amd64|arm64) ;; *) die "--arch $a: this project packages amd64 and arm64" ;; esac
done

tools=(dpkg-dev lintian help2man binutils file)
for a in "${archs[@]}"; do [ "$a" != arm64 ] || tools+=(binutils-aarch64-linux-gnu qemu-user-static); done
latctl_install_packages "${tools[@]}"

# Per architecture: CMake preset, build folder, ELF machine of its binaries, strip, how to run a binary (for
# help2man's --help/--version; the text is the same on both architectures).
arch_preset() { case "$1" in amd64) echo release ;; arm64) echo aarch64 ;; esac; }
arch_dir() { case "$1" in amd64) echo build ;; arm64) echo build-aarch64 ;; esac; }
arch_machine() { case "$1" in amd64) echo "Advanced Micro Devices X86-64" ;; arm64) echo AArch64 ;; esac; }
arch_strip() { case "$1" in amd64) echo strip ;; arm64) echo aarch64-linux-gnu-strip ;; esac; }
# The arm64 binaries run under qemu-user with the multiarch :arm64 run-time (as the aarch64 preset runs its tests).
arch_runner() { case "$1" in amd64) echo "" ;; arm64) echo "qemu-aarch64-static" ;; esac; }

mkdir -p "$out"
out="$(cd "$out" && pwd)"
lint_rc=0
works=()
# shellcheck disable=SC2317 # called by the trap
cleanup() { [ ${#works[@]} -eq 0 ] || rm -rf "${works[@]}"; }
trap cleanup EXIT

package_one() {
  local arch="$1" preset dir
  preset="$(arch_preset "$arch")" dir="$(arch_dir "$arch")"
  echo "== package.sh: $arch (preset $preset, $dir/)"
  if [ "$build" -eq 1 ]; then
    grep -q "\"name\": \"$preset\"" CMakePresets.json ||
      die "there is no CMake preset '$preset' for $arch in this tree (the aarch64 cross build provides it)"
    cmake --preset "$preset" >/dev/null
    cmake --build --preset "$preset" -j "$(nproc)" --target latctl-fw latctl latctl_shipped_gain_tables latctl_params_json
  fi
  [ -f "$dir/CMakeCache.txt" ] || die "$dir/ is not configured (run without --no-build, or cmake --preset $preset)"
  local version
  version="$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$dir/CMakeCache.txt")"
  [[ "$version" =~ ^[0-9]+\.[0-9]+\.[0-9]+$ ]] || die "$dir/CMakeCache.txt holds no project version ('$version')"
  local changelog_version
  changelog_version="$(dpkg-parsechangelog -l deploy/debian/changelog -S Version)"
  [ "$changelog_version" = "$version" ] ||
    die "deploy/debian/changelog starts with version $changelog_version, the project is $version: add an entry"

  local b
  for b in latctl-fw latctl; do
    [ -x "$dir/bin/$b" ] || die "$dir/bin/$b does not exist (build it, or drop --no-build)"
    readelf -h "$dir/bin/$b" | grep -q "Machine: *$(arch_machine "$arch")" ||
      die "$dir/bin/$b is not an $arch executable: $(readelf -h "$dir/bin/$b" | sed -n 's/^ *Machine: *//p')"
  done
  local tables=("$dir"/share/latctl/*.gains.bin)
  [ -f "${tables[0]}" ] || die "$dir/share/latctl/ holds no gain tables (target latctl_shipped_gain_tables)"
  [ -f "$dir/share/latctl/params.json" ] || die "$dir/share/latctl/params.json is missing (target latctl_params_json)"

  local work tree
  work="$(mktemp -d "$out/.work-$arch.XXXXXX")"
  works+=("$work")
  # dpkg-shlibdeps expects the files in debian/<package>/ beside a debian/control.
  tree="$work/debian/latctl"

  # ---- The file tree, as installed. ----
  install -d "$tree/usr/bin" "$tree/usr/libexec/latctl" "$tree/lib/systemd/system" "$tree/usr/lib/sysusers.d" \
    "$tree/etc/latctl/vehicles" "$tree/etc/latctl/can" "$tree/usr/share/latctl" "$tree/usr/share/doc/latctl" \
    "$tree/usr/share/man/man1" "$tree/var/lib/latctl"
  for b in latctl-fw latctl; do
    install -m 0755 "$dir/bin/$b" "$tree/usr/bin/$b"
    # As dh_strip does: no symbols, no .comment/.note sections (the build ID note stays).
    "$(arch_strip "$arch")" --strip-unneeded --remove-section=.comment --remove-section=.note "$tree/usr/bin/$b"
  done
  install -m 0755 deploy/libexec/latctl-can-up "$tree/usr/libexec/latctl/latctl-can-up"
  install -m 0644 deploy/systemd/latctl-fw.service deploy/systemd/latctl-can@.service "$tree/lib/systemd/system/"
  install -m 0644 deploy/sysusers/latctl.conf "$tree/usr/lib/sysusers.d/latctl.conf"
  install -m 0644 deploy/etc/latctl-fw.toml "$tree/etc/latctl/latctl-fw.toml"
  install -m 0644 firmware/config/vehicles/*.toml "$tree/etc/latctl/vehicles/"
  install -m 0644 deploy/etc/can/can0.conf "$tree/etc/latctl/can/can0.conf"
  install -m 0644 "${tables[@]}" "$dir/share/latctl/params.json" "$tree/usr/share/latctl/"
  # The shipped configuration names a table of a shipped vehicle: check it here, where both are known.
  local named
  named="$(sed -n 's/^gain_table *= *"\([^"]*\)".*/\1/p' deploy/etc/latctl-fw.toml)"
  [ -f "$tree$named" ] || die "deploy/etc/latctl-fw.toml names gain_table $named, which the package does not hold"
  install -m 0644 deploy/debian/copyright "$tree/usr/share/doc/latctl/copyright"
  gzip -9n -c deploy/debian/changelog >"$tree/usr/share/doc/latctl/changelog.gz"
  local d
  for d in README.md docs/deploy.md docs/firmware.md; do
    [ -f "$d" ] || die "$d is missing"
    gzip -9n -c "$d" >"$tree/usr/share/doc/latctl/$(basename "$d").gz"
  done
  local runner
  runner="$(arch_runner "$arch")"
  for b in latctl-fw latctl; do
    # help2man runs the program for --help and --version: a wrapper runs the target binary (under qemu for arm64).
    printf '#!/bin/sh\nexec %s %q "$@"\n' "$runner" "$LATCTL_ROOT/$dir/bin/$b" >"$work/$b"
    chmod 0755 "$work/$b"
    local name
    case "$b" in
      latctl-fw) name="lane-keeping lateral controller firmware (100 Hz)" ;;
      latctl) name="lane-keeping lateral controller tools" ;;
    esac
    help2man --no-info --section=1 --name="$name" --include="deploy/man/$b.h2m" "$work/$b" >"$work/$b.1" ||
      die "help2man $b failed"
    gzip -9n -c "$work/$b.1" >"$tree/usr/share/man/man1/$b.1.gz"
  done
  # Reproducible content: every file stamped with the commit's time (or the changelog's, outside git).
  local epoch
  epoch="$(git log -1 --format=%ct 2>/dev/null || dpkg-parsechangelog -l deploy/debian/changelog -S Timestamp)"
  find "$tree" -exec touch -h -d "@$epoch" {} +

  # ---- DEBIAN/: dependencies computed by dpkg-shlibdeps against this architecture's libraries. ----
  local shlibs
  install -d "$tree/DEBIAN"   # dpkg-shlibdeps finds the package root by its DEBIAN/ folder
  printf 'Source: latctl\n\nPackage: latctl\nArchitecture: %s\n' "$arch" >"$work/debian/control"
  shlibs="$(cd "$work" && DEB_HOST_ARCH="$arch" dpkg-shlibdeps -O --warnings=7 \
    -edebian/latctl/usr/bin/latctl-fw -edebian/latctl/usr/bin/latctl 2>"$work/shlibdeps.err")" ||
    die "dpkg-shlibdeps failed: $(cat "$work/shlibdeps.err")"
  [ ! -s "$work/shlibdeps.err" ] || { echo "package.sh: dpkg-shlibdeps says:" >&2; cat "$work/shlibdeps.err" >&2; }
  shlibs="${shlibs#shlibs:Depends=}"
  [ -n "$shlibs" ] || die "dpkg-shlibdeps found no library dependencies for $arch"
  local size
  size="$(du -sk --exclude=DEBIAN "$tree" | cut -f1)"
  sed -e "s/@VERSION@/$version/" -e "s/@ARCH@/$arch/" -e "s/@INSTALLED_SIZE@/$size/" \
    -e "s/@SHLIBS_DEPENDS@/$shlibs/" deploy/debian/control >"$tree/DEBIAN/control"
  (cd "$tree" && find etc -type f | LC_ALL=C sort | sed 's|^|/|') >"$tree/DEBIAN/conffiles"
  install -m 0755 deploy/debian/postinst deploy/debian/prerm deploy/debian/postrm "$tree/DEBIAN/"
  (cd "$tree" && find . -path ./DEBIAN -prune -o -type f -printf '%P\0' | LC_ALL=C sort -z | xargs -0 md5sum) \
    >"$tree/DEBIAN/md5sums"
  chmod 0644 "$tree/DEBIAN/control" "$tree/DEBIAN/conffiles" "$tree/DEBIAN/md5sums"
  touch -h -d "@$epoch" "$tree/DEBIAN" "$tree/DEBIAN"/*

  local deb="$out/latctl_${version}_${arch}.deb"
  SOURCE_DATE_EPOCH="$epoch" dpkg-deb --root-owner-group -Zxz --build "$tree" "$work/pkg.deb" >/dev/null
  mv -f "$work/pkg.deb" "$deb"
  echo "== package.sh: $deb ($(du -h "$deb" | cut -f1); Depends: $(dpkg-deb -f "$deb" Depends))"
  if [ "$keep" -eq 1 ]; then
    rm -rf "$out/tree-$arch"
    mv "$tree" "$out/tree-$arch"
  fi

  if [ "$lint" -eq 1 ]; then
    echo "== package.sh: lintian $deb"
    local rc=0
    # lintian exits 1 on errors (the default --fail-on); warnings are listed and explained in docs/deploy.md.
    lintian --display-info "$deb" || rc=$?
    [ "$rc" -eq 0 ] || lint_rc=1
  fi
}

for a in "${archs[@]}"; do package_one "$a"; done
[ "$lint_rc" -eq 0 ] || { echo "package.sh: lintian reported errors" >&2; exit 1; }
echo "== package.sh: done: ${archs[*]}"
