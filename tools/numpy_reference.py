#!/usr/bin/env python3
"""An independent numpy implementation of helictl's paper scenario, sampled-data RK4.

Written from the equations of docs/derivation.md (not from the Rust code) for two uses:

* a second formulation that `tests/numpy_reference.rs` compares with `helictl run` step by
  step (same plant, same controller, same zero-order-hold semantics);
* the "numpy implementation" that `cargo bench` measures in the same run, so that the speed
  ratios of the README are ratios to a baseline measured on the same machine.

Only the paper's configuration: Table 1 plant with the simplified force f = [0, 0, -T_M],
helix reference, sinusoidal d1 and d2, the BLF controller (or the quadratic baseline),
ideal sensors and actuators, controller sampled at every RK4 step (1 kHz by default).

    python3 tools/numpy_reference.py --horizon 60 --step 0.001 --out ref.csv [--baseline]
"""

import argparse
import csv
import sys
import time

import numpy as np

# Table 1 and Section 5 (scenarios/paper.toml).
M = 8.0
J = np.array([0.26, 0.35, 0.29])
C_MA, C_MB, C_MQ, D_MQ = 107.0, 199.0, 0.0044, 0.6304
Z_M, X_T, Z_T = 0.284, 0.915, 0.104
G = 9.81
E3 = np.array([0.0, 0.0, 1.0])
BETA1 = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # w x e3 = BETA1 w

K = [0.0056, 0.42, 0.22, 0.059, 3.5, 3.3]
EPS = [1.0, 1.0, 1.0, 1.0, 0.5, 0.08, 0.02]
LAM = [0.06, 0.004, 0.025, 0.04]
L1 = L2 = 200.0
KB1, KB2, KB3, KB4 = (np.full(3, v) for v in (10.0, 2.4, 3.8, 13.0))
KB5, KB6 = 0.25, 0.24


def reference(t):
    """Helix P_d and derivatives 0..4, yaw psi_d and derivatives 0..2."""
    r, w, vz = 10.0, 0.2, 0.1
    s, c = np.sin(w * t), np.cos(w * t)
    p = [
        np.array([r * c, r * s, 5.0 + vz * t]),
        np.array([-r * w * s, r * w * c, vz]),
        np.array([-r * w**2 * c, -r * w**2 * s, 0.0]),
        np.array([r * w**3 * s, -r * w**3 * c, 0.0]),
        np.array([r * w**4 * c, r * w**4 * s, 0.0]),
    ]
    a, wy = 0.1, 0.1
    psi = [a * np.sin(wy * t), a * wy * np.cos(wy * t), -a * wy**2 * np.sin(wy * t)]
    return p, psi


def disturbances(t):
    d1 = np.array([1.5 * np.sin(0.5 * t), 0.8 * np.sin(0.4 * t), 1.3 * np.sin(0.6 * t)])
    d2 = np.array([0.5 * np.sin(0.45 * t), 0.6 * np.sin(0.5 * t), 0.6 * np.sin(0.4 * t)])
    return d1, d2


