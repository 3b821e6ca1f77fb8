#!/usr/bin/env python3
"""Independent SciPy reference numbers for example (2.10) of Chapter 2, recorded in
tests/test_observers_frequency_dob.cpp (u = 0.5 cos 2t) and tests/test_ch02.cpp (u = 0).

d_hat = Q Gn^-1 Gp (d + u) - Q u  (= Q d_l, (2.2)-(2.3)),  d_l = Gn^-1 Gp d + (Gn^-1 Gp - 1) u,
Q = 1/(lam s + 1), Gn = (s+1)/((s+0.5)(s+2)), Gp = (s+3)/((s+1)(s+4)),
d = sin t (t <= 1), 1 + sin t (t > 1); zero initial states; solve_ivp DOP853, rtol 1e-12,
integrated piecewise across the jump at t = 1.
Run: /usr/bin/python3 scripts/ch02_reference.py
"""
import numpy as np
from scipy import signal
from scipy.integrate import solve_ivp

P = np.polymul


def simulate(systems, inputs, ts):
    """systems: list of (A, B, C, D); inputs: list of f(t, jump) -> input of each system."""
    ns = [s[0].shape[0] for s in systems]
    off = np.cumsum([0] + ns)

    def f(t, x, jump):
        dx = np.zeros_like(x)
        for i, (A, B, C, D) in enumerate(systems):
            dx[off[i]:off[i + 1]] = A @ x[off[i]:off[i + 1]] + B[:, 0] * inputs[i](t, jump)
        return dx

    kw = dict(rtol=1e-12, atol=1e-14, method="DOP853", dense_output=True)
    s1 = solve_ivp(f, (0, 1), np.zeros(off[-1]), args=(0.0,), **kw)
    s2 = solve_ivp(f, (1, max(ts)), s1.y[:, -1], args=(1.0,), **kw)
    out = []
    for t in ts:
        x = s1.sol(t) if t <= 1 else s2.sol(t)
        jump = 1.0 if t > 1 else 0.0
        out.append([(C @ x[off[i]:off[i + 1]])[0] + D[0, 0] * inputs[i](t, jump)
                    for i, (A, B, C, D) in enumerate(systems)])
    return out


def main():
    ts = [0.5, 1.0, 1.5, 3.0, 6.0, 10.0]
    for uamp in (0.5, 0.0):
        u = lambda t: uamp * np.cos(2 * t)
        print(f"u = {uamp} cos 2t")
        for lam in (2.0, 0.2, 0.02):
            s1 = signal.tf2ss(P(P([1, 0.5], [1, 2]), [1, 3]), P(P(P([lam, 1], [1, 1]), [1, 1]), [1, 4]))
            s2 = signal.tf2ss([1.0], [lam, 1.0])
            r = simulate([s1, s2], [lambda t, j: np.sin(t) + j + u(t), lambda t, j: u(t)], ts)
            print(f"  d_hat lambda={lam}:", ["%.12f" % (a - b) for a, b in r])
    sl = signal.tf2ss(P(P([1, 0.5], [1, 2]), [1, 3]), P(P([1, 1], [1, 1]), [1, 4]))
    r = simulate([sl], [lambda t, j: np.sin(t) + j], [0.5, 3.0, 10.0])
    print("d_l (u = 0) at 0.5, 3, 10:", ["%.12f" % v[0] for v in r])


if __name__ == "__main__":
    main()
