#!/usr/bin/env bash
# The main job: builds latctl, generates the gain table of the vehicle, prints its summary and plots it, runs the
# closed-loop scenario suite (every scenario x controller, docs/sim.md), prints the comparison table and the
# suite's targets for lqr (met/missed), runs the robustness campaign (200 perturbed cases x every controller), and
# leaves everything under out/: the gain files, out/suite/ (suite.json, a trace.csv and summary.json per run, PNGs),
# out/campaign/ (campaign.json, campaign.md, campaign.png) and out/results.md. It writes nothing outside out/ and
# build/.
#
#   ./scripts/run.sh [VEHICLE.toml]                 default firmware/config/vehicles/lincoln_mkz.toml
#   ./scripts/run.sh --update-docs                  the same for the default vehicle, then regenerates the tracked
#                                                   docs from it: docs/results.md (+ results_overview.png,
#                                                   results_campaign.png) and the
#                                                   parameter tables (latctl params --update-docs)
set -euo pipefail
source "$(dirname "$0")/lib/setup.sh"
cd "$LATCTL_ROOT"

DEFAULT_VEHICLE=firmware/config/vehicles/lincoln_mkz.toml
update_docs=0
if [ "${1:-}" = "--update-docs" ]; then
  update_docs=1
  shift
  if [ $# -gt 0 ] && [ "$1" != "$DEFAULT_VEHICLE" ]; then
    echo "run.sh: --update-docs regenerates docs/results.md from the default vehicle ($DEFAULT_VEHICLE) only" >&2
    exit 2
  fi
fi
VEHICLE="${1:-$DEFAULT_VEHICLE}"

latctl_install_packages "${LATCTL_PACKAGES[@]}"
latctl_build release
mkdir -p out
build/bin/latctl gaingen --vehicle "$VEHICLE" --csv out/gains.csv --table out/gains.bin --plot out/gains.png
rm -rf out/suite
build/bin/latctl sim --suite --vehicle "$VEHICLE" --out out/suite --plot
# The robustness campaign (docs/sim.md): 200 cases x 4 controllers, about 30 s on two free cores. Exit 1 (a limit
# violation somewhere) is reported by the tables and must not hide them.
rm -rf out/campaign
campaign_rc=0
build/bin/latctl sim --campaign 200 --seed 1 --vehicle "$VEHICLE" --out out/campaign --plot --jobs 2 || campaign_rc=$?
[ "$campaign_rc" -le 1 ] || exit "$campaign_rc"
"$PY" scripts/gen_results.py --suite out/suite --campaign out/campaign --out out/results.md \
  --figure out/results_overview.png

if [ "$update_docs" = 1 ]; then
  "$PY" scripts/gen_results.py --suite out/suite --campaign out/campaign --out docs/results.md \
    --figure docs/results_overview.png
  build/bin/latctl params --update-docs docs/controller.md docs/firmware.md docs/model.md
  echo "run.sh: docs/results.md, docs/results_overview.png and the parameter tables regenerated"
fi
