#!/usr/bin/env python3
"""Plots of one sirvio_run output folder (docs/eval.md), written to OUT/plots/*.png:

  velocity_error.png   velocity error per axis in W with the estimate's own ±3σ envelope
  position_error.png   position error likewise
  nees.png             NEES of p, v, θ over time with the single-run χ²(3) band
  range_feature_score.png  the front-end's corner score at the LRF pixel, created range
                       features marked (the paper's Fig. 7); image datasets only
  facet_planarity.png  per facet estimator: the facet's planarity error beside the velocity
                       error (the paper's Fig. 8); only where the back-end reports it

usage: plot_run.py OUT
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = [h.lstrip("#").strip() for h in rows[0]]
    columns = {h: [] for h in header}
    for row in rows[1:]:
        for h, value in zip(header, row):
            columns[h].append(value)
    return columns


def numbers(values):
    out = []
    for v in values:
        try:
            out.append(float(v))
        except ValueError:
            out.append(math.nan)
    return out


def estimator_dirs(out):
    dirs = []
    for name in sorted(os.listdir(out)):
        d = os.path.join(out, name)
        if os.path.isfile(os.path.join(d, "errors.csv")) and os.path.isfile(os.path.join(d, "estimate.csv")):
            dirs.append((name, d))
    return dirs


def load(d):
    errors = read_csv(os.path.join(d, "errors.csv"))
    estimate = read_csv(os.path.join(d, "estimate.csv"))
    sigma = {}
    t_est = numbers(estimate["t"])
    index = {t: i for i, t in enumerate(t_est)}
    t = numbers(errors["t"])
    for block, first in (("p", 0), ("v", 3), ("th", 6)):
        for axis in range(3):
            var = numbers(estimate["var_%d" % (first + axis)])
            sigma[(block, axis)] = [math.sqrt(var[index[x]]) if x in index and var[index[x]] >= 0 else math.nan for x in t]
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    return t, errors, sigma, summary


def error_plot(runs, block, label, unit, path):
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for k, (name, (t, errors, sigma, _)) in enumerate(runs):
        c = COLOURS[k % len(COLOURS)]
        for axis, ax in enumerate(axes):
            e = numbers(errors["e%s_%s" % (block, "xyz"[axis])])
            s = sigma[(block if block != "th" else "th", axis)]
            ax.plot(t, e, color=c, lw=1.2, label=name if axis == 0 else None)
            ax.plot(t, [3 * x for x in s], color=c, lw=0.8, ls="--")
            ax.plot(t, [-3 * x for x in s], color=c, lw=0.8, ls="--")
    for axis, ax in enumerate(axes):
        ax.set_ylabel("%s %s [%s]" % (label, "xyz"[axis], unit))
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="k", lw=0.5)
    # Keep the axes on the errors: a ±3σ of a diverged or huge prior would flatten them.
    for axis, ax in enumerate(axes):
        values = []
        for _, (t, errors, sigma, _) in runs:
            values += [abs(x) for x in numbers(errors["e%s_%s" % (block, "xyz"[axis])]) if math.isfinite(x)]
        if values:
            values.sort()
            top = values[min(len(values) - 1, int(0.98 * len(values)))]
            ax.set_ylim(-2.0 * top - 1e-9, 2.0 * top + 1e-9)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title("%s error (true − estimate, W); dashed: ±3σ of the estimate" % label)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def nees_plot(runs, path):
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    band = runs[0][1][3]["nees_band"]
    for k, (name, (t, errors, _, summary)) in enumerate(runs):
        c = COLOURS[k % len(COLOURS)]
        for ax, column in zip(axes, ("nees_p", "nees_v", "nees_th")):
            ax.semilogy(t, numbers(errors[column]), color=c, lw=1.0, label=name)
    for ax, label in zip(axes, ("position", "velocity", "attitude")):
        ax.axhline(band[0], color="k", ls=":", lw=1)
        ax.axhline(band[1], color="k", ls=":", lw=1)
        ax.axhline(3.0, color="grey", lw=0.5)
        ax.set_ylabel("NEES %s" % label)
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title("NEES per 3-block; dotted: 95%% band of χ²(3) [%.3f, %.3f]" % (band[0], band[1]))
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def score_plot(out, path):
    scores = read_csv(os.path.join(out, "scores.csv"))
    t = [x / 1e9 for x in numbers(scores["timestamp [ns]"])]
    s = numbers(scores["score"])
    created = [i for i, v in enumerate(scores["created"]) if v.strip() in ("1", "true")]
    triggered = [i for i, v in enumerate(scores["triggered"]) if v.strip() in ("1", "true")]
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, s, color="tab:blue", lw=1.0, label="corner score at the LRF pixel")
    ax.plot([t[i] for i in triggered], [s[i] for i in triggered], "x", color="tab:orange",
            label="selector fired (%d)" % len(triggered))
    ax.plot([t[i] for i in created], [s[i] for i in created], "o", mfc="none", color="tab:red",
            ms=8, label="range feature created (%d)" % len(created))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("min eigenvalue score")
    ax.set_title("Range-feature score series (paper Fig. 7)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def planarity_plots(out, runs, plots):
    made = []
    for name, (t, errors, _, _) in runs:
        if not name.endswith("_facet"):
            continue
        diag = read_csv(os.path.join(out, name, "diagnostics.csv"))
        column = "facet_planarity_error"
        if column not in diag or not any(math.isfinite(x) for x in numbers(diag[column])):
            print("plot_run.py: %s reports no facet planarity error; no Fig. 8 plot" % name)
            continue
        fig, (a, b) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
        a.plot(numbers(diag["t"]), numbers(diag[column]), ".", ms=3, color="tab:purple")
        a.set_ylabel("facet planarity error [m]")
        a.set_title("%s: facet planarity error beside the velocity error (paper Fig. 8)" % name)
        for axis, c in zip("xyz", COLOURS):
            b.plot(t, numbers(errors["ev_" + axis]), color=c, lw=1.0, label="ev_" + axis)
        b.set_ylabel("velocity error [m/s]")
        b.set_xlabel("t [s]")
        b.legend(fontsize=8)
        for ax in (a, b):
            ax.grid(alpha=0.3)
        fig.tight_layout()
        path = os.path.join(plots, "facet_planarity_%s.png" % name)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        made.append(path)
    return made


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    runs = [(name, load(d)) for name, d in estimator_dirs(out)]
    if not runs:
        sys.exit("plot_run.py: no estimator folder with errors.csv in %s" % out)
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    made = []
    for block, label, unit, name in (("v", "velocity", "m/s", "velocity_error.png"),
                                     ("p", "position", "m", "position_error.png")):
        error_plot(runs, block, label, unit, os.path.join(plots, name))
        made.append(os.path.join(plots, name))
    nees_plot(runs, os.path.join(plots, "nees.png"))
    made.append(os.path.join(plots, "nees.png"))
    if os.path.isfile(os.path.join(out, "scores.csv")):
        score_plot(out, os.path.join(plots, "range_feature_score.png"))
        made.append(os.path.join(plots, "range_feature_score.png"))
    made += planarity_plots(out, runs, plots)
    for path in made:
        print("wrote", path)


if __name__ == "__main__":
    main()
