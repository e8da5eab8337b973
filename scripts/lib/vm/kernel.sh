# shellcheck shell=bash
# Sourced by scripts/hil-vm.sh. Owns the guest kernel: finds Debian's current linux-image-*-$VM_ARCH package (amd64, or
# arm64 through dpkg's multiarch package lists), downloads it with `apt-get download` (nothing is installed), and keeps
# vmlinuz plus the requested modules (and every module they depend on, in load order, decompressed) in a cache keyed
# by package name and version, so later runs start offline.
#
# Cache layout: $LATCTL_VM_CACHE/<package>_<version>/{vmlinuz, vmlinux.pvh, kernel-release, modules/*.ko (the union
# of every set requested, with dependencies), modules.request, modules.builtin-names, complete}.
# LATCTL_VM_KERNEL_DEB=/path/to/linux-image-*.deb skips the apt look-up (an offline CI mirror, a pinned kernel).
# VM_ARCH (set before sourcing; default amd64) is the guest's Debian architecture; a foreign one needs
# `dpkg --add-architecture` (hil-vm.sh does that) and reads its modules with the cross binutils (VM_OBJCOPY).
#
# After vm_kernel_fetch: VM_KERNEL_DIR, VM_KERNEL_IMAGE, VM_KERNEL_RELEASE, VM_KERNEL_PACKAGE are set, and
# VM_KERNEL_MODULES lists the .ko paths to insmod, in order, for the modules asked for.

# Exit 2 = a missing prerequisite (see hil-vm.sh); VM_DIED tells hil-vm.sh's exit trap that the failure was diagnosed.
vm_die() { echo "hil-vm: error: $*" >&2; VM_DIED=1; exit 2; }

VM_CACHE_ROOT="${LATCTL_VM_CACHE:-${XDG_CACHE_HOME:-${HOME:?HOME is unset: set LATCTL_VM_CACHE}/.cache}/latctl/vm}"
VM_CACHE_FORMAT=3   # bump when the cache layout changes, so old entries are rebuilt rather than half used
VM_ARCH="${VM_ARCH:-amd64}"   # may be set again before vm_kernel_fetch
: "${VM_OBJCOPY:=objcopy}"   # reads the .modinfo of the guest's modules: an objcopy that knows the guest's ELF

# The metapackage linux-image-$VM_ARCH holds no kernel; its one Depends names the real, versioned image package.
# Prints the package name (without the :arch qualifier apt adds to foreign packages) and its version.
vm_kernel_resolve_package() {
  local meta="${LATCTL_VM_KERNEL_META:-linux-image-$VM_ARCH}" real
  vm_kernel_depends() {
    apt-cache depends "$meta:$VM_ARCH" 2>/dev/null |
      sed -n 's/^ *Depends: \(linux-image-[0-9][^:]*\)\(:[a-z0-9]*\)\{0,1\}$/\1/p' | head -n1
  }
  real="$(vm_kernel_depends)"
  if [ -z "$real" ]; then
    # A fresh machine or CI container may have empty package lists.
    echo "== hil-vm: apt-cache knows no $meta; running apt-get update" >&2
    local sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update >&2 || vm_die "apt-get update failed; cannot find the kernel package $meta"
    real="$(vm_kernel_depends)"
  fi
  [ -n "$real" ] || vm_die "cannot resolve $meta:$VM_ARCH to a versioned linux-image package (apt-cache depends $meta:$VM_ARCH)"
  local ver
  ver="$(apt-cache show --no-all-versions "$real:$VM_ARCH" 2>/dev/null | sed -n 's/^Version: //p' | head -n1)"
  [ -n "$ver" ] || vm_die "apt-cache show $real:$VM_ARCH gives no Version"
  echo "$real $ver"
}

# Module names may be spelled with - or _ (can-raw.ko vs virtio_pci.ko); the kernel treats them as equal.
vm_mod_key() { echo "${1//-/_}"; }

