#!/usr/bin/env python3
"""Draws the figure of `tgboa bench`: latency CDFs of our pipeline and of the
stock path, their tails, the per-stage breakdown and the throughput/CPU cost.

    plot_bench.py BENCH.json SAMPLES.json OUT.png

BENCH.json and SAMPLES.json are what `tgboa bench` writes (bench.json,
bench_samples.json). Matplotlib with the Agg backend (no display needed). If
the interpreter has no matplotlib, the script re-executes itself with the
system /usr/bin/python3, where Debian's python3-matplotlib lives.
"""

import json
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError:
    SYSTEM_PYTHON = "/usr/bin/python3"
    if os.path.realpath(sys.executable) != os.path.realpath(SYSTEM_PYTHON) and os.path.exists(SYSTEM_PYTHON):
        os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON] + sys.argv)
    sys.stderr.write("plot_bench.py: matplotlib and numpy are needed (Debian: apt-get install python3-matplotlib)\n")
    sys.exit(2)

OURS = "#1f77b4"
OURS_LIVE = "#2ca02c"
OURS_FAST = "#9467bd"
STOCK = "#d62728"

# (path, stage, label, colour, line style)
CURVES = [
    ("ours_paced_replay", "vision", "ours: vision chain (paced replay)", OURS, ":"),
    ("ours_paced_replay", "total", "ours: arrival -> plan (paced replay, 90 fps)", OURS, "-"),
    ("ours_live_rtp", "total", "ours: arrival -> plan (live RTP, 90 fps)", OURS_LIVE, "-"),
    ("ours_fast_replay", "total", "ours: arrival -> plan (fast replay, queued)", OURS_FAST, "--"),
    ("stock", "ours_vision_same_thread", "ours: kernels only, same thread and gray frame as stock", "#17becf", "-."),
    ("stock", "vision", "stock: vision chain (cvtColor..count)", STOCK, ":"),
    ("stock", "total", "stock: pull -> counts (incl. decode to BGR)", STOCK, "-"),
]

OUR_STAGES = [("ingest", "ingest copy"), ("binarize", "binarize"), ("label", "label"),
              ("correlate", "correlate"), ("plan", "plan")]
STOCK_STAGES = [("decode", "decode + BGR"), ("cvtcolor", "cvtColor"), ("threshold", "threshold OTSU"),
                ("cc", "connected comp."), ("count", "countNonZero x13")]


def sorted_samples(samples, path, stage):
    values = np.asarray(samples.get(path, {}).get(stage, []), dtype=float)
    values = values[values > 0]
    return np.sort(values)


def paper_band(ax, bench, y=0.5):
    low, high = bench.get("paper_budget_ms", [26, 30])
    ax.axvspan(low * 1e3, high * 1e3, color="0.85", zorder=0)
    ax.text(np.sqrt(low * high) * 1e3, y, "paper\n%g-%g ms" % (low, high), ha="center", va="center",
            fontsize=8, color="0.3", transform=ax.get_xaxis_transform())