def rotation(phi, theta, psi):
    """R = Rz(psi) Ry(theta) Rx(phi), body to earth, z down."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    rz = np.array([[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]])
    return rz @ ry @ rx


def euler_matrix(phi, theta):
    """H with d(phi, theta, psi)/dt = H w."""
    cf, sf, ct, tt = np.cos(phi), np.sin(phi), np.cos(theta), np.tan(theta)
    return np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])


def skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def main_rotor_torque(tm):
    return C_MQ * max(tm, 0.0) ** 1.5 + D_MQ


def rotor_inputs(tm, tau):
    """Inverse of Eq. (3): (T_T, a, b) giving moment tau at thrust tm."""
    tt = (tau[2] + main_rotor_torque(tm)) / X_T
    a = tau[1] / (Z_M * tm + C_MA)
    b = (tau[0] + Z_T * tt) / (Z_M * tm + C_MB)
    return tt, a, b


def rotor_moment(tm, tt, a, b):
    """Eq. (3)."""
    return np.array(
        [Z_M * b * tm - Z_T * tt + C_MB * b, Z_M * a * tm + C_MA * a, X_T * tt - main_rotor_torque(tm)]
    )


class Controller:
    """Steps 1-6 with the observers of Eq. (7), (9); BLF or quadratic weights."""

    def __init__(self, blf):
        self.blf = blf

    def weights(self, e, kb):
        if self.blf:
            gap = kb * kb - e * e
            if np.any(gap <= 0.0):
                raise RuntimeError("barrier reached")
            return 1.0 / gap, gap
        return 1.0 / (kb * kb), kb * kb

    def signals(self, y, t, init=False):
        pos, vel, att, w = y[0:3], y[3:6], y[6:9], y[9:12]
        tm, tm1 = y[12], y[13]
        ctrl = y[14:30].copy()
        p, psi = reference(t)
        phi, theta, _ = att
        r = rotation(*att)
        h = euler_matrix(phi, theta)
        h3 = h[2]
        x1 = pos - p[0]
        x2 = vel - p[1]
        x3 = G * E3 - tm / M * r @ E3 - p[2]
        x4 = -tm1 / M * r @ E3 - tm / M * r @ np.cross(w, E3) - p[3]
        x5 = att[2] - psi[0]
        x6 = h3 @ w - psi[1]
        jw = J * w
        mgain = tm / M * r @ BETA1 @ np.diag(1.0 / J)  # (T_M/m) R beta1 J^-1
        f1 = (
            mgain @ np.cross(w, jw)
            - 2.0 * tm1 / M * r @ np.cross(w, E3)
            - tm / M * r @ np.cross(w, np.cross(w, E3))
            - p[4]
        )
        rates = h @ w
        ct, st, cf, sf = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
        dh3 = np.array(
            [0.0, cf * rates[0] / ct + sf * st * rates[1] / ct**2, -sf * rates[0] / ct + cf * st * rates[1] / ct**2]
        )
        f2 = -h3 @ (np.cross(w, jw) / J) + dh3 @ w - psi[2]
        n = h3 / J

        if init:
            ctrl[0:3] = -L1 * x2
            ctrl[3:6] = -L2 * jw
        d1_hat = ctrl[0:3] + L1 * x2
        d2_hat = ctrl[3:6] + L2 * jw

        c1, a1 = self.weights(x1, KB1)
        alpha1 = -K[0] * a1 * x1 - EPS[0] / 2 * c1 * x1
        if init:
            ctrl[6:9] = alpha1
        g2 = ctrl[6:9] - alpha1
        e2 = x2 - ctrl[6:9]
        c2, a2 = self.weights(e2, KB2)
        alpha2 = -K[1] * a2 * e2 - a2 * c1 * x1 - (EPS[1] + EPS[2]) / 2 * c2 * e2 - d1_hat - g2 / LAM[0]
        if init:
            ctrl[9:12] = alpha2
        g3 = ctrl[9:12] - alpha2
        e3 = x3 - ctrl[9:12]
        c3, a3 = self.weights(e3, KB3)
        alpha3 = -K[2] * a3 * e3 - a3 * c2 * e2 - EPS[3] / 2 * c3 * e3 - g3 / LAM[1]
        if init:
            ctrl[12:15] = alpha3
        g4 = ctrl[12:15] - alpha3
        e4 = x4 - ctrl[12:15]
        c4, a4 = self.weights(e4, KB4)
        u1 = -K[3] * a4 * e4 - a4 * c3 * e3 - EPS[4] / 2 * mgain @ (mgain.T @ (c4 * e4)) + mgain @ d2_hat - g4 / LAM[2]
        c5, a5 = self.weights(np.array([x5]), np.array([KB5]))
        alpha5 = -K[4] * a5[0] * x5 - EPS[5] * c5[0] * x5
        if init:
            ctrl[15] = alpha5
        g6 = ctrl[15] - alpha5
        e6 = x6 - ctrl[15]
        c6, a6 = self.weights(np.array([e6]), np.array([KB6]))
        u2 = -K[5] * a6[0] * e6 - c5[0] * a6[0] * x5 - EPS[6] / 2 * c6[0] * (n @ n) * e6 - n @ d2_hat - g6 / LAM[3]

        # Decoupling inverse of Eq. (6).
        v = M * r.T @ (u1 - f1)
        wx, wy = v[1] / tm, -v[0] / tm
        wz = (ct * (u2 - f2) - sf * wy) / cf
        command = (-v[2], J * np.array([wx, wy, wz]))
        return {
            "ctrl": ctrl,
            "command": command,
            "x3": x3,
            "d1_hat": d1_hat,
            "d2_hat": d2_hat,
            "gammas": (g2, g3, g4, g6),
            "r": r,
            "h": h,
            "jw": jw,
        }

    def initial(self, y):
        y = y.copy()
        y[14:30] = self.signals(y, 0.0, init=True)["ctrl"]
        return y


def derivative(ctl, t, y, hold):
    """Closed-loop right-hand side with the held command [T_M2, tau]."""
    s = ctl.signals(y, t)
    tm2, tau_cmd = hold
    vel, w, tm, tm1 = y[3:6], y[9:12], y[12], y[13]
    tau = rotor_moment(tm, *rotor_inputs(tm, tau_cmd))
    d1, d2 = disturbances(t)
    dy = np.zeros(30)
    dy[0:3] = vel
    dy[3:6] = G * E3 - tm / M * s["r"] @ E3 + d1
    dy[6:9] = s["h"] @ w
    dy[9:12] = (-np.cross(w, s["jw"]) + tau + d2) / J
    dy[12], dy[13] = tm1, tm2
    g2, g3, g4, g6 = s["gammas"]
    dy[14:17] = -L1 * (s["x3"] + s["d1_hat"])
    dy[17:20] = -L2 * (-np.cross(w, s["jw"]) + tau_cmd + s["d2_hat"])
    dy[20:23], dy[23:26], dy[26:29], dy[29] = -g2 / LAM[0], -g3 / LAM[1], -g4 / LAM[2], -g6 / LAM[3]
    return dy


def simulate(blf, horizon, step, every):
    ctl = Controller(blf)
    y = np.zeros(30)
    y[0:3] = [2.0, 2.0, 1.5]
    y[6:9] = [0.0, 0.0, -0.1]
    y[12] = M * G
    y = ctl.initial(y)
    rows = []
    n = int(round(horizon / step))
    for k in range(n + 1):
        t = k * step
        hold = ctl.signals(y, t)["command"]
        if k % every == 0:
            rows.append([t, *y[0:14], hold[0], *hold[1]])
        if k == n:
            break
        k1 = derivative(ctl, t, y, hold)
        k2 = derivative(ctl, t + step / 2, y + step / 2 * k1, hold)
        k3 = derivative(ctl, t + step / 2, y + step / 2 * k2, hold)
        k4 = derivative(ctl, (k + 1) * step, y + step * k3, hold)
        y = y + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return rows


HEADER = [
    "t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "phi_rad", "theta_rad",
    "psi_rad", "p_rad_s", "q_rad_s", "r_rad_s", "T_M_N", "T_M1_N_per_s", "T_M2_N_per_s2",
    "tau_x_n_m", "tau_y_n_m", "tau_z_n_m",
]


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--horizon", type=float, default=60.0, help="final time, s")
    ap.add_argument("--step", type=float, default=0.001, help="RK4 step and controller period, s")
    ap.add_argument("--output-every", type=int, default=10, help="log every N steps")
    ap.add_argument("--baseline", action="store_true", help="quadratic weights instead of the BLF")
    ap.add_argument("--out", help="CSV file to write (none: print the run time only)")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    rows = simulate(not args.baseline, args.horizon, args.step, args.output_every)
    elapsed = time.perf_counter() - start
    if args.out:
        with open(args.out, "w", newline="") as f:
            out = csv.writer(f)
            out.writerow(HEADER)
            out.writerows([repr(float(v)) for v in row] for row in rows)
    print(f"numpy reference: {args.horizon} s simulated in {elapsed:.3f} s", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
