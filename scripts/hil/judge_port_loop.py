#!/usr/bin/python3
"""Judges one closed-loop HIL run on a car port (the folder 35-port-closed-loop.sh left) on the host.

  judge_port_loop.py RUN_DIR --latctl BIN --vehicle F.toml --port P.toml [--max-factor 2]
                     [--max-missed-fraction F] [--json OUT] [--header]

A car's bus carries no LATCTL_STATUS, so the verdict comes from the plant's summary, the firmware's exit statistics
and the command frames on the wire:
  - the plant ran the whole scenario against a controller it found on the bus, and accepted a command in at least
    1 - --max-missed-fraction of its cycles (default 1 %, in the VM 5 %, as for latctl's own matrix), none rejected
    (Toyota's sum) and no counter error;
  - latctl-fw rejected no frame of the simulated car, its TX guard replaced no frame, it was ACTIVE for at least
    half of the scenario, and it stopped on the signal;
  - tracking within --max-factor of `latctl sim --port` of the same scenario and seed, run here on the host: max |e|
    and rms e against the true road, both from the runs' own summary.json;
  - every STEERING_LKA frame on the powertrain bus (candump -l log), decoded here from opendbc's layout (0x2E4, 5
    bytes: STEER_REQUEST bit 0, COUNTER bits 1-6, SET_ME_1 bit 7 of byte 0; STEER_TORQUE_CMD a big-endian int16 in
    bytes 1-2; LKA_STATE byte 3; CHECKSUM byte 4) and held to the facts, not to the firmware's arithmetic: Toyota's
    checksum (id high + id low + length + bytes 0-3, mod 256), the counter one step on per frame (mod 64),
    SET_ME_1 = 1, |torque| <= [tx.limits] max of the port file, a growing |torque| by at most rate_up_per_frame and a
    falling one by at most rate_down_per_frame (through zero: down to 0, then up), no torque without the request
    bit, about one frame per firmware cycle, and the last frame released (request off, torque 0).
Prints one markdown row and the reasons for any failure; exit 0 pass, 1 fail, 2 missing evidence.
"""

import argparse
import os
import subprocess
import sys
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from judge_lib import add_common_arguments, load, ratio, report, run_env  # noqa: E402

LKA_ID = 0x2E4
LKA_LEN = 5


def port_limits(port_path):
    try:
        with open(port_path, "rb") as f:
            doc = tomllib.load(f)
        lim = doc["tx"]["limits"]
        return {k: float(lim[k]) for k in ("max", "rate_up_per_frame", "rate_down_per_frame")}
    except (OSError, KeyError, ValueError, tomllib.TOMLDecodeError) as e:
        sys.exit(f"judge: {port_path}: cannot read [tx.limits] max, rate_up_per_frame, rate_down_per_frame: {e}")


def lka_frames(candump_log, iface):
    """(t, bytes) of every STEERING_LKA frame on `iface`, in log order."""
    out = []
    with open(candump_log, encoding="utf-8", errors="replace") as f:
        for n, line in enumerate(f, 1):
            parts = line.split()
            if len(parts) != 3 or parts[1] != iface or "#" not in parts[2]:
                continue
            can_id, _, data = parts[2].partition("#")
            if int(can_id, 16) != LKA_ID or len(can_id) > 3:
                continue
            try:
                out.append((float(parts[0].strip("()")), bytes.fromhex(data)))
            except ValueError:
                sys.exit(f"judge: {candump_log}:{n}: not a candump -l frame: {line.strip()}")
    return out


