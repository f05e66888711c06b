# %% [markdown]
# # Table 1 of Tian et al. from Python
#
# The paper's seven experiments (Section 5's 2D models on the default scenario, Figure 7's
# classical models with leader noise), each over 20 seeds, scored against the paper's merged
# field fit, then the std-of-speed curves plotted with matplotlib. The same numbers as
# `platoon-lab reproduce --seeds 20`. Run as a script (`python table1.py [OUT.png]`) or cell
# by cell in Jupyter / VS Code. Needs matplotlib, the package's `plot` extra:
# `pip install "./python[plot]"` from the repository's root.

# %%
import sys

try:
    import matplotlib
except ImportError:
    sys.exit('table1.py draws with matplotlib, which is not installed: '
             'pip install "./python[plot]" (or pip install matplotlib)')

if __name__ == "__main__" and "ipykernel" not in sys.modules:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import platoon_lab as pl

SEEDS = 20

# %% The runs: 7 models x 20 seeds x 1.4 M vehicle-updates, a few seconds in all.
rows = [pl.std_curve(model, scenario=scenario, seeds=SEEDS) for model, scenario in pl.paper_experiments()]

# %% Table 1
print(f"{'model':<12} {'RMSE':>5} {'RMSPE':>6}  per-seed RMSE  verdict   paper RMSE/RMSPE")
for r in rows:
    t = r["table1"]
    paper = f"{t['paper_rmse']:.2f}/{t['paper_rmspe']:.2f}" if t["paper_rmse"] is not None else "-"
    print(f"{r['model']:<12} {t['rmse']:5.2f} {t['rmspe']:6.2f}  {t['rmse_per_seed_mean']:.2f} ± "
          f"{t['rmse_per_seed_sd']:.2f}    {t['verdict']:<8}  {paper}")

# %% The curves against the field reference
fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
for ax, group, title in [(axes[0], rows[:4], "Section 5: 2D models"),
                         (axes[1], rows[4:], "Figure 7: classical models, leader noise")]:
    for r in group:
        cars = np.arange(1, r["mean"].size + 1)
        line, = ax.plot(cars, r["mean"], label=f"{r['model']} (RMSE {r['table1']['rmse']:.2f})")
        ax.fill_between(cars, r["mean"] - r["sd"], r["mean"] + r["sd"], color=line.get_color(),
                        alpha=0.2, linewidth=0)
    ax.plot(cars, rows[0]["reference"], "k--", label="field fit −10.4·exp(−x/94.29) + 10.56")
    ax.set_title(title)
    ax.set_xlabel("car number in the platoon (1 = leader)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
axes[0].set_ylabel("std of speed (m/s)")
fig.suptitle(f"Std of speed along a 95-car platoon, mean ± s.d. over {SEEDS} seeds")
fig.tight_layout()
out = sys.argv[1] if len(sys.argv) > 1 and __name__ == "__main__" else "table1.png"
fig.savefig(out, dpi=120)
print(f"figure written to {out}")
