#!/usr/bin/python3
"""Judges one closed-loop HIL run (the folder hil_closed_loop left) on the host.

  judge_closed_loop.py RUN_DIR --latctl BIN --vehicle F.toml --dbc dbc/latctl.dbc [--max-factor 2] [--json OUT]

Owns the verdict on a closed-loop run (docs/hil.md, "Closed loop"):
  - the plant ran the whole scenario against a controller it found on the bus (summary.json stats);
  - the firmware kept 100 Hz: its schedule holds the 10 ms grid exactly (cycles plus skipped deadlines cover its
    run time), and it skipped at most --max-missed-fraction of the deadlines (latctl-fw's exit statistics), the
    plant accepting at least 1 - that fraction of a command per cycle. Default 1 % on a real machine; 5 % in the
    TCG VM, where a deadline is skipped when the host did not run the emulated CPU (docs/hil.md has the numbers);
  - tracking within --max-factor of the SIL run of the same scenario and seed (`latctl sim`, run here on the host):
    max |e| and rms e against the true road, both from the runs' own summary.json;
  - limit_violations = 0 on the command stream as the firmware timed it (command_audit.py: every STEERING_COMMAND
    of its --tx-log against the limits at the speed it had, over its own cycle times, with the declared limits from
    the params.json beside --latctl's bin/); the plant-grid audit of the
    shared metrics (summary.json limit_violations) is reported beside it, not judged: on a jittery machine one plant
    tick can hold two firmware cycles' commands, which that audit counts as a double step;
  - the firmware stopped cleanly on SIGTERM: its last STEERING_COMMAND on the bus has the request bit off, read
    back from the candump -l log with the project's own decoder (`latctl dbc decode`).
Every verdict also says whether and why the firmware left ACTIVE while the plant ran (its LATCTL_STATUS mode and
fault bits, from --tx-log). With --void the run is an attempt the bus part repeated because the firmware left
ACTIVE on stale inputs (closed_loop.sh, hil_cl_stale_disengage): it passes when that disengage is what the firmware
must do, i.e. a stale-input fault bit set in that cycle and no frame rejected, the limits kept and the release
sent; tracking and timing are reported, not judged, since the machine (not the controller) broke the run.
Prints one markdown row and the reasons for any failure; exit 0 pass, 1 fail, 2 missing evidence.
"""

import argparse
import csv
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import command_audit  # noqa: E402
from judge_lib import add_common_arguments, load, ratio, report, run_env  # noqa: E402


def sil_summary(latctl, vehicle, scenario, seed, out):
    cmd = [latctl, "sim", "--vehicle", vehicle, "--scenario", scenario, "--seed", str(seed), "--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 1):  # 1: the SIL run itself broke a limit; still a reference, reported below
        sys.exit(f"judge: {' '.join(cmd)} exited {p.returncode}: {p.stderr.strip()}")
    return load(os.path.join(out, "summary.json"))


def last_command_request(latctl, dbc, log, out_csv):
    cmd = [latctl, "dbc", "decode", "--dbc", dbc, "--log", log, "--signals", "STEERING_COMMAND.STEER_REQUEST",
           "--csv", out_csv]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"judge: the project's reader failed on {log}: {' '.join(cmd)}: {p.stderr.strip()}")
    with open(out_csv, encoding="utf-8") as f:
        rows = [r for r in csv.DictReader(f) if r["signal"] == "STEER_REQUEST"]
    return (float(rows[-1]["value"]) if rows else None), len(rows)


# LATCTL_STATUS.FAULT_BITS, bit by bit (firmware/core/include/latctl/core/outputs.hpp, namespace fault_bit).
FAULT_BITS = ("speed_invalid", "yaw_rate_invalid", "eps_invalid", "request_invalid", "lane_left_invalid",
              "lane_right_invalid", "lane_degraded", "lane_lost", "time_invalid", "e2e_failure", "internal_non_finite",
              "eps_fault", "driver_override", "limit_active", "limit_conflict", "fault_latched")
# Bits that mean an input did not arrive in time, when no frame was rejected (the same set as closed_loop.sh).
STALE_INPUT_BITS = ("speed_invalid", "yaw_rate_invalid", "eps_invalid", "request_invalid", "lane_lost", "time_invalid")
MODES = ("OFF", "STANDBY", "ACTIVE", "RAMP_OUT", "FAULT")


def bit_names(bits):
    return [n for i, n in enumerate(FAULT_BITS) if (bits >> i) & 1]