def audit_lka(frames, lim):
    """Problems of the STEERING_LKA stream (at most a few examples per rule) and its counts."""
    problems, counts = [], {"frames": len(frames), "requesting": 0, "max_abs_torque": 0}
    last_counter, last_torque = None, 0
    for i, (t, b) in enumerate(frames):
        where = f"frame {i} (t {t:.3f})"
        if len(b) != LKA_LEN:
            problems.append(f"{where}: {len(b)} bytes, not {LKA_LEN}")
            continue
        if (0x02 + 0xE4 + LKA_LEN + sum(b[:4])) & 0xFF != b[4]:
            problems.append(f"{where}: checksum 0x{b[4]:02x} is not Toyota's sum")
        request = b[0] & 1
        counter = (b[0] >> 1) & 0x3F
        torque = int.from_bytes(b[1:3], "big", signed=True)
        if not (b[0] >> 7) & 1:
            problems.append(f"{where}: SET_ME_1 is 0")
        if last_counter is not None and counter != (last_counter + 1) % 64:
            problems.append(f"{where}: counter {counter} after {last_counter}")
        last_counter = counter
        counts["requesting"] += request
        counts["max_abs_torque"] = max(counts["max_abs_torque"], abs(torque))
        if abs(torque) > lim["max"]:
            problems.append(f"{where}: |torque| {abs(torque)} > {lim['max']:.0f}")
        if not request and torque != 0:
            problems.append(f"{where}: torque {torque} without the request bit")
        if (torque > 0 > last_torque) or (torque < 0 < last_torque):  # through zero: down to 0, then up
            if abs(last_torque) > lim["rate_down_per_frame"] or abs(torque) > lim["rate_up_per_frame"]:
                problems.append(f"{where}: {last_torque} -> {torque} crosses zero faster than the rates allow")
        else:
            step = abs(torque) - abs(last_torque)
            if step > lim["rate_up_per_frame"] or -step > lim["rate_down_per_frame"]:
                problems.append(f"{where}: {last_torque} -> {torque} ({step:+d} in |torque|) beyond the rates "
                                f"+{lim['rate_up_per_frame']:.0f} / -{lim['rate_down_per_frame']:.0f}")
        last_torque = torque
    if frames:
        b = frames[-1][1]
        if len(b) == LKA_LEN and (b[0] & 1 or int.from_bytes(b[1:3], "big", signed=True) != 0):
            problems.append("the last STEERING_LKA frame still requests or carries torque: no release")
    if len(problems) > 8:
        problems = problems[:8] + [f"... {len(problems) - 8} more"]
    return problems, counts


