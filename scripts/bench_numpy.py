#!/usr/bin/python3
"""The outside reference of the benchmark (issue 18): the blade-element sums
and the two-coefficient least-squares fit of docs/MODEL.md sections 1-7 (the
paper's estimator: bemfit's `fit --estimator ols`, not its default ivqd),
written again in numpy from the contract alone, vectorised over wingbeats,
steps and elements in blocks of wingbeats (memory bounded by --chunk).

It is not part of bemfit and shares no code with it; scripts/bench times it
beside bemfit in the same run, and `--check SUMS` compares its sums with a
sums table (the golden vectors, or bemfit's own) as an independent check of
the conventions.

Usage: bench_numpy.py DATA [--wing WING.csv] [--steps N] [--elements N]
                           [--chord F] [--chunk N] [--check SUMS.csv]
                           [--expect FIT.json]
DATA is a wingbeat table (plain or gzip). Prints C_Pa, C_D0, MSE and the
seconds spent (reading excluded) on one line of JSON; --expect FILE compares
the coefficients with bemfit's `fit --estimator ols --json` and exits 1 when
they differ by more than 1e-9 relative.
"""
import argparse
import csv
import gzip
import io
import json
import math
import sys
import time

import numpy as np

G0_ACC = 9.81
BODY = ["x", "y", "z", "yaw", "pitch", "roll"]
WING = ["phi", "theta", "omega0", "omegar"]
ANGLES = {"yaw", "pitch", "roll", "phi", "theta", "omega0", "omegar"}
F_A = 0.5   # added-mass reference point (MODEL.md section 4)
DEFAULT_WING = "data/eristalis_wing.csv"


def open_text(path):
    raw = sys.stdin.buffer.read() if path == "-" else open(path, "rb").read()
    if raw[:2] == b"\x1f\x8b":
        raw = gzip.decompress(raw)
    return io.StringIO(raw.decode("utf-8-sig"))


def read_table(path):
    """The numeric columns by name as float arrays (NaN where empty), and the
    number of rows."""
    rows = [r for r in csv.reader(open_text(path)) if r and not r[0].startswith("#")]
    cols, body = rows[0], rows[1:]
    num = {}
    for j, name in enumerate(cols):
        try:
            num[name] = np.array([float(r[j]) if r[j] != "" else np.nan for r in body])
        except ValueError:
            pass   # an identifier (insect, sequence) or a label: not an input of the fit
    return num, len(body)


def harmonic(tab, var, rows):
    """(c0, a[K], b[K], p[3]) arrays over wingbeats for one variable (MODEL.md
    section 3); a missing or empty coefficient is zero, angles in radians."""
    order = 0
    while f"{var}_a{order + 1}" in tab or f"{var}_b{order + 1}" in tab:
        order += 1
    n = len(range(*rows.indices(len(tab["period_ms"]))))

    def col(name):
        v = tab.get(name)
        return np.zeros(n) if v is None else np.nan_to_num(v[rows], nan=0.0)

    scale = math.pi / 180.0 if var.rstrip("RL") in ANGLES else 1.0
    c0 = col(f"{var}_c0") * scale
    a = np.stack([col(f"{var}_a{k}") for k in range(1, order + 1)], 1) * scale if order else np.zeros((n, 0))
    b = np.stack([col(f"{var}_b{k}") for k in range(1, order + 1)], 1) * scale if order else np.zeros((n, 0))
    p = np.stack([col(f"{var}_p{j}") for j in (1, 2, 3)], 1) * scale
    return c0, a, b, p


def evaluate(h, s, period):
    """q, dq/dt, d2q/dt2 at normalised times s for a chunk of wingbeats: (W, T) each."""
    c0, a, b, p = h
    w = 2 * math.pi * np.arange(1, a.shape[1] + 1)
    ph = s[:, None] * w[None, :]                 # (T, K)
    cos, sin = np.cos(ph), np.sin(ph)
    # Sums over the harmonics as (W, K) x (K, T) products.
    q = c0[:, None] + a @ cos.T + b @ sin.T + p[:, 0:1] * s + p[:, 1:2] * s**2 + p[:, 2:3] * s**3
    dq = (a * w) @ -sin.T + (b * w) @ cos.T + p[:, 0:1] + 2 * p[:, 1:2] * s + 3 * p[:, 2:3] * s**2
    d2q = (a * w**2) @ -cos.T + (b * w**2) @ -sin.T + 2 * p[:, 1:2] + 6 * p[:, 2:3] * s
    T = period[:, None]
    return q, dq / T, d2q / T**2


