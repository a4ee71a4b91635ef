#!/usr/bin/env python3
"""Plots of a sirvio_mc Monte Carlo (docs/eval.md "Monte Carlo"), written to DIR/plots/:

  velocity_errors.png   every run's velocity error per axis (W, true minus estimate), stacked,
                        one row per estimator (the paper's Fig. 9); diverged runs in red
  final_velocity_error.png  distribution of the final velocity error norm per estimator
  nees_v.png            the run-averaged velocity NEES over time with its chi2(3N)/N band
  run0/                 run 0 alone (the single-run experiments): velocity_modes.png, the
                        velocity error with and without range features per back-end (the
                        paper's Fig. 5); facet_planarity_<estimator>.png, the facet's planarity
                        error beside the velocity error (Fig. 8), from plot_run.py; and
                        plot_run.py's velocity_error.png (with its own 3 sigma) and nees.png

usage: plot_mc.py DIR
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_run  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def num(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def manifest(dir_):
    fields = {}
    with open(os.path.join(dir_, "manifest.txt")) as f:
        for line in f.read().splitlines()[1:]:
            key, _, value = line.partition(": ")
            fields[key] = value
    return int(fields["runs"]), fields["estimators"].split(","), fields["mode"], fields["seed"]


def main(dir_):
    runs, estimators, mode, seed = manifest(dir_)
    out = os.path.join(dir_, "plots")
    os.makedirs(out, exist_ok=True)
    title = f"{runs} runs, seed {seed}, {mode} mode"

    finals = {e: [] for e in estimators}
    diverged = {e: set() for e in estimators}
    for k in range(runs):
        header, rows = read_csv(os.path.join(dir_, "runs", str(k), "run.csv"))
        for r in rows:
            if r[0] in finals:
                finals[r[0]].append(num(r[2]))
                if r[1] == "1":
                    diverged[r[0]].add(k)

    # Fig. 9: stacked velocity errors.
    fig, axes = plt.subplots(len(estimators), 3, figsize=(13, 2.3 * len(estimators) + 0.6),
                             sharex=True, squeeze=False)
    for i, e in enumerate(estimators):
        curves, magnitudes = [], []
        for k in range(runs):
            header, rows = read_csv(os.path.join(dir_, "runs", str(k), e, "errors.csv"))
            t = [num(r[0]) for r in rows]
            ev = [[num(r[4 + a]) for r in rows] for a in range(3)]
            curves.append((k, t, ev))
            magnitudes += [abs(v) for a in range(3) for v in ev[a] if math.isfinite(v)]
        magnitudes.sort()
        limit = max(1.0, 1.2 * magnitudes[int(0.95 * (len(magnitudes) - 1))]) if magnitudes else 1.0
        for a, axis in enumerate("xyz"):
            ax = axes[i][a]
            for k, t, ev in curves:
                bad = k in diverged[e]
                ax.plot(t, ev[a], lw=0.6, color="tab:red" if bad else "tab:blue",
                        alpha=0.8 if bad else 0.35)
            ax.axhline(0.0, color="k", lw=0.5)
            ax.set_ylim(-limit, limit)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(f"velocity error {axis} (W)")
            if a == 0:
                ax.set_ylabel(f"{e}\n[m/s]", fontsize=8)
            if i == len(estimators) - 1:
                ax.set_xlabel("t [s]")
        axes[i][2].text(0.98, 0.92, f"{len(diverged[e])}/{runs} diverged", ha="right", va="top",
                        transform=axes[i][2].transAxes, fontsize=8, color="tab:red")
    fig.suptitle(f"Velocity error of every run (diverged in red; y clipped at the 95th "
                 f"percentile x 1.2), {title}")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "velocity_errors.png"), dpi=90)
    plt.close(fig)

    # Final velocity error distributions.
    fig, ax = plt.subplots(figsize=(9, 4.5))
    data = [[v for v in finals[e] if math.isfinite(v) and v > 0] or [math.nan] for e in estimators]
    ax.boxplot(data, labels=estimators, showfliers=True, whis=(0, 100))
    for i, e in enumerate(estimators):
        xs = [i + 1 + 0.15 * ((k % 7) - 3) / 3 for k in range(len(finals[e]))]
        colors = ["tab:red" if k in diverged[e] else "tab:blue" for k in range(len(finals[e]))]
        ax.scatter(xs, finals[e], s=8, c=colors, alpha=0.6, zorder=3)
    ax.set_yscale("log")
    ax.set_ylabel("final |v_true - v_est| [m/s]")
    ax.set_title(f"Final velocity error per run (red: diverged), {title}")
    ax.grid(alpha=0.3, which="both")
    plt.setp(ax.get_xticklabels(), rotation=15, fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "final_velocity_error.png"), dpi=90)
    plt.close(fig)

    # Run-averaged NEES with its band.
    header, rows = read_csv(os.path.join(dir_, "nees_v.csv"))
    cols = 2 if len(estimators) > 1 else 1
    nrows = (len(estimators) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(12, 2.6 * nrows + 0.6), sharex=True,
                             squeeze=False)
    for i, e in enumerate(estimators):
        ax = axes[i // cols][i % cols]
        mine = [r for r in rows if r[0] == e]
        t = [num(r[1]) for r in mine]
        nees = [num(r[3]) for r in mine]
        lower = [num(r[4]) for r in mine]
        upper = [num(r[5]) for r in mine]
        ax.plot(t, nees, lw=0.8, color="tab:blue", label="NEES_v averaged over the runs at t")
        ax.axhline(3.0, color="k", lw=0.6, ls=":", label="dimension 3")
        ax.fill_between(t, lower, upper, color="tab:green", alpha=0.2,
                        label="95% band of chi2(3M)/M, M runs at t")
        ax2 = ax.twinx()
        ax2.plot(t, [int(r[2]) for r in mine], color="tab:gray", lw=0.6, ls="--")
        ax2.set_ylabel("runs M", fontsize=7, color="tab:gray")
        ax.set_yscale("log")
        ax.set_title(e, fontsize=9)
        ax.grid(alpha=0.3, which="both")
        if i == 0:
            ax.legend(fontsize=7, loc="upper left")
    for i in range(len(estimators), nrows * cols):
        axes[i // cols][i % cols].axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(f"Velocity NEES averaged over runs, {title}")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "nees_v.png"), dpi=90)
    plt.close(fig)

    single_run(dir_, estimators, title)


def single_run(dir_, estimators, title):
    """Figures of run 0 alone, to DIR/plots/run0/."""
    run = os.path.join(dir_, "runs", "0")
    plots = os.path.join(dir_, "plots", "run0")
    os.makedirs(plots, exist_ok=True)
    runs = [(name, plot_run.load(os.path.join(run, name))) for name in estimators]
    plot_run.error_plot(runs, "v", "velocity", "m/s", os.path.join(plots, "velocity_error.png"))
    plot_run.nees_plot(runs, os.path.join(plots, "nees.png"))
    plot_run.planarity_plots(run, runs, plots)

    # Fig. 5: the velocity error norm of each LRF mode, one panel per back-end.
    backends = sorted({e.split("_", 1)[0] for e in estimators})
    styles = {"none": ("tab:red", "visual only"), "facet": ("tab:orange", "range facet"),
              "range_feature": ("tab:blue", "range feature")}
    fig, axes = plt.subplots(len(backends), 1, figsize=(10, 3.2 * len(backends)), sharex=True,
                             squeeze=False)
    for ax, backend in zip(axes[:, 0], backends):
        for e in estimators:
            b, mode = e.split("_", 1)
            if b != backend:
                continue
            header, rows = read_csv(os.path.join(run, e, "errors.csv"))
            t = [num(r[0]) for r in rows]
            ev = [math.sqrt(sum(num(r[4 + a]) ** 2 for a in range(3))) for r in rows]
            colour, label = styles.get(mode, ("k", mode))
            ax.plot(t, ev, color=colour, lw=1.0, label=label)
        ax.set_yscale("log")
        ax.set_ylabel("|v_true - v_est| [m/s]")
        ax.set_title(f"{backend}: velocity error of each LRF mode")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(f"run 0, {title}")
    fig.tight_layout()
    fig.savefig(os.path.join(plots, "velocity_modes.png"), dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
