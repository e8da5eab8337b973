#!/usr/bin/python3
"""Figures of a `latctl sim --campaign` run: per metric the empirical distribution (sorted values against their
rank, log scale) of every controller, with lqr's target bound, and per controller the steady offset against the
case's friction and camera latency.

Usage: plot_campaign.py --campaign DIR [--out FILE]   (reads DIR/campaign.json; writes DIR/campaign.png, or FILE)
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"lqr": "tab:blue", "apollo": "tab:orange", "stanley": "tab:green", "pure_pursuit": "tab:red"}
METRICS = [
    ("steady_offset_m", "steady offset [m]", 0.015),
    ("peak_error_after_5s_m", "peak |e| after 5 s [m]", 0.12),
    ("straight_swa_rate_rms_deg_s", "rms command rate, noise-only straight [deg/s]", 3.0),
]


def load_campaign(campaign_dir):
    path = os.path.join(campaign_dir, "campaign.json")
    try:
        with open(path) as f:
            campaign = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        raise SystemExit(f"{path}: {e}")
    for key in ("controllers", "case_list"):
        if key not in campaign or not isinstance(campaign[key], list):
            raise SystemExit(f"{path}: no \"{key}\" list")
    return campaign


def plot(campaign_dir, out):
    campaign = load_campaign(campaign_dir)
    controllers = campaign["controllers"]
    cases = campaign["case_list"]
    fig, axes = plt.subplots(2, 3, figsize=(16, 8.5))
    for ax, (key, title, target) in zip(axes[0], METRICS):
        for c in controllers:
            values = sorted(case["results"][c][key] for case in cases if case["results"][c][key] is not None)
            if not values:
                continue
            ranks = [(i + 0.5) / len(values) for i in range(len(values))]
            ax.plot(values, ranks, lw=1.2, color=COLOURS.get(c), label=c)
        ax.axvline(target, color="k", ls="--", lw=0.8, label="lqr target (p95)")
        ax.axhline(0.95, color="grey", ls=":", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel(title)
        ax.set_ylabel("share of cases <= x")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    scatter = [("friction", "friction coefficient"), ("camera_latency_s", "camera latency [s]"),
               ("eps_delay_s", "EPS transport delay [s]")]
    for ax, (key, label) in zip(axes[1], scatter):
        for c in controllers:
            xs = [case[key] for case in cases]
            ys = [case["results"][c]["peak_error_after_5s_m"] for case in cases]
            ax.scatter(xs, ys, s=9, color=COLOURS.get(c), label=c, alpha=0.7)
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("peak |e| after 5 s [m]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"campaign: {campaign.get('vehicle', '?')}, {len(cases)} cases, seed {campaign.get('seed', '?')}")
    fig.tight_layout()
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)
    print(f"wrote {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", required=True, help="directory of a `latctl sim --campaign` run")
    ap.add_argument("--out", help="output PNG (default DIR/campaign.png)")
    a = ap.parse_args()
    plot(a.campaign, a.out or os.path.join(a.campaign, "campaign.png"))


if __name__ == "__main__":
    main()
