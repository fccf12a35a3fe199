"""The seed pair's speed sweep from Python: the bifurcation diagram
coloured by motion class, both sweep directions.

    python examples/python/seed_speed.py [OUT.png]

Needs the package (pip install ./python) and matplotlib; run from the
repository root. Takes about a minute on two cores.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import gearchaos as gc

study = gc.load("studies/seed.toml")
sweep = study.sweep(param="omega", start=0.1, stop=1.5, points=141, direction="both")
gc.set_options(tables="numpy")
points, diagram = sweep.points, sweep.bifurcation

# The class of each (value, direction) point, for its section values.
cls = {(v, d): c for v, d, c in zip(points["value"], points["direction"], points["class"])}
def order(name):
    """period-1, period-2, ... by period, then quasi-periodic, chaotic, unresolved."""
    if name.startswith("period-"):
        return (0, int(name.split("-")[1]))
    return (1, ["quasi-periodic", "chaotic"].index(name) if name in ("quasi-periodic", "chaotic") else 2)


classes = sorted(set(points["class"]), key=order)
fixed = {"period-1": "tab:blue", "quasi-periodic": "tab:purple", "chaotic": "tab:red", "unresolved": "0.6"}
others = iter(plt.cm.Dark2.colors * 3)
colours = {name: fixed.get(name) or next(others) for name in classes}

fig, axes = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
for ax, direction in zip(axes, ("up", "down")):
    rows = diagram["direction"] == direction
    v, x = diagram["value"][rows], diagram["X"][rows]
    c = np.array([cls[(a, direction)] for a in v])
    for name in classes:
        on = c == name
        ax.scatter(v[on], x[on], s=1, color=colours[name], label=name if direction == "up" else None)
    ax.set_ylabel(f"X at the section ({direction})")
axes[-1].set_xlabel("Omega = w_mesh / w_n")
fig.legend(markerscale=8, fontsize=8, loc="center right")
fig.subplots_adjust(right=0.82)
fig.suptitle(f"{study.name}: bifurcation diagram over speed, by motion class")
out = sys.argv[1] if len(sys.argv) > 1 else "seed_speed.png"
fig.savefig(out, dpi=150)
print(f"{out}: {len(points)} points, classes {', '.join(classes)}")
