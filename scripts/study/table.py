#!/usr/bin/env python3
"""Tables of the issue-12 study from scripts/study/results/*.tsv.

Usage: scripts/study/table.py NAME [NAME ...] [--cpa 2.70] [--cd0 0.15] [--seeds A-B]

Per condition and estimator, over the data sets that ran:
  bias       mean(estimate - truth), the reported (constrained) estimate
  bias/se    that bias over the mean clustered s.e. (unconstrained s.e. for C_D0)
  sd/se      sd of the estimates over the mean s.e. (1 = the s.e. is right)
  cov        share of sets whose 95 % interval covers the truth:
             C_Pa  estimate +/- 1.96 CR1 s.e. (as reported)
             old   C_D0 estimate +/- 1.96 s.e. as bemfit reports it today
                   (held at the bound: s.e. 0, so no interval: a miss)
             clip  the unconstrained interval clipped to [0, inf); at the bound
                   this is [0, max(0, b_u + 1.96 se_u)]
             1sd   two-sided inside, one-sided [0, b_u + 1.645 se_u] at the bound
             boot  cluster-bootstrap percentile interval (ivf, ivqd)
  bound      sets with C_D0 held at 0
  phi        mean AR(1) estimate of the residuals (x_b, y_b, z_b)
"""
import math
import os
import sys

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")


SEEDS = None


def load(name):
    rows = {}
    failed = 0
    import glob
    lines = []
    for path in sorted(glob.glob(os.path.join(HERE, name, "*.tsv"))):
        with open(path) as f:
            head = f.readline().rstrip("\n").split("\t")
            lines += f.readlines()
    if True:
        for line in lines:
            p = line.rstrip("\n").split("\t")
            if len(p) < 3:
                if len(p) == 2 and p[1] == "FAILED":
                    failed += 1
                continue
            d = dict(zip(head, p))
            for k in head[2:]:
                d[k] = float(d[k])
            d["seed"] = int(p[0])
            if SEEDS and not SEEDS[0] <= d["seed"] <= SEEDS[1]:
                continue
            rows.setdefault(d["est"], []).append(d)
    return rows, failed


def mean(v):
    return sum(v) / len(v) if v else float("nan")


def sd(v):
    m = mean(v)
    return math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")


def pct(k, n):
    return f"{100.0 * k / n:.0f} %" if n else "-"


def main():
    args = sys.argv[1:]
    cpa, cd0 = 2.70, 0.15
    names = []
    i = 0
    while i < len(args):
        if args[i] == "--cpa":
            cpa = float(args[i + 1]); i += 2
        elif args[i] == "--seeds":
            global SEEDS
            a, b = args[i + 1].split("-")
            SEEDS = (int(a), int(b)); i += 2
        elif args[i] == "--cd0":
            cd0 = float(args[i + 1]); i += 2
        else:
            names.append(args[i]); i += 1
    print("| condition | estimator | sets | C_Pa bias (s.e.) | C_D0 bias (s.e.) | mean s.e. C_Pa, C_D0 | sd/se C_Pa, C_D0 "
          "| C_Pa cov | C_D0 cov old | clip | 1-sided at bound | boot | at bound | phi x,y,z |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name in names:
        rows, failed = load(name)
        for est in ("ols", "ivf", "ivqd", "ac0", "ac1"):
            r = rows.get(est, [])
            n = len(r)
            if not n:
                continue
            bp = [x["cpa"] - cpa for x in r]
            bd = [x["cd0"] - cd0 for x in r]
            sep = mean([x["se_cpa"] for x in r])
            sed = mean([x["se_cd0_u"] for x in r])
            cov_pa = sum(abs(x["cpa"] - cpa) <= 1.96 * x["se_cpa"] for x in r)
            cov_old = sum(abs(x["cd0"] - cd0) <= 1.96 * x["se_cd0"] for x in r)
            cov_clip = sum(max(0.0, x["cd0_u"] - 1.96 * x["se_cd0_u"]) <= cd0 <=
                           max(0.0, x["cd0_u"] + 1.96 * x["se_cd0_u"]) for x in r)
            one = 0
            for x in r:
                if x["clamped"]:
                    one += cd0 <= max(0.0, x["cd0_u"] + 1.645 * x["se_cd0_u"])
                else:
                    one += abs(x["cd0"] - cd0) <= 1.96 * x["se_cd0"]
            if not math.isnan(r[0]["boot_lo"]):
                boot = pct(sum(max(0.0, x["boot_lo"]) <= cd0 <= max(0.0, x["boot_hi"]) for x in r), n)
            else:
                boot = "-"
            bound = sum(int(x["clamped"]) for x in r)
            phi = ",".join(f"{mean([x[k] for x in r]):.2f}" for k in ("phi_x", "phi_y", "phi_z"))
            print(f"| {name}{' (%d failed)' % failed if failed else ''} | {est} | {n} "
                  f"| {mean(bp):+.4f} ({mean(bp) / sep:+.2f}) | {mean(bd):+.4f} ({mean(bd) / sed:+.2f}) "
                  f"| {sep:.4f}, {sed:.4f} | {sd([x['cpa'] for x in r]) / sep:.2f}, {sd([x['cd0'] for x in r]) / sed:.2f} "
                  f"| {pct(cov_pa, n)} | {pct(cov_old, n)} | {pct(cov_clip, n)} | {pct(one, n)} "
                  f"| {boot} | {bound} | {phi} |")
    seeds = set()
    for name in names:
        rows, _ = load(name)
        s = sorted(x["seed"] for x in rows.get("ols", []))
        if s:
            print(f"\n{name}: seeds {s[0]}..{s[-1]} ({len(s)} sets)", end="")
    print()


if __name__ == "__main__":
    main()
