#!/usr/bin/env python3
"""Parameter sweep: forward speed reached after N beats against the wing
mass ratio, for the main job's case, plotted with matplotlib.

    python examples/python/sweep_wing_mass.py [--out out/python_sweep] [--beats 30] [--points 6]
"""
import argparse
import pathlib

import numpy as np

import flapfsi

CASE = pathlib.Path(__file__).resolve().parent.parent / "cases" / "hawkmoth_forward.toml"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/python_sweep")
    ap.add_argument("--beats", type=float, default=30.0)
    ap.add_argument("--points", type=int, default=6)
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ratios = np.linspace(0.0, 0.10, args.points)
    final, peak = [], []
    for ratio in ratios:
        s = flapfsi.run(CASE, overrides={"flyer.wing_mass_ratio": float(ratio),
                                         "dynamics.duration_beats": args.beats}).summary
        final.append(s["final_forward_speed_mps"])
        peak.append(s["peak_forward_speed_mps"])
        print(f"wing mass ratio {ratio:.3f}: final {final[-1]:.3f} m/s, peak {peak[-1]:.3f} m/s")
    np.savetxt(out / "sweep.csv", np.column_stack([ratios, final, peak]), delimiter=",",
               header="wing_mass_ratio,final_speed_mps,peak_speed_mps", comments="")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ratios, final, "o-", label="final")
    ax.plot(ratios, peak, "s--", label="peak")
    ax.set_xlabel("wing mass ratio (both wings / total mass)")
    ax.set_ylabel(f"forward speed after {args.beats:g} beats (m/s)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "sweep.png", dpi=120)
    print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.png'}")


if __name__ == "__main__":
    main()
