#!/usr/bin/env python3
"""Draws a `tgboa demo` flight like the paper's Figure 12: the path flown, seen
from the top (x-y) and from the side (x-z), with the world's obstacles, the
start f_A and the goal f_B.

    plot_world.py WORLD.json CONTROL.csv OUT.png [--title TEXT]

WORLD.json is the world.json `tgboa demo --out` writes; CONTROL.csv the
controller CSV (t,x,y,z,...). Matplotlib with the Agg backend; like
plot_flight.py it re-executes itself with /usr/bin/python3 when the running
interpreter has no matplotlib.
"""

import argparse
import json
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.patches as patches
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError:
    SYSTEM_PYTHON = "/usr/bin/python3"
    if os.path.realpath(sys.executable) != os.path.realpath(SYSTEM_PYTHON) and os.path.exists(SYSTEM_PYTHON):
        os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON] + sys.argv)
    sys.stderr.write("plot_world.py: matplotlib and numpy are needed (Debian: apt-get install python3-matplotlib)\n")
    sys.exit(2)

OBSTACLE = dict(facecolor="0.6", edgecolor="0.25", alpha=0.8)


def draw_obstacles(ax, obstacles, view):
    """view 'top': (x, y); 'side': (x, z)."""
    for o in obstacles:
        c = o["center"]
        if o["shape"] == "box":
            h = o["half_extents"]
            if view == "top":
                ax.add_patch(patches.Rectangle((c[0] - h[0], c[1] - h[1]), 2 * h[0], 2 * h[1], **OBSTACLE))
            else:
                ax.add_patch(patches.Rectangle((c[0] - h[0], c[2] - h[2]), 2 * h[0], 2 * h[2], **OBSTACLE))
        elif o["shape"] == "pole":
            r = o["radius"]
            if view == "top":
                ax.add_patch(patches.Circle((c[0], c[1]), r, **OBSTACLE))
            else:
                ax.add_patch(patches.Rectangle((c[0] - r, 0.0), 2 * r, o["height"], **OBSTACLE))
        else:
            r = o["radius"]
            ax.add_patch(patches.Circle((c[0], c[1] if view == "top" else c[2]), r, **OBSTACLE))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("world")
    ap.add_argument("csv")
    ap.add_argument("out")
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    with open(a.world) as f:
        world = json.load(f)
    data = np.genfromtxt(a.csv, delimiter=",", names=True, dtype=None, encoding="utf-8")
    if data.size == 0:
        raise SystemExit(f"plot_world.py: {a.csv}: no rows")
    x, y, z = data["x"], data["y"], data["z"]
    start, goal = world["start"], world["goal"]

    fig, (top, side) = plt.subplots(2, 1, figsize=(11, 7.5), sharex=True)
    for ax, view, v, vi in ((top, "top", y, 1), (side, "side", z, 2)):
        draw_obstacles(ax, world["obstacles"], view)
        ax.plot(x, v, color="tab:blue", lw=1.6, label="path flown")
        ax.plot([start[0], goal[0]], [start[vi], goal[vi]], color="tab:red", lw=0.8, ls="--", label="straight line")
        ax.plot(start[0], start[vi], "o", color="tab:green", ms=8, label="$f_A$ (start)")
        ax.plot(goal[0], goal[vi], "*", color="tab:red", ms=13, label="$f_B$ (goal)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    top.set_ylabel("y [m] (left)")
    top.set_title("top view")
    side.set_ylabel("z [m]")
    side.set_xlabel("x [m] (forward)")
    side.set_title("side view")
    side.set_ylim(bottom=0.0)
    top.legend(loc="upper left", fontsize=8, ncol=4)
    fig.suptitle(a.title or world.get("name", ""))
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
