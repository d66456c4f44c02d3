#!/usr/bin/env python3
"""Construct data/hover.csv, the standard hovering wingbeat of bemfit.

The wingbeat is built from a handful of interpretable parameters rather than
measured: the paper's own standard wingbeat (Walker & Taylor 2021, fig. 10)
is not available here. Each kinematic variable is written as the FORMAT.md
harmonic series, so the file is an ordinary one-row wingbeat table.

  stroke      phi(s)   = phi_mean - A cos(2 pi s)            (tip posterior at s = 0,
                                                               the start of the downstroke)
  deviation   theta(s) = theta_mean + B cos(2 pi s) + B2 sin(4 pi s)
              B ~ A, so the tip path is inclined ~45 deg to the body's x-y plane
  pitch       mid-span pitch omega0 + omegar/2 = m + W q(s),  twist omegar(s) = -T q(s)
              q(s) a smoothed square wave (first three odd sine harmonics with
              Lanczos sigma factors, scaled so that q = +1 at mid-downstroke and
              -1 at mid-upstroke), so the wing flips at each stroke reversal and
              the twist (root-to-tip change of pitch) reverses with it. The
              signs put the ventral surface to the oncoming flow and the leading
              edge first on both half-strokes, and lower the angle of attack
              towards the tip on both.

The body is stationary at pitch 43.6 deg (the paper's hovering pitch), roll 0.
The mass is then chosen so that the vertical force that bemfit predicts with
C_Pa = 2.70, C_D0 = 0.15 equals the weight (run with --mass-from FILE, see
below). Usage:

  scripts/make_hover.py > data/hover.csv
  bemfit predict --history 1 data/hover.csv --summary   # check the shares
"""
import math
import sys

P = dict(
    period_ms=1000.0 / 188.0,  # 188 Hz
    mass_mg=None,               # set below from the predicted vertical force
    rho=1.2,
    R_mm=10.5,
    hinge=(1.0, 1.9, -1.2),     # right hinge, body axes, mm (ahead, right, dorsal)
    pitch=43.6,
    phi_mean=8.0, A=41.0,       # stroke amplitude (half the peak-to-peak stroke)
    theta_mean=-4.0, B=39.0, B2=-6.0,  # deviation amplitude ~ stroke amplitude
    m=47.0, W=-41.0,            # mid-span pitch 6 deg mid-downstroke, 88 deg mid-upstroke
    T=16.0,                     # twist root to tip, reversing between half-strokes
)
# Chosen so that the predicted stroke-averaged vertical force equals the weight
# (C_Pa 2.70, C_D0 0.15; see the README section "The hover wingbeat").
MASS_MG = 141.4


def square_wave():
    """Coefficients (k, b_k) of the smoothed square wave q(s) = sum b_k sin(2 pi k s)."""
    ks = (1, 3, 5)
    out = []
    for k in ks:
        sigma = math.sin(math.pi * k / 7) / (math.pi * k / 7)  # Lanczos smoothing
        out.append((k, 4.0 / math.pi / k * sigma))
    peak = sum(b * math.sin(2 * math.pi * k * 0.25) for k, b in out)
    return [(k, b / peak) for k, b in out]


def series(order, c0=0.0, a=None, b=None):
    a = a or {}
    b = b or {}
    coef = [c0]
    for k in range(1, order + 1):
        coef += [a.get(k, 0.0), b.get(k, 0.0)]
    return coef + [0.0, 0.0, 0.0]


def names(var, order):
    out = [f"{var}_c0"]
    for k in range(1, order + 1):
        out += [f"{var}_a{k}", f"{var}_b{k}"]
    return out + [f"{var}_p1", f"{var}_p2", f"{var}_p3"]


def main():
    sq = dict(square_wave())
    cols = ["insect", "sequence", "wingbeat", "period_ms", "mass_mg", "rho_kgm3",
            "wing_length_mm", "hinge_x_mm", "hinge_y_mm", "hinge_z_mm"]
    vals = ["hover", "hover", "1", repr(P["period_ms"]), repr(MASS_MG), repr(P["rho"]),
            repr(P["R_mm"])] + [repr(h) for h in P["hinge"]]
    body = {"x": 0.0, "y": 0.0, "z": 0.0, "yaw": 0.0, "pitch": P["pitch"], "roll": 0.0}
    for var, c0 in body.items():
        cols += names(var, 1)
        vals += [repr(v) for v in series(1, c0)]
    for side in "RL":
        phi = series(4, P["phi_mean"], a={1: -P["A"]})
        theta = series(4, P["theta_mean"], a={1: P["B"]}, b={2: P["B2"]})
        om0 = series(6, P["m"], b={k: (P["W"] + P["T"] / 2) * v for k, v in sq.items()})
        omr = series(6, 0.0, b={k: -P["T"] * v for k, v in sq.items()})
        for var, coef, order in ((f"phi{side}", phi, 4), (f"theta{side}", theta, 4),
                                 (f"omega0{side}", om0, 6), (f"omegar{side}", omr, 6)):
            cols += names(var, order)
            vals += [repr(v) for v in coef]
    print("# bemfit standard hovering wingbeat, constructed by scripts/make_hover.py (not measured)")
    print(",".join(cols))
    print(",".join(vals))


if __name__ == "__main__":
    sys.exit(main())