# Prints the module names (normalised) that a .ko depends on, from its .modinfo section.
vm_mod_depends() {
  "$VM_OBJCOPY" -O binary --only-section=.modinfo "$1" /dev/stdout 2>/dev/null | tr '\0' '\n' |
    sed -n 's/^depends=//p' | tr ',' '\n' | sed '/^$/d; s/-/_/g'
}

# vm_kernel_collect_modules TREE DEST MODULE...: copies MODULE... and every module they depend on from the unpacked
# TREE (…/lib/modules/<release>) into DEST/modules/<name>.ko, decompressed, and lists the kernel's built-in modules
# in DEST/modules.builtin-names. A module that is neither built in nor shipped is an error.
vm_kernel_collect_modules() {
  local tree="$1" dest="$2"; shift 2
  declare -A path=() seen=() builtin=()
  local f k
  # Parameter expansion only: a subshell per file would cost a minute over the ~4000 modules of a distro kernel.
  while IFS= read -r f; do
    k="${f##*/}"; k="${k%.xz}"; k="${k%.zst}"; k="${k%.gz}"; k="${k%.ko}"
    path[${k//-/_}]="$f"
  done < <(find "$tree/kernel" -name '*.ko' -o -name '*.ko.xz' -o -name '*.ko.zst' -o -name '*.ko.gz')
  : >"$dest/modules.builtin-names"
  if [ -f "$tree/modules.builtin" ]; then
    while IFS= read -r f; do
      k="${f##*/}"; k="${k%.ko}"; builtin[${k//-/_}]=1; echo "${k//-/_}" >>"$dest/modules.builtin-names"
    done <"$tree/modules.builtin"
  fi
  mkdir -p "$dest/modules"
  local todo=() m src ko d
  for k in "$@"; do todo+=("$(vm_mod_key "$k")"); done
  while [ ${#todo[@]} -gt 0 ]; do
    m="${todo[0]}"; todo=("${todo[@]:1}")
    [ -z "${seen[$m]:-}" ] || continue
    seen[$m]=1
    [ -z "${builtin[$m]:-}" ] || continue
    src="${path[$m]:-}"
    [ -n "$src" ] || vm_die "kernel module '$m' is neither built into nor shipped with ${tree##*/}"
    ko="$dest/modules/$m.ko"
    case "$src" in
      *.xz) xz -dc "$src" >"$ko" ;;   # busybox insmod reads plain ELF only: decompress on the host
      *.zst) zstd -qdc "$src" >"$ko" ;;
      *.gz) gzip -dc "$src" >"$ko" ;;
      *) cp "$src" "$ko" ;;
    esac || vm_die "cannot decompress $src"
    for d in $(vm_mod_depends "$ko"); do todo+=("$d"); done
  done
}

# vm_kernel_order DIR MODULE...: prints the insmod order (paths) of MODULE... and their dependencies from a cache
# entry, dependencies first; returns 1 (with the reason on stderr) when the cache lacks one of them.
vm_kernel_order() {
  local dir="$1" k; shift
  declare -A state=() builtin=()
  while IFS= read -r k; do builtin[$k]=1; done <"$dir/modules.builtin-names"
  local order=()
  visit() {
    local m="$1" d
    [ "${state[$m]:-}" = "done" ] && return 0
    [ "${state[$m]:-}" != active ] || { echo "hil-vm: module dependency cycle at $m" >&2; return 1; }
    if [ -n "${builtin[$m]:-}" ]; then state[$m]="done"; return 0; fi
    [ -f "$dir/modules/$m.ko" ] || { echo "hil-vm: kernel module $m is not in the cache yet" >&2; return 1; }
    state[$m]=active
    for d in $(vm_mod_depends "$dir/modules/$m.ko"); do visit "$d" || return 1; done
    state[$m]="done"
    order+=("$dir/modules/$m.ko")
  }
  for k in "$@"; do visit "$(vm_mod_key "$k")" || return 1; done
  printf '%s\n' "${order[@]}"
}

# vm_kernel_extract_pvh BZIMAGE OUT: the uncompressed vmlinux inside a bzImage (as the kernel's extract-vmlinux
# does: find the payload's compression magic, decompress from there), kept only if it has the PVH entry note
# (Xen ELF note 0x12). QEMU starts such an ELF directly at its 32-bit entry point: no SeaBIOS real-mode boot and no
# decompression under TCG, which saves several seconds per boot on a loaded 2-core machine.
vm_kernel_extract_pvh() {
  local img="$1" out="$2" magic tool pos
  for magic in 'xz:\xfd\x37\x7a\x58\x5a\x00' 'zstd:\x28\xb5\x2f\xfd' 'gzip:\x1f\x8b\x08'; do
    tool="${magic%%:*}"
    for pos in $(LC_ALL=C grep -aobP "${magic#*:}" "$img" 2>/dev/null | cut -d: -f1 | head -n 4); do
      # The decompressor stub appends its own data after the stream: the decompressors complain about it after
      # having written the whole kernel, so their status says nothing; the ELF check below does.
      tail -c +$((pos + 1)) "$img" | "$tool" -dc >"$out" 2>/dev/null || true
      if [ "$(head -c 4 "$out" | od -An -c | tr -d ' ')" = '177ELF' ] &&
        [[ "$(readelf -n "$out" 2>/dev/null)" =~ Xen[^$'\n']*\(0x00000012\) ]]; then
        return 0
      fi
    done
  done
  rm -f "$out"
  return 1
}

# vm_kernel_fetch MODULE... : makes sure the cache holds the kernel and these modules, sets VM_KERNEL_*.
vm_kernel_fetch() {
  command -v "$VM_OBJCOPY" >/dev/null || vm_die "$VM_OBJCOPY (binutils) is needed to read kernel module dependencies"
  command -v dpkg-deb >/dev/null || vm_die "dpkg-deb is needed to unpack the kernel package"
  local pkg ver deb="${LATCTL_VM_KERNEL_DEB:-}"
  if [ -n "$deb" ]; then
    [ -f "$deb" ] || vm_die "LATCTL_VM_KERNEL_DEB=$deb does not exist"
    pkg="$(dpkg-deb -f "$deb" Package)"; ver="$(dpkg-deb -f "$deb" Version)"
  else
    # apt-cache costs seconds on a busy machine; its answer can only change when the package lists do.
    local lists_stamp resolved="$VM_CACHE_ROOT/resolved-package"
    [ "$VM_ARCH" = amd64 ] || resolved="$VM_CACHE_ROOT/resolved-package-$VM_ARCH"
    lists_stamp="$(stat -c %Y /var/lib/apt/lists 2>/dev/null || echo none) ${LATCTL_VM_KERNEL_META:-linux-image-$VM_ARCH}"
    if [ -f "$resolved" ] && [ "$(sed -n 1p "$resolved")" = "$lists_stamp" ]; then
      read -r pkg ver < <(sed -n 2p "$resolved")
    else
      read -r pkg ver < <(vm_kernel_resolve_package)
      mkdir -p "$VM_CACHE_ROOT"
      printf '%s\n%s %s\n' "$lists_stamp" "$pkg" "$ver" >"$resolved"
    fi
  fi
  [ -n "${pkg:-}" ] && [ -n "${ver:-}" ] || vm_die "could not determine the kernel package and version"
  local dir="$VM_CACHE_ROOT/${pkg}_${ver}"
  mkdir -p "$dir"
  # Two runs at once (CI and a developer) must not unpack into the same directory.
  exec {lockfd}>"$dir/.lock"
  flock "$lockfd"
  local load_order=""
  if [ "$(cat "$dir/complete" 2>/dev/null)" = "$VM_CACHE_FORMAT" ] && load_order="$(vm_kernel_order "$dir" "$@" 2>/dev/null)"
  then
    echo "== hil-vm: kernel $pkg $ver from cache $dir"
  else
    # The cache keeps the union of every module set asked for, so that alternating check selections do not unpack
    # the package again and again.
    local request
    request="$( { cat "$dir/modules.request" 2>/dev/null || true; printf '%s\n' "$@"; } | sed '/^$/d' | sort -u)"
    rm -f "$dir/complete"
    # The .deb (70 MB) is not kept: downloading it again (a new module set) takes seconds, and apt checks its hash.
    local un; un="$(mktemp -d "$dir/unpack.XXXXXX")"
    if [ -z "$deb" ]; then
      echo "== hil-vm: downloading $pkg $ver"
      # As root, apt would hand the download to its _apt user, who cannot write into a cache under /root.
      local sandbox=(); [ "$(id -u)" -ne 0 ] || sandbox=(-o APT::Sandbox::User=root)
      (cd "$un" && apt-get download "${sandbox[@]}" "$pkg:$VM_ARCH=$ver") ||
        { rm -rf "$un"; vm_die "apt-get download $pkg=$ver failed"; }
      deb="$(ls "$un"/*.deb 2>/dev/null | head -n1)"
      [ -n "$deb" ] || { rm -rf "$un"; vm_die "apt-get download $pkg=$ver left no .deb"; }
    fi
    echo "== hil-vm: unpacking $pkg $ver into the cache"
    dpkg-deb -x "$deb" "$un" || { rm -rf "$un"; vm_die "dpkg-deb -x $deb failed"; }
    local img; img="$(ls "$un"/boot/vmlinuz-* 2>/dev/null | head -n1)"
    [ -n "$img" ] || { rm -rf "$un"; vm_die "$pkg has no /boot/vmlinuz-*"; }
    local rel="${img##*/vmlinuz-}"
    [ -d "$un/lib/modules/$rel" ] || { rm -rf "$un"; vm_die "$pkg has no /lib/modules/$rel"; }
    rm -rf "$dir/modules"
    # shellcheck disable=SC2086 # one module name per word
    ( vm_kernel_collect_modules "$un/lib/modules/$rel" "$dir" $request ) || { rm -rf "$un"; VM_DIED=1; exit 2; }
    cp "$img" "$dir/vmlinuz"
    if [ "$VM_ARCH" != amd64 ]; then
      :   # arm64's vmlinuz is the uncompressed Image (with its EFI stub), which QEMU's -kernel boots directly
    elif vm_kernel_extract_pvh "$img" "$dir/vmlinux.pvh"; then
      echo "== hil-vm: extracted an uncompressed PVH vmlinux (direct boot)"
    else
      echo "== hil-vm: note: no PVH-capable vmlinux inside $img; booting the compressed bzImage (slower)"
    fi
    echo "$rel" >"$dir/kernel-release"
    printf '%s\n' "$request" >"$dir/modules.request"
    rm -rf "$un"
    echo "$VM_CACHE_FORMAT" >"$dir/complete"
    # Older kernel versions (of this architecture's flavour) are of no further use; keep the cache from growing with
    # every Debian point release.
    local old
    for old in "$VM_CACHE_ROOT"/linux-image-*-"$VM_ARCH"_*; do
      [ "$old" = "$dir" ] || [ ! -d "$old" ] || rm -rf "$old"
    done
  fi
  [ -n "$load_order" ] || load_order="$(vm_kernel_order "$dir" "$@")" ||
    vm_die "the kernel cache $dir lacks modules just unpacked"
  exec {lockfd}>&-
  mapfile -t VM_KERNEL_MODULES <<<"$load_order"
  VM_KERNEL_DIR="$dir"
  VM_KERNEL_IMAGE="$dir/vmlinuz"
  [ ! -f "$dir/vmlinux.pvh" ] || VM_KERNEL_IMAGE="$dir/vmlinux.pvh"
  VM_KERNEL_RELEASE="$(cat "$dir/kernel-release")"
  VM_KERNEL_PACKAGE="$pkg $ver"
}
