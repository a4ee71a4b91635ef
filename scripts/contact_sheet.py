#!/usr/bin/python3
"""Tile frames of a EuRoC-layout dataset into one PNG, each labelled with its time and LRF range.

    scripts/contact_sheet.py --dataset DIR --out sheet.png [--frames 12] [--columns 4]

Frames are spread evenly over the sequence (first and last included). The label's range is the
LRF reading at the frame's time when the dataset has lrf0/, which for a nadir descent is the
height above the ground under the camera.
"""
import argparse
import csv
import os
import sys


def fail(message):
    print(f"contact_sheet: {message}", file=sys.stderr)
    sys.exit(1)


def read_rows(path):
    """Rows of a EuRoC CSV (comment header skipped) as lists of strings."""
    if not os.path.isfile(path):
        fail(f"{path}: no such file")
    rows = []
    with open(path, newline="") as f:
        for line_number, row in enumerate(csv.reader(f), start=1):
            if not row or row[0].startswith("#"):
                continue
            if len(row) < 2:
                fail(f"{path}:{line_number}: expected at least 2 columns, got {len(row)}")
            rows.append(row)
    if not rows:
        fail(f"{path}: no data rows")
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", required=True, help="dataset folder (holds mav0/)")
    parser.add_argument("--out", required=True, help="PNG to write")
    parser.add_argument("--frames", type=int, default=12)
    parser.add_argument("--columns", type=int, default=4)
    parser.add_argument("--overwrite", action="store_true", help="replace an existing --out")
    args = parser.parse_args()
    if args.frames < 1 or args.columns < 1:
        fail("--frames and --columns must be positive")
    if os.path.exists(args.out) and not args.overwrite:
        fail(f"{args.out} exists (pass --overwrite to replace it)")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    cam = os.path.join(args.dataset, "mav0", "cam0")
    images = [(int(r[0]), r[1].strip()) for r in read_rows(os.path.join(cam, "data.csv"))]
    ranges = {}
    lrf = os.path.join(args.dataset, "mav0", "lrf0", "data.csv")
    if os.path.isfile(lrf):
        ranges = {int(r[0]): float(r[1]) for r in read_rows(lrf)}
    n = min(args.frames, len(images))
    picks = [images[round(k * (len(images) - 1) / max(n - 1, 1))] for k in range(n)]
    t0 = images[0][0]
    rows = (n + args.columns - 1) // args.columns
    fig, axes = plt.subplots(rows, args.columns, figsize=(3.2 * args.columns, 2.6 * rows),
                             squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, (t_ns, name) in zip(axes.flat, picks):
        path = os.path.join(cam, "data", name)
        if not os.path.isfile(path):
            fail(f"{path}: listed in cam0/data.csv but missing")
        ax.imshow(mpimg.imread(path), cmap="gray", vmin=0, vmax=1)
        label = f"t = {(t_ns - t0) * 1e-9:.1f} s"
        if t_ns in ranges:
            label += f", LRF {ranges[t_ns]:.0f} m"
        ax.set_title(label, fontsize=9)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"contact_sheet: wrote {args.out} ({n} frames)")


if __name__ == "__main__":
    main()
