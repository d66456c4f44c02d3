#!/usr/bin/env python3
"""The one-sided interval [0, upper] of the sets held at the bound:
scripts/study/bound.py NAME TRUTH_CD0 [EST]: per rule, how many bound sets it
covers and the mean upper limit."""
import sys, os
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import table
name, truth = sys.argv[1], float(sys.argv[2])
for est in (sys.argv[3:] or ["ols", "ivqd"]):
    rows, _ = table.load(name)
    b = [r for r in rows[est] if r["clamped"]]
    if not b:
        print(f"{name} {est}: no set at the bound"); continue
    for rule, up in (("b_u+1.96s_u", lambda r: max(0.0, r["cd0_u"] + 1.96 * r["se_cd0_u"])),
                     ("b_u+1.645s_u", lambda r: max(0.0, r["cd0_u"] + 1.645 * r["se_cd0_u"])),
                     ("boot 95th pct", lambda r: r["boot_up"] if r["boot_up"] != r["boot_up"] else max(0.0, r["boot_up"]))):
        u = [up(r) for r in b]
        if any(x != x for x in u): continue
        print(f"{name} {est}: {len(b)} of {len(rows[est])} sets at the bound; [0, {rule}] covers "
              f"{sum(truth <= x for x in u)}/{len(b)}, mean upper {sum(u)/len(u):.4f}")
