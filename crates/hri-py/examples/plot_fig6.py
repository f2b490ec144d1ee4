"""Fig. 6 of the paper from Python: the human's force ‖f_H‖ under fixed and adaptive impedance,
from the numpy traces of the two runs (matplotlib needed: `pip install matplotlib`).

    python crates/hri-py/examples/plot_fig6.py [OUT.png]
"""

import sys

import matplotlib.pyplot as plt

import hri_impedance as hri

out = sys.argv[1] if len(sys.argv) > 1 else "fig6_force_comparison.png"
runs = {case: hri.Scenario.paper(case).run() for case in ("fixed", "adaptive")}
fig, ax = plt.subplots(figsize=(8, 3.5))
for case, style in (("fixed", "--"), ("adaptive", "-")):
    r = runs[case]
    ax.plot(r.trace("t"), r.trace("f_h_norm"), style, lw=0.8,
            label=f"{case} impedance, C = {r.metrics['cost_c_n2s']:.0f} N²·s")
ax.set_xlabel("time (s)")
ax.set_ylabel("‖f_H‖ (N)")
ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
fig.tight_layout()
fig.savefig(out, dpi=150)
print(f"wrote {out}")
