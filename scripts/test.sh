#!/usr/bin/env bash
# Runs every test: installs what is missing, then
#   1. release build + the whole ctest suite (every layer; the SciPy cross-check and the real-data tests included),
#   2. the firmware-side suites (core, config, dbc, hal, app) again under ASan + UBSan (dev preset),
#   3. a short libFuzzer smoke run of every harness (scripts/fuzz.sh),
#   4. HIL in a VM with a real kernel vcan (scripts/hil-vm.sh),
#   5. fleet: corpus replay of a generated corpus, locally and through a private single-node Slurm cluster
#      (scripts/fleet-slurm-test.sh, docs/fleet.md),
#   6. aarch64: the cross-build (aarch64 preset, build-aarch64/), its firmware-side suites under qemu-user, and the
#      same answers as the amd64 build (gain tables, SIL runs, replays, byte for byte),
#   7. hil-arm64: the HIL checks on an emulated ARM ECU (scripts/hil-vm.sh --arch arm64) with the aarch64 binaries,
#   8. service: the Debian packages (scripts/package.sh, lintian; arm64 too when the aarch64 stage ran), the amd64
#      one installed and its service checked on a booted Debian 12 with systemd (scripts/service-vm.sh),
#   9. mutation: a fixed sample of 16 mutants of the safety code (scripts/mutate.py --in-place build; supervisor,
#      limiter, RX checks, E2E, TX guard), each of which some test must kill (docs/safety.md, "Mutation testing"),
#  10. coverage: line and branch coverage of the safety code (scripts/coverage.sh; docs/lint.md): a gcov build of the
#      unit-test programs of the supervisor, limiter, steering limits, input validation, RX checks and E2E check in
#      build-cov/; fails below 100 % of lines or 95 % of branches of any of those files,
#  11. lint: clang-format, clang-tidy and cppcheck gates (scripts/lint.sh; docs/lint.md) on the release build's
#      compile_commands.json (configured and built here when the release stage is not selected); last, so that a
#      style finding never hides what the functional stages found.
# Each stage prints its own verdict; the script stops at the first failing stage and exits non-zero.
# LATCTL_TEST_STAGES (default "release dev fuzz hil fleet aarch64 hil-arm64 service mutation coverage lint") selects
# stages.
set -euo pipefail
source "$(dirname "$0")/lib/setup.sh"
cd "$LATCTL_ROOT"

stages="${LATCTL_TEST_STAGES:-release dev fuzz hil fleet aarch64 hil-arm64 service mutation coverage lint}"
has_stage() { [[ " $stages " == *" $1 "* ]]; }
stamp() { date +%s; }
t0=$(stamp)

latctl_install_packages "${LATCTL_PACKAGES[@]}" qemu-system-x86 busybox-static rt-tests binutils slurm-wlm munge \
  clang-format-14 clang-tidy-14 cppcheck gcovr

if has_stage release; then
  echo "== [release] build"
  latctl_build release
  echo "== [release] ctest"
  ctest --preset release
  echo "== [release] done after $(( $(stamp) - t0 )) s"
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

if has_stage fleet; then
  echo "== [fleet] corpus replay, locally and through a private single-node Slurm cluster"
  ts=$(stamp)
  if ! has_stage release; then
    cmake --preset release >/dev/null
    cmake --build --preset release -j "$(nproc)" --target latctl
  fi
  ./scripts/fleet-slurm-test.sh --bin-dir build/bin --out out/fleet
  echo "== [fleet] done in $(( $(stamp) - ts )) s, after $(( $(stamp) - t0 )) s"
fi

# The aarch64 stages build the host's latctl (the reference side, and the code generator through
# LATCTL_HOST_BUILD_DIR) in build/ and only what they need of the cross build.
aarch64_build() {
  latctl_add_architecture arm64
  latctl_install_packages "${LATCTL_AARCH64_PACKAGES[@]}"
  cmake --preset release >/dev/null
  cmake --build --preset release -j "$(nproc)" --target latctl latctl-fw
  cmake --preset aarch64 -DLATCTL_HOST_BUILD_DIR="$LATCTL_ROOT/build" >/dev/null
  cmake --build --preset aarch64 -j "$(nproc)" "$@"
}

if has_stage aarch64; then
  echo "== [aarch64] cross-build (build-aarch64/): the firmware-side suites, latctl, latctl-fw"
  ts=$(stamp)
  aarch64_build
  echo "== [aarch64] ctest --preset aarch64 (aarch64 binaries under qemu-aarch64-static; same answers as amd64)"
  ctest --preset aarch64
  echo "== [aarch64] done in $(( $(stamp) - ts )) s, after $(( $(stamp) - t0 )) s"
fi

if has_stage hil-arm64; then
  echo "== [hil-arm64] HIL on an emulated ARM ECU (Debian arm64 kernel, qemu-system-aarch64 -M virt -cpu cortex-a53)"
  ts=$(stamp)
  has_stage aarch64 || aarch64_build --target latctl latctl-fw hal_socketcan_kernel_test
  ./scripts/hil-vm.sh --arch arm64 --bin-dir build-aarch64/bin --host-bin-dir build/bin --out out/hil-vm-arm64
  echo "== [hil-arm64] done in $(( $(stamp) - ts )) s, after $(( $(stamp) - t0 )) s"
fi

if has_stage service; then
  # The arm64 package too when the cross build is part of this run (it needs build-aarch64/).
  ts=$(stamp)
  package_archs=(--arch amd64)
  if has_stage aarch64; then package_archs+=(--arch arm64); fi
  echo "== [service] Debian package(s): ${package_archs[*]}"
  ./scripts/package.sh "${package_archs[@]}"
  echo "== [service] the package and its service on a booted Debian 12 (QEMU/TCG, systemd as PID 1)"
  ./scripts/service-vm.sh --out out/service-vm
  echo "== [service] done in $(( $(stamp) - ts )) s, after $(( $(stamp) - t0 )) s"
fi

if has_stage mutation; then
  echo "== [mutation] a sample of mutants of the safety code, each to be killed by a test"
  ts=$(stamp)
  has_stage release || latctl_build release
  /usr/bin/python3 scripts/mutate.py --sample 16 --seed 1 --in-place build --out out/mutation
  echo "== [mutation] done in $(( $(stamp) - ts )) s, after $(( $(stamp) - t0 )) s"
fi

if has_stage coverage; then
  echo "== [coverage] line and branch coverage of the safety code (gcov build in build-cov/, gcovr)"
  ts=$(stamp)
  ./scripts/coverage.sh
  echo "== [coverage] done in $(( $(stamp) - ts )) s, after $(( $(stamp) - t0 )) s"
fi

if has_stage lint; then
  echo "== [lint] clang-format, clang-tidy, cppcheck"
  ts=$(stamp)
  # clang-tidy needs the compile commands and the generated gain-table header of the release build.
  has_stage release || latctl_build release
  ./scripts/lint.sh
  echo "== [lint] done in $(( $(stamp) - ts )) s, after $(( $(stamp) - t0 )) s"
fi
echo "== all stages passed ($stages) in $(( $(stamp) - t0 )) s"
