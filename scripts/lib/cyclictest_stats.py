#!/usr/bin/python3
"""Wake-up latency statistics for the HIL timing comparison (docs/hil.md, "Loop timing").

Owns three things:
  hist FILE [--json OUT] [--source NAME]   cyclictest's histogram (-h US / --histfile) -> p50, p99, max (microseconds)
  fw FILE [--json OUT]                     latctl-fw's exit statistics (--stats-json, or a log holding that JSON
                                           line) -> the same shape, from its "wakeup_latency_ns" distribution
  compare LABEL=STATS.json ... [--md OUT]  a side-by-side table of such stats files, with ratios to the first one

The stats JSON is the exchange format: {"source", "samples", "min_us", "avg_us", "p50_us", "p99_us", "max_us",
"overflows", "histogram_limit_us"}; latctl-fw's exit statistics can be written in the same shape and compared in
the same table (`fw`). Percentiles are nearest-rank over the 1 us bins (the smallest latency with at least ceil(q*N) samples
at or below it), so they are actual observed values; a percentile that falls in cyclictest's overflow bucket is
reported as null with overflows > 0, never as the limit.
"""

import argparse
import json
import math
import sys


class StatsError(Exception):
    pass


def parse_histogram(path):
    bins = {}
    summary = {}
    with open(path, encoding="ascii", errors="replace") as f:
        for lineno, raw in enumerate(f, 1):
            line = raw.strip()
            if not line:
                continue
            if line.startswith("#"):
                key, sep, value = line[1:].partition(":")
                if sep:
                    summary[key.strip()] = value.split()
                continue
            fields = line.split()
            if len(fields) != 2:
                raise StatsError(
                    f"{path}:{lineno}: expected '<latency_us> <count>' (one thread), got {line!r}; "
                    "run cyclictest with one measurement thread")
            try:
                latency, count = int(fields[0], 10), int(fields[1], 10)
            except ValueError:
                raise StatsError(f"{path}:{lineno}: not a histogram row: {line!r}") from None
            bins[latency] = bins.get(latency, 0) + count

    def one(key):
        if key not in summary or len(summary[key]) < 1:
            raise StatsError(f"{path}: no '# {key}:' line (is this cyclictest -h output?)")
        if len(summary[key]) != 1:
            raise StatsError(f"{path}: '# {key}:' has {len(summary[key])} values; expected one thread")
        try:
            return int(summary[key][0], 10)
        except ValueError:
            raise StatsError(f"{path}: '# {key}:' value {summary[key][0]!r} is not an integer") from None

    total, overflows = one("Total"), one("Histogram Overflows")
    if not bins:
        raise StatsError(f"{path}: no histogram rows")
    if sum(bins.values()) != total:
        raise StatsError(f"{path}: histogram rows sum to {sum(bins.values())} but '# Total:' says {total}")
    samples = total + overflows
    if samples == 0:
        raise StatsError(f"{path}: no samples")
    limit = max(bins) + 1

    def percentile(q):
        rank = math.ceil(q * samples)
        seen = 0
        for latency in sorted(bins):
            seen += bins[latency]
            if seen >= rank:
                return latency
        return None  # in the overflow bucket: at least `limit`

    return {
        "samples": samples,
        "min_us": one("Min Latencies"),
        "avg_us": one("Avg Latencies"),
        "p50_us": percentile(0.50),
        "p99_us": percentile(0.99),
        "max_us": one("Max Latencies"),
        "overflows": overflows,
        "histogram_limit_us": limit,
    }


