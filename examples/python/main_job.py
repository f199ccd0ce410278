#!/usr/bin/env python3
"""The main job from Python: hawkmoth forward flight with and without wing
mass (examples/cases/hawkmoth_forward.toml), plotted with matplotlib.

    python examples/python/main_job.py [--out out/python_main_job] [--beats 30]
"""
import argparse
import pathlib

import flapfsi

HERE = pathlib.Path(__file__).resolve().parent
CASE = HERE.parent / "cases" / "hawkmoth_forward.toml"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/python_main_job")
    ap.add_argument("--beats", type=float, default=30.0)
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    runs = {}
    for label, ratio in (("wing mass 4.66 %", 0.0466), ("massless wings", 0.0)):
        r = flapfsi.run(CASE, overrides={"flyer.wing_mass_ratio": ratio, "dynamics.duration_beats": args.beats},
                        output_dir=out / ("wing_mass" if ratio > 0 else "massless"))
        runs[label] = r
        s = r.summary
        print(f"{label}: final speed {s['final_forward_speed_mps']:.3f} m/s, "
              f"peak {s['peak_forward_speed_mps']:.3f} m/s, run time {s['run_time_s']:.2f} s")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for label, r in runs.items():
        axs[0].plot(r.history["t_beats"], r.history["u_mps"], label=label)
        axs[1].plot(r.history["t_beats"], r.history["pitch_deg"], label=label)
    axs[0].set_ylabel("forward speed (m/s)")
    axs[1].set_ylabel("body angle, nose up (deg)")
    axs[1].set_xlabel("time (wingbeats)")
    for a in axs:
        a.grid(alpha=0.3)
        a.legend()
    fig.tight_layout()
    fig.savefig(out / "main_job.png", dpi=120)
    print(f"wrote {out / 'main_job.png'}")


if __name__ == "__main__":
    main()
