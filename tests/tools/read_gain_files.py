#!/usr/bin/python3
"""Independent reader for `latctl gaingen` outputs, used by gaingen_cli_test: parses the binary table with
struct and checks its CRC with zlib.crc32 (not the project's CRC code), then compares it with the CSV. Given the
vehicle TOML as well, it computes the table's input hash itself (tomllib, the canonical text of
docs/gain-table.md, FNV-1a 64) and requires the binary to carry exactly that hash and [lqr] period_s.

Usage: read_gain_files.py TABLE.bin GAINS.csv [VEHICLE.toml]
       -> prints "OK <entries> <hash hex> <period>" or exits non-zero.
"""
import csv
import math
import struct
import sys
import tomllib
import zlib


def fnv1a64(data):
    h = 0xCBF29CE484222325
    for b in data:
        h ^= b
        h = (h * 0x100000001B3) % (1 << 64)
    return h


def canonical_inputs(path, version):
    """The canonical text, written from the documented rule (not from the C++ code)."""
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    v, q = doc["vehicle"], doc["lqr"]
    rad = math.pi / 180.0
    lines = [f"latctl gain table inputs; blob format {version}"]
    fields = [
        ("mass_kg", v["mass_kg"]),
        ("yaw_inertia_kgm2", v["yaw_inertia_kgm2"]),
        ("cg_to_front_axle_m", v["cg_to_front_axle_m"]),
        ("cg_to_rear_axle_m", v["cg_to_rear_axle_m"]),
        ("cornering_stiffness_front_axle_n_per_rad", v["cornering_stiffness_front_axle_n_per_rad"]),
        ("cornering_stiffness_rear_axle_n_per_rad", v["cornering_stiffness_rear_axle_n_per_rad"]),
        ("steering_ratio", v["steering_ratio"]),
        ("max_steering_wheel_angle_rad", float(v["max_steering_wheel_angle_deg"]) * rad),
        ("max_steering_wheel_rate_rad_s", float(v["max_steering_wheel_rate_deg_s"]) * rad),
        ("period_s", q["period_s"]),
        ("q0", q["q"][0]), ("q1", q["q"][1]), ("q2", q["q"][2]), ("q3", q["q"][3]),
        ("r", q["r"]),
        ("r_speed_exponent", q.get("r_speed_exponent", 0.0)),
        ("r_reference_speed_mps", q.get("r_reference_speed_mps", 0.0)),
        ("speed_min_mps", q["speed_min_mps"]),
        ("speed_max_mps", q["speed_max_mps"]),
        ("speed_step_mps", q["speed_step_mps"]),
    ]
    lines += [f"{k}={'%.17g' % float(x)}" for k, x in fields]
    lines.append(f"discretization={q['discretization']}")
    return ("\n".join(lines) + "\n").encode(), float(q["period_s"])


def main(bin_path, csv_path, vehicle_path=None):
    data = open(bin_path, "rb").read()
    magic, version, n, input_hash, period = struct.unpack_from("<8sIIQd", data, 0)
    if magic != b"LATCTLGT":
        sys.exit(f"bad magic {magic!r}")
    if version != 2:
        sys.exit(f"bad version {version}")
    expected = 32 + 40 * n + 4
    if len(data) != expected:
        sys.exit(f"size {len(data)} != {expected} for {n} entries")
    (crc,) = struct.unpack_from("<I", data, len(data) - 4)
    if zlib.crc32(data[:-4]) != crc:
        sys.exit(f"crc {crc:#010x} != zlib {zlib.crc32(data[:-4]):#010x}")
    speeds = struct.unpack_from(f"<{n}d", data, 32)
    gains = struct.unpack_from(f"<{4 * n}d", data, 32 + 8 * n)

    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    if rows[0] != ["speed_mps", "k_ed", "k_ed_dot", "k_ephi", "k_ephi_dot"]:
        sys.exit(f"csv header {rows[0]}")
    if len(rows) - 1 != n:
        sys.exit(f"csv has {len(rows) - 1} rows, binary {n}")
    for i, row in enumerate(rows[1:]):
        vals = [float(t) for t in row]
        # %.17g round-trips: the CSV text must parse to the very same doubles as the binary.
        if vals[0] != speeds[i] or vals[1:] != list(gains[4 * i:4 * i + 4]):
            sys.exit(f"row {i}: csv {vals} != binary {speeds[i]} {gains[4 * i:4 * i + 4]}")
        if not all(math.isfinite(v) for v in vals):
            sys.exit(f"row {i}: non-finite")
    if vehicle_path is not None:
        text, lqr_period = canonical_inputs(vehicle_path, version)
        if fnv1a64(text) != input_hash:
            sys.exit(f"input hash {input_hash:016x} != {fnv1a64(text):016x} of the canonical text:\n{text.decode()}")
        if period != lqr_period:
            sys.exit(f"period {period!r} != [lqr] period_s {lqr_period!r}")
    print(f"OK {n} {input_hash:016x} {period!r}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
