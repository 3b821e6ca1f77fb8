#!/usr/bin/env python3
"""Regenerates tests/data/design_carex.txt and tests/data/design_place.txt: the cases of SciPy's
own test suite for solve_continuous_are (scipy/linalg/tests/test_solvers.py, the CAREX collection
of Benner, Laub and Mehrmann) and place_poles (scipy/signal/tests/test_ltisys.py::TestPlacePoles),
with SciPy's digit requirement and the digits SciPy itself reaches, graded by the rules the C++
tests use (tests/test_design_scipy_care.cpp, tests/test_design_scipy_place.cpp):

  CARE : digits = log10(1.5 / max|X A + A^T X - X B R^-1 B^T X + Q|), the residual of SciPy's X
         evaluated in extended precision (numpy.longdouble, R^-1 by iterative refinement);
         SciPy's test asserts digits > its min_decimal (assert_array_almost_equal).
  place: digits = -log10(max_i |lambda_i - p_i| / (1 + |p_i|)), lambda the eigenvalues of A - B K
         computed with mpmath at 40 digits, matched greedily to the requested p; SciPy's test
         asserts closeness to 1e-8 (rtol = atol = 1e-8), i.e. 8 digits.

Run with Debian's python3 (SciPy 1.10.1, NumPy 1.24.2, mpmath 1.2.1) from the repository root:
    /usr/bin/python3 scripts/design_scipy_cases.py
The data files are plain text (no NumPy needed to read them); matrices are written as sparse
triplets "i j value" (0-based) with 17 significant digits. Format, one case per block:
    case <name> <n> <m> <min_decimal or -1> <scipy_digits or nan> <expect>
    <matrix name> <rows> <cols> <nnz>   followed by nnz lines "i j value"
    poles <k>   followed by k lines "re im": place: the requested poles; CARE: the closed-loop
                poles eig(A - B R^-1 B^T X) of SciPy's solution X (k = 0 if SciPy fails).
<expect> is "ok" (a stabilising solution / a placement exists) or the expected error kind."""
import os
import numpy as np
import scipy
import scipy.linalg as la
from scipy.linalg import block_diag
from scipy.signal import place_poles
import mpmath

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(os.path.dirname(la.__file__), 'tests', 'data')
OUT = os.path.join(ROOT, 'tests', 'data')


def load(k):
    d = np.load(os.path.join(DATA, 'carex_%d_data.npz' % k))
    return d['A'], d['B'], d['Q'], d['R']


