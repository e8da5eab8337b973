# shellcheck shell=bash
# Sourced by scripts/hil-vm.sh. Owns the guest's root file system: staging trees turned into uncompressed newc cpio
# archives (the kernel unpacks them faster under TCG than it would decompress them). Everything that goes in is named
# explicitly; anything missing (a tool, a library that ldd cannot resolve, a project binary, a data path) stops the
# build with a message naming it, so a check can never be skipped because its program silently was not there.
#
# Two archives, concatenated (the kernel unpacks a concatenation in order): the base (busybox, host tools, their
# libraries, kernel modules), cached because collecting it costs dozens of forks, and the project part (binaries,
# data, /init, the run's configuration), built on every run.
#
# A guest of the host's own architecture gets the host's programs and the libraries ldd lists. A guest of another
# architecture (VM_ARCH=arm64 on amd64) gets the same programs built for it, from Debian's packages, and libraries
# resolved from the ELF headers without running anything (scripts/lib/vm/foreign.sh, which must be sourced and
# initialised with vm_fr_init first).
#
# Guest layout:
#   /init                        the guest PID 1 (scripts/lib/vm/init)
#   /bin, /sbin, /usr/…          busybox-static applets, overridden by the host tools copied in at their host paths
#   /lib/…, /lib64/…             shared libraries and the dynamic loader of every ELF file copied in (from ldd; for
#                                a foreign guest from PT_INTERP/DT_NEEDED, at the multiarch paths /lib/<triplet>/…)
#   /lib/modules/*.ko, modules.load   the kernel modules, in insmod order
#   <bin dir>/                   the project's binaries at the same absolute path as on the host (debug info
#                                stripped from the copies), so paths compiled into them or written into checks hold
#   <repo root>/<path>           project data (scripts/hil, configs, scenarios), at the same absolute paths as well
#   /etc/latctl-vm.conf          what the host asked for (check names, end-marker token, interface)

vm_ir_die() { echo "hil-vm: initramfs: $*" >&2; VM_DIED=1; exit 2; }   # as vm_die in kernel.sh
vm_ir_fail() { VM_DIED=1; exit 2; }   # after a helper in a $(...) subshell has said why

# The guest's Debian architecture (VM_ARCH, read when the archive is built) against the host's.
VM_IR_HOST_ARCH="$(dpkg --print-architecture)"
vm_ir_foreign() { [ "${VM_ARCH:-$VM_IR_HOST_ARCH}" != "$VM_IR_HOST_ARCH" ]; }
: "${VM_IR_STRIP:=strip}"   # a strip that knows the guest's ELF (aarch64-linux-gnu-strip for arm64)

# vm_ir_begin STAGE [BASE_STAGE]: an empty tree; files already in BASE_STAGE (the cached base) are not copied again.
vm_ir_begin() {
  VM_IR_STAGE="$1"
  VM_IR_BASE="${2:-}"
  rm -rf "$VM_IR_STAGE"
  mkdir -p "$VM_IR_STAGE"
}

# vm_ir_add_busybox: the file-system skeleton, busybox-static and the shell link /init needs.
vm_ir_add_busybox() {
  mkdir -p "$VM_IR_STAGE"/{bin,sbin,usr/bin,usr/sbin,lib,lib64,etc,proc,sys,dev,tmp,run,root,lib/modules}
  local bb
  if vm_ir_foreign; then
    bb="$(vm_fr_resolve /bin/busybox)" || { vm_fr_ensure busybox-static; bb="$(vm_fr_resolve /bin/busybox)"; } ||
      vm_ir_die "busybox-static:$VM_ARCH has no /bin/busybox"
    vm_fr_check_elf "$bb" "busybox-static:$VM_ARCH"
    ! readelf -lW "$bb" | grep -q 'program interpreter' || vm_ir_die "$bb is dynamically linked"
  else
    bb="$(command -v busybox)" || vm_ir_die "busybox not found (package busybox-static)"
    # Debian's plain busybox package is dynamic; only busybox-static runs in a tree without libc guarantees.
    case "$(ldd "$bb" 2>&1)" in
      *'not a dynamic executable'*) ;;
      *) vm_ir_die "$bb is dynamically linked; install busybox-static" ;;
    esac
  fi
  cp "$bb" "$VM_IR_STAGE/bin/busybox"
  # Only the shell of /init is linked here; /init runs `busybox --install -s`, which links the other applets without
  # replacing the host tools already in place (and costs no fork per applet on the host).
  ln -s busybox "$VM_IR_STAGE/bin/sh"
  touch "$VM_IR_STAGE/etc/passwd" "$VM_IR_STAGE/etc/group"
  echo 'root:x:0:0:root:/root:/bin/sh' >"$VM_IR_STAGE/etc/passwd"
  echo 'root:x:0:' >"$VM_IR_STAGE/etc/group"
}

