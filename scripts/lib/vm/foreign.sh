# shellcheck shell=bash
# Sourced by scripts/hil-vm.sh for a guest of another architecture than the host (arm64 on an amd64 machine). Owns the
# guest's userland where the host's own programs cannot serve: the guest's busybox, bash, iproute2, can-utils,
# rt-tests, ... come from Debian's .debs for the guest architecture, fetched with `apt-get download` (nothing is
# installed) and unpacked into a cache tree; the shared libraries of those programs and of the project's
# cross-built binaries are found without running anything, from each ELF file's PT_INTERP and DT_NEEDED entries
# (readelf), in the guest architecture's multiarch directories: the host's (/lib/<triplet>, /usr/lib/<triplet>, where
# the :arm64 development packages put what the cross build linked against), then the cache tree's. A library found in
# neither is fetched: its package is the one that ships the same soname for the host architecture (dpkg -S), in the
# guest's architecture. Every ELF file that goes into the guest must be a guest-architecture ELF: anything else stops
# the build, naming it.
#
# Cache: $VM_CACHE_ROOT/userland-<arch>/ holds the unpacked packages, one marker per package and version in .pkgs/
# (a new version in the archive is fetched and unpacked over the old one).

# shellcheck disable=SC2034 # VM_DIED tells hil-vm.sh's exit trap that the failure was diagnosed
vm_fr_die() { echo "hil-vm: $VM_ARCH userland: $*" >&2; VM_DIED=1; exit 2; }

# vm_fr_init ARCH CACHE_ROOT: VM_FR_ROOT, VM_FR_TRIPLET, VM_FR_MACHINE (ELF e_machine of the guest).
vm_fr_init() {
  VM_FR_ARCH="$1"
  VM_FR_ROOT="$2/userland-$1"
  VM_FR_TRIPLET="$(dpkg-architecture -a "$1" -qDEB_HOST_MULTIARCH 2>/dev/null)" ||
    vm_fr_die "dpkg-architecture knows no architecture '$1'"
  case "$1" in
    arm64) VM_FR_MACHINE=183 ;;
    amd64) VM_FR_MACHINE=62 ;;
    *) vm_fr_die "no ELF machine number known for '$1'" ;;
  esac
  mkdir -p "$VM_FR_ROOT/.pkgs"
}

# vm_elf_machine FILE: the ELF e_machine number (62 x86-64, 183 AArch64), empty for a non-ELF file.
vm_elf_machine() {
  [ "$(head -c 4 "$1" 2>/dev/null | od -An -c | tr -d ' ')" = '177ELF' ] || return 0
  od -An -j18 -N2 -tu2 "$1" | tr -d ' '
}

# vm_fr_check_elf FILE WHAT: FILE, if an ELF file, is one of the guest's architecture.
vm_fr_check_elf() {
  local m; m="$(vm_elf_machine "$1")"
  [ -z "$m" ] || [ "$m" = "$VM_FR_MACHINE" ] ||
    vm_fr_die "$2 ($1) is an ELF file for machine $m, not for the $VM_FR_ARCH guest (machine $VM_FR_MACHINE)"
}

