#!/usr/bin/env python3
"""Axial velocity behind a body from flapfsi run folders (their wake_axis.csv), one curve each.

    wake_profiles.py RUN_DIR... [--label TEXT ...] [--reference L] [--out PLOT.png]

wake_axis.csv (written by every flow run with a body) holds u/U along the downstream axis,
coordinate in body diameters from the body's rearmost point. Prints JSON with each run's
reversed-flow length (summary.json's recirculation_length), its strongest reversed velocity
and, from case.toml, h (shortest box side / flow.cells, in diameters when the body radius is
0.5) and the GFD filter settings; --reference draws a published length as a vertical line.
"""
import argparse
import csv
import json
import os
import sys

import flowrun  # scripts/flowrun.py, next to this file


def load(folder):
    files = {n: os.path.join(folder, n) for n in ("wake_axis.csv", "summary.json")}
    for n, p in files.items():
        if not os.path.isfile(p):
            sys.exit(f"wake_profiles: {folder} has no {n}; expected a finished `flapfsi run` of a flow case with a body")
    with open(files["wake_axis.csv"]) as f:
        rows = list(csv.DictReader(f))
    if not rows or "coord" not in rows[0] or "value" not in rows[0]:
        sys.exit(f"wake_profiles: {files['wake_axis.csv']} needs the columns coord,value")
    x = [float(r["coord"]) for r in rows]
    u = [float(r["value"]) for r in rows]
    c = flowrun.case_values(folder, "wake_profiles")
    h = flowrun.h_over_diameter(c, "wake_profiles")
    with open(files["summary.json"]) as f:
        s = json.load(f)
    return {
        "dir": folder,
        "h_over_D": h,
        "gfd_filter": float(flowrun.value(c, "flow.gfd_filter", "wake_profiles")),
        # runs written before the key existed had the global scaling
        "gfd_filter_local_step": c.get("flow.gfd_filter_local_step", "false") == "true",
        "recirculation_length": s.get("recirculation_length"),
        "min_u": min(u),
        "x": x,
        "u": u,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--label", action="append", default=[], help="one per run, in order (default: h and filter)")
    ap.add_argument("--reference", type=float, help="a published reversed-flow length, in diameters")
    ap.add_argument("--out", help="PNG to write")
    a = ap.parse_args()
    if a.label and len(a.label) != len(a.runs):
        sys.exit(f"wake_profiles: {len(a.label)} --label given for {len(a.runs)} runs; give one per run or none")
    runs = [load(r) for r in a.runs]
    for k, r in enumerate(runs):
        r["label"] = a.label[k] if a.label else (
            f"h = D/{1.0 / r['h_over_D']:.3g}, filter {r['gfd_filter']:g}" + (" per node step" if r["gfd_filter_local_step"] else ""))
    print(json.dumps([{k: v for k, v in r.items() if k not in ("x", "u")} for r in runs], indent=2))
    if a.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4))
        for r in runs:
            ax.plot(r["x"], r["u"], label=r["label"] + (f" (L = {r['recirculation_length']:.3f} D)" if r["recirculation_length"] else ""))
        ax.axhline(0.0, color="k", lw=0.6)
        if a.reference is not None:
            ax.axvline(a.reference, color="k", ls="--", lw=0.8, label=f"published length {a.reference:g} D")
        ax.set_xlim(0.0, 3.0)
        ax.set_xlabel("distance behind the body / D")
        ax.set_ylabel("u / U on the axis")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.out, dpi=110)
        print(f"wake_profiles: wrote {a.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
