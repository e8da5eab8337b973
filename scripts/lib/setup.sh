# Sourced by run.sh and test.sh: installs the Debian packages latctl needs (only the missing ones, after an
# `apt-get update`), then configures and builds the release preset into build/.
set -euo pipefail

LATCTL_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export LATCTL_ROOT
export LATCTL_CAN_DATA="${LATCTL_CAN_DATA:-$LATCTL_ROOT/../shared/data/can}"
PY=/usr/bin/python3

# Build and test dependencies. Kept in one list so that a fresh machine and CI install the same set.
LATCTL_PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgtest-dev libgmock-dev googletest libbenchmark-dev libtomlplusplus-dev libcli11-dev libsystemd-dev
  nlohmann-json3-dev
  python3 python3-scipy python3-matplotlib python3-can
  clang-14 libclang-rt-14-dev
  can-utils iproute2
  systemd
)

# The aarch64 cross build (test.sh stages aarch64, hil-arm64): Debian's cross toolchain, qemu-user for its tests, and
# the :arm64 development packages it links against (latctl_add_architecture arm64 first).
LATCTL_AARCH64_PACKAGES=(
  crossbuild-essential-arm64 g++-aarch64-linux-gnu qemu-user-static pkgconf:arm64 libc6:arm64 libstdc++6:arm64
  libgtest-dev:arm64 libgmock-dev:arm64 libtomlplusplus-dev:arm64 libsystemd-dev:arm64
)

latctl_install_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "== installing: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"
  fi
}

# latctl_add_architecture ARCH: dpkg's multiarch for ARCH (the cross build's :arm64 packages, the arm64 VM's), with
# the package lists fetched for it.
latctl_add_architecture() {
  dpkg --print-foreign-architectures | grep -qx "$1" && return 0
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "== adding the Debian architecture $1"
  $sudo dpkg --add-architecture "$1"
  $sudo apt-get update
}

latctl_build() {
  local preset="${1:-release}"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$(nproc)"
}
