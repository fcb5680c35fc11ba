#!/usr/bin/python3
"""Draws a sweep's figures (PNG) from its results.csv and sweep.json.

    /usr/bin/python3 scripts/plot_sweep.py OUTPUT_DIR [--figures DIR] [--quiet]

OUTPUT_DIR is a sweep's output folder (scenarios/sweep, docs/sweeps.md). The metrics drawn
are sweep.json's "plot" list, or every metric column. Metrics are grouped by the part of
their name after the last dot ("h0.5.settling_time_s" and "h2.5.settling_time_s" are one
group, "settling_time_s"); each group is one figure:

  - one swept parameter: lines, metric against the parameter, one line per member of the
    group (a log axis when the parameter's values are log-spaced);
  - two swept parameters on a grid: a heat map per member, side by side (the first
    parameter on y, the second on x); cells of failed points are crossed out and
    cells of stopped points (a Stewart run that left its workspace) marked with a dot; a
    cell whose metric was not measured (nan) is left grey;
  - otherwise (latin hypercube, more parameters): the first two parameters as a scatter,
    coloured by the metric.

Figures go to OUTPUT_DIR/figures/<group>.png. Runs with /usr/bin/python3 and Debian's
python3-matplotlib (Agg backend, no display).
"""

import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_results(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise SystemExit(f"{path}: empty")
    return rows[0], rows[1:]


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def log_spaced(values):
    v = sorted(set(values))
    if len(v) < 3 or v[0] <= 0:
        return False
    ratios = [v[i + 1] / v[i] for i in range(len(v) - 1)]
    diffs = [v[i + 1] - v[i] for i in range(len(v) - 1)]
    return max(ratios) / min(ratios) < 1.05 and max(diffs) / min(diffs) > 1.5


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--figures")
    ap.add_argument("--quiet", action="store_true", help="no summary line (the sweep binary prints its own)")
    a = ap.parse_args()
    with open(os.path.join(a.out, "sweep.json")) as f:
        info = json.load(f)
    header, rows = read_results(os.path.join(a.out, "results.csv"))
    col = {name: i for i, name in enumerate(header)}
    params = [p["name"] for p in info["parameters"]]
    metrics = info.get("plot") or info["metrics"]
    missing = [m for m in metrics if m not in col]
    if missing:
        print(f"plot_sweep: warning: no column {', '.join(missing)} in results.csv (skipped)", file=sys.stderr)
    metrics = [m for m in metrics if m in col]
    groups = {}
    for m in metrics:
        groups.setdefault(m.rsplit(".", 1)[-1], []).append(m)
    fig_dir = a.figures or os.path.join(a.out, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    outcome = [r[col["outcome"]] for r in rows]
    pv = [[number(r[col[p]]) for r in rows] for p in params]
    grid = info.get("mode") == "grid" and len(params) == 2
    title_base = f"{info['scenario']} sweep '{info.get('name', '')}'"
    drawn = 0
    for group, members in groups.items():
        if len(params) == 1:
            fig, ax = plt.subplots(figsize=(6.4, 4.2))
            x = pv[0]
            order = sorted(range(len(rows)), key=lambda i: x[i])
            for m in members:
                y = [number(rows[i][col[m]]) for i in order]
                ax.plot([x[i] for i in order], y, marker="o", ms=3, label=m)
            bad = [i for i in order if outcome[i] == "failed"]
            if bad:
                ax.plot([x[i] for i in bad], [0.0] * len(bad), "rx", label="failed point")
            if log_spaced(x):
                ax.set_xscale("log")
            ax.set_xlabel(params[0])
            ax.set_ylabel(group)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7)
            ax.set_title(f"{title_base}\n{group}", fontsize=9)
        elif grid:
            xs = sorted(set(pv[1]))
            ys = sorted(set(pv[0]))
            n = len(members)
            fig, axes = plt.subplots(1, n, figsize=(max(6.0, 4.6 * n + 0.6), 4.4), squeeze=False)
            import numpy as np

            # One colour scale for the whole group (TCAC and AC side by side compare), a
            # diverging one centred on 0 for a difference.
            grids = []
            for m in members:
                z = [[math.nan] * len(xs) for _ in ys]
                for i, r in enumerate(rows):
                    z[ys.index(pv[0][i])][xs.index(pv[1][i])] = number(r[col[m]])
                grids.append(np.ma.masked_invalid(np.array(z, dtype=float)))
            finite = [v for g in grids for v in g.compressed()]
            vmin, vmax = (min(finite), max(finite)) if finite else (0.0, 1.0)
            cmap = plt.get_cmap("viridis").copy()
            if "minus" in group and finite:
                vmax = max(abs(vmin), abs(vmax)) or 1.0
                vmin = -vmax
                cmap = plt.get_cmap("RdBu_r").copy()
            cmap.set_bad("#bbbbbb")
            for ax, m, zz in zip(axes[0], members, grids):
                im = ax.imshow(zz, origin="lower", aspect="auto", cmap=cmap, interpolation="nearest", vmin=vmin, vmax=vmax)
                fig.colorbar(im, ax=ax, shrink=0.85)
                prefix = m.rsplit(".", 1)[0] if "." in m else ""
                for i in range(len(rows)):
                    cx, cy = xs.index(pv[1][i]), ys.index(pv[0][i])
                    if outcome[i] == "failed":
                        ax.plot(cx, cy, "rx", ms=7)
                    elif outcome[i] == "stopped":
                        done = col.get(prefix + ".completed")
                        if done is not None and rows[i][done] == "0":
                            ax.plot(cx, cy, "w.", ms=5)
                ax.set_xticks(range(len(xs)))
                ax.set_xticklabels([f"{v:.3g}" for v in xs], rotation=60, fontsize=7)
                ax.set_yticks(range(len(ys)))
                ax.set_yticklabels([f"{v:.3g}" for v in ys], fontsize=7)
                ax.set_xlabel(params[1])
                ax.set_ylabel(params[0])
                ax.set_title(m, fontsize=9)
            fig.suptitle(title_base + "\nx: point failed, white dot: this run stopped, grey: not measured", fontsize=9)
        else:
            n = len(members)
            fig, axes = plt.subplots(1, n, figsize=(max(6.0, 4.6 * n + 0.6), 4.4), squeeze=False)
            for ax, m in zip(axes[0], members):
                c = [number(r[col[m]]) for r in rows]
                sc = ax.scatter(pv[0], pv[1] if len(params) > 1 else [0] * len(rows), c=c, cmap="viridis", s=18)
                fig.colorbar(sc, ax=ax, shrink=0.85)
                ax.set_xlabel(params[0])
                ax.set_ylabel(params[1] if len(params) > 1 else "")
                ax.set_title(m, fontsize=9)
            fig.suptitle(title_base, fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(fig_dir, f"{group}.png"), dpi=90)
        plt.close(fig)
        drawn += 1
    if not a.quiet:
        print(f"plot_sweep: {drawn} figures in {fig_dir}")


if __name__ == "__main__":
    main()
