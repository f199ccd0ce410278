#!/usr/bin/env python3
"""Turn flapfsi output folders into PNG plots, overlaying several runs.

    plot_runs.py --out PLOTS_DIR RUN_DIR[=LABEL] [RUN_DIR[=LABEL] ...]

Reads history.csv (and wingtips.csv when present) from each run folder and
writes into PLOTS_DIR:
  pitch.png       body angle (nose up) against wingbeats
  speed.png       forward and vertical speed against wingbeats
  forces.png      every *_N and *_Nm column of history.csv
  wingtips.png    left-wing tip path relative to the wing root, body frame
                  (the whole run; the paper's Fig. 5 shows it at top speed)
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_runs: {path} has a header but no rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="folder for the PNG files")
    ap.add_argument("runs", nargs="+", help="run folder, optionally =label")
    args = ap.parse_args()
    runs = []
    for spec in args.runs:
        path, _, label = spec.partition("=")
        hist = os.path.join(path, "history.csv")
        if not os.path.isfile(hist):
            sys.exit(f"plot_runs: {hist} not found; give a folder written by a flapfsi run")
        tips = os.path.join(path, "wingtips.csv")
        runs.append((label or os.path.basename(os.path.normpath(path)), read_csv(hist),
                     read_csv(tips) if os.path.isfile(tips) else None))
    os.makedirs(args.out, exist_ok=True)
    written = []

    def save(fig, name):
        p = os.path.join(args.out, name)
        fig.tight_layout()
        fig.savefig(p, dpi=120)
        plt.close(fig)
        written.append(p)

    fig, ax = plt.subplots(figsize=(7, 4))
    for label, h, _ in runs:
        ax.plot(h["t_beats"], h["pitch_deg"], label=label)
    ax.set_xlabel("time (wingbeats)")
    ax.set_ylabel("body angle, nose up (deg)")
    ax.grid(alpha=0.3)
    ax.legend()
    save(fig, "pitch.png")

    fig, axs = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for label, h, _ in runs:
        axs[0].plot(h["t_beats"], h["u_mps"], label=label)
        axs[1].plot(h["t_beats"], h["w_mps"], label=label)
    axs[0].set_ylabel("forward speed u (m/s)")
    axs[1].set_ylabel("vertical speed w (m/s)")
    axs[1].set_xlabel("time (wingbeats)")
    for a in axs:
        a.grid(alpha=0.3)
        a.legend()
    save(fig, "speed.png")

    force_cols = [k for k in runs[0][1] if k.endswith("_N") or k.endswith("_Nm")]
    if force_cols:
        fig, axs = plt.subplots(len(force_cols), 1, figsize=(7, 2.2 * len(force_cols)), sharex=True)
        axs = axs if len(force_cols) > 1 else [axs]
        for a, col in zip(axs, force_cols):
            for label, h, _ in runs:
                if col in h:
                    a.plot(h["t_beats"], h[col], label=label)
            a.set_ylabel(col)
            a.grid(alpha=0.3)
        axs[0].legend()
        axs[-1].set_xlabel("time (wingbeats)")
        save(fig, "forces.png")

    if any(t is not None for _, _, t in runs):
        fig, ax = plt.subplots(figsize=(6, 5))
        for label, _, t in runs:
            if t is None:
                continue
            # Relative to the wing root when the run wrote it (flapfsi run does).
            kx, kz = ("left_x_rel_B_m", "left_z_rel_B_m") if "left_x_rel_B_m" in t else ("left_x_B_m", "left_z_B_m")
            ax.plot(t[kx], t[kz], label=label, lw=0.8)
        ax.plot([0.0], [0.0], "k+", ms=12, label="wing root")
        ax.set_xlabel("tip x relative to the wing root, body frame (m)")
        ax.set_ylabel("tip z relative to the wing root, body frame (m)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend()
        save(fig, "wingtips.png")

    for p in written:
        print(f"plot_runs: wrote {p}")


if __name__ == "__main__":
    main()
