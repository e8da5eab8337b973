#!/usr/bin/python3
"""Writes the results page (out/results.md, or docs/results.md with ./scripts/run.sh --update-docs) from a
`latctl sim --suite` run and, with --campaign, a `latctl sim --campaign` run, so the numbers in the docs are the ones
the code produces.

Usage: gen_results.py --suite DIR [--campaign CDIR] [--out docs/results.md] [--figure docs/results_overview.png]
Reads DIR/suite.json and DIR/overview.png (made by plot_suite.py), and CDIR/campaign.json, CDIR/campaign.md,
CDIR/timing.txt and CDIR/campaign.png (plot_campaign.py); copies the figures next to the page. Everything is
written to a temporary file and renamed, so a failed run leaves the previous page in place.
"""
import argparse
import json
import math
import os
import shutil
import sys

CONTROLLERS = ["lqr", "apollo", "stanley", "pure_pursuit"]


def num(v, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}f}"


def load(path):
    try:
        with open(path) as f:
            suite = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        raise SystemExit(f"{path}: {e}")
    for key in ("results", "targets"):
        if not isinstance(suite.get(key), list):
            raise SystemExit(f"{path}: no \"{key}\" list")
    return suite


def pivot_table(results, metric, title, digits=3):
    scenarios = []
    for r in results:
        if r["scenario"] not in scenarios:
            scenarios.append(r["scenario"])
    present = [c for c in CONTROLLERS if any(r["controller"] == c for r in results)]
    lines = [f"| scenario | " + " | ".join(present) + " | best |", "|---|" + "---:|" * len(present) + "---|"]
    for sc in scenarios:
        vals = {}
        for r in results:
            if r["scenario"] == sc:
                vals[r["controller"]] = r["metrics"].get(metric)
        finite = {c: v for c, v in vals.items() if v is not None}
        best = min(finite, key=finite.get) if finite else "-"
        cells = []
        for c in present:
            v = vals.get(c)
            text = num(v, digits)
            cells.append(f"**{text}**" if c == best else text)
        lines.append(f"| {sc} | " + " | ".join(cells) + f" | {best} |")
    return f"### {title}\n\n" + "\n".join(lines) + "\n"