# Copies one file to the same absolute path inside the stage (dereferencing symlinks).
vm_ir_copy_abs() { vm_ir_copy_to "$1" "$1"; }

# vm_ir_in_guest PATH: true when the stage or the base already holds a file at the guest path PATH.
vm_ir_in_guest() {
  { [ -e "$VM_IR_STAGE$1" ] && [ ! -L "$VM_IR_STAGE$1" ]; } ||
    { [ -n "$VM_IR_BASE" ] && [ -e "$VM_IR_BASE$1" ] && [ ! -L "$VM_IR_BASE$1" ]; }
}

# vm_ir_copy_to SRC GUEST_PATH: one file (dereferenced) to GUEST_PATH inside the stage, unless already there.
vm_ir_copy_to() {
  local src="$1" dst="$VM_IR_STAGE$2"
  vm_ir_in_guest "$2" && return 0
  mkdir -p "${dst%/*}"
  rm -f "$dst"
  cp -L "$src" "$dst" || vm_ir_die "cannot copy $src"
}

# vm_ir_add_libs_foreign ELF: for a guest of another architecture, the loader and the shared libraries ELF needs,
# transitively, from PT_INTERP and DT_NEEDED (foreign.sh), at their multiarch paths; an unresolved one is fatal.
vm_ir_add_libs_foreign() {
  local todo=("$1") elf item guest src found
  while [ ${#todo[@]} -gt 0 ]; do
    elf="${todo[0]}"; todo=("${todo[@]:1}")
    while IFS= read -r item; do
      case "$item" in
        interp:*)
          guest="${item#interp:}"
          vm_ir_in_guest "$guest" && continue
          src="$(readlink -f "$guest" 2>/dev/null)"
          if [ -z "$src" ] || [ "$(vm_elf_machine "$src")" != "$VM_FR_MACHINE" ]; then
            src="$(vm_fr_resolve "$guest")" || { vm_fr_ensure libc6; src="$(vm_fr_resolve "$guest")"; } ||
              vm_ir_die "$elf: its loader $guest is neither on the host nor in libc6:$VM_ARCH"
          fi ;;
        *)
          vm_ir_in_guest "/lib/$VM_FR_TRIPLET/$item" && continue
          vm_ir_in_guest "/usr/lib/$VM_FR_TRIPLET/$item" && continue
          found="$(vm_fr_lib "$item")" || vm_ir_fail
          guest="${found%% *}" src="${found#* }" ;;
      esac
      vm_fr_check_elf "$src" "library $item of $elf"
      vm_ir_copy_to "$src" "$guest"
      todo+=("$src")
    done < <(vm_fr_needed "$elf")
  done
}

