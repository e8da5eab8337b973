#!/usr/bin/python3
"""The SciPy side of bench_gain_table: solves the same gain grid as `latctl gaingen` in a Python loop
(discretise with scipy.linalg.expm or Apollo's Tustin, scipy.linalg.solve_discrete_are, K), timed with
time.process_time (CPU time, like the C++ side's ratio) over several repetitions.

  scipy_gain_grid.py CASES REPS K_OUT

CASES: first line "disc T r r_speed_exponent r_reference_speed_mps q0 q1 q2 q3", then one line per grid speed:
"speed A(16 row-major) B(4)". The input weight at each speed is the [lqr] schedule R(v) = r (1 + (v / v_ref)^n),
computed here from the formula (n = 0: constant R = r), the same problem the gain table solves.
Output on stdout: "scipy_grid_cpu_seconds min=<s> median=<s> reps=<n> entries=<n>"; K_OUT gets one line per speed,
"speed k0 k1 k2 k3", which the caller compares with its own K before it reports a ratio.
"""
import statistics
import sys
import time

import numpy as np
import scipy.linalg as sl


def r_at(r, exponent, v_ref, v):
    return r * (1.0 + (v / v_ref) ** exponent) if exponent > 0.0 else r


def solve_grid(disc, T, Q, r_schedule, cases):
    ks = []
    I = np.eye(4)
    for v, A, B in cases:
        R = np.array([[r_at(*r_schedule, v)]])
        if disc == "zoh":
            M = np.zeros((5, 5))
            M[:4, :4] = A * T
            M[:4, 4:] = B * T
            E = sl.expm(M)
            Ad, Bd = E[:4, :4], E[:4, 4:]
        else:
            Ad = np.linalg.solve(I - T / 2 * A, I + T / 2 * A)
            Bd = B * T
        P = sl.solve_discrete_are(Ad, Bd, Q, R)
        ks.append(np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad).ravel())
    return ks


def main(path, reps, k_out):
    lines = open(path).read().split("\n")
    head = lines[0].split()
    disc, T = head[0], float(head[1])
    r_schedule = (float(head[2]), float(head[3]), float(head[4]))
    Q = np.diag([float(x) for x in head[5:9]])
    cases = []
    for line in lines[1:]:
        if not line.strip():
            continue
        x = [float(t) for t in line.split()]
        cases.append((x[0], np.array(x[1:17]).reshape(4, 4), np.array(x[17:21]).reshape(4, 1)))
    times = []
    ks = None
    for _ in range(reps):
        t0 = time.process_time()
        ks = solve_grid(disc, T, Q, r_schedule, cases)
        times.append(time.process_time() - t0)
    with open(k_out, "w") as f:
        for (v, _, _), k in zip(cases, ks):
            f.write(f"{v!r} " + " ".join(repr(float(x)) for x in k) + "\n")
    print(f"scipy_grid_cpu_seconds min={min(times):.6e} median={statistics.median(times):.6e} reps={reps} "
          f"entries={len(cases)}")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3])