def first_disengage(latctl, dbc, tx_log, out_csv, t0_s, wall_s):
    """The first cycle in which latctl-fw left ACTIVE within the scenario (t0_s .. t0_s + wall_s, its duration: after
    the plant's last tick the inputs go stale by design): {t_s, mode, fault_bits, faults}, or None."""
    cmd = [latctl, "dbc", "decode", "--dbc", dbc, "--log", tx_log, "--signals", "LATCTL_STATUS.MODE",
           "LATCTL_STATUS.FAULT_BITS", "--csv", out_csv]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"judge: the project's reader failed on {tx_log}: {' '.join(cmd)}: {p.stderr.strip()}")
    prev, mode, t_mode = None, None, None
    with open(out_csv, encoding="utf-8") as f:
        for r in csv.DictReader(f):
            if r["signal"] == "MODE":
                mode, t_mode = int(float(r["value"])), r["t"]
            elif r["signal"] == "FAULT_BITS" and r["t"] == t_mode:
                rel = float(r["t"]) - t0_s
                bits = int(float(r["value"]))
                if prev == 2 and mode != 2 and 0 <= rel < wall_s:
                    return {"t_s": round(rel, 3), "mode": MODES[mode] if mode < len(MODES) else str(mode),
                            "fault_bits": bits, "faults": bit_names(bits)}
                prev = mode
    return None


def judge(args):
    d = args.run_dir
    for p in ("plant/summary.json", "fw-stats.json", "fw-tx.log", "candump.log", "run.env"):
        if not os.path.exists(os.path.join(d, p)):
            print(f"judge: {d}/{p} missing", file=sys.stderr)
            return 2, None
    hil = load(os.path.join(d, "plant/summary.json"))
    fw = load(os.path.join(d, "fw-stats.json"))
    env = run_env(os.path.join(d, "run.env"))
    if args.max_missed_fraction is None:
        args.max_missed_fraction = 0.05 if env.get("in_vm") == "1" else 0.01
    min_command_fraction = 1.0 - args.max_missed_fraction
    scenario, seed = hil["scenario"], hil["seed"]
    sil = sil_summary(args.latctl, args.vehicle, scenario, seed, os.path.join(d, "sil"))
    hs, hm, sm, fs = hil["stats"], hil["metrics"], sil["metrics"], fw
    problems = []
    void = args.void
    disengage = first_disengage(args.latctl, args.dbc, os.path.join(d, "fw-tx.log"), os.path.join(d, "fw-status.csv"),
                                hs["start_unix_ns"] * 1e-9, hil["duration_s"])
    stale = disengage is not None and any(n in STALE_INPUT_BITS for n in disengage["faults"])
    if void and not stale:
        problems.append("a repeated attempt without a stale-input disengage: "
                        + (f"latctl-fw left ACTIVE at t = {disengage['t_s']} s with {disengage['faults']}"
                           if disengage else "latctl-fw never left ACTIVE while the plant ran"))

    if hs["controller_missing"] or hs["stopped_early"]:
        problems.append(f"the plant did not run the whole scenario (controller_missing={hs['controller_missing']}, "
                        f"stopped_early={hs['stopped_early']})")
    period_s = fs["period_ns"] * 1e-9
    deadlines = fs["cycles"] + fs["missed_deadlines"]
    expected = fs["duration_s"] / period_s
    if abs(deadlines - expected) > 2 and not void:
        problems.append(f"latctl-fw served {fs['cycles']} cycles + skipped {fs['missed_deadlines']} deadlines in "
                        f"{fs['duration_s']:.3f} s; 100 Hz means {expected:.0f}")
    missed_fraction = fs["missed_deadlines"] / max(deadlines, 1)
    if missed_fraction > args.max_missed_fraction and not void:
        problems.append(f"latctl-fw skipped {fs['missed_deadlines']} of {deadlines} deadlines "
                        f"({100 * missed_fraction:.2f} % > {100 * args.max_missed_fraction:.2f} %)")
    cmd_fraction = hs["eps_commands_accepted"] / max(hs["cycles"], 1)
    if cmd_fraction < min_command_fraction and not void:
        problems.append(f"the plant accepted {hs['eps_commands_accepted']} commands in {hs['cycles']} cycles "
                        f"({cmd_fraction:.3f} < {min_command_fraction:.3f})")
    if hs["eps_commands_rejected"] or hs["eps_counter_errors"]:
        problems.append(f"the plant rejected {hs['eps_commands_rejected']} commands and saw "
                        f"{hs['eps_counter_errors']} counter errors")
    if fs["rx"]["rejected"]:
        problems.append(f"latctl-fw rejected {fs['rx']['rejected']} frames of the plant: {fs['rx']}")
    try:
        audit = command_audit.audit(os.path.join(d, "fw-tx.log"), os.path.join(d, "candump.log"), args.vehicle,
                                    command_audit.params_beside(args.latctl))
    except (OSError, command_audit.AuditError) as e:
        sys.exit(f"judge: command audit: {e}")
    if audit["limit_violations"] != 0:
        problems.append(f"limit_violations = {audit['limit_violations']} on the firmware's command stream (must be 0): "
                        f"{audit['examples'][:3]}")
    f_max = ratio(hm["max_abs_lateral_error_m"], sm["max_abs_lateral_error_m"])
    f_rms = ratio(hm["rms_lateral_error_m"], sm["rms_lateral_error_m"])
    for name, f in (("max |e|", f_max), ("rms e", f_rms)):
        if (f is None or f > args.max_factor) and not void:
            problems.append(f"{name}: HIL/SIL = {f} > {args.max_factor}")
    request, n_cmd = last_command_request(args.latctl, args.dbc, os.path.join(d, "candump.log"),
                                          os.path.join(d, "candump-steer-request.csv"))
    if n_cmd == 0:
        problems.append("no STEERING_COMMAND in the candump -l log")
    elif request != 0:
        problems.append(f"the last STEERING_COMMAND on the bus still requests steering ({request}): no release")

    result = {
        "scenario": scenario, "seed": seed, "order": env.get("order"), "in_vm": env.get("in_vm"),
        "pass": not problems, "problems": problems, "void": void,
        # Where and why the firmware left ACTIVE while the plant ran (None: it stayed engaged).
        "disengage": disengage, "time_in_mode_s": fs.get("time_in_mode_s"),
        "hil": {"max_abs_lateral_error_m": hm["max_abs_lateral_error_m"], "rms_lateral_error_m": hm["rms_lateral_error_m"],
                "limit_violations": audit["limit_violations"], "plant_grid_limit_violations": hm["limit_violations"],
                "mode_sequence": hm["mode_sequence"]},
        "command_audit": audit,
        "sil": {"max_abs_lateral_error_m": sm["max_abs_lateral_error_m"], "rms_lateral_error_m": sm["rms_lateral_error_m"],
                "limit_violations": sm["limit_violations"], "mode_sequence": sm["mode_sequence"]},
        "factor_max": f_max, "factor_rms": f_rms,
        # Reported, not judged: the plant's first rows can precede the first LATCTL_STATUS it decodes (OFF).
        "mode_sequence_as_sil": hm["mode_sequence"] == sm["mode_sequence"],
        "fw": {"cycles": fs["cycles"], "missed_deadlines": fs["missed_deadlines"], "overruns": fs["overruns"],
               "duration_s": fs["duration_s"], "wakeup_p99_us": fs["wakeup_latency_ns"]["p99"] / 1000,
               "wakeup_max_us": fs["wakeup_latency_ns"]["max"] / 1000, "compute_p50_us": fs["compute_ns"]["p50"] / 1000,
               "rx": fs["rx"]},
        "plant": {"cycles": hs["cycles"], "commands": hs["eps_commands_accepted"],
                  "max_command_gap_ms": hs["max_command_gap_ms"], "late_ticks": hs["late_ticks"],
                  "wake_p99_us": hs["wake_latency"]["p99_us"], "tick_compute_p50_us": hs["tick_compute"]["p50_us"],
                  "send_lateness_p99_us": hs["send_lateness"]["p99_us"], "controller_wait_s": hs["controller_wait_s"]},
    }
    return (0 if not problems else 1), result