# vm_ir_add_libs ELF: the dynamic loader and every shared library ldd resolves for ELF; an unresolved one is fatal.
vm_ir_add_libs() {
  local elf="$1" out line lib
  if vm_ir_foreign; then vm_ir_add_libs_foreign "$elf"; return; fi
  # Pattern matching instead of grep: this runs for every ELF file, and forks are what makes packing slow.
  out="$(ldd "$elf" 2>&1)" || {
    [[ "$out" == *'not a dynamic executable'* ]] && return 0
    vm_ir_die "ldd $elf failed: $out"
  }
  [[ "$out" == *'not a dynamic executable'* ]] && return 0
  [[ "$out" != *'not found'* ]] || vm_ir_die "$elf needs libraries that ldd cannot find: ${out//$'\n'/; }"
  while IFS= read -r line; do
    line="${line#"${line%%[![:space:]]*}"}"
    case "$line" in
      *'=> /'*) lib="${line#*=> }"; lib="${lib%% (*}" ;;
      /*) lib="${line%% (*}"; lib="${lib%% *}" ;;
      *) continue ;;  # linux-vdso.so.1 lives in the kernel
    esac
    [ -f "$lib" ] || vm_ir_die "$elf: library $lib reported by ldd does not exist"
    vm_ir_copy_abs "$lib"
  done <<<"$out"
}

# vm_ir_add_tool NAME...: host programs at their host paths, with their libraries; each also reachable as /bin/NAME
# so that "#!/bin/bash" and PATH look-ups find it before a busybox applet of the same name (iproute2's ip must win
# over busybox's, which cannot create vcan links).
vm_ir_add_tool() {
  local name path real found
  for name in "$@"; do
    path="$(command -v "$name" 2>/dev/null)" || vm_ir_die "host tool '$name' not found in PATH (is its package installed?)"
    [ -x "$path" ] || vm_ir_die "host tool '$name' ($path) is not an executable file"
    if vm_ir_foreign; then
      # The guest's build of the same program, at the host program's path.
      found="$(vm_fr_tool "$name")" || vm_ir_fail
      real="${found%% *}"
      vm_ir_copy_to "${found#* }" "$real"
      vm_ir_add_libs_foreign "${found#* }"
    else
      real="$(readlink -f "$path")"
      vm_ir_copy_abs "$real"
      vm_ir_add_libs "$real"
    fi
    local d
    for d in bin sbin usr/bin usr/sbin; do
      if [ -L "$VM_IR_STAGE/$d/$name" ] || [ ! -e "$VM_IR_STAGE/$d/$name" ]; then
        [ "/$d/$name" = "$real" ] || ln -sfn "$real" "$VM_IR_STAGE/$d/$name"
      fi
    done
  done
}

# The guest mounts proc, sys and dev over these: project files placed there would be hidden.
vm_ir_check_guest_path() {
  case "$1" in
    /*) ;;
    *) vm_ir_die "internal: '$1' is not an absolute path" ;;
  esac
  case "$1/" in
    /proc/*|/sys/*|/dev/*) vm_ir_die "$1 would be hidden by the guest's $(echo "$1" | cut -d/ -f2) mount" ;;
  esac
}

# vm_ir_add_project_bin PATH...: project binaries (absolute paths) at the same path in the guest, debug info
# stripped (a smaller cpio boots faster). An ELF file built for another architecture than the guest's stops here
# (a --bin-dir of the wrong build).
vm_ir_add_project_bin() {
  local src dst m want=62
  [ "${VM_ARCH:-amd64}" != arm64 ] || want=183
  for src in "$@"; do
    vm_ir_check_guest_path "$src"
    [ -f "$src" ] && [ -x "$src" ] || vm_ir_die "project binary $src does not exist or is not executable (build it first)"
    m="$(od -An -j18 -N2 -tu2 "$src" 2>/dev/null | tr -d ' ')"
    [ "$(head -c 4 "$src" | od -An -c | tr -d ' ')" != '177ELF' ] || [ "$m" = "$want" ] ||
      vm_ir_die "project binary $src is built for ELF machine $m, not for the $VM_ARCH guest ($want): a --bin-dir of the other architecture's build?"
    dst="$VM_IR_STAGE$src"
    mkdir -p "${dst%/*}"
    cp -L "$src" "$dst"
    "$VM_IR_STRIP" --strip-debug "$dst" 2>/dev/null || true  # a script or an already stripped file is fine as it is
    vm_ir_add_libs "$src"
  done
}

# vm_ir_add_data ROOT PATH...: files or folders, relative to ROOT (the repository) or absolute, at the same absolute
# paths in the guest.
vm_ir_add_data() {
  local root="$1" rel src; shift
  for rel in "$@"; do
    case "$rel" in /*) src="$rel" ;; *) src="$root/$rel" ;; esac
    vm_ir_check_guest_path "$src"
    [ -e "$src" ] || vm_ir_die "project data '$src' does not exist"
    mkdir -p "$VM_IR_STAGE${src%/*}"
    cp -a "$src" "$VM_IR_STAGE${src%/*}/" || vm_ir_die "cannot copy $src"
  done
}

# vm_ir_add_modules KO...: kernel modules, in the order given (the insmod order), and that order as modules.load.
vm_ir_add_modules() {
  local ko
  [ $# -gt 0 ] || vm_ir_die "no kernel modules given"
  : >"$VM_IR_STAGE/lib/modules/modules.load"
  for ko in "$@"; do
    [ -f "$ko" ] || vm_ir_die "kernel module $ko is missing from the cache"
    cp "$ko" "$VM_IR_STAGE/lib/modules/"
    echo "${ko##*/}" >>"$VM_IR_STAGE/lib/modules/modules.load"
  done
}

