#!/usr/bin/python3
"""The host's half of the service VM's SIGTERM check: in the candump -L log taken in the guest while
`systemctl stop latctl-fw` ended a steering run, the firmware's last STEERING_COMMAND must be the release.

  release_check.py CANDUMP.log

Shares no code with the firmware: python-can reads the log, the fields come from dbc/latctl.dbc's layout written out
again here (STEERING_COMMAND 0x200, 4 bytes: CHECKSUM 0|8 = CRC-8/SAE-J1850 over id low, id high, bytes 1..3;
COUNTER 8|4; STEER_REQUEST 12|1; STEER_ANGLE_CMD 16|16 signed x0.1 deg). Required:
  - the firmware was steering: commands with the request bit set, the last of them just before the end;
  - the last command has the request bit off, a valid checksum, the next counter, and the angle of the one before
    (released where it was, not snapped to 0);
  - it is the only command with the request bit off after the steering ones.
Exit 0 and a one-line summary when all hold; 1 naming what does not.
"""

import sys

import can

STEERING_COMMAND = 0x200


def crc8_sae_j1850(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def decode(msg):
    d = bytes(msg.data)
    if len(d) != 4:
        raise ValueError(f"STEERING_COMMAND with {len(d)} bytes at {msg.timestamp}")
    crc_ok = d[0] == crc8_sae_j1850([STEERING_COMMAND & 0xFF, STEERING_COMMAND >> 8, d[1], d[2], d[3]])
    angle = int.from_bytes(d[2:4], "little", signed=True) * 0.1
    return {"t": msg.timestamp, "crc_ok": crc_ok, "counter": d[1] & 0x0F, "request": bool(d[1] & 0x10), "angle": angle}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    cmds = [decode(m) for m in can.CanutilsLogReader(sys.argv[1])
            if m.arbitration_id == STEERING_COMMAND and not m.is_extended_id]
    problems = []
    steering = [i for i, c in enumerate(cmds) if c["request"]]
    if not steering:
        sys.exit(f"FAIL: none of the {len(cmds)} STEERING_COMMAND frames has the request bit set: it never steered")
    last_on = steering[-1]
    tail = cmds[last_on + 1:]
    if len(tail) != 1:
        problems.append(f"{len(tail)} commands after the last steering one (want exactly the release)")
    if not tail:
        sys.exit("FAIL: " + "; ".join(problems))
    before, release = cmds[last_on], tail[-1]
    if release["request"]:
        problems.append("the last command has the request bit set")
    if not release["crc_ok"]:
        problems.append("the last command's checksum is wrong")
    if not all(c["crc_ok"] for c in cmds):
        problems.append(f"{sum(not c['crc_ok'] for c in cmds)} commands with a wrong checksum")
    if release["counter"] != (before["counter"] + 1) % 16:
        problems.append(f"counter {release['counter']} after {before['counter']}")
    if abs(release["angle"] - before["angle"]) > 1e-9:
        problems.append(f"released at {release['angle']:.1f} deg, steering was at {before['angle']:.1f} deg")
    if problems:
        sys.exit("FAIL: " + "; ".join(problems))
    print(f"{len(cmds)} STEERING_COMMAND frames, {len(steering)} with the request bit set; the last, "
          f"{release['t'] - before['t']:.3f} s after the last steering one, has it off (counter {before['counter']} -> "
          f"{release['counter']}, angle held at {release['angle']:.1f} deg, checksum valid)")


if __name__ == "__main__":
    main()
