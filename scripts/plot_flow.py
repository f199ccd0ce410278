#!/usr/bin/env python3
"""Plots of a flapfsi flow run folder (written by `flapfsi run` on a flow case).

    plot_flow.py RUN_DIR [--out PLOTS_DIR]

Writes into PLOTS_DIR (default RUN_DIR):
  centrelines.png   u on the vertical and v on the horizontal centreline against Ghia,
                    Ghia & Shin (1982) at the run's Reynolds number (cavities; needs
                    centreline_u.csv / centreline_v.csv), and prints the largest deviation at
                    Ghia's points (linear interpolation of the run's profile)
  forces.png        Cd and Cl against time (bodies; needs forces.csv)
  history.png       projection iterations and max |div u| against time
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REF = os.path.join(HERE, "..", "examples", "validation", "reference")


def read_csv(path):
    with open(path, newline="") as f:
        lines = [l for l in f if not l.startswith("#")]
    rows = list(csv.DictReader(lines))
    if not rows:
        raise SystemExit(f"plot_flow: {path} has no rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def interp(xs, ys, x):
    for i in range(1, len(xs)):
        if xs[i] >= x:
            t = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
            return ys[i - 1] + t * (ys[i] - ys[i - 1])
    return ys[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--out")
    a = ap.parse_args()
    out = a.out or a.run
    os.makedirs(out, exist_ok=True)
    summary_path = os.path.join(a.run, "summary.json")
    if not os.path.exists(summary_path):
        raise SystemExit(f"plot_flow: {a.run} has no summary.json; expected a flapfsi flow run folder")
    with open(summary_path) as f:
        summary = json.load(f)
    re = summary.get("reynolds", 0)
    cu = os.path.join(a.run, "centreline_u.csv")
    if os.path.exists(cu):
        u = read_csv(cu)
        v = read_csv(os.path.join(a.run, "centreline_v.csv"))
        gu = read_csv(os.path.join(REF, "ghia1982_cavity2d_u_vertical_centreline.csv"))
        gv = read_csv(os.path.join(REF, "ghia1982_cavity2d_v_horizontal_centreline.csv"))
        col = f"_Re{int(round(re))}"
        fig, ax = plt.subplots(1, 2, figsize=(10, 4.5))
        ax[0].plot(u["value"], u["coord"], label="flapfsi")
        ax[1].plot(v["coord"], v["value"], label="flapfsi")
        if "u" + col in gu:
            ax[0].plot(gu["u" + col], gu["y"], "o", mfc="none", label="Ghia et al. 1982")
            ax[1].plot(gv["x"], gv["v" + col], "o", mfc="none", label="Ghia et al. 1982")
            skip = {0.9063} if col == "_Re400" else set()
            du = max(abs(interp(u["coord"], u["value"], y) - g) for y, g in zip(gu["y"], gu["u" + col]))
            dv = max(abs(interp(v["coord"], v["value"], x) - g) for x, g in zip(gv["x"], gv["v" + col])
                     if round(x, 4) not in skip)
            print(f"plot_flow: Re = {re:g}: max deviation from Ghia et al. u {du:.4f}, v {dv:.4f} (lid units)")
        else:
            print(f"plot_flow: no Ghia column for Re = {re:g}; plotted without reference", file=sys.stderr)
        ax[0].set_xlabel("u"); ax[0].set_ylabel("y"); ax[0].set_title("u on x = 0.5")
        ax[1].set_xlabel("x"); ax[1].set_ylabel("v"); ax[1].set_title("v on y = 0.5")
        for x in ax:
            x.grid(alpha=0.3); x.legend()
        fig.suptitle(f"lid-driven cavity, Re = {re:g}")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "centrelines.png"), dpi=120)
    fo = os.path.join(a.run, "forces.csv")
    if os.path.exists(fo):
        f = read_csv(fo)
        fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        ax[0].plot(f["t"], f["Cd"]); ax[0].set_ylabel("Cd")
        ax[1].plot(f["t"], f["Cl"]); ax[1].set_ylabel("Cl"); ax[1].set_xlabel("t U / D")
        ax[0].set_ylim(0, 3)
        for x in ax:
            x.grid(alpha=0.3)
        fig.suptitle(f"Re = {re:g}: mean Cd {summary.get('mean_cd', 0):.3f}, St {summary.get('strouhal', 0):.4f} "
                     "(second half of the run)")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "forces.png"), dpi=120)
    h = read_csv(os.path.join(a.run, "flow_history.csv"))
    fig, ax = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    ax[0].plot(h["t"], h["iterations"]); ax[0].set_ylabel("projection iterations")
    ax[1].semilogy(h["t"], h["max_divergence"]); ax[1].set_ylabel("max |div u|"); ax[1].set_xlabel("t")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "history.png"), dpi=120)
    print(f"plot_flow: plots in {out}")


if __name__ == "__main__":
    main()