# vm_ir_add_file SRC DEST_IN_GUEST [MODE]
vm_ir_add_file() {
  [ -f "$1" ] || vm_ir_die "$1 does not exist"
  mkdir -p "$(dirname "$VM_IR_STAGE$2")"
  cp "$1" "$VM_IR_STAGE$2"
  chmod "${3:-0644}" "$VM_IR_STAGE$2"
}

# vm_ir_finish OUT.cpio: packs the stage.
vm_ir_finish() {
  (cd "$VM_IR_STAGE" && find . -mindepth 1 | LC_ALL=C sort | busybox cpio -o -H newc -R 0:0 2>/dev/null) >"$1" ||
    vm_ir_die "cpio failed"
}

# vm_ir_base CACHE_ROOT TOOLS MODULES: the base archive for these tools (a space-separated list) and kernel modules
# (.ko paths in insmod order, space-separated), from the cache or built now. Its key covers everything it is made
# of: both lists, the guest architecture, this file (and foreign.sh), and dpkg's status file (any package install or
# upgrade may change a tool or a library). Sets VM_IR_BASE_STAGE and VM_IR_BASE_CPIO.
vm_ir_base() {
  local cache="$1" tools="$2" mods="$3" key dir tmp
  key="$({ echo "${VM_ARCH:-amd64}"; echo "$tools"; echo "$mods"
    stat -c '%Y %s' /var/lib/dpkg/status "${BASH_SOURCE[0]}" "${BASH_SOURCE[0]%/*}/foreign.sh"; } |
    sha256sum | cut -c1-16)"
  dir="$cache/initramfs-base-${VM_ARCH:-amd64}-$key"
  if [ ! -f "$dir/complete" ]; then
    mkdir -p "$cache"
    tmp="$(mktemp -d "$cache/initramfs-base.XXXXXX")"
    ( vm_ir_begin "$tmp/stage"
      # shellcheck disable=SC2086 # word lists by design
      ! vm_ir_foreign || vm_fr_prefetch busybox $tools
      vm_ir_add_busybox
      # shellcheck disable=SC2086
      vm_ir_add_tool $tools
      # shellcheck disable=SC2086
      vm_ir_add_modules $mods
      vm_ir_finish "$tmp/base.cpio" ) || { rm -rf "$tmp"; VM_DIED=1; exit 2; }
    touch "$tmp/complete"
    # Another run may have built the same base meanwhile; either copy is good.
    mv -T "$tmp" "$dir" 2>/dev/null || rm -rf "$tmp"
    # Bases of other tool lists or package states (of this architecture, or named before the architecture was part
    # of the name): drop them once no run can still be using them.
    find "$cache" -maxdepth 1 \( -name "initramfs-base-${VM_ARCH:-amd64}-*" -o -name 'initramfs-base-????????????????' \) \
      ! -name "${dir##*/}" -mmin +30 -exec rm -rf {} + 2>/dev/null || true
    echo "== hil-vm: built the base initramfs ($(du -h "$dir/base.cpio" | cut -f1)) into the cache"
  else
    echo "== hil-vm: base initramfs from cache $dir"
  fi
  VM_IR_BASE_STAGE="$dir/stage"
  VM_IR_BASE_CPIO="$dir/base.cpio"
}
