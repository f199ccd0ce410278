#!/usr/bin/env python3
"""Grid-convergence study of a flow body's drag from three or more flapfsi run folders.

    grid_study.py RUN_DIR... [--at T] [--reference CD] [--out PLOT.png]

Each RUN_DIR is a finished `flapfsi run` of the same case at a different flow.cells. Reads
h from case.toml (shortest box side / flow.cells, in body diameters when the body radius is
0.5) and Cd at time T (default: the last time all runs reached) from forces.csv. With three
grids h1 > h2 > h3 it solves Cd(h) = Cd0 + C h^p for the observed order p (any refinement
ratios: p is the root of (f1 - f2)/(f2 - f3) = (h1^p - h2^p)/(h2^p - h3^p)) and the Richardson
estimate Cd0, and prints JSON (with the pressure and viscous parts of Cd where forces.csv
splits Fx, and the order and Richardson value of each part and the sum of the parts' limits);
with --out it plots Cd(t) per grid, Cd against h^p and the parts against h.
"""
import argparse
import csv
import json
import math
import os
import sys

import flowrun  # scripts/flowrun.py, next to this file


def load_run(folder):
    case = flowrun.case_values(folder, "grid_study")
    forces = os.path.join(folder, "forces.csv")
    if not os.path.exists(forces):
        raise SystemExit(f"grid_study: {forces} is missing; expected a finished flapfsi flow run with a body")
    h = flowrun.h_over_diameter(case, "grid_study")
    cells = int(case["flow.cells"])
    t, cd, cdp, cdv = [], [], [], []
    with open(forces, newline="") as f:
        for row in csv.DictReader(f):
            t.append(float(row["t"]))
            cd.append(float(row["Cd"]))
            # the pressure and viscous parts of Cd, where forces.csv splits Fx
            if "Fx_pressure" in row and float(row["Fx"]) != 0.0:
                cdp.append(cd[-1] * float(row["Fx_pressure"]) / float(row["Fx"]))
                cdv.append(cd[-1] * float(row["Fx_viscous"]) / float(row["Fx"]))
    if not t:
        raise SystemExit(f"grid_study: {forces} has no rows")
    run = {"dir": folder, "h": h, "cells": cells, "t": t, "cd": cd}
    if len(cdp) == len(t):
        run["cd_pressure"], run["cd_viscous"] = cdp, cdv
    return run


def cd_at(run, time, key="cd"):
    t, cd = run["t"], run[key]
    if time > t[-1] + 1e-9:
        raise SystemExit(f"grid_study: {run['dir']} ends at t = {t[-1]:.4g}, before t = {time:.4g}")
    for i in range(1, len(t)):
        if t[i] >= time:
            a = (time - t[i - 1]) / (t[i] - t[i - 1])
            return cd[i - 1] + a * (cd[i] - cd[i - 1])
    return cd[-1]