def parse_fw_stats(path):
    """latctl-fw's exit statistics: the JSON object with "latctl_fw_stats" (a file of its own or a line in a log)."""
    obj = None
    with open(path, encoding="utf-8", errors="replace") as f:
        for lineno, line in enumerate(f, 1):
            line = line.strip()
            if not line.startswith("{") or "latctl_fw_stats" not in line:
                continue
            try:
                obj = json.loads(line)
            except json.JSONDecodeError as e:
                raise StatsError(f"{path}:{lineno}: latctl-fw statistics line is not JSON: {e}") from None
    if obj is None:
        with open(path, encoding="utf-8", errors="replace") as f:
            try:
                obj = json.load(f)
            except json.JSONDecodeError:
                obj = None
    if not isinstance(obj, dict) or "latctl_fw_stats" not in obj:
        raise StatsError(f"{path}: no latctl-fw statistics object (a JSON object with \"latctl_fw_stats\")")
    dist = obj.get("wakeup_latency_ns")
    if not isinstance(dist, dict):
        raise StatsError(f"{path}: no \"wakeup_latency_ns\" object in the latctl-fw statistics")
    for key in ("count", "min", "p50", "p99", "max", "mean"):
        if not isinstance(dist.get(key), (int, float)) or isinstance(dist.get(key), bool):
            raise StatsError(f"{path}: wakeup_latency_ns.{key} is missing or not a number: {dist.get(key)!r}")
    if dist["count"] <= 0:
        raise StatsError(f"{path}: latctl-fw recorded no wake-ups")
    us = {k: dist[k] / 1000.0 for k in ("min", "mean", "p50", "p99", "max")}
    return {
        "samples": int(dist["count"]),
        "min_us": us["min"],
        "avg_us": us["mean"],
        "p50_us": us["p50"],
        "p99_us": us["p99"],
        "max_us": us["max"],
        "overflows": 0,
        "cycles": obj.get("cycles"),
        "overruns": obj.get("overruns"),
    }


def fmt(stats, key):
    v = stats.get(key)
    if v is None:
        return f">={stats.get('histogram_limit_us', '?')}"
    return f"{v:g}" if isinstance(v, float) else str(v)


def compare(pairs, md_out):
    rows = []
    for pair in pairs:
        label, sep, path = pair.partition("=")
        if not sep or not label or not path:
            raise StatsError(f"compare: expected LABEL=STATS.json, got {pair!r}")
        try:
            with open(path, encoding="utf-8") as f:
                stats = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            raise StatsError(f"compare: cannot read {path}: {e}") from None
        for key in ("samples", "p50_us", "p99_us", "max_us"):
            if key not in stats:
                raise StatsError(f"compare: {path} has no '{key}'")
        rows.append((label, stats))
    ref_label, ref = rows[0]
    lines = [
        f"| run | source | samples | p50 (us) | p99 (us) | max (us) | p99 / {ref_label} p99 |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for label, stats in rows:
        ratio = "n/a"
        if stats["p99_us"] is not None and ref["p99_us"]:
            ratio = f"{stats['p99_us'] / ref['p99_us']:.2f}"
        lines.append(f"| {label} | {stats.get('source', '?')} | {stats['samples']} | {fmt(stats, 'p50_us')} | "
                     f"{fmt(stats, 'p99_us')} | {fmt(stats, 'max_us')} | {ratio} |")
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if md_out:
        with open(md_out, "w", encoding="utf-8") as f:
            f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    h = sub.add_parser("hist", help="statistics of one cyclictest histogram file")
    h.add_argument("file")
    h.add_argument("--json", help="write the statistics here")
    h.add_argument("--source", default="cyclictest")
    w = sub.add_parser("fw", help="statistics of latctl-fw's exit JSON")
    w.add_argument("file")
    w.add_argument("--json", help="write the statistics here")
    c = sub.add_parser("compare", help="table of stats files; ratios against the first")
    c.add_argument("pairs", nargs="+", metavar="LABEL=STATS.json")
    c.add_argument("--md", help="also write the table here")
    args = ap.parse_args()
    try:
        if args.cmd in ("hist", "fw"):
            if args.cmd == "hist":
                stats = {"source": args.source, **parse_histogram(args.file)}
            else:
                stats = {"source": "latctl-fw", **parse_fw_stats(args.file)}
            text = json.dumps(stats, indent=2) + "\n"
            if args.json:
                with open(args.json, "w", encoding="utf-8") as f:
                    f.write(text)
            sys.stdout.write(text)
        else:
            compare(args.pairs, args.md)
    except (OSError, StatsError) as e:
        print(f"cyclictest_stats: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