# vm_fr_ensure PKG...: the guest-architecture packages PKG... are unpacked in VM_FR_ROOT (their candidate versions).
vm_fr_ensure() {
  [ $# -gt 0 ] || return 0
  local query=() p name ver want=() sandbox=() tmp deb
  for p in "$@"; do query+=("$p:$VM_FR_ARCH"); done
  # One apt-cache call for all: Package/Version pairs of the candidates.
  while read -r name ver; do
    [ -f "$VM_FR_ROOT/.pkgs/${name}_$ver" ] || want+=("$name:$VM_FR_ARCH=$ver")
  done < <(apt-cache show --no-all-versions "${query[@]}" 2>/dev/null |
    awk '/^Package: / { p = $2 } /^Version: / { print p, $2 }')
  for p in "$@"; do
    compgen -G "$VM_FR_ROOT/.pkgs/${p}_*" >/dev/null || printf '%s\n' "${want[@]}" | grep -q "^$p:" ||
      vm_fr_die "apt knows no package $p:$VM_FR_ARCH (run apt-get update after dpkg --add-architecture $VM_FR_ARCH)"
  done
  [ ${#want[@]} -gt 0 ] || return 0
  echo "== hil-vm: fetching $VM_FR_ARCH packages: ${want[*]}" >&2
  tmp="$(mktemp -d "$VM_FR_ROOT/.download.XXXXXX")"
  # As root, apt would hand the download to its _apt user, who cannot write into a cache under /root.
  [ "$(id -u)" -ne 0 ] || sandbox=(-o APT::Sandbox::User=root)
  (cd "$tmp" && apt-get download -q "${sandbox[@]}" "${want[@]}" >/dev/null) ||
    { rm -rf "$tmp"; vm_fr_die "apt-get download ${want[*]} failed"; }
  for deb in "$tmp"/*.deb; do
    dpkg-deb -x "$deb" "$VM_FR_ROOT" || { rm -rf "$tmp"; vm_fr_die "dpkg-deb -x $deb failed"; }
    touch "$VM_FR_ROOT/.pkgs/$(dpkg-deb -f "$deb" Package)_$(dpkg-deb -f "$deb" Version)"
  done
  rm -rf "$tmp"
}

# vm_fr_resolve PATH: the file PATH names inside VM_FR_ROOT, following symbolic links inside the tree (an absolute
# link target is taken relative to the tree, never to the host) and the merged-/usr aliases (/bin = /usr/bin, ...):
# a package may ship /bin/bash where the host's path is /usr/bin/bash. Prints the tree path; returns 1 if none.
vm_fr_resolve() {
  local p="$1" cand t hops
  for cand in "$p" "${p#/usr}" "/usr$p"; do
    p="$cand"
    for ((hops = 0; hops < 40; hops++)); do
      if [ -L "$VM_FR_ROOT$p" ]; then
        t="$(readlink "$VM_FR_ROOT$p")"
        case "$t" in /*) p="$t" ;; *) p="$(dirname "$p")/$t" ;; esac
        p="$(realpath -m -s "$p")"
        continue
      fi
      # A merged-/usr alias in the middle of the path (a link to /bin/... that the package ships as /usr/bin/...).
      if [ ! -e "$VM_FR_ROOT$p" ]; then
        case "$p" in
          /bin/*|/sbin/*|/lib/*) [ -e "$VM_FR_ROOT/usr$p" ] || [ -L "$VM_FR_ROOT/usr$p" ] && { p="/usr$p"; continue; } ;;
          /usr/bin/*|/usr/sbin/*|/usr/lib/*) [ -e "$VM_FR_ROOT${p#/usr}" ] || [ -L "$VM_FR_ROOT${p#/usr}" ] && { p="${p#/usr}"; continue; } ;;
        esac
      fi
      break
    done
    [ -f "$VM_FR_ROOT$p" ] && { echo "$VM_FR_ROOT$p"; return 0; }
  done
  return 1
}

# vm_fr_host_package PATH: the host package that ships PATH (or its merged-/usr alias), without the :arch suffix.
vm_fr_host_package() {
  local p out
  for p in "$1" "${1#/usr}" "/usr$1"; do
    out="$(dpkg -S "$p" 2>/dev/null | head -n1)" || continue
    [ -n "$out" ] || continue
    out="${out%%:*}"; out="${out%%,*}"
    echo "$out"
    return 0
  done
  return 1
}

# vm_fr_tool NAME: the guest-architecture build of the host program NAME. Prints "GUEST_PATH TREE_PATH": GUEST_PATH
# is the host's real path of the program (so the guest has it where the host does), TREE_PATH the guest-architecture
# file in VM_FR_ROOT, fetched from the package that ships NAME on the host.
vm_fr_tool() {
  local name="$1" path real pkg src
  path="$(command -v "$name" 2>/dev/null)" || vm_fr_die "host tool '$name' not found in PATH (is its package installed?)"
  real="$(readlink -f "$path")"
  src="$(vm_fr_resolve "$real")" || {
    pkg="$(vm_fr_host_package "$real")" || vm_fr_die "no host package ships $real (dpkg -S)"
    vm_fr_ensure "$pkg"
    src="$(vm_fr_resolve "$real")" || vm_fr_die "$pkg:$VM_FR_ARCH has no $real"
  }
  vm_fr_check_elf "$src" "the $VM_FR_ARCH '$name'"
  echo "$real $src"
}

# vm_fr_find_lib SONAME: prints "GUEST_PATH SOURCE" for a library of the guest's multiarch directories: the host's
# (what the cross build linked against), then the cache tree's; returns 1 when neither has it.
vm_fr_find_lib() {
  local d src
  for d in "/lib/$VM_FR_TRIPLET" "/usr/lib/$VM_FR_TRIPLET"; do
    if [ -e "$d/$1" ]; then echo "$d/$1 $(readlink -f "$d/$1")"; return 0; fi
  done
  for d in "/lib/$VM_FR_TRIPLET" "/usr/lib/$VM_FR_TRIPLET"; do
    if src="$(vm_fr_resolve "$d/$1")"; then echo "$d/$1 $src"; return 0; fi
  done
  return 1
}

# vm_fr_lib SONAME: as vm_fr_find_lib, fetching the package when neither place has the library: the package that
# ships SONAME for the host's architecture, which Debian builds for every architecture under the same name.
vm_fr_lib() {
  local found host_triplet d pkg=""
  found="$(vm_fr_find_lib "$1")" && { echo "$found"; return 0; }
  host_triplet="$(dpkg-architecture -qDEB_HOST_MULTIARCH)"
  for d in "/lib/$host_triplet" "/usr/lib/$host_triplet"; do
    [ -e "$d/$1" ] && pkg="$(vm_fr_host_package "$d/$1")" && break
  done
  [ -n "$pkg" ] || vm_fr_die "library $1: in no $VM_FR_TRIPLET directory, and no host package ships it to tell which package to fetch"
  vm_fr_ensure "$pkg"
  found="$(vm_fr_find_lib "$1")" || vm_fr_die "library $1: $pkg:$VM_FR_ARCH does not ship it"
  echo "$found"
}

# vm_fr_prefetch TOOL...: fetches, in one apt call, the guest-architecture packages of the host programs TOOL... and of
# the libraries the host's builds of them load (ldd of the host's own binaries: the guest's builds need the same
# libraries under the same names, nearly always). What this misses, vm_fr_lib still fetches one by one; this only
# saves an apt round trip per library.
vm_fr_prefetch() {
  local name real paths=() line lib p pkgs
  for name in "$@"; do
    real="$(readlink -f "$(command -v "$name")")" || vm_fr_die "host tool '$name' not found in PATH"
    paths+=("$real")
    while IFS= read -r line; do
      case "$line" in *'=> /'*) lib="${line#*=> }"; lib="${lib%% (*}" ;; *) continue ;; esac
      # Libraries the host's multiarch directories already have for the guest need no package.
      [ -e "/lib/$VM_FR_TRIPLET/${lib##*/}" ] || [ -e "/usr/lib/$VM_FR_TRIPLET/${lib##*/}" ] || paths+=("$lib")
    done < <(ldd "$real" 2>/dev/null)
  done
  # One dpkg -S for every path and its merged-/usr alias (dpkg knows each file under the path its package ships).
  local query=()
  for p in "${paths[@]}"; do query+=("$p" "${p#/usr}" "/usr$p"); done
  mapfile -t pkgs < <(dpkg -S "${query[@]}" 2>/dev/null | grep -v '^diversion by' | sed 's/[:,].*//' | sort -u)
  vm_fr_ensure "${pkgs[@]}"
}

# vm_fr_needed ELF: its interpreter (PT_INTERP, if any) and DT_NEEDED sonames, one per line, the interpreter first and
# marked "interp:".
vm_fr_needed() {
  readelf -lW "$1" 2>/dev/null | sed -n 's/.*Requesting program interpreter: \(.*\)]$/interp:\1/p'
  readelf -dW "$1" 2>/dev/null | sed -n 's/.*(NEEDED).*Shared library: \[\(.*\)\]$/\1/p'
}
