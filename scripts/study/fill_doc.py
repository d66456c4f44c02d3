#!/usr/bin/env python3
"""Refresh the generated blocks of docs/statistics.md from the stored results:
<!-- NAME --> ... <!-- /NAME --> for NAME in tables, paired, bound."""
import glob, os, re, subprocess, sys
here = os.path.dirname(os.path.abspath(__file__))
doc = os.path.join(here, "..", "..", "docs", "statistics.md")
def run(*a):
    return subprocess.run([sys.executable, *a], cwd=here, capture_output=True, text=True, check=True).stdout
t = "table.py"
blocks = {}
parts = ["**2 000 wingbeats / 60 sequences / 3 insects, current controller, seeds 1-100**\n",
         run(t, "d0_white", "d0_ar05", "d0_ar08", "--seeds", "1-100"),
         "\n**The same, controller delayed one wingbeat (`control_delay = 1`), seeds 1-100**\n",
         run(t, "d1_white", "d1_ar05", "d1_ar08", "--seeds", "1-100"),
         "\n**2 000 / 60, current controller, all seeds run (1-200)**\n",
         run(t, "d0_white", "d0_ar05"),
         "\n**Paper size: 26 541 wingbeats / 854 sequences / 36 insects**\n"]
for c in ("p0_white", "p0_ar05", "p1_white", "p1_ar05"):
    if glob.glob(os.path.join(here, "results", c, "*.tsv")):
        parts.append(run(t, c))
        parts.append("\n")
parts += ["**C_D0 near or at its bound (2 000 / 60, seeds 1-100; bias and coverage against the stated truth)**\n",
          run(t, "b0_white", "--cd0", "0"), "\n", run(t, "b05_white", "--cd0", "0.05"), "\n",
          run(t, "b05_ar05", "--cd0", "0.05")]
blocks["tables"] = "".join(parts)
blocks["paired"] = "```\n" + run("paired.py", "d0_white", "d0_ar05", "d0_ar08", "d1_white", "d1_ar05", "d1_ar08", "--seeds", "1-100") + \
    "".join(run("paired.py", c) for c in ("p0_white", "p0_ar05", "p1_white", "p1_ar05") if glob.glob(os.path.join(here, "results", c, "*.tsv"))) + "```\n"
blocks["bound"] = "```\n" + "".join(run("bound.py", *a) for a in (("b0_white", "0"), ("b05_white", "0.05"), ("b05_ar05", "0.05"),
                                                          ("d0_ar08", "0.15"), ("d1_ar08", "0.15"))) + "```\n"
s = open(doc).read()
for k, v in blocks.items():
    s = re.sub(r"<!-- %s -->.*?<!-- /%s -->" % (k, k), lambda m: "<!-- %s -->\n%s<!-- /%s -->" % (k, v, k), s, flags=re.S)
open(doc, "w").write(s)
