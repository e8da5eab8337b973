#!/usr/bin/python3
"""Reference check for the lane estimator's covariance, run live by estimator_scipy_test (Debian's SciPy).

Input: one case per line, whitespace-separated numbers:
  speed dt  A(64, row-major) b(8) q(8, diagonal)  Phi(64) Gamma(8)  sigma_gyro sigma_swa camera(4)  P(64)
where P is the C++ filter's covariance after its gyro and camera updates, run until it stopped changing with a
camera frame (both lines) every cycle. Here: Phi, Gamma again with scipy.linalg.expm of the augmented matrix;
Q = q dt + Gamma sigma_swa^2 Gamma'; the steady a-priori covariance from scipy.linalg.solve_discrete_are for the
joint measurement H = [c0..c3; r + b_r], R = diag(camera^2 / 2, sigma_gyro^2); the a-posteriori one from it.
Output per case: "speed rel_phi rel_gamma rel_p", rel_p = max |P_cpp - P_ref|_ij / sqrt(P_ref_ii P_ref_jj).
"""
import sys

import numpy as np
import scipy.linalg as sl

N = 8


def main(path):
    for line in open(path):
        x = [float(t) for t in line.split()]
        if not x:
            continue
        speed, dt = x[0], x[1]
        i = 2
        A = np.array(x[i:i + 64]).reshape(N, N); i += 64
        b = np.array(x[i:i + 8]).reshape(N, 1); i += 8
        q = np.diag(x[i:i + 8]); i += 8
        Phi = np.array(x[i:i + 64]).reshape(N, N); i += 64
        Gamma = np.array(x[i:i + 8]).reshape(N, 1); i += 8
        s_gyro, s_swa = x[i:i + 2]; i += 2
        cam = np.array(x[i:i + 4]); i += 4
        P = np.array(x[i:i + 64]).reshape(N, N); i += 64
        assert i == len(x), f"{speed}: {len(x)} numbers, expected {i}"

        M = np.zeros((N + 1, N + 1))
        M[:N, :N] = A * dt
        M[:N, N:] = b * dt
        E = sl.expm(M)
        Phi_ref, Gamma_ref = E[:N, :N], E[:N, N:]
        rel_phi = np.max(np.abs(Phi - Phi_ref)) / np.max(np.abs(Phi_ref))
        rel_gamma = np.max(np.abs(Gamma - Gamma_ref)) / np.max(np.abs(Gamma_ref))

        Q = q * dt + Gamma_ref @ Gamma_ref.T * s_swa ** 2
        H = np.zeros((5, N))
        H[:4, :4] = np.eye(4)
        H[4, 5] = 1.0
        H[4, 6] = 1.0
        R = np.diag(np.concatenate([cam ** 2 / 2.0, [s_gyro ** 2]]))
        Pm = sl.solve_discrete_are(Phi_ref.T, H.T, Q, R)
        S = H @ Pm @ H.T + R
        Pp = Pm - Pm @ H.T @ np.linalg.solve(S, H @ Pm)
        d = np.sqrt(np.outer(np.diag(Pp), np.diag(Pp)))
        rel_p = np.max(np.abs(P - Pp) / d)
        print(f"{speed!r} {rel_phi:.3e} {rel_gamma:.3e} {rel_p:.3e}")


if __name__ == "__main__":
    main(sys.argv[1])