def carex_cases():
    """(name, a, b, q, r, min_decimal) exactly as in test_solvers.py::test_solve_continuous_are."""
    a6, b6, q6, r6 = load(6)
    a15, b15, q15, r15 = load(15)
    a18, b18, q18, r18 = load(18)
    a20, b20, q20, r20 = load(20)
    cases = [
        ('carex1', np.diag([1.], 1), np.array([[0], [1]]), block_diag(1., 2.), 1, 14),
        ('carex2', np.array([[4, 3], [-4.5, -3.5]]), np.array([[1], [-1]]),
         np.array([[9, 6], [6, 4.]]), 1, 12),
        ('carex3', np.array([[0, 1, 0, 0], [0, -1.89, 0.39, -5.53], [0, -0.034, -2.98, 2.43],
                             [0.034, -0.0011, -0.99, -0.21]]),
         np.array([[0, 0], [0.36, -1.6], [-0.95, -0.032], [0.03, 0]]),
         np.array([[2.313, 2.727, 0.688, 0.023], [2.727, 4.271, 1.148, 0.323],
                   [0.688, 1.148, 0.313, 0.102], [0.023, 0.323, 0.102, 0.083]]), np.eye(2), 13),
        ('carex4', np.array([[-0.991, 0.529, 0, 0, 0, 0, 0, 0], [0.522, -1.051, 0.596, 0, 0, 0, 0, 0],
                             [0, 0.522, -1.118, 0.596, 0, 0, 0, 0], [0, 0, 0.522, -1.548, 0.718, 0, 0, 0],
                             [0, 0, 0, 0.922, -1.64, 0.799, 0, 0], [0, 0, 0, 0, 0.922, -1.721, 0.901, 0],
                             [0, 0, 0, 0, 0, 0.922, -1.823, 1.021], [0, 0, 0, 0, 0, 0, 0.922, -1.943]]),
         np.array([[3.84, 4.00, 37.60, 3.08, 2.36, 2.88, 3.08, 3.00],
                   [-2.88, -3.04, -2.80, -2.32, -3.32, -3.82, -4.12, -3.96]]).T * 0.001,
         np.array([[1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.1], [0.0, 1.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
                   [0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
                   [0.5, 0.1, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0], [0.0, 0.0, 0.5, 0.0, 0.0, 0.1, 0.0, 0.0],
                   [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0], [0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1]]),
         np.eye(2), 14),
        ('carex5', np.array(
            [[-4.019, 5.120, 0., 0., -2.082, 0., 0., 0., 0.870],
             [-0.346, 0.986, 0., 0., -2.340, 0., 0., 0., 0.970],
             [-7.909, 15.407, -4.069, 0., -6.450, 0., 0., 0., 2.680],
             [-21.816, 35.606, -0.339, -3.870, -17.800, 0., 0., 0., 7.390],
             [-60.196, 98.188, -7.907, 0.340, -53.008, 0., 0., 0., 20.400],
             [0, 0, 0, 0, 94.000, -147.200, 0., 53.200, 0.],
             [0, 0, 0, 0, 0, 94.000, -147.200, 0, 0],
             [0, 0, 0, 0, 0, 12.800, 0.000, -31.600, 0],
             [0, 0, 0, 0, 12.800, 0.000, 0.000, 18.800, -31.600]]),
         np.array([[0.010, -0.011, -0.151], [0.003, -0.021, 0.000], [0.009, -0.059, 0.000],
                   [0.024, -0.162, 0.000], [0.068, -0.445, 0.000], [0.000, 0.000, 0.000],
                   [0.000, 0.000, 0.000], [0.000, 0.000, 0.000], [0.000, 0.000, 0.000]]),
         np.eye(9), np.eye(3), 11),
        ('carex6', a6, b6, q6, r6, 6),
        ('carex8', block_diag(-0.1, -0.02), np.array([[0.100, 0.000], [0.001, 0.010]]),
         np.array([[100, 1000], [1000, 10000]]), np.ones((2, 2)) + block_diag(1e-6, 0), 5),
        ('carex9', np.array([[0, 1e6], [0, 0]]), np.array([[0], [1.]]), np.eye(2), 1., 7),
        ('carex10', np.array([[1.0000001, 1], [1., 1.0000001]]), np.eye(2), np.eye(2), np.eye(2), 14),
        ('carex11', np.array([[3, 1.], [4, 2]]), np.array([[1], [1]]),
         np.array([[-11, -5], [-5, -2.]]), 1., 14),
        ('carex13', np.array([[0, 0.4, 0, 0], [0, 0, 0.345, 0], [0, -0.524e6, -0.465e6, 0.262e6],
                              [0, 0, 0, -1e6]]), np.array([[0, 0, 0, 1e6]]).T,
         np.diag([1, 0, 1, 0]), 1., 9),
        ('carex14', np.array([[-1e-6, 1, 0, 0], [-1, -1e-6, 0, 0], [0, 0, 1e-6, 1], [0, 0, -1, 1e-6]]),
         np.ones((4, 1)), np.ones((4, 4)), 1., 14),
        ('carex15', a15, b15, q15, r15, 13),
        ('carex16', np.eye(64, 64, k=-1) + np.eye(64, 64) * (-2.) +
         np.rot90(block_diag(1, np.zeros((62, 62)), 1)) + np.eye(64, 64, k=1),
         np.eye(64), np.eye(64), np.eye(64), 14),
        ('carex18', a18, b18, q18, r18, 12),
        # SciPy marks carex20 as a known failure ('Bad Residual Accuracy'): no requirement
        ('carex20', a20, b20, q20, r20, -1),
    ]
    return cases


def ld_residual_digits(a, b, q, r, x):
    """log10(1.5 / max|residual|), residual in numpy.longdouble."""
    L = np.longdouble
    a, b, q, r, x = (np.asarray(np.atleast_2d(m), dtype=L) for m in (a, b, q, r, x))
    xb = x @ b
    v = xb.T.copy()
    y = np.linalg.solve(r.astype(float), v.astype(float)).astype(L)
    for _ in range(4):  # iterative refinement of R^-1 (x b)^T in extended precision
        d = v - r @ y
        y = y + np.linalg.solve(r.astype(float), d.astype(float)).astype(L)
    res = x @ a + a.T @ x + q - xb @ y
    m = float(np.max(np.abs(res)))
    return np.log10(1.5 / m) if m > 0 else 99.0


def write_matrix(f, name, M):
    M = np.atleast_2d(np.asarray(M, dtype=float))
    nz = np.argwhere(M != 0)
    f.write('%s %d %d %d\n' % (name, M.shape[0], M.shape[1], len(nz)))
    for i, j in nz:
        f.write('%d %d %.17g\n' % (i, j, M[i, j]))


def write_carex():
    path = os.path.join(OUT, 'design_carex.txt')
    with open(path, 'w') as f:
        f.write('# generated by scripts/design_scipy_cases.py (SciPy %s); do not edit\n' % scipy.__version__)
        for name, a, b, q, r, dec in carex_cases():
            a = np.atleast_2d(np.asarray(a, float)); b = np.atleast_2d(np.asarray(b, float))
            q = np.atleast_2d(np.asarray(q, float)); r = np.atleast_2d(np.asarray(r, float))
            expect = 'no_stabilising_solution' if name == 'carex11' else 'ok'
            cl = []
            try:
                x = la.solve_continuous_are(a, b, q, r)
                dig = ld_residual_digits(a, b, q, r, x)
                cl = np.linalg.eigvals(a - b @ np.linalg.solve(r, b.T @ x))
            except Exception as e:  # noqa: BLE001
                print(name, 'scipy failed:', e)
                dig = float('nan')
            print('%-8s n=%3d m=%3d min_decimal=%3d scipy digits %.2f' % (name, a.shape[0], b.shape[1], dec, dig))
            f.write('case %s %d %d %d %.3f %s\n' % (name, a.shape[0], b.shape[1], dec, dig, expect))
            write_matrix(f, 'A', a); write_matrix(f, 'B', b); write_matrix(f, 'Q', q); write_matrix(f, 'R', r)
            f.write('poles %d\n' % len(cl))  # SciPy's closed-loop poles eig(A - B R^-1 B^T X)
            for z in cl:
                f.write('%.17g %.17g\n' % (z.real, z.imag))


def pole_digits(a, b, k, p):
    mpmath.mp.dps = 40
    M = mpmath.matrix((np.asarray(a, float) - np.asarray(b, float) @ np.asarray(k, float)).tolist())
    ev = [complex(e) for e in mpmath.eig(M, left=False, right=False)]
    used = [False] * len(ev)
    worst = 0.0
    for pj in sorted(p, key=lambda z: (z.real, z.imag)):
        best, bi = None, -1
        for i, e in enumerate(ev):
            if not used[i] and (best is None or abs(e - pj) < best):
                best, bi = abs(e - pj), i
        used[bi] = True
        worst = max(worst, best / (1.0 + abs(pj)))
    return -np.log10(worst) if worst > 0 else 99.0


def place_cases():
    """(name, A, B, P, scipy keyword args, expect) from test_ltisys.py::TestPlacePoles."""
    A1 = np.array([1.380, -0.2077, 6.715, -5.676, -0.5814, -4.290, 0, 0.6750, 1.067, 4.273, -6.654,
                   5.893, 0.0480, 4.273, 1.343, -2.104]).reshape(4, 4)
    B1 = np.array([0, 5.679, 1.136, 1.136, 0, 0, -3.146, 0]).reshape(4, 2)
    P1 = np.array([-0.2, -0.5, -5.0566, -8.6659])
    Ac = np.array([[0, 7, 0, 0], [0, 0, 0, 7 / 3.], [0, 0, 0, 0], [0, 0, 0, 0]])
    Bc = np.array([[0, 0], [0, 0], [1, 0], [0, 1]])
    A6 = np.array([-2148, -2902, -2267, -598, -1722, -1829, -165, -283, -2546, -167, -754, -2285,
                   -543, -1700, -584, -2978, -925, -1300, -1583, -984, -386, -2650, -764, -897,
                   -517, -1598, 2, -1709, -291, -338, -153, -1804, -1106, -1168, -867,
                   -2297]).reshape(6, 6)
    B6 = np.array([-108, -374, -524, -1285, -1232, -161, -1204, -672, -637, -15, -483, -23, -931,
                   -780, -1245, -1129, -1290, -1502, -952, -1374, -62, -964, -930, -939, -792,
                   -756, -1437, -491, -1543, -686]).reshape(6, 5)
    bigA = np.ones((11, 11)) - np.eye(11)
    bigB = np.ones((11, 10)) - np.diag([1] * 10, 1)[:, 1:]
    bigA[:6, :6] = A6
    bigB[:6, :5] = B6
    A5 = np.array([0, 7, 0, 0, 0, 0, 0, 7 / 3., 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 5, 0, 0, 0, 0,
                   9]).reshape(5, 5)
    B5 = np.array([0, 0, 0, 0, 1, 0, 0, 1, 2, 3]).reshape(5, 2)
    Bt = np.array([0, 5.679, 1.136, 1.136, 0, 0, -3.146, 0, 1, 2, 3, 4, 5, 6, 7, 8]).reshape(4, 4)
    Ae = np.array([0, 7, 0, 0, 0, 0, 0, 7 / 3., 0, 0, 0, 0, 0, 0, 0, 0]).reshape(4, 4)
    Be = np.array([0, 0, 0, 0, 1, 0, 0, 1]).reshape(4, 2)
    return [
        ('real_KNV0', A1, B1, P1, dict(method='KNV0'), 'ok'),
        ('real_YT', A1, B1, P1, dict(method='YT'), 'ok'),
        ('real_repeated_2233', A1, B1, np.array([2, 2, 3, 3.]), {}, 'ok'),
        ('car_complex', Ac, Bc, np.array([-3, -1, -2 - 1j, -2 + 1j]), {}, 'ok'),
        ('car_near_eig', Ac, Bc, np.array([0 - 1e-6j, 0 + 1e-6j, -10, 10]), dict(maxiter=1000), 'ok'),
        ('montecarlo_6x5', A6, B6, np.array([-25. - 29.j, -25. + 29.j, 31. - 42.j, 31. + 42.j,
                                             33. - 41.j, 33. + 41.j]), {}, 'ok'),
        ('big_11x10', bigA, bigB, np.array([-10, -20, -30, 40, 50, 60, 70, -20 - 5j, -20 + 5j,
                                            5 + 3j, 5 - 3j]), {}, 'ok'),
        ('big_10x9_real', bigA[:-1, :-1], bigB[:-1, :-1],
         np.array([-10, -20, -30, -40, -50, -60, -70, -80, -90, -100.]), {}, 'ok'),
        ('big_10x9_complex', bigA[:-1, :-1], bigB[:-1, :-1],
         np.array([-10 + 10j, -20 + 20j, -30 + 30j, -40 + 40j, -50 + 50j, -10 - 10j, -20 - 20j,
                   -30 - 30j, -40 - 40j, -50 - 50j]), {}, 'ok'),
        ('five_one_real', A5, B5, np.array([-2, -3 + 1j, -3 - 1j, -1 + 1j, -1 - 1j]), {}, 'ok'),
        ('five_three_real', A5, B5, np.array([-2, -3, -4, -1 + 1j, -1 - 1j]), {}, 'ok'),
        ('tricky_B_square_real', A1, Bt, P1, {}, 'ok'),
        ('tricky_B_square_complex', A1, Bt, np.array((-2 + 1j, -2 - 1j, -3, -2)), {}, 'ok'),
        ('tricky_B_one_column', A1, Bt[:, :1], np.array((-2 + 1j, -2 - 1j, -3, -2)), {}, 'ok'),
        ('errors_nilpotent', Ae, Be, np.array([-1, -2, -3, -4.]), dict(rtol=1e-16, maxiter=42), 'ok'),
        # the ill-posed ones of test_errors
        ('uncontrollable', np.ones((4, 4)), np.ones((4, 2)), np.array([1, 2, 3, 4.]), {}, 'not_controllable'),
        ('repeated_over_rank', Ae, Be, np.array([-2, -2, -2, -2.]), {}, 'repeated_pole'),
    ]


def write_place():
    path = os.path.join(OUT, 'design_place.txt')
    import warnings
    with open(path, 'w') as f:
        f.write('# generated by scripts/design_scipy_cases.py (SciPy %s); do not edit\n' % scipy.__version__)
        for name, a, b, p, kw, expect in place_cases():
            a = np.asarray(a, float); b = np.asarray(b, float); p = np.asarray(p, complex)
            dig = float('nan')
            if expect == 'ok':
                with warnings.catch_warnings():
                    warnings.simplefilter('ignore')
                    with np.errstate(all='ignore'):
                        k = place_poles(a, b, p, **kw).gain_matrix
                dig = pole_digits(a, b, k, p)
            print('%-24s n=%2d m=%2d scipy digits %.2f  %s' % (name, a.shape[0], b.shape[1], dig, expect))
            f.write('case %s %d %d 8 %.3f %s\n' % (name, a.shape[0], b.shape[1], dig, expect))
            write_matrix(f, 'A', a); write_matrix(f, 'B', b)
            f.write('poles %d\n' % len(p))
            for z in p:
                f.write('%.17g %.17g\n' % (z.real, z.imag))


if __name__ == '__main__':
    os.makedirs(OUT, exist_ok=True)
    print('scipy', scipy.__version__, 'numpy', np.__version__, 'mpmath', mpmath.__version__)
    write_carex()
    write_place()