def main(argv):
    if len(argv) != 4:
        sys.stderr.write(__doc__)
        return 2
    with open(argv[1]) as f:
        bench = json.load(f)
    with open(argv[2]) as f:
        samples = json.load(f)
    out = argv[3]
    paths = bench["paths"]
    scene = bench["scene"]

    fig = plt.figure(figsize=(14, 9.5), constrained_layout=True)
    grid = fig.add_gridspec(2, 2)
    ax_cdf = fig.add_subplot(grid[0, 0])
    ax_tail = fig.add_subplot(grid[0, 1])
    ax_stage = fig.add_subplot(grid[1, 0])
    ax_tp = fig.add_subplot(grid[1, 1])
    title = "tgboa bench: %d frames %dx%d H.264 @ %d fps, seed %d%s" % (
        scene["frames"], scene["width_px"], scene["height_px"], scene["fps"], scene["seed"],
        "  (--quick: figures not meaningful)" if bench.get("quick") else "")
    fig.suptitle(title, fontsize=13)

    # (a) CDF and (b) tail, log-x in microseconds.
    lo, hi = np.inf, 0.0
    for path, stage, label, colour, style in CURVES:
        v = sorted_samples(samples, path, stage)
        if v.size == 0:
            continue
        lo, hi = min(lo, v[0]), max(hi, v[-1])
        frac = np.arange(1, v.size + 1) / v.size
        ax_cdf.plot(v, frac, style, color=colour, label=label, linewidth=1.6)
        tail = 1.0 - (np.arange(0, v.size) / v.size)
        ax_tail.plot(v, tail, style, color=colour, label=label, linewidth=1.6)
    hi = max(hi, 35e3)
    for ax in (ax_cdf, ax_tail):
        ax.set_xscale("log")
        ax.set_xlim(max(lo * 0.7, 1.0), hi * 1.3)
        ax.set_xlabel("latency per frame (us, log)")
        ax.grid(True, which="major", alpha=0.4)
        ax.grid(True, which="minor", alpha=0.12)
        # Above the p99 / p99.9 guides of the tail panel.
        paper_band(ax, bench, 0.5 if ax is ax_cdf else 0.8)
    ax_cdf.set_ylim(0, 1.01)
    ax_cdf.set_ylabel("fraction of frames")
    ax_cdf.set_title("(a) latency CDF, same frames, both paths")
    ax_cdf.legend(loc="lower right", fontsize=8, framealpha=0.9)
    n = max(len(samples.get(p, {}).get("total", [])) for p in samples) or 1
    ax_tail.set_yscale("log")
    ax_tail.set_ylim(0.5 / n, 1.2)
    for q, name in ((1e-2, "p99"), (1e-3, "p99.9")):
        if q >= 1.0 / n:
            ax_tail.axhline(q, color="0.5", linewidth=0.8, linestyle="--")
            ax_tail.text(1.0, q, " " + name, transform=ax_tail.get_yaxis_transform(), va="center", fontsize=8,
                         color="0.35", clip_on=False)
    ax_tail.set_ylabel("fraction of frames slower (log)")
    ax_tail.set_title("(b) tail: 1 - CDF")

    # (c) stage breakdown: p50 bars, p99 ticks; ours paced replay vs stock.
    rows = []
    for key, name in OUR_STAGES:
        s = paths["ours_paced_replay"]["latency_us"].get(key)
        if s:
            rows.append(("ours: " + name, s["p50"], s["p99"], OURS))
    s = paths["ours_paced_replay"]["latency_us"]["total"]
    rows.append(("ours: arrival -> plan", s["p50"], s["p99"], OURS))
    for key, name in STOCK_STAGES:
        s = paths["stock"]["latency_us"].get(key)
        if s:
            rows.append(("stock: " + name, s["p50"], s["p99"], STOCK))
    s = paths["stock"]["latency_us"]["total"]
    rows.append(("stock: pull -> counts", s["p50"], s["p99"], STOCK))
    y = np.arange(len(rows))[::-1]
    p50 = np.array([max(r[1], 0.1) for r in rows])
    p99 = np.array([max(r[2], 0.1) for r in rows])
    ax_stage.barh(y, p50, color=[r[3] for r in rows], alpha=0.8, height=0.65, label="p50")
    ax_stage.scatter(p99, y, marker="|", s=180, color="k", zorder=3, label="p99")
    for yi, (v50, v99) in zip(y, zip(p50, p99)):
        ax_stage.text(max(v50, v99) * 1.15, yi, "%s / %s" % (fmt_us(v50), fmt_us(v99)), va="center", fontsize=7.5)
    ax_stage.set_yticks(y)
    ax_stage.set_yticklabels([r[0] for r in rows], fontsize=8.5)
    ax_stage.set_xscale("log")
    ax_stage.set_xlim(0.5, max(p99.max(), p50.max()) * 8)
    ax_stage.set_xlabel("per-stage latency (us, log): bar p50, tick p99; labels p50 / p99")
    ax_stage.set_title("(c) stage breakdown (ours: paced replay at %d fps)" % scene["fps"])
    ax_stage.grid(True, axis="x", which="major", alpha=0.4)
    ax_stage.axhline(y[len([r for r in rows if r[0].startswith("ours")])] + 0.5, color="0.6", linewidth=0.8)
    ax_stage.legend(loc="upper right", fontsize=8)

    # (d) throughput and CPU per frame.
    order = [("ours_fast_replay", "ours\nfast replay", OURS_FAST), ("ours_paced_replay", "ours\npaced 90 fps", OURS),
             ("ours_live_rtp", "ours\nlive RTP", OURS_LIVE), ("stock", "stock\none thread", STOCK)]
    order = [o for o in order if o[0] in paths]
    x = np.arange(len(order))
    fps = [paths[k]["frames_per_s"] for k, _, _ in order]
    cpu = [paths[k]["cpu_ms_per_frame"] for k, _, _ in order]
    width = 0.38
    bars = ax_tp.bar(x - width / 2, fps, width, color=[c for _, _, c in order], alpha=0.85)
    for b, v in zip(bars, fps):
        ax_tp.text(b.get_x() + b.get_width() / 2, v, "%.0f" % v, ha="center", va="bottom", fontsize=8)
    ax_tp.set_ylabel("frames/s (left bars)")
    ax_tp.set_xticks(x)
    ax_tp.set_xticklabels([n for _, n, _ in order], fontsize=9)
    ax_tp.set_ylim(0, max(fps) * 1.18)
    ax_cpu = ax_tp.twinx()
    cbars = ax_cpu.bar(x + width / 2, cpu, width, color="0.55", hatch="//", edgecolor="0.3", alpha=0.7)
    for b, v in zip(cbars, cpu):
        ax_cpu.text(b.get_x() + b.get_width() / 2, v, "%.2f" % v, ha="center", va="bottom", fontsize=8)
    ax_cpu.set_ylabel("CPU ms per frame, whole process (right, hatched)")
    ax_cpu.set_ylim(0, max(cpu) * 1.18)
    ax_tp.set_title("(d) throughput and CPU cost (all include H.264 decode)")
    ax_tp.grid(True, axis="y", alpha=0.3)

    fig.savefig(out, dpi=110)
    return 0


def fmt_us(v):
    if v >= 10000:
        return "%.1fms" % (v / 1e3)
    if v >= 100:
        return "%.0f" % v
    return "%.1f" % v


if __name__ == "__main__":
    sys.exit(main(sys.argv))
