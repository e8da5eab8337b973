#!/usr/bin/python3
"""Compares what a live latctl-fw sent while canplayer played a trace into it with what `latctl replay` computes
from the same trace (the can-utils-interop check, docs/hil.md).

  replay_compare.py --bus-log play/candump.log --tx-log play/fw-tx.log --latctl BIN --config FW.toml --out DIR

Owns the alignment and the verdict:
  - Input to the replay: the played frames exactly as the live firmware received them (candump -l of the
    playback, kernel receive stamps, the firmware's own 0x200/0x210/0x211 removed), read by the project's candump reader.
  - Alignment: the replay ticks every 10 ms from its first frame; the live firmware wakes on its own 10 ms grid plus
    its wake-up latency (the --tx-log stamps each cycle's frames with the wake-up time it used). A foreign frame
    (0x7FF, not a controller input: the replay ignores and counts it) is put first, on the firmware's grid at its
    smallest observed latency and at the firmware's first cycle (so the replay has the live firmware's idle cycles
    before the playback too), so replay tick n and live cycle n see the same clock. Live cycle k is matched to
    tick floor((wake_k - anchor) / 10 ms).
  - Verdict: the mode sequence (consecutive duplicates removed) must be identical; per matched cycle the
    commanded angle must agree within one quantisation step (0.1 deg: two computations a hair apart can round to
    neighbouring steps). A cycle beyond that is explained by timing when, within the preceding --memory cycles, the
    live firmware saw a different set of frames than the replay's tick (a frame arrived between the grid tick and
    the live wake-up) or woke more than --jitter-ms off the grid (the controller integrates over its measured dt),
    or when it continues a difference so explained: from an explained cycle until live and replay next agree
    exactly. A replay of a fixed trace is open loop, so the integrators (the angle loop's, the integral action's)
    keep a difference once it is there, and it lasts as long as it lasts, not a fixed number of cycles.
    At most --max-unexplained (default 2 %) of the matched cycles may differ without such a sign: the stamps show
    when a frame reached the kernel, not when it reached the firmware's socket, and in the TCG VM a frame stamped
    just before a wake-up is at times delivered after it and consumed a cycle later than its stamp says (seen: 0, 0,
    1 and 9 of about 800 cycles in four runs of one tree). More fails, as any mode difference does.
Exit 0 pass, 1 fail, 2 bad input.
"""

import argparse
import bisect
import json
import os
import subprocess
import sys

import can

P = 0.01
STEP = 0.1


def read_frames(path):
    try:
        return list(can.CanutilsLogReader(path))
    except Exception as e:  # python-can raises plain exceptions on bad lines
        sys.exit(f"replay_compare: cannot read {path}: {e}")


def own(m):
    return not m.is_extended_id and m.arbitration_id in (0x200, 0x210, 0x211)


def cycles_of(msgs):
    """[(t, request, angle_deg, mode)] from alternating 0x200/0x210 frames with one stamp per cycle."""
    out = []
    pending = None
    for m in msgs:
        if m.arbitration_id == 0x200:
            pending = (m.timestamp, bool(m.data[1] & 0x10), int.from_bytes(bytes(m.data[2:4]), "little", signed=True) * STEP)
        elif m.arbitration_id == 0x210 and pending is not None and abs(m.timestamp - pending[0]) < 1e-4:
            out.append(pending + (m.data[0] & 0x0F,))
            pending = None
    return out


def grid_anchor(wakes):
    """Phase of the live firmware's grid at its smallest latency: the start of the arc the wake-up residues fill."""
    res = sorted(((w - wakes[0]) % P) for w in wakes)
    gaps = [(res[(i + 1) % len(res)] - res[i]) % P for i in range(len(res))]
    i = max(range(len(gaps)), key=lambda j: gaps[j]) if len(res) > 1 else -1
    return wakes[0] + res[(i + 1) % len(res)]


def dedup(seq):
    out = []
    for s in seq:
        if not out or out[-1] != s:
            out.append(s)
    return out


