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
  libeigen3-dev libgtest-dev libgmock-dev googletest libbenchmark-dev libtomlplusplus-dev libcli11-dev
  nlohmann-json3-dev
  python3 python3-scipy python3-matplotlib python3-can
  clang-14 libclang-rt-14-dev
  can-utils iproute2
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

latctl_build() {
  local preset="${1:-release}"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$(nproc)"
}