def rot(axis, a):
    """R, dR/da, d2R/da2 of an active rotation about axis 0/1/2, angles (W, T): (W, T, 3, 3)."""
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    if axis == 0:
        R = [[o, z, z], [z, c, -s], [z, s, c]]
        D = [[z, z, z], [z, -s, -c], [z, c, -s]]
        E = [[z, z, z], [z, -c, s], [z, -s, -c]]
    elif axis == 1:
        R = [[c, z, s], [z, o, z], [-s, z, c]]
        D = [[-s, z, c], [z, z, z], [-c, z, -s]]
        E = [[-c, z, -s], [z, z, z], [s, z, -c]]
    else:
        R = [[c, -s, z], [s, c, z], [z, z, o]]
        D = [[-s, -c, z], [c, -s, z], [z, z, z]]
        E = [[-c, s, z], [-s, -c, z], [z, z, z]]
    to = lambda m: np.stack([np.stack(row, -1) for row in m], -2)
    return to(R), to(D), to(E)


def moving(axis, q):
    """A rotation by the angle q = (q, q', q'') and its first two time derivatives."""
    R, D, E = rot(axis, q[0])
    d1, d2 = q[1][..., None, None], q[2][..., None, None]
    return R, D * d1, E * d1**2 + D * d2


def product(A, B):
    """(AB, (AB)', (AB)'') from (M, M', M'') of two time-dependent matrices."""
    m = np.matmul
    return m(A[0], B[0]), m(A[1], B[0]) + m(A[0], B[1]), m(A[2], B[0]) + 2 * m(A[1], B[1]) + m(A[0], B[2])


def entries(M):
    """The nine entries of M (W, T, 3, 3) as contiguous (W, T) arrays."""
    return [[np.ascontiguousarray(M[:, :, i, j]) for j in range(3)] for i in range(3)]


def apply(M, x, y, z):
    """M (entries(), one matrix per wingbeat and step) times a vector field over
    the elements given by its components (E, W, T) (y may be None: 0). The
    elements are the outer axis so that numpy's inner loops run over the
    wingbeats and steps, not over the 20 elements."""
    out = []
    for i in range(3):
        r = M[i][0] * x + M[i][2] * z
        if y is not None:
            r = r + M[i][1] * y
        out.append(r)
    return out


def load_wing(path, n_el):
    rows = [r for r in csv.reader(open(path)) if r and not r[0].startswith("#")]
    idx = {n: i for i, n in enumerate(rows[0])}
    tab = np.array([[float(r[idx[k]]) for k in ("r_hat", "c_hat", "xle_hat")] for r in rows[1:]])
    rh = (np.arange(n_el) + 0.5) / n_el
    return rh, np.interp(rh, tab[:, 0], tab[:, 1]), np.interp(rh, tab[:, 0], tab[:, 2])