def full_table(results):
    lines = [
        "| scenario | controller | max \\|e\\| m | rms m | steady \\|e\\| m | settle s | overshoot m | "
        "max \\|e_psi\\| rad | a_y max | jerk max | swa rate max deg/s | limit viol. | mode sequence |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in results:
        m = r["metrics"]
        settle = "not settled" if m.get("settle_time_s") is None else num(m["settle_time_s"], 2)
        seq = [s for s in m.get("mode_sequence", [])]
        while seq and seq[0] == "OFF":
            seq.pop(0)
        lines.append(
            f"| {r['scenario']} | {r['controller']} | {num(m['max_abs_lateral_error_m'])} | "
            f"{num(m['rms_lateral_error_m'])} | {num(m.get('steady_state_lateral_error_m'))} | {settle} | "
            f"{num(m.get('overshoot_m'))} | {num(m['max_abs_heading_error_rad'], 4)} | "
            f"{num(m['max_lateral_accel_mps2'], 2)} | {num(m['max_lateral_jerk_mps3'], 2)} | "
            f"{num(m['max_swa_rate_deg_s'], 1)} | {m['limit_violations']} | {' > '.join(seq)} |")
    return "\n".join(lines) + "\n"


def targets_table(targets):
    met = sum(1 for t in targets if t["met"])
    lines = [f"{met} of {len(targets)} met.\n", "| scenario | controller | target | measured | |", "|---|---|---|---|---|"]
    for t in targets:
        target = t["target"]  # pipes come escaped from the suite (a bare one would split the cell)
        lines.append(f"| {t['scenario']} | {t['controller']} | {target} | {t['measured']} | "
                     f"{'met' if t['met'] else '**missed**'} |")
    return "\n".join(lines) + "\n"


def campaign_section(cdir, page_dir):
    path = os.path.join(cdir, "campaign.json")
    try:
        with open(path) as f:
            campaign = json.load(f)
        with open(os.path.join(cdir, "campaign.md")) as f:
            tables = f.read()
    except (OSError, json.JSONDecodeError) as e:
        raise SystemExit(f"{path}: {e}")
    timing = ""
    try:
        with open(os.path.join(cdir, "timing.txt")) as f:
            timing = f.read().strip()
    except OSError:
        pass
    met = sum(1 for t in campaign.get("targets", []) if t["met"])
    parts = [
        "## The robustness campaign\n",
        f"`latctl sim --campaign {campaign['cases']} --seed {campaign['seed']}`: {campaign['cases']} cases, each a car "
        "that is not the configured one, one set of conditions and one road, every controller on each; the "
        "controller is configured for the vehicle file every time (docs/sim.md, \"The robustness campaign\"). "
        f"{timing}.\n",
    ]
    figure_src = os.path.join(cdir, "campaign.png")
    if os.path.isfile(figure_src):
        dst = os.path.join(page_dir, "results_campaign.png")
        shutil.copyfile(figure_src, dst + ".tmp")
        os.replace(dst + ".tmp", dst)
        parts.append("![campaign](results_campaign.png)\n")
    table, _, targets = tables.partition("\n\n")
    parts.append("### Distributions per controller\n\n" + table.strip() + "\n")
    total = len(campaign.get("targets", []))
    parts.append(f"### Targets for `lqr` (reported, not asserted): {met} of {total} met\n\n" + targets.strip() + "\n")
    return parts


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", required=True)
    ap.add_argument("--out", default="docs/results.md")
    ap.add_argument("--figure", default=None, help="where to copy overview.png (default: beside --out)")
    ap.add_argument("--campaign", default=None, help="a `latctl sim --campaign` output directory to add")
    args = ap.parse_args(argv)
    suite = load(os.path.join(args.suite, "suite.json"))
    results = suite["results"]
    figure_src = os.path.join(args.suite, "overview.png")
    figure_dst = args.figure or os.path.join(os.path.dirname(os.path.abspath(args.out)), "results_overview.png")
    have_figure = os.path.isfile(figure_src)
    if have_figure:
        shutil.copyfile(figure_src, figure_dst + ".tmp")
        os.replace(figure_dst + ".tmp", figure_dst)
    rel_fig = os.path.relpath(figure_dst, os.path.dirname(os.path.abspath(args.out)))
    parts = [
        "# Results: the scenario suite" + (" and the robustness campaign" if args.campaign else "") + "\n",
        "<!-- Generated by scripts/gen_results.py from the suite.json of `latctl sim --suite`"
        + (" and the campaign.json of `latctl sim --campaign`" if args.campaign else "") + ". "
        "Do not edit: regenerate with ./scripts/run.sh --update-docs. -->\n",
        f"Vehicle: `{suite.get('vehicle', '?')}` ({suite.get('vehicle_file', '?')}). {len(results)} runs "
        f"(every scenario x controller) in {num(suite.get('wall_time_s'), 1)} s wall time. Same plant, sensors, CAN "
        "codec and RX checks, supervisor and final limiter for every controller; only the control law differs "
        "(docs/sim.md). Errors are against the true centre line; metric definitions in docs/sim.md.\n",
    ]
    if have_figure:
        parts.append(f"![overview]({rel_fig})\n")
    parts.append(pivot_table(results, "max_abs_lateral_error_m", "max |lateral error| [m] (bold: best)"))
    parts.append(pivot_table(results, "rms_lateral_error_m", "rms lateral error [m] (bold: best)"))
    parts.append("### Targets for `lqr` (docs/sim.md, \"Targets\"; reported, not asserted)\n\n" +
                 targets_table(suite["targets"]))
    parts.append("### Every metric\n\n" + full_table(results))
    if args.campaign:
        parts.extend(campaign_section(args.campaign, os.path.dirname(os.path.abspath(args.out))))
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out + ".tmp", "w") as f:
        f.write("\n".join(parts))
    os.replace(args.out + ".tmp", args.out)
    print(f"wrote {args.out}" + (f" and {figure_dst}" if have_figure else " (no overview.png: figure left out)"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
