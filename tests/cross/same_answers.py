#!/usr/bin/python3
"""Same answers on both architectures: runs the build machine's (amd64) `latctl` and the cross-built (aarch64) one,
the latter under the emulator, on the same inputs, and requires byte-identical outputs:

  gains/<vehicle>     `latctl gaingen` of every shipped vehicle: the CSV, the binary table, the C++ header;
  sim/<scenario>      `latctl sim` of every shipped scenario (plant, DARE solve, firmware cycle in closed loop):
                      trace.csv, summary.json (minus the wall-clock fields) and the bus as a candump trace;
  replay/<scenario>   `latctl replay` of the amd64 simulator's bus trace of that scenario (the vehicle's frames
                      drive the firmware, which engages: the replay must spend time in ACTIVE), output log and
                      summary; and of the real RAV4 recording when the shared CAN data is there.

With --objdump it also requires that the aarch64 latctl and latctl-fw hold no fused multiply-add instruction (the
rule that makes the bits equal, docs/build.md). Where two outputs differ it says by how much: cells or frames that differ, the first one, the largest absolute
difference and its distance in units in the last place (decoded signals for candump logs, via `latctl dbc
decode`). Writes report.json and report.md into --work. Exit 0 when everything matched, 1 when anything differed or
a run failed, 2 on bad arguments (a --host-bin that holds no amd64 latctl, say).
"""
import argparse
import csv
import io
import json
import math
import re
import shlex
import shutil
import struct
import subprocess
import sys
import time
from pathlib import Path

ELF_MACHINES = {62: "x86-64", 183: "aarch64"}
# Keys of sim's summary.json whose values are measurements of the machine, not results of the run.
WALL_CLOCK_KEYS = {"wall_time_s", "real_time_factor"}
# AArch64 fused multiply-add forms, scalar and vector (objdump -d mnemonics).
FUSED = re.compile(r"\t(fmadd|fmsub|fnmadd|fnmsub|fmla|fmls)\t")


def elf_machine(path):
    with open(path, "rb") as f:
        head = f.read(20)
    if len(head) < 20 or head[:4] != b"\x7fELF":
        return None
    return ELF_MACHINES.get(struct.unpack_from("<H", head, 18)[0], "other")


def ulps(a, b):
    """Distance of two doubles in units in the last place (0 = identical bits)."""
    def key(x):
        i = struct.unpack("<q", struct.pack("<d", x))[0]
        return i if i >= 0 else -(i & 0x7FFFFFFFFFFFFFFF)
    return abs(key(a) - key(b))


class Side:
    def __init__(self, name, prefix, bin_dir):
        self.name, self.prefix, self.bin_dir = name, prefix, bin_dir
        self.seconds = 0.0

    def latctl(self, args, check=True):
        cmd = self.prefix + [str(self.bin_dir / "latctl")] + [str(a) for a in args]
        t0 = time.monotonic()
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.seconds += time.monotonic() - t0
        if check and r.returncode != 0:
            raise RunFailed(f"{self.name}: {shlex.join(cmd)} exited {r.returncode}:\n{r.stdout[-2000:]}")
        return r


class RunFailed(Exception):
    pass


def numbers(text):
    try:
        return float(text)
    except ValueError:
        return None


def compare_tables(rows_a, rows_b, key_columns):
    """Cell by cell; returns (differing cells, details) with the largest difference per column."""
    if len(rows_a) != len(rows_b):
        return 1, [f"{len(rows_a)} rows against {len(rows_b)}"]
    header = rows_a[0] if rows_a else []
    if rows_b and rows_b[0] != header:
        return 1, [f"headers differ: {rows_a[0]} / {rows_b[0]}"]
    diff_cells, first, worst = 0, None, {}
    for i, (ra, rb) in enumerate(zip(rows_a[1:], rows_b[1:]), start=2):
        for j, (a, b) in enumerate(zip(ra, rb)):
            if a == b:
                continue
            diff_cells += 1
            col = header[j] if j < len(header) else str(j)
            where = " ".join(f"{header[k]}={ra[k]}" for k in key_columns if k < len(ra))
            first = first or f"line {i} ({where}) column {col}: {a} / {b}"
            fa, fb = numbers(a), numbers(b)
            if fa is not None and fb is not None and math.isfinite(fa) and math.isfinite(fb):
                d = abs(fa - fb)
                # Units in the last place mean something for two values of one sign and binade range only.
                u = ulps(fa, fb) if fa * fb > 0 and 0.5 <= abs(fa / fb) <= 2 else None
                if col not in worst or d > worst[col][0]:
                    worst[col] = (d, u, where)
    if not diff_cells:
        return 0, []
    details = [f"{diff_cells} cells differ; first at {first}"]
    for col, (d, u, where) in sorted(worst.items(), key=lambda kv: -kv[1][0]):
        details.append(f"  {col}: max |difference| {d:.3g}{f' ({u} ulp)' if u is not None else ''} at {where}")
    return diff_cells, details


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def flatten(obj, prefix=""):
    if isinstance(obj, dict):
        out = {}
        for k, v in obj.items():
            if k in WALL_CLOCK_KEYS:
                continue
            out.update(flatten(v, f"{prefix}{k}."))
        return out
    if isinstance(obj, list):
        out = {}
        for i, v in enumerate(obj):
            out.update(flatten(v, f"{prefix}{i}."))
        return out
    return {prefix[:-1]: obj}