def sums_chunk(tab, rows, wing, n_t, f_q):
    """Sigma_Pa, Sigma_D0, Sigma_A (both wings) and F_meas, lab axes, mN: (W, 3) each.

    Every array is (elements, wingbeats, steps) or smaller; the 3x3 rotations
    are products per wingbeat and step only, and the twist about the span
    (the one rotation that differs between elements) is applied to the
    element's point in closed form, so the per-element work is elementwise."""
    num = lambda name: tab[name][rows]
    period = num("period_ms") * 1e-3
    nw = len(period)
    mass = num("mass_mg") * 1e-6
    rho = num("rho_kgm3")
    R = num("wing_length_mm") * 1e-3
    hinge = np.stack([np.nan_to_num(num(f"hinge_{a}_mm")) * 1e-3 if f"hinge_{a}_mm" in tab else np.zeros(nw)
                      for a in "xyz"], 1)
    s = np.arange(n_t) / n_t
    body = {v: evaluate(harmonic(tab, v, rows), s, period) for v in BODY}
    X1 = np.stack([body[v][1] for v in "xyz"], -1)           # (W, T, 3)
    X2 = np.stack([body[v][2] for v in "xyz"], -1)
    # MODEL.md section 1: R_b = F Rz(psi) Ry(chi) Rx(eta), F = diag(1, -1, -1).
    Rb = product(product(moving(2, body["yaw"]), moving(1, body["pitch"])), moving(0, body["roll"]))
    Fm = np.array([1.0, -1.0, -1.0])[:, None]
    B, B1, B2 = (Fm * m for m in Rb)

    rh, ch, xh = wing
    r = (rh[:, None] * R[None, :])[:, :, None]               # (E, W, 1) metres
    c = (ch[:, None] * R[None, :])[:, :, None]
    xle = (xh[:, None] * R[None, :])[:, :, None]
    dr = (R / len(rh))[:, None]                              # (W, 1)
    k = 0.5 * rho[:, None] * dr * c                          # (E, W, 1)
    kam = math.pi / 4 * rho[:, None] * dr * c**2
    total = {n: np.zeros((nw, 3)) for n in ("Pa", "D0", "A")}
    neg = lambda q: tuple(-x for x in q)
    for side, S in (("R", np.ones(3)), ("L", np.array([1.0, -1.0, 1.0]))):
        h = hinge * S                                        # S = I or M = diag(1, -1, 1)
        ev = {v: evaluate(harmonic(tab, v + side, rows), s, period) for v in WING}
        # MODEL.md section 2: W = Rz(-phi) Rx(-theta) Ry(omega(r^)) = P Ry(omega).
        P = product(moving(2, neg(ev["phi"])), moving(0, neg(ev["theta"])))
        SP = [S[:, None] * m for m in P]                     # S P, (S P)', (S P)''
        # MODEL.md section 5: P = X_b + R_b (h + S W p). With q = S P Ry p the
        # lab velocity and acceleration of a point of the wing are
        #   v = X' + B' h + (B' S P + B S P') g + B S P g'
        #   a = X'' + B'' h + (B'' S P + 2 B' S P' + B S P'') g
        #       + 2 (B' S P + B S P') g' + B S P g''
        # with g = Ry(omega) p and its time derivatives g', g''.
        m = np.matmul
        G0 = entries(m(B, SP[0]))
        Gv = entries(m(B1, SP[0]) + m(B, SP[1]))
        Ga = entries(m(B2, SP[0]) + 2 * m(B1, SP[1]) + m(B, SP[2]))
        cv = X1 + mv(B1, h[:, None, :])                      # (W, T, 3)
        ca = X2 + mv(B2, h[:, None, :])
        cv = [np.ascontiguousarray(cv[..., i]) for i in range(3)]
        ca = [np.ascontiguousarray(ca[..., i]) for i in range(3)]
        # omega(r^) = omega0 + omegar r^ and its rates, per element: (E, W, T).
        om = [ev["omega0"][j] + ev["omegar"][j] * rh[:, None, None] for j in range(3)]
        co, so = np.cos(om[0]), np.sin(om[0])
        w1, w2 = om[1], om[2]
        # The chord and normal directions: Ry's first and third columns.
        e_c = apply(G0, co, None, -so)
        n = apply(G0, so, None, co)

        def point(f, accel):
            # p = (x_LE - f c, r, 0); g = Ry p = (cos px, r, -sin px).
            px = xle - f * c
            g0 = (co * px, r, -so * px)
            d = (-so * px, -co * px)          # dRy/domega p, its x and z
            dd = (-co * px, so * px)          # d2Ry/domega2 p
            g1 = (w1 * d[0], None, w1 * d[1])
            if not accel:
                return [cv[i] + a + b for i, (a, b) in
                        enumerate(zip(apply(Gv, *g0), apply(G0, *g1)))]
            g2 = (w2 * d[0] + w1 * w1 * dd[0], None, w2 * d[1] + w1 * w1 * dd[1])
            return [ca[i] + a + 2 * b + e for i, (a, b, e) in
                    enumerate(zip(apply(Ga, *g0), apply(Gv, *g1), apply(G0, *g2)))]

        v = point(f_q, False)
        acc = point(F_A, True)
        # MODEL.md section 6, with w = -v.
        wc = -(v[0] * e_c[0] + v[1] * e_c[1] + v[2] * e_c[2])
        wn = -(v[0] * n[0] + v[1] * n[1] + v[2] * n[2])
        u = [wc * e_c[i] + wn * n[i] for i in range(3)]
        U = np.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
        kU = k * U
        kUwn = kU * wn
        an = kam * (acc[0] * n[0] + acc[1] * n[1] + acc[2] * n[2])
        for i in range(3):
            total["Pa"][:, i] += (kUwn * n[i]).sum((0, 2)) / n_t
            total["D0"][:, i] += (kU * u[i]).sum((0, 2)) / n_t
            total["A"][:, i] += -(an * n[i]).sum((0, 2)) / n_t
    g = np.array([0.0, 0.0, -G0_ACC])
    fmeas = mass[:, None] * (X2 - g).mean(1)                # MODEL.md section 7
    if all(f"F{a}_mN" in tab for a in "xyz"):
        given = np.stack([num(f"F{a}_mN") for a in "xyz"], 1)
        have = ~np.isnan(given).any(1)
        fmeas[have] = given[have] * 1e-3
    return {n: v * 1e3 for n, v in total.items()}, fmeas * 1e3


