#!/usr/bin/env python3
"""Draws a controller CSV as a four-panel figure like the paper's Figure 7:
(a) position against the reference, (b) attitude, (c) control inputs, (d) the 3D path.

The CSV is the one controller schema (include/tgboa/flight/control_csv.hpp,
docs/controller.md): `tgboa simulate --csv`, or the control.csv of
`tgboa live/replay/demo`.

    plot_flight.py FLIGHT.csv OUT.png [--title TEXT]

Matplotlib with the Agg backend (no display needed). If the interpreter that runs
this has no matplotlib (a pyenv or venv python, say), the script re-executes
itself with the system /usr/bin/python3, where Debian's python3-matplotlib lives.
"""

import argparse
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)
except ImportError:
    SYSTEM_PYTHON = "/usr/bin/python3"
    if os.path.realpath(sys.executable) != os.path.realpath(SYSTEM_PYTHON) and os.path.exists(SYSTEM_PYTHON):
        os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON] + sys.argv)
    sys.stderr.write("plot_flight.py: matplotlib and numpy are needed (Debian: apt-get install python3-matplotlib)\n")
    sys.exit(2)

REQUIRED = ["t", "x", "y", "z", "phi", "theta", "psi", "x_ref", "y_ref", "z_ref", "psi_ref",
            "u1", "u2", "u3", "u4"]
AXIS_COLOURS = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green"}


def load(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    if data.size == 0:
        raise SystemExit(f"plot_flight.py: {path}: no rows")
    missing = [c for c in REQUIRED if c not in data.dtype.names]
    if missing:
        raise SystemExit(f"plot_flight.py: {path}: missing columns {', '.join(missing)}")
    return np.atleast_1d(data)


def panel_position(ax, d):
    for axis in ("x", "y", "z"):
        c = AXIS_COLOURS[axis]
        ax.plot(d["t"], d[axis], color=c, lw=1.6, label=f"${axis}$")
        ax.plot(d["t"], d[axis + "_ref"], color=c, lw=1.0, ls="--", label=f"${axis}_{{ref}}$")
    ax.set_title("(a) position control")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("position [m]")
    ax.legend(ncol=3, fontsize=8, loc="best")


def panel_attitude(ax, d):
    deg = 180.0 / np.pi
    ax.plot(d["t"], d["phi"] * deg, color="tab:red", lw=1.3, label=r"$\phi$")
    ax.plot(d["t"], d["theta"] * deg, color="tab:purple", lw=1.3, label=r"$\theta$")
    ax.plot(d["t"], d["psi"] * deg, color="tab:brown", lw=1.3, label=r"$\psi$")
    ax.plot(d["t"], d["psi_ref"] * deg, color="tab:brown", lw=0.8, ls="--", label=r"$\psi_{ref}$")
    ax.set_title("(b) attitude control")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle [deg]")
    ax.legend(ncol=3, fontsize=8, loc="best")


def panel_inputs(fig, spec, d):
    # u1 (thrust, ~m g) and u2..u4 (differences and a torque) differ by two orders
    # of magnitude: two stacked axes sharing time.
    inner = spec.subgridspec(2, 1, hspace=0.08, height_ratios=[1, 1.3])
    top = fig.add_subplot(inner[0])
    bottom = fig.add_subplot(inner[1], sharex=top)
    top.plot(d["t"], d["u1"], color="black", lw=1.2, label="$u_1$ [N]")
    top.set_title("(c) control inputs")
    top.set_ylabel("thrust [N]")
    top.tick_params(labelbottom=False)
    bottom.plot(d["t"], d["u2"], color="tab:red", lw=1.0, label="$u_2$ roll [N]")
    bottom.plot(d["t"], d["u3"], color="tab:purple", lw=1.0, label="$u_3$ pitch [N]")
    bottom.plot(d["t"], d["u4"] * 10.0, color="tab:brown", lw=1.0, label=r"$u_4 \times 10$ yaw [N m]")
    # Spikes at the waypoint steps would flatten the rest: clip the view to
    # the 0.5-99.5 percentile range (the curves themselves are not altered).
    stacked = np.concatenate([d["u2"], d["u3"], d["u4"] * 10.0])
    lo, hi = np.percentile(stacked, [0.5, 99.5])
    pad = 0.15 * max(hi - lo, 1e-3)
    bottom.set_ylim(lo - pad, hi + pad)
    bottom.set_xlabel("time [s]")
    bottom.set_ylabel("differential")
    bottom.legend(ncol=3, fontsize=7, loc="lower right")
    top.legend(fontsize=8, loc="upper right", ncol=2)
    bottom.set_ylabel("differential (view clipped)")


def panel_path(ax, d):
    ax.plot(d["x"], d["y"], d["z"], color="tab:blue", lw=1.5, label="flight")
    ax.plot(d["x_ref"], d["y_ref"], d["z_ref"], color="gray", lw=0.8, ls="--", label="reference")
    # The held points (where the reference rests) as markers.
    pts = np.unique(np.round(np.stack([d["x_ref"], d["y_ref"], d["z_ref"]], axis=1), 4), axis=0)
    if len(pts) <= 64:
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], color="tab:red", s=14, depthshade=False, label="waypoints")
    ax.scatter([d["x"][0]], [d["y"][0]], [d["z"][0]], color="black", marker="o", s=25, label="start")
    ax.set_title("(d) 3D path")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    # Autoscaled axes (like the paper's Figure 7d), but never narrower than
    # 1 m so that millimetre wobbles do not fill the box.
    for setter, col in ((ax.set_xlim, "x"), (ax.set_ylim, "y"), (ax.set_zlim, "z")):
        lo = min(d[col].min(), d[col + "_ref"].min())
        hi = max(d[col].max(), d[col + "_ref"].max())
        mid, half = 0.5 * (lo + hi), max(0.55 * (hi - lo), 0.5)
        setter(mid - half, mid + half)
    ax.legend(fontsize=7, loc="upper left")
    ax.view_init(elev=22, azim=-60)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv")
    parser.add_argument("png")
    parser.add_argument("--title", default="")
    args = parser.parse_args()
    d = load(args.csv)

    fig = plt.figure(figsize=(13, 9), dpi=110)
    grid = fig.add_gridspec(2, 2, hspace=0.32, wspace=0.22, left=0.06, right=0.98, top=0.92, bottom=0.07)
    panel_position(fig.add_subplot(grid[0, 0]), d)
    panel_attitude(fig.add_subplot(grid[0, 1]), d)
    panel_inputs(fig, grid[1, 0], d)
    panel_path(fig.add_subplot(grid[1, 1], projection="3d"), d)
    fig.suptitle(("tgboa simulate: " + args.title) if args.title else "tgboa simulate", fontsize=13)
    fig.savefig(args.png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
