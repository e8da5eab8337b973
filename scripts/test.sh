#!/usr/bin/env bash
# Runs every test: installs what is missing, then
#   1. release build + the whole ctest suite (every layer; the SciPy cross-check and the real-data tests included),
#   lint: clang-format, clang-tidy and cppcheck gates (scripts/lint.sh; docs/lint.md), on the release build's
#      compile_commands.json (configured and built here when the release stage is not selected); ~4 min,
#   2. the firmware-side suites (core, config, dbc, hal, app) again under ASan + UBSan (dev preset),
#   3. a short libFuzzer smoke run of every harness (scripts/fuzz.sh),
#   4. HIL in a VM with a real kernel vcan (scripts/hil-vm.sh).
# Each stage prints its own verdict; the script stops at the first failing stage and exits non-zero.
# LATCTL_TEST_STAGES (default "release lint dev fuzz hil") selects stages.
set -euo pipefail
source "$(dirname "$0")/lib/setup.sh"
cd "$LATCTL_ROOT"

stages="${LATCTL_TEST_STAGES:-release lint dev fuzz hil}"
has_stage() { [[ " $stages " == *" $1 "* ]]; }
stamp() { date +%s; }
t0=$(stamp)

latctl_install_packages "${LATCTL_PACKAGES[@]}" qemu-system-x86 busybox-static rt-tests binutils \
  clang-format-14 clang-tidy-14 cppcheck

if has_stage release; then
  echo "== [release] build"
  latctl_build release
  echo "== [release] ctest"
  ctest --preset release
  echo "== [release] done after $(( $(stamp) - t0 )) s"
fi

if has_stage lint; then
  echo "== [lint] clang-format, clang-tidy, cppcheck"
  # clang-tidy needs the compile commands and the generated gain-table header of the release build.
  has_stage release || latctl_build release
  ./scripts/lint.sh
  echo "== [lint] done after $(( $(stamp) - t0 )) s"
fi

if has_stage dev; then
  echo "== [dev] ASan + UBSan build of the firmware-side suites"
  cmake --preset dev >/dev/null
  # Only the firmware-side test folders (and what they need): the tools' suites are the release stage's.
  cmake --build --preset dev -j "$(nproc)" --target tests/core/all tests/config/all tests/dbc/all tests/hal/all \
    tests/app/all
  echo "== [dev] ctest -L 'core|config|dbc|hal|app'"
  ctest --preset dev -L 'core|config|dbc|hal|app'
  echo "== [dev] done after $(( $(stamp) - t0 )) s"
fi

if has_stage fuzz; then
  echo "== [fuzz] libFuzzer smoke run"
  ./scripts/fuzz.sh "${LATCTL_FUZZ_SECONDS:-10}"
  echo "== [fuzz] done after $(( $(stamp) - t0 )) s"
fi

if has_stage hil; then
  echo "== [hil] HIL in a VM (Debian kernel under QEMU/TCG, real vcan)"
  ./scripts/hil-vm.sh --bin-dir build/bin --out out/hil-vm
  echo "== [hil] done after $(( $(stamp) - t0 )) s"
fi
echo "== all stages passed ($stages) in $(( $(stamp) - t0 )) s"