MODES = {0: "OFF", 1: "STANDBY", 2: "ACTIVE", 3: "RAMP_OUT", 4: "FAULT"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bus-log", required=True)
    ap.add_argument("--tx-log", required=True)
    ap.add_argument("--latctl", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--memory", type=int, default=100, help="cycles a timing difference is taken to persist")
    ap.add_argument("--jitter-ms", type=float, default=0.5)
    ap.add_argument("--max-unexplained", type=float, default=0.02,
                    help="fraction of the matched cycles that may differ by more than a step with no timing sign")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)

    bus = read_frames(a.bus_log)
    vehicle = [m for m in bus if not own(m)]
    live = cycles_of(read_frames(a.tx_log))
    if not vehicle or len(live) < 10:
        print(f"replay_compare: {len(vehicle)} vehicle frames, {len(live)} live cycles: nothing to compare", file=sys.stderr)
        return 2
    wakes = [c[0] for c in live]
    phase = grid_anchor(wakes)
    # The replay starts where the live firmware did: at the grid point at or before its first wake-up (or the first
    # played frame, if that came earlier). Started at the first played frame instead, the replay would lack the
    # live firmware's idle cycles before the playback, so a lane frame whose camera time (arrival - camera
    # latency) precedes the replay's first cycle would be refused there and taken live (seen: the first lane frame
    # 58.7 ms after the first frame, with a 60 ms latency: the replay engaged 5 cycles later).
    first = min(vehicle[0].timestamp, wakes[0])
    anchor = phase + ((first - phase) // P) * P  # the grid point at or before it
    if anchor > first:
        anchor -= P

    # Replay input: the anchor frame, then the played lines as candump wrote them (the project's reader reads them).
    replay_in = os.path.join(a.out, "replay-in.log")
    iface = None
    with open(a.bus_log, encoding="ascii") as src, open(replay_in, "w", encoding="ascii") as dst:
        lines = [ln for ln in src if ln.startswith("(")]
        iface = lines[0].split()[1]
        dst.write(f"({anchor:.6f}) {iface} 7FF#00\n")
        for ln in lines:
            ident = ln.split()[2].split("#")[0]
            if ident not in ("200", "210", "211"):
                dst.write(ln)
    replay_out = os.path.join(a.out, "replay-out.log")
    summary = os.path.join(a.out, "replay.json")
    cmd = [a.latctl, "replay", "--config", a.config, "--in", replay_in, "--out", replay_out, "--summary", summary,
           "--tx-interface", iface]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        print(f"replay_compare: {' '.join(cmd)} exited {p.returncode}: {p.stderr.strip()}", file=sys.stderr)
        return 1
    with open(summary, encoding="utf-8") as f:
        rs = json.load(f)
    rep = cycles_of(read_frames(replay_out))
    rep_t = [c[0] for c in rep]

    # Which cycle consumed each played frame, live (first wake-up at or after it) and in the replay (first tick at
    # or after it); a difference marks the live cycle where the two diverge.
    vt = [m.timestamp for m in vehicle]
    disturbed = [False] * len(live)
    for t in vt:
        k = bisect.bisect_left(wakes, t)
        n = int(-(-(t - anchor) // P))  # ceil
        if k < len(live) and int((wakes[k] - anchor) // P + 1e-6) != n:
            disturbed[k] = True
    for k in range(1, len(live)):
        if abs(wakes[k] - wakes[k - 1] - P * round((wakes[k] - wakes[k - 1]) / P)) > a.jitter_ms * 1e-3:
            disturbed[k] = True
    recent = []
    last = -10**9
    for k in range(len(live)):
        if disturbed[k]:
            last = k
        recent.append(k - last <= a.memory)

    compared = same = within = beyond_explained = beyond_unexplained = mode_diff = 0
    carried = False  # an explained difference that live and replay have not yet left (no identical cycle since)
    max_diff = 0.0
    examples = []
    live_modes, rep_modes = [], []
    for k, (t, req, ang, mode) in enumerate(live):
        n = int((t - anchor) // P + 1e-6)
        if n < 0 or n >= len(rep):
            continue
        rt, rreq, rang, rmode = rep[n]
        if abs(rt - (anchor + n * P)) > 1e-5:
            print(f"replay_compare: replay cycle {n} at {rt:.6f}, expected {anchor + n * P:.6f}", file=sys.stderr)
            return 2
        compared += 1
        live_modes.append(mode)
        rep_modes.append(rmode)
        mode_diff += mode != rmode
        d = abs(ang - rang)
        max_diff = max(max_diff, d)
        if d < 1e-9:
            same += 1
            carried = False
        elif d <= STEP + 1e-9:
            within += 1
        elif recent[k] or carried:
            beyond_explained += 1
            carried = True
        else:
            beyond_unexplained += 1
            if len(examples) < 5:
                examples.append(f"live cycle {k} at {t:.6f}: {ang:.1f} deg, replay {rang:.1f} deg")
    seq_live = [MODES.get(m, str(m)) for m in dedup(live_modes)]
    seq_rep = [MODES.get(m, str(m)) for m in dedup(rep_modes)]
    problems = []
    in_span = sum(1 for t in wakes if anchor <= t <= vt[-1] + P)
    if compared < in_span - 1:
        problems.append(f"only {compared} of the {in_span} live cycles during the playback had a replay cycle")
    if seq_live != seq_rep:
        problems.append(f"mode sequence live {seq_live} != replay {seq_rep}")
    if beyond_unexplained > a.max_unexplained * compared:
        problems.append(f"{beyond_unexplained} of {compared} cycles differ by more than one step with no timing "
                        f"difference (at most {a.max_unexplained:.0%}): {examples}")
    if rs.get("frames_in") != len(vehicle) + 1:
        problems.append(f"the project's reader took {rs.get('frames_in')} frames from {replay_in}, which holds "
                        f"{len(vehicle) + 1}")
    result = {
        "live_cycles": len(live), "compared": compared, "angle_identical": same, "angle_within_one_step": within,
        "angle_beyond_step_timing_explained": beyond_explained, "angle_beyond_step_unexplained": beyond_unexplained,
        "max_angle_diff_deg": round(max_diff, 3), "cycles_mode_differs": mode_diff,
        "cycles_timing_disturbed": sum(disturbed), "mode_sequence_live": seq_live, "mode_sequence_replay": seq_rep,
        "anchor_s": anchor, "replay_frames_in": rs.get("frames_in"), "replay_frames_ignored": rs.get("frames_ignored"),
        "replay_frames_rejected": rs.get("frames_rejected"), "pass": not problems, "problems": problems,
    }
    with open(os.path.join(a.out, "compare.json"), "w", encoding="utf-8") as f:
        json.dump(result, f, indent=2)
        f.write("\n")
    print(f"live vs replay: {compared} cycles compared; angle identical {same}, within one 0.1 deg step {within}, "
          f"beyond it {beyond_explained} (after a timing difference) + {beyond_unexplained} (unexplained), max "
          f"{max_diff:.2f} deg; mode differs in {mode_diff} cycles; {sum(disturbed)} live cycles saw other frames or "
          f"woke > {a.jitter_ms} ms off the grid; mode sequence live {seq_live} / replay {seq_rep}")
    for p_ in problems:
        print(f"  FAIL: {p_}")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