def observed_order(h, f):
    """p and f0 of f = f0 + C h^p through three points (h decreasing)."""
    (h1, h2, h3), (f1, f2, f3) = h, f
    if (f1 - f2) * (f2 - f3) <= 0.0:
        return None, None  # not monotone: no asymptotic order
    target = (f1 - f2) / (f2 - f3)

    def g(p):
        return (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p) - target

    lo, hi = 0.05, 12.0
    if g(lo) * g(hi) > 0.0:
        return None, None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0.0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    f0 = f3 - (f2 - f3) / ((h2 / h3) ** p - 1.0)
    return p, f0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--at", type=float, default=None, help="time at which Cd is compared")
    ap.add_argument("--reference", type=float, default=None, help="published Cd")
    ap.add_argument("--out", default=None, help="plot file")
    a = ap.parse_args()
    runs = sorted((load_run(d) for d in a.runs), key=lambda r: -r["h"])
    if len(runs) < 3:
        raise SystemExit("grid_study: expected at least three runs (three resolutions)")
    time = a.at if a.at is not None else min(r["t"][-1] for r in runs)
    cds = [cd_at(r, time) for r in runs]
    p, f0 = observed_order([r["h"] for r in runs[-3:]], cds[-3:])
    grids = []
    for r, c in zip(runs, cds):
        g = {"dir": r["dir"], "cells": r["cells"], "h_over_D": r["h"], "cd": c}
        if "cd_pressure" in r:
            g["cd_pressure"] = cd_at(r, time, "cd_pressure")
            g["cd_viscous"] = cd_at(r, time, "cd_viscous")
        grids.append(g)
    parts = all("cd_pressure" in g for g in grids)
    out = {
        "t": time,
        "grids": grids,
        "observed_order": p,
        "richardson_cd": f0,
    }
    if parts:
        # Each part on its own: where they converge from opposite sides the total's order says
        # little, and a part's order shows whether that part is in the asymptotic range.
        out["parts"] = {}
        for name in ("pressure", "viscous"):
            pp, pf0 = observed_order([g["h_over_D"] for g in grids[-3:]], [g[f"cd_{name}"] for g in grids[-3:]])
            out["parts"][name] = {"observed_order": pp, "richardson_cd": pf0}
        # The sum of the parts' limits: the estimate to use where the parts converge at
        # different orders (then the total is no single power law and its own order is low).
        limits = [out["parts"][n]["richardson_cd"] for n in ("pressure", "viscous")]
        out["richardson_cd_from_parts"] = sum(limits) if None not in limits else None
    if a.reference is not None:
        out["reference_cd"] = a.reference
        out["finest_error_percent"] = 100.0 * (cds[-1] - a.reference) / a.reference
        if f0 is not None:
            out["richardson_error_percent"] = 100.0 * (f0 - a.reference) / a.reference
        if out.get("richardson_cd_from_parts") is not None:
            out["richardson_from_parts_error_percent"] = (
                100.0 * (out["richardson_cd_from_parts"] - a.reference) / a.reference)
    print(json.dumps(out, indent=2))
    if a.out:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 3 if parts else 2, figsize=(15 if parts else 10, 4))
        ax1, ax2 = axes[0], axes[1]
        for r in runs:
            ax1.plot(r["t"], r["cd"], label=f"h = D/{1.0 / r['h']:.0f}")
        if a.reference is not None:
            ax1.axhline(a.reference, color="k", ls="--", lw=0.8, label=f"reference {a.reference}")
        ax1.axvline(time, color="grey", lw=0.5)
        ax1.set_xlabel("t U / D")
        ax1.set_ylabel("Cd")
        ax1.set_ylim(min(cds) - 0.1, max(cds) + 0.15)
        ax1.legend()
        q = p if p is not None else 2.0
        ax2.plot([r["h"] ** q for r in runs], cds, "o-", label="runs")
        if f0 is not None:
            ax2.plot([0.0], [f0], "s", label=f"Richardson {f0:.4f} (p = {q:.2f})")
        if out.get("richardson_cd_from_parts") is not None:
            fp = out["richardson_cd_from_parts"]
            ax2.plot([0.0], [fp], "D", label=f"sum of the parts' limits {fp:.4f}")
        if a.reference is not None:
            ax2.axhline(a.reference, color="k", ls="--", lw=0.8)
        ax2.set_xlabel(f"(h/D)^{q:.2f}")
        ax2.ticklabel_format(axis="x", style="sci", scilimits=(-2, 2))  # h^p spans decades for large p
        ax2.set_ylabel(f"Cd at t = {time:.3g}")
        ax2.legend()
        if parts:
            ax3 = axes[2]
            hs = [g["h_over_D"] for g in grids]
            ax3.plot(hs, [g["cd_pressure"] for g in grids], "o-", label="pressure part")
            ax3.plot(hs, [g["cd_viscous"] for g in grids], "s-", label="viscous part")
            for name, mk in (("pressure", "o"), ("viscous", "s")):
                part = out["parts"][name]
                if part["richardson_cd"] is not None:
                    ax3.plot([0.0], [part["richardson_cd"]], mk, mfc="none", color="grey",
                             label=f"{name}: limit {part['richardson_cd']:.4f} (p = {part['observed_order']:.2f})")
            ax3.set_xlabel("h / D")
            ax3.set_ylabel(f"Cd part at t = {time:.3g}")
            ax3.set_xlim(-0.01, 1.1 * max(hs))
            ax3.margins(y=0.1)
            ax3.legend(loc="best", fontsize="small")
        fig.tight_layout()
        fig.savefig(a.out, dpi=110)
        print(f"grid_study: wrote {a.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
