#!/usr/bin/env bash
# The coverage gate of the safety code: a gcov build (coverage preset, build-cov/) of the unit-test programs of the
# files that decide what reaches the wheel, those programs run, and gcovr's line and branch coverage of those files:
# the supervisor (modes), the command limiter, the steering limits, the input validation, the RX checks and the E2E
# check. Gate: 100 % of their lines and at least 95 % of their branches, each file on its own; the TX guard is
# reported beside them. Branches exclude those gcc adds for exceptions (the core has none) and unreachable code
# (gcovr --exclude-throw-branches --exclude-unreachable-branches); the few marked GCOVR_EXCL_* in the source are
# listed with their reasons in docs/lint.md.
#
#   scripts/coverage.sh [--report-only]     --report-only: print the table, never fail on the bar
#
# Output (each written to a temporary file and renamed): out/coverage/coverage.txt (the table),
# out/coverage/coverage.json (gcovr's JSON summary) and out/coverage/uncovered.txt (each gated or reported file's
# lines and branches not covered). Exit 0 when every gated file meets the bar, 1 otherwise, 2 on a set-up error.
set -euo pipefail
source "$(dirname "$0")/lib/setup.sh"
cd "$LATCTL_ROOT"

report_only=0
[ "${1:-}" = "--report-only" ] && report_only=1

GATED=(
  firmware/core/src/supervisor.cpp
  firmware/core/src/command_limiter.cpp
  firmware/core/src/steering_limits.cpp
  firmware/core/src/input_validation.cpp
  firmware/app/src/rx_checks.cpp
  dbc/include/latctl/dbc/e2e.hpp
)
REPORTED=(firmware/app/src/tx_guard.cpp firmware/app/src/port_tx.cpp firmware/app/src/port_tx_guard.cpp
  firmware/core/src/torque_loop.cpp)
# The test programs of those files, built alone: the gcov build and run of every core, dbc and app suite took 2.5
# times as long.
TESTS=(
  latctl_controller_unit_tests    # supervisor, limiter, input validation, steering limits, the controller's step
  latctl_limits_golden_core_tests # steering limits against the golden table
  app_rx_checks_test              # RX checks and their E2E use
  app_tx_guard_test               # TX guard
  app_port_tx_test                # a car port's command stage, its guard, the torque loop (reads the shared data)
  dbc_codec_test                  # E2E profile, codec
)
LINE_BAR=100.0
BRANCH_BAR=95.0

# A run that fails part-way leaves no table of an earlier run behind.
rm -f out/coverage/coverage.txt out/coverage/coverage.json out/coverage/uncovered.txt out/coverage/*.tmp
latctl_install_packages gcovr
command -v gcovr >/dev/null || { echo "coverage: gcovr is not installed" >&2; exit 2; }
cmake --preset coverage >/dev/null
cmake --build --preset coverage -j"$(nproc)" --target "${TESTS[@]}"
find build-cov -name '*.gcda' -delete
for t in "${TESTS[@]}"; do
  echo "== coverage: $t"
  "build-cov/bin/$t" --gtest_brief=1 || { echo "coverage: $t failed: no coverage measured" >&2; exit 1; }
done
mkdir -p out/coverage
# A --filter that does not start with "/" is a regular expression over the path relative to --root (the dots
# escaped; an absolute one anchored with "^" would never match).
filters=()
for f in "${GATED[@]}" "${REPORTED[@]}"; do filters+=(--filter "^${f//./\\.}\$"); done
# Only the objects linked into the programs just run (each target's folder that holds .gcda files): gcovr also
# reads a .gcno without its .gcda as "never run", and build-cov/ may hold objects of programs not run here (an
# earlier build of more targets, CMake's compiler check), whose copies of the inline E2E functions would count.
mapfile -t objdirs < <(find build-cov -name '*.gcda' -printf '%h\n' | sed 's|\(\.dir\)/.*|\1|' | sort -u)
((${#objdirs[@]})) || { echo "coverage: no .gcda files in build-cov/ (was the build instrumented?)" >&2; exit 2; }
gcovr --root "$LATCTL_ROOT" --object-directory build-cov "${filters[@]}" \
  --exclude-throw-branches --exclude-unreachable-branches \
  --json out/coverage/detail.json.tmp --json-summary out/coverage/coverage.json.tmp "${objdirs[@]}" >/dev/null

set +e
/usr/bin/python3 - "$LINE_BAR" "$BRANCH_BAR" "$report_only" "${GATED[*]}" <<'PY' | tee out/coverage/coverage.txt.tmp
import json, sys
line_bar, branch_bar, report_only = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3] == "1"
gated = sys.argv[4].split()
summary = json.load(open("out/coverage/coverage.json.tmp"))
files = {f["filename"]: f for f in summary["files"]}

# Each file's lines never run and branches never taken, with the source line (gcovr numbers branches per line).
with open("out/coverage/uncovered.txt.tmp", "w") as out:
    for f in json.load(open("out/coverage/detail.json.tmp"))["files"]:
        src = open(f["file"]).read().split("\n")
        for line in f["lines"]:
            if line.get("gcovr/noncode"):
                continue
            missed = [i for i, b in enumerate(line["branches"]) if b["count"] == 0]
            if line["count"] == 0 or missed:
                n = line["line_number"]
                what = "line not run" if line["count"] == 0 else f"branches {missed} of {len(line['branches'])}"
                out.write(f"{f['file']}:{n}: {what}: {src[n - 1].strip()}\n")

print("| file | lines | line % | branches | branch % | gate |")
print("|---|---:|---:|---:|---:|---|")
failed = []
for name in sorted(files, key=lambda n: (n not in gated, n)):
    f = files[name]
    lp = 100.0 * f["line_covered"] / f["line_total"] if f["line_total"] else 100.0
    bp = 100.0 * f["branch_covered"] / f["branch_total"] if f["branch_total"] else 100.0
    if name in gated:
        ok = lp >= line_bar and bp >= branch_bar
        verdict = "pass" if ok else "FAIL"
        if not ok:
            failed.append(name)
    else:
        verdict = "reported"
    print(f"| {name} | {f['line_covered']}/{f['line_total']} | {lp:.1f} | {f['branch_covered']}/{f['branch_total']} | "
          f"{bp:.1f} | {verdict} |")
missing = [g for g in gated if g not in files]
for m in missing:
    print(f"coverage: {m}: no coverage data (not compiled into any test?)")
print(f"bar: {line_bar:.0f} % of lines and {branch_bar:.0f} % of branches per gated file; "
      f"{len(gated) - len(failed) - len(missing)} of {len(gated)} meet it")
sys.exit(0 if report_only or not (failed or missing) else 1)
PY
rc=${PIPESTATUS[0]}
set -e
((rc <= 1)) || exit 2
mv out/coverage/uncovered.txt.tmp out/coverage/uncovered.txt
mv out/coverage/coverage.json.tmp out/coverage/coverage.json
mv out/coverage/coverage.txt.tmp out/coverage/coverage.txt
rm -f out/coverage/detail.json.tmp
exit "$rc"