class Checker:
    def __init__(self, args):
        self.args = args
        self.work = Path(args.work)
        self.results = []  # {"what", "equal", "details"}
        self.failures = 0

    def record(self, what, equal, details=(), verdicts=("same", "DIFFERENT")):
        self.results.append({"what": what, "equal": equal, "details": list(details)})
        if not equal:
            self.failures += 1
        print(f"{verdicts[0] if equal else verdicts[1]}: {what}")
        for d in details:
            print(f"    {d}")

    def bytes_equal(self, a, b):
        return Path(a).read_bytes() == Path(b).read_bytes()

    def compare_csv(self, what, a, b, key_columns=(0,)):
        if self.bytes_equal(a, b):
            return self.record(what, True)
        n, details = compare_tables(read_csv(a), read_csv(b), key_columns)
        self.record(what, False, details or ["the bytes differ, every cell is equal (formatting?)"])

    def compare_binary(self, what, a, b):
        da, db = Path(a).read_bytes(), Path(b).read_bytes()
        if da == db:
            return self.record(what, True)
        first = next((i for i, (x, y) in enumerate(zip(da, db)) if x != y), min(len(da), len(db)))
        n = sum(x != y for x, y in zip(da, db)) + abs(len(da) - len(db))
        self.record(what, False, [f"{n} of {len(da)} bytes differ, the first at offset {first}"])

    def compare_text(self, what, a, b):
        la, lb = Path(a).read_text().splitlines(), Path(b).read_text().splitlines()
        if la == lb:
            return self.record(what, True)
        diffs = [i for i, (x, y) in enumerate(zip(la, lb)) if x != y]
        first = diffs[0] if diffs else min(len(la), len(lb))
        self.record(what, False, [f"{len(diffs) + abs(len(la) - len(lb))} of {len(la)} lines differ; first, line "
                                  f"{first + 1}:", f"  {la[first] if first < len(la) else '<end>'}",
                                  f"  {lb[first] if first < len(lb) else '<end>'}"])

    def compare_json(self, what, a, b):
        fa, fb = flatten(json.loads(Path(a).read_text())), flatten(json.loads(Path(b).read_text()))
        if fa == fb:
            return self.record(what, True)
        keys = sorted(k for k in set(fa) | set(fb) if fa.get(k) != fb.get(k))
        self.record(what, False, [f"{len(keys)} values differ"] +
                    [f"  {k}: {fa.get(k)!r} / {fb.get(k)!r}" for k in keys[:12]])

    def compare_candump(self, what, a, b, host):
        """Line by line; on a difference, the decoded signals of both logs say by how much."""
        if self.bytes_equal(a, b):
            return self.record(what, True)
        la, lb = Path(a).read_text().splitlines(), Path(b).read_text().splitlines()
        diffs = [i for i, (x, y) in enumerate(zip(la, lb)) if x != y]
        details = [f"{len(diffs)} of {len(la)} frames differ ({len(la)} / {len(lb)} lines)"]
        if diffs:
            details += [f"first, line {diffs[0] + 1}:", f"  {la[diffs[0]]}", f"  {lb[diffs[0]]}"]
        decoded = []
        for log in (a, b):
            out = Path(str(log) + ".decoded.csv")
            host.latctl(["dbc", "decode", "--dbc", self.args.source / "dbc/latctl.dbc", "--log", log, "--csv", out])
            rows = read_csv(out)[1:]
            decoded.append({(r[0], r[1], r[2]): r[3] for r in rows})
        # Per signal: how many frames carry another value, and the largest difference.
        per_signal = {}
        for k in sorted(set(decoded[0]) | set(decoded[1])):
            va, vb = decoded[0].get(k), decoded[1].get(k)
            if va == vb:
                continue
            n, worst, at = per_signal.get(f"{k[1]}.{k[2]}", (0, 0.0, ""))
            fa, fb = numbers(va or ""), numbers(vb or "")
            d = abs(fa - fb) if fa is not None and fb is not None else math.inf
            per_signal[f"{k[1]}.{k[2]}"] = (n + 1, max(worst, d), at if worst >= d else f"t={k[0]} ({va} / {vb})")
        for sig, (n, worst, at) in sorted(per_signal.items(), key=lambda kv: -kv[1][0]):
            details.append(f"  {sig}: {n} frames differ, max |difference| {worst:.6g} at {at}")
        self.record(what, False, details)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--host-bin", type=Path, required=True, help="bin/ of the native amd64 build")
    p.add_argument("--target-bin", type=Path, required=True, help="bin/ of the aarch64 cross build")
    p.add_argument("--emulator", default="", help="command prefix that runs a target binary (space-separated)")
    p.add_argument("--source", type=Path, required=True, help="the repository")
    p.add_argument("--can-data", type=Path, help="shared real CAN data (the RAV4 recording); skipped when absent")
    p.add_argument("--work", type=Path, required=True, help="scratch and report folder (emptied)")
    p.add_argument("--scenarios", help="comma-separated scenario names (default: every tools/scenarios/*.toml)")
    p.add_argument("--objdump", help="the target's objdump: also require that latctl and latctl-fw hold no fused "
                                     "multiply-add instruction")
    args = p.parse_args()

    for side, want in ((args.host_bin, "x86-64"), (args.target_bin, "aarch64")):
        exe = side / "latctl"
        if not exe.is_file():
            how = ("build the release preset (cmake --workflow --preset release) or configure the aarch64 build "
                   "with -DLATCTL_HOST_BIN_DIR=DIR" if want == "x86-64" else "cmake --build --preset aarch64")
            print(f"same_answers: no {exe}: {how}", file=sys.stderr)
            sys.exit(2)
        got = elf_machine(exe)
        if got != want:
            print(f"same_answers: {exe} is {got or 'not an ELF file'}, expected {want}", file=sys.stderr)
            sys.exit(2)

    shutil.rmtree(args.work, ignore_errors=True)
    args.work.mkdir(parents=True)
    host = Side("amd64", [], args.host_bin)
    target = Side("aarch64", shlex.split(args.emulator), args.target_bin)
    chk = Checker(args)
    src = args.source
    scenarios = (args.scenarios.split(",") if args.scenarios
                 else sorted(f.stem for f in (src / "tools/scenarios").glob("*.toml")))
    vehicles = sorted((src / "firmware/config/vehicles").glob("*.toml"))
    fw_config = src / "firmware/config/latctl-fw.toml"
    default_vehicle = src / "firmware/config/vehicles/lincoln_mkz.toml"
    engaged = {}

    try:
        for v in vehicles:
            d = args.work / "gains" / v.stem
            d.mkdir(parents=True)
            for side in (host, target):
                side.latctl(["gaingen", "--vehicle", v, "--csv", d / f"{side.name}.csv", "--table",
                             d / f"{side.name}.bin", "--header", d / f"{side.name}.hpp"])
            chk.compare_csv(f"gaingen {v.stem}: CSV", d / "amd64.csv", d / "aarch64.csv")
            chk.compare_binary(f"gaingen {v.stem}: binary table", d / "amd64.bin", d / "aarch64.bin")
            chk.compare_text(f"gaingen {v.stem}: C++ header", d / "amd64.hpp", d / "aarch64.hpp")

        for s in scenarios:
            d = args.work / "sim" / s
            for side in (host, target):
                # Exit 1 = a command outside the limits: a result like any other, compared all the same.
                r = side.latctl(["sim", "--vehicle", default_vehicle, "--scenario", s, "--out", d / side.name,
                                 "--can-log", d / f"{side.name}.log"], check=False)
                if r.returncode not in (0, 1):
                    raise RunFailed(f"{side.name}: latctl sim {s} exited {r.returncode}:\n{r.stdout[-2000:]}")
            chk.compare_csv(f"sim {s}: trace.csv", d / "amd64/trace.csv", d / "aarch64/trace.csv")
            chk.compare_json(f"sim {s}: summary.json", d / "amd64/summary.json", d / "aarch64/summary.json")
            chk.compare_candump(f"sim {s}: the bus", d / "amd64.log", d / "aarch64.log", host)

            trace = d / "amd64.log"   # the one trace both replays read
            r_dir = args.work / "replay" / s
            r_dir.mkdir(parents=True)
            for side in (host, target):
                side.latctl(["replay", "--config", fw_config, "--in", trace, "--out", r_dir / f"{side.name}.log",
                             "--summary", r_dir / f"{side.name}.json"])
            chk.compare_candump(f"replay {s}: commands", r_dir / "amd64.log", r_dir / "aarch64.log", host)
            chk.compare_json(f"replay {s}: summary", r_dir / "amd64.json", r_dir / "aarch64.json")
            engaged[s] = json.loads((r_dir / "amd64.json").read_text())["time_in_mode_s"].get("ACTIVE", 0.0)

        rav4 = args.can_data / "comma2k19_rav4/toyota_rav4_comma2k19.log" if args.can_data else None
        if rav4 and rav4.is_file():
            r_dir = args.work / "replay" / "rav4"
            r_dir.mkdir(parents=True)
            for side in (host, target):
                side.latctl(["replay", "--config", fw_config, "--in", rav4, "--out", r_dir / f"{side.name}.log",
                             "--summary", r_dir / f"{side.name}.json"])
            chk.compare_candump("replay RAV4 recording: commands", r_dir / "amd64.log", r_dir / "aarch64.log", host)
            chk.compare_json("replay RAV4 recording: summary", r_dir / "amd64.json", r_dir / "aarch64.json")
        else:
            print(f"note: no RAV4 recording under {args.can_data}: its replay is not compared")
    except RunFailed as e:
        print(f"FAILED: {e}", file=sys.stderr)
        chk.failures += 1

    # The rule behind the identical bits, checked where it is applied: no fused multiply-add in the aarch64 code
    # (-ffp-contract=off, EIGEN_DONT_VECTORIZE; docs/build.md). Names the functions that hold one.
    if args.objdump:
        for exe in ("latctl", "latctl-fw"):
            dis = subprocess.run([args.objdump, "-d", "-C", str(args.target_bin / exe)], stdout=subprocess.PIPE,
                                 text=True, check=True).stdout
            per_fn, fn = {}, "?"
            for line in dis.splitlines():
                if line.endswith(">:"):
                    fn = line[line.find("<") + 1:-2]
                elif FUSED.search(line):
                    per_fn[fn] = per_fn.get(fn, 0) + 1
            worst = sorted(per_fn.items(), key=lambda kv: -kv[1])[:5]
            chk.record(f"aarch64 {exe}: no fused multiply-add instruction", not per_fn,
                       [f"{n} in {f[:140]}" for f, n in worst], ("ok", "FAILED"))

    # A replay that never engages would compare OFF against OFF: every scenario trace must drive the controller.
    idle = [s for s in scenarios if s in engaged and not engaged[s] > 0.0]
    if idle:
        chk.record(f"replays engage the controller: {', '.join(idle)} never reached ACTIVE", False,
                   verdicts=("ok", "FAILED"))
    elif engaged:
        chk.record(f"replays engage the controller: ACTIVE in every scenario trace "
                   f"({min(engaged.values()):.1f}-{max(engaged.values()):.1f} s)", True, verdicts=("ok", "FAILED"))

    # glibc's libm rounds alike on aarch64 and on x86-64 with FMA (its FMA builds of sin, cos, atan, ...); on an
    # x86-64 CPU without FMA its generic builds round some results differently (docs/build.md).
    try:
        flags = next((l for l in open("/proc/cpuinfo") if l.startswith("flags")), "")
    except OSError:
        flags = ""
    if flags and " fma" not in flags and chk.failures:
        print("note: this amd64 CPU has no FMA, so glibc computes sin/cos/atan/... with its generic builds, which "
              "round some results 1 ulp away from aarch64's: differences here may be the reference machine's "
              "(docs/build.md)", file=sys.stderr)

    same = sum(r["equal"] for r in chk.results)
    summary = {"compared": len(chk.results), "same": same, "different": len(chk.results) - same,
               "failures": chk.failures, "host_seconds": round(host.seconds, 2),
               "target_seconds": round(target.seconds, 2), "active_s": engaged, "results": chk.results}
    (args.work / "report.json").write_text(json.dumps(summary, indent=2) + "\n")
    with open(args.work / "report.md", "w") as f:
        f.write(f"| comparison | amd64 = aarch64 |\n|---|---|\n")
        for r in chk.results:
            f.write(f"| {r['what']} | {'yes' if r['equal'] else 'NO: ' + '; '.join(r['details'][:2])} |\n")
    print(f"same_answers: {same} of {len(chk.results)} comparisons identical; amd64 runs {host.seconds:.1f} s, "
          f"aarch64 runs (emulated) {target.seconds:.1f} s; report in {args.work}/report.md")
    return 0 if chk.failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