ROW_HEAD = ("| scenario | order | HIL max/rms e (m) | SIL max/rms e (m) | factor max/rms | violations (fw timing / plant grid) | fw cycles/"
            "skipped/overruns | fw wake p99/max (us) | plant cmds/cycles, max gap (ms) | verdict |\n"
            "|---|---|---|---|---|---:|---|---|---|---|")


def row(r):
    h, s, fw, pl = r["hil"], r["sil"], r["fw"], r["plant"]
    return (f"| {r['scenario']} | {r['order']} | {h['max_abs_lateral_error_m']:.3f} / {h['rms_lateral_error_m']:.3f} | "
            f"{s['max_abs_lateral_error_m']:.3f} / {s['rms_lateral_error_m']:.3f} | {r['factor_max']:.2f} / "
            f"{r['factor_rms']:.2f} | {h['limit_violations']} / {h['plant_grid_limit_violations']} | {fw['cycles']}/{fw['missed_deadlines']}/{fw['overruns']} | "
            f"{fw['wakeup_p99_us']:.0f} / {fw['wakeup_max_us']:.0f} | {pl['commands']}/{pl['cycles']}, "
            f"{pl['max_command_gap_ms']:.1f} | {verdict(r)} |")


def verdict(r):
    if r["void"]:
        return "void: stale inputs, fw reacted correctly" if r["pass"] else "FAIL (void attempt)"
    return "pass" if r["pass"] else "FAIL"


def disengage_line(r):
    g = r["disengage"]
    if g is None:
        return None
    return (f"latctl-fw left ACTIVE for {g['mode']} at t = {g['t_s']} s of the plant's run, fault bits "
            f"0x{g['fault_bits']:04x} ({', '.join(g['faults']) or 'none'}); time in mode {r['time_in_mode_s']}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_common_arguments(ap)
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--void", action="store_true", help="judge an attempt the bus part repeated (see above)")
    args = ap.parse_args()
    rc, result = judge(args)
    if result is None:
        return rc
    report(args, result, ROW_HEAD, row)
    line = disengage_line(result)
    if line and (result["problems"] or result["void"]):
        print(f"  {result['scenario']}: {line}")
    return rc


if __name__ == "__main__":
    sys.exit(main())
