#!/usr/bin/env python3
"""Plot the pitching moment against forward speed, one line per wing-plane angle.

    plot_sweep.py --out PLOTS_DIR [CSV_OR_RUN_DIR]

Reads pitch_moment_sweep.csv (written by examples/pitch_moment_sweep; give the
file or the folder holding it, default out/pitch_moment_sweep) and writes
PLOTS_DIR/pitch_moment_sweep.png: the cycle-averaged pitch-up moment about the
body CoM (nose up positive) against forward speed, with the least-squares line
and its R^2 per plane angle in the legend.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = ("plane_angle_deg", "speed_mps", "pitch_up_moment_Nm")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_sweep: {path} has a header but no rows")
    missing = [c for c in COLUMNS if c not in rows[0]]
    if missing:
        raise SystemExit(f"plot_sweep: {path} lacks the columns {', '.join(missing)}; "
                         "give a file written by examples/pitch_moment_sweep")
    return [{k: float(v) for k, v in r.items()} for r in rows]


def line_fit(x, y):
    """Least-squares slope, intercept and R^2 (nan when y is constant)."""
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    syy = sum((b - my) ** 2 for b in y)
    slope = sxy / sxx
    icpt = my - slope * mx
    ss_res = sum((b - icpt - slope * a) ** 2 for a, b in zip(x, y))
    return slope, icpt, (1.0 - ss_res / syy) if syy > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="folder for pitch_moment_sweep.png")
    ap.add_argument("csv", nargs="?", default="out/pitch_moment_sweep",
                    help="pitch_moment_sweep.csv or the folder holding it")
    args = ap.parse_args()
    path = args.csv
    if os.path.isdir(path):
        path = os.path.join(path, "pitch_moment_sweep.csv")
    if not os.path.isfile(path):
        sys.exit(f"plot_sweep: {path} not found; run examples/pitch_moment_sweep first")
    rows = read_csv(path)

    series = {}
    for r in rows:
        series.setdefault(r["plane_angle_deg"], []).append((r["speed_mps"], r["pitch_up_moment_Nm"]))

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for angle in sorted(series):
        pts = sorted(series[angle])
        v = [p[0] for p in pts]
        m = [p[1] * 1e6 for p in pts]  # µN m
        (line,) = ax.plot(v, m, "o", ms=4)
        label = f"{angle:g}°"
        if len(v) >= 2 and len(set(v)) >= 2:
            slope, icpt, r2 = line_fit(v, m)
            ax.plot([v[0], v[-1]], [icpt + slope * v[0], icpt + slope * v[-1]], "-",
                    color=line.get_color(), lw=1.2)
            label += f": slope {slope:.2f} µN·m/(m/s), R² = {r2:.4f}"
        line.set_label(label)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("forward speed (m/s)")
    ax.set_ylabel("mean pitch-up moment about CoM (µN·m)")
    ax.set_title("Pitching moment vs forward speed (tethered, quasi-steady)")
    ax.grid(alpha=0.3)
    ax.legend(title="wing-plane angle (forward tilt)", fontsize=8, title_fontsize=8)

    os.makedirs(args.out, exist_ok=True)
    out = os.path.join(args.out, "pitch_moment_sweep.png")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(f"plot_sweep: wrote {out}")


if __name__ == "__main__":
    main()
