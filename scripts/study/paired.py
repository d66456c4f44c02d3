#!/usr/bin/env python3
"""Paired shifts between estimators on the same data sets:
scripts/study/paired.py NAME [--seeds A-B]: per estimator, mean and range of
(estimate - ols) for C_Pa and C_D0, and on how many sets it is positive."""
import sys, os
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import table
args = sys.argv[1:]
if "--seeds" in args:
    i = args.index("--seeds"); a, b = args[i + 1].split("-"); table.SEEDS = (int(a), int(b)); del args[i:i + 2]
for name in args:
    rows, _ = table.load(name)
    ols = {r["seed"]: r for r in rows["ols"]}
    for est in ("ivf", "ivqd", "ac0", "ac1"):
        if est not in rows: continue
        dp = [r["cpa"] - ols[r["seed"]]["cpa"] for r in rows[est] if r["seed"] in ols]
        dd = [r["cd0_u"] - ols[r["seed"]]["cd0_u"] for r in rows[est] if r["seed"] in ols]
        n = len(dd)
        print(f"{name} {est}-ols over {n} sets: C_Pa {sum(dp)/n:+.4f} [{min(dp):+.4f}, {max(dp):+.4f}], "
              f"C_D0 {sum(dd)/n:+.4f} [{min(dd):+.4f}, {max(dd):+.4f}], C_D0 up on {sum(x > 0 for x in dd)}/{n}")
