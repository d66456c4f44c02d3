#!/usr/bin/env python3
"""Construct data/eristalis_wing.csv, the default wing shape of bemfit.

Constructed, not measured: a smooth planform with the proportions of an
Eristalis (drone fly) wing. Chord c/R = k (r + 0.06)^0.55 (1 - r)^0.5, which
is broad near the base, widest just inboard of mid-span and rounded to zero
at the tip; k is set so that the mean chord (trapezoid rule over the table) is
0.280 R, i.e. a one-wing aspect ratio R^2/S of 3.57. The leading edge lies
x_LE/R = 0.04 (1 - r)^1.2 ahead of the hinge-to-tip axis: slightly ahead at
the root, on the axis at the tip. 41 stations, r/R = 0, 0.025, ..., 1.
"""
N = 40
MEAN_CHORD = 0.280


def shape(r):
    return (r + 0.06) ** 0.55 * (1.0 - r) ** 0.5


rs = [i / N for i in range(N + 1)]
raw = [shape(r) for r in rs]
area = sum(0.5 * (raw[i] + raw[i + 1]) * (rs[i + 1] - rs[i]) for i in range(N))
k = MEAN_CHORD / area
print("# Eristalis-like wing planform, constructed by scripts/make_wing.py (not a measured wing).")
print("# c_hat = k (r_hat + 0.06)^0.55 (1 - r_hat)^0.5 with mean chord 0.280 R; "
      "xle_hat = 0.04 (1 - r_hat)^1.2.")
print("r_hat,c_hat,xle_hat")
for r, c in zip(rs, raw):
    print(f"{r:.3f},{k * c:.6f},{0.04 * (1.0 - r) ** 1.2:.6f}")