def sil_summary(latctl, vehicle, port, scenario, seed, out):
    cmd = [latctl, "sim", "--vehicle", vehicle, "--port", port, "--scenario", scenario, "--seed", str(seed),
           "--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 1):  # 1: the SIL run itself broke a limit; still a reference, reported below
        sys.exit(f"judge: {' '.join(cmd)} exited {p.returncode}: {p.stderr.strip()}")
    return load(os.path.join(out, "summary.json"))


def judge(args):
    d = args.run_dir
    for p in ("plant/summary.json", "fw-stats.json", "candump.log", "run.env"):
        if not os.path.exists(os.path.join(d, p)):
            print(f"judge: {d}/{p} missing", file=sys.stderr)
            return 2, None
    hil = load(os.path.join(d, "plant/summary.json"))
    fs = load(os.path.join(d, "fw-stats.json"))
    env = run_env(os.path.join(d, "run.env"))
    lim = port_limits(args.port)
    if args.max_missed_fraction is None:
        args.max_missed_fraction = 0.05 if env.get("in_vm") == "1" else 0.01
    scenario, seed = hil["scenario"], hil["seed"]
    sil = sil_summary(args.latctl, args.vehicle, args.port, scenario, seed, os.path.join(d, "sil"))
    hs, hm, sm = hil["stats"], hil["metrics"], sil["metrics"]
    problems = []

    if hs["controller_missing"] or hs["stopped_early"]:
        problems.append(f"the plant did not run the whole scenario (controller_missing={hs['controller_missing']}, "
                        f"stopped_early={hs['stopped_early']})")
    cmd_fraction = hs["eps_commands_accepted"] / max(hs["cycles"], 1)
    if cmd_fraction < 1.0 - args.max_missed_fraction:
        problems.append(f"the plant accepted {hs['eps_commands_accepted']} commands in {hs['cycles']} cycles "
                        f"({cmd_fraction:.3f} < {1.0 - args.max_missed_fraction:.3f})")
    if hs["eps_commands_rejected"] or hs["eps_counter_errors"]:
        problems.append(f"the plant rejected {hs['eps_commands_rejected']} commands and saw "
                        f"{hs['eps_counter_errors']} counter errors")
    if fs["rx"]["rejected"]:
        problems.append(f"latctl-fw rejected {fs['rx']['rejected']} frames of the simulated car: {fs['rx']}")
    if fs["tx_guard"]["interventions"]:
        problems.append(f"latctl-fw's TX guard replaced {fs['tx_guard']['interventions']} frames: {fs['tx_guard']}")
    if fs.get("stop_reason") != "signal":
        problems.append(f"latctl-fw stopped on '{fs.get('stop_reason')}', not on the signal")
    active_s = fs["time_in_mode_s"]["ACTIVE"]
    if active_s < 0.5 * hil["duration_s"]:
        problems.append(f"latctl-fw was ACTIVE for {active_s:.2f} s of the {hil['duration_s']} s scenario "
                        f"(time in mode {fs['time_in_mode_s']})")
    f_max = ratio(hm["max_abs_lateral_error_m"], sm["max_abs_lateral_error_m"])
    f_rms = ratio(hm["rms_lateral_error_m"], sm["rms_lateral_error_m"])
    for name, f in (("max |e|", f_max), ("rms e", f_rms)):
        if f > args.max_factor:
            problems.append(f"{name}: HIL/SIL = {f:.3f} > {args.max_factor}")
    frames = lka_frames(os.path.join(d, "candump.log"), env.get("pt", "vcan0"))
    wire, counts = audit_lka(frames, lim)
    problems += [f"STEERING_LKA on the wire: {p}" for p in wire]
    if not frames:
        problems.append("no STEERING_LKA frame in the candump -l log")
    elif abs(len(frames) - fs["cycles"]) > 0.02 * fs["cycles"] + 2:
        problems.append(f"{len(frames)} STEERING_LKA frames for {fs['cycles']} firmware cycles (100 Hz: one each)")

    result = {
        "scenario": scenario, "seed": seed, "in_vm": env.get("in_vm"), "pass": not problems, "problems": problems,
        "limits": lim, "wire": counts, "time_in_mode_s": fs["time_in_mode_s"],
        "hil": {"max_abs_lateral_error_m": hm["max_abs_lateral_error_m"], "rms_lateral_error_m": hm["rms_lateral_error_m"]},
        "sil": {"max_abs_lateral_error_m": sm["max_abs_lateral_error_m"], "rms_lateral_error_m": sm["rms_lateral_error_m"],
                "active_fraction": sm["active_fraction"]},
        "factor_max": f_max, "factor_rms": f_rms,
        "fw": {"cycles": fs["cycles"], "missed_deadlines": fs["missed_deadlines"], "overruns": fs["overruns"],
               "wakeup_p99_us": fs["wakeup_latency_ns"]["p99"] / 1000, "rx": fs["rx"], "tx_guard": fs["tx_guard"]},
        "plant": {"cycles": hs["cycles"], "commands": hs["eps_commands_accepted"],
                  "max_command_gap_ms": hs["max_command_gap_ms"], "late_ticks": hs["late_ticks"]},
    }
    return (0 if not problems else 1), result


ROW_HEAD = ("| scenario | HIL max/rms e (m) | SIL max/rms e (m) | factor max/rms | STEERING_LKA frames / requesting / "
            "max abs torque | fw ACTIVE (s) | fw cycles/skipped | plant cmds/cycles | verdict |\n"
            "|---|---|---|---|---|---:|---|---|---|")


def row(r):
    h, s, w, fw, pl = r["hil"], r["sil"], r["wire"], r["fw"], r["plant"]
    return (f"| {r['scenario']} | {h['max_abs_lateral_error_m']:.3f} / {h['rms_lateral_error_m']:.3f} | "
            f"{s['max_abs_lateral_error_m']:.3f} / {s['rms_lateral_error_m']:.3f} | {r['factor_max']:.2f} / "
            f"{r['factor_rms']:.2f} | {w['frames']} / {w['requesting']} / {w['max_abs_torque']} | "
            f"{r['time_in_mode_s']['ACTIVE']:.2f} | {fw['cycles']}/{fw['missed_deadlines']} | "
            f"{pl['commands']}/{pl['cycles']} | {'pass' if r['pass'] else 'FAIL'} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_common_arguments(ap)
    ap.add_argument("--port", required=True)
    args = ap.parse_args()
    rc, result = judge(args)
    if result is None:
        return rc
    report(args, result, ROW_HEAD, row)
    return rc


if __name__ == "__main__":
    sys.exit(main())