def mv(A, x):
    """Batched 3x3 matrix times vector."""
    return np.matmul(A, x[..., None])[..., 0]


def fit(spa, sd0, sa, fm):
    """MODEL.md section 7: least squares over 3N rows, C_D0 >= 0."""
    y = (fm - sa).ravel()
    X = np.stack([spa.ravel(), sd0.ravel()], 1)
    beta = np.linalg.lstsq(X, y, rcond=None)[0]
    if beta[1] < 0:
        beta = np.array([X[:, 0] @ y / (X[:, 0] @ X[:, 0]), 0.0])
    e = y - X @ beta
    return beta, float(e @ e / len(y))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("data")
    ap.add_argument("--wing", default=DEFAULT_WING)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--elements", type=int, default=20)
    ap.add_argument("--chord", type=float, default=0.75, help="quasi-steady reference point f_q")
    ap.add_argument("--chunk", type=int, default=256, help="wingbeats per vectorised block")
    ap.add_argument("--check", metavar="SUMS", help="compare the sums with this sums table")
    ap.add_argument("--expect", metavar="JSON",
                    help="bemfit fit --estimator ols --json of the same data: exit 1 unless C_Pa and "
                         "C_D0 agree to 1e-9 relative")
    o = ap.parse_args()
    tab, n_rows = read_table(o.data)
    wing = load_wing(o.wing, o.elements)
    t0 = time.perf_counter()
    parts = [sums_chunk(tab, slice(i, min(i + o.chunk, n_rows)), wing, o.steps, o.chord)
             for i in range(0, n_rows, o.chunk)]
    spa, sd0, sa = (np.concatenate([p[0][n] for p in parts]) for n in ("Pa", "D0", "A"))
    fm = np.concatenate([p[1] for p in parts])
    beta, mse = fit(spa, sd0, sa, fm)
    seconds = time.perf_counter() - t0
    out = {"wingbeats": n_rows, "C_Pa": beta[0], "C_D0": beta[1], "MSE": mse, "seconds": seconds}
    if o.check:
        stab, _ = read_table(o.check)
        worst = 0.0
        for name, arr in (("SPa", spa), ("SD0", sd0), ("SA", sa), ("Fmeas", fm)):
            ref = np.stack([stab[f"{name}_{a}"] for a in "XYZ"], 1)
            scale = np.abs(ref).max()
            worst = max(worst, float(np.abs(arr - ref).max() / scale))
        out["max_rel_diff"] = worst
    status = 0
    if o.expect:
        coef = json.load(open(o.expect))["coefficients"]
        worst = max(abs(out[n] - coef[n]["value"]) / abs(coef[n]["value"]) for n in ("C_Pa", "C_D0"))
        out["max_rel_diff_coef"] = worst
        status = 0 if worst <= 1e-9 else 1
    json.dump(out, sys.stdout)
    print()
    return status


if __name__ == "__main__":
    sys.exit(main())
