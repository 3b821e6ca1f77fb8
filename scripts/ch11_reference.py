#!/usr/bin/env python3
# Usage: ch11_ball_mill --out DIR && python3 scripts/ch11_reference.py DIR (needs SciPy).
# The reference numbers of tests/test_ch11.cpp ("the exact solution") come from this script.
# Independent check of the Chapter 11 step cases (I, III): the plant (11.5) re-integrated with
# SciPy's solve_ivp (DOP853, rtol 1e-12), the integration split at every switch of a delayed
# input and at the exact delayed disturbance jumps, driven by the applied inputs the C++ run
# recorded (fig_11_7.csv); compares y at the samples with fig_11_6.csv and recomputes the
# Table 11.2 / 11.3 numbers (peak, trapezoid IAE) from SciPy's outputs.
import sys, csv
import numpy as np
from scipy.integrate import solve_ivp
d = sys.argv[1]
def load(name):
    with open(f"{d}/{name}.csv") as f:
        r = list(csv.reader(f))
    hdr = r[0]; a = np.array([[float(v) for v in row] for row in r[1:]])
    return {h: a[:, i] for i, h in enumerate(hdr)}
y = load("fig_11_6"); u = load("fig_11_7")
t = y["t"]
nominal = dict(g=[[(-0.58, 2.5, 0.68), (0.26, 3.0, 1.5)], [(2.2, 6.0, 0.6), (2.83, 3.5, 0.13)]])
mismatch = dict(g=[[(-0.4, 3.5, 0.5), (0.20, 4.0, 1.0)], [(0.8, 3.2, 0.3), (2.5, 5.5, 0.2)]])
H = [[(-6.4, 4.8, 0.52), (-8.6, 5.2, 0.58)], [(32.0, 5.3, 0.46), (40.0, 6.2, 0.63)]]
u0 = (65.0, 45.0); y0 = (70.0, 150.0)
dist = [(20.0, 0.2), (100.0, -0.2)]  # (time, size) of d_oh, d_fps
def simulate(p, u1, u2):
    U = [u1, u2]
    chans = []  # (output i, K, T, theta, input function)
    for i in range(2):
        for j in range(2):
            K, T, th = p["g"][i][j]
            chans.append((i, K, T, th, ("u", j)))
            K, T, th = H[i][j]
            chans.append((i, K, T, th, ("d", j)))
    def v(src, tau):  # the (deviation) input of a channel at tau (right-continuous)
        kind, j = src
        if kind == "d":
            t0, a = dist[j]
            return a if tau >= t0 else 0.0
        k = np.searchsorted(t, tau, side="right") - 1
        return (U[j][k] - u0[j]) if k >= 0 else 0.0
    # every switch time of every channel
    sw = set()
    for (_, _, _, th, src) in chans:
        if src[0] == "d":
            sw.add(dist[src[1]][0] + th)
        else:
            sw.update((t + th).tolist())
    grid = np.unique(np.concatenate([t, np.array(sorted(sw))]))
    grid = grid[(grid >= t[0]) & (grid <= t[-1])]
    x = np.zeros(len(chans))
    out = np.zeros((len(t), 2)); out[0] = y0
    ti = 1
    for a, b in zip(grid[:-1], grid[1:]):
        mid = 0.5 * (a + b)
        vin = np.array([v(c[4], mid - c[3]) for c in chans])
        K = np.array([c[1] for c in chans]); T = np.array([c[2] for c in chans])
        sol = solve_ivp(lambda s, xx: (K * vin - xx) / T, (a, b), x, method="DOP853",
                        rtol=1e-12, atol=1e-14)
        x = sol.y[:, -1]
        while ti < len(t) and abs(t[ti] - b) < 1e-9:
            out[ti, 0] = y0[0] + sum(x[k] for k, c in enumerate(chans) if c[0] == 0)
            out[ti, 1] = y0[1] + sum(x[k] for k, c in enumerate(chans) if c[0] == 1)
            ti += 1
    return out
def metrics(yy, r):
    e = np.abs(yy - r)
    return e.max(), np.trapz(e, t)
for case, p, tag in (("I", nominal, "nominal"), ("III", mismatch, "mismatch")):
    for ctrl in ("MPC", "DOB-MPC"):
        ys = simulate(p, u[f"ore_{ctrl}-{tag}"], u[f"water_{ctrl}-{tag}"])
        e1 = np.max(np.abs(ys[:, 0] - y[f"size_{ctrl}-{tag}"]))
        e2 = np.max(np.abs(ys[:, 1] - y[f"load_{ctrl}-{tag}"]))
        p1, i1 = metrics(ys[:, 0], 70.0); p2, i2 = metrics(ys[:, 1], 150.0)
        print(f"Case {case} {ctrl:8s}: max|y_scipy - y_c++| = {e1:.1e}, {e2:.1e}; "
              f"size peak {p1:.10f} IAE {i1:.10f}; load peak {p2:.10f} IAE {i2:.10f}")
