"""Draws docs/reliability/lateness.png from docs/reliability/lateness-sweep.csv (RELIABILITY.md)."""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = Path(__file__).parent
rows = list(csv.DictReader(open(here / "lateness-sweep.csv")))
names = {
    "A": "before: missed updates skipped",
    "B": "now: every update made",
    "C": "every update made + wait for named values (dropped)",
}
fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
for variant, style in (("A", "o-r"), ("B", "s-b"), ("C", "^--g")):
    mine = [r for r in rows if r["variant"] == variant]
    share = [100 * float(r["share"]) for r in mine]
    top.plot(share, [int(r["patterns"]) for r in mine], style, label=names[variant])
    bottom.semilogy(share, [float(r["ref_dev_m"]) for r in mine], style, label=names[variant])
top.set_ylabel("patterns completed (of 2)")
top.set_ylim(-0.2, 2.3)
top.legend(loc="center right", fontsize=8)
bottom.axhline(1.0, color="k", lw=0.8, ls=":")
bottom.text(0.2, 1.15, "reference_within = 1 m", fontsize=8)
bottom.set_ylabel("largest deviation from the reference [m]")
bottom.set_xlabel("injected late share [%] ([timing] lateness, holds 0.1-0.5 s, on top of the machine's own)")
fig.suptitle("spacecraft-nine-wall, time_scale 22, on a loaded 2-core machine")
fig.tight_layout()
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else here / "lateness.png", dpi=90)
