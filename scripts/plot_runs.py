#!/usr/bin/python3
"""Figures from run folders, like the paper's: attitude against reference, tracking errors, the ESO
estimate against the true lumped disturbance and, for a cut, cutting force, blade speed and depth.
With several run folders (e.g. one scenario flown by each controller) their curves are overlaid,
labelled by the controller in each summary.json.

Uses Debian's python3-matplotlib (hence /usr/bin/python3).

Every time axis marks the cut's contact, separation (and failure, and the piece striking the
robot) of the first run; value axes are robust (plot_common.robust_limits: a one-sample spike of the
observer does not set the scale; the samples off scale are counted in the panel). With several
runs each ESO estimate is drawn as its 50 ms moving mean over its raw samples, faint.

Usage: scripts/plot_runs.py RUN_DIR [RUN_DIR...] --out DIR [--format png|svg|pdf]
Writes DIR/attitude.png, DIR/errors.png, DIR/eso.png and, when a run cut, DIR/cut.png (or .svg, .pdf).
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no window system
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402

AXES = ["roll", "pitch", "yaw"]
DEG = 180.0 / math.pi


def load(run_dir):
    with open(os.path.join(run_dir, "telemetry.csv"), newline="") as fh:
        rows = list(csv.DictReader(fh))
    with open(os.path.join(run_dir, "summary.json")) as fh:
        summary = json.load(fh)
    cols = {k: [float(r[k]) if k not in ("phase", "allocation_mode", "saw_state") else r[k] for r in rows]
            for k in rows[0].keys()}
    return cols, summary


def label(summary, many_scenarios):
    return f"{summary['scenario']} ({summary['controller']})" if many_scenarios else summary["controller"]


def save(fig, path):
    fig.tight_layout()
    pc.save(fig, path)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", required=True)
    pc.add_format_argument(ap)
    args = ap.parse_args()
    ext = "." + (args.format or "png")
    os.makedirs(args.out, exist_ok=True)
    runs = [load(d) for d in args.runs]
    many = len({s["scenario"] for _, s in runs}) > 1
    title = runs[0][1]["scenario"] if not many else "runs"
    many_runs = len(runs) > 1

    fig, axs = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    for i, ax in enumerate(AXES):
        for n, (c, s) in enumerate(runs):
            axs[i].plot(c["t_s"], [v * DEG for v in c[ax + "_rad"]], lw=1.2, label=label(s, many))
        c0 = runs[0][0]
        axs[i].plot(c0["t_s"], [v * DEG for v in c0[ax + "_ref_rad"]], "k--", lw=1.0, label="reference")
        pc.set_robust_ylim(axs[i], [[v * DEG for v in c[ax + "_rad"]] for c, _ in runs] +
                           [[v * DEG for v in c0[ax + "_ref_rad"]]])
        axs[i].set_ylabel(f"{ax} (deg)")
        axs[i].grid(alpha=0.3)
    pc.mark_events(axs, runs[0][1], legend_ax=axs[0])
    axs[0].legend(loc="upper right", fontsize=8)
    axs[0].set_title(f"{title}: attitude against reference")
    axs[-1].set_xlabel("time (s)")
    save(fig, os.path.join(args.out, "attitude" + ext))

    fig, axs = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    errs = []
    for i, ax in enumerate(AXES):
        for c, s in runs:
            err = [math.remainder(a - b, 2 * math.pi) * DEG for a, b in zip(c[ax + "_rad"], c[ax + "_ref_rad"])]
            axs[i].plot(c["t_s"], err, lw=1.0, label=label(s, many))
            errs.append(err)
        pc.set_robust_ylim(axs[i], errs)
        errs = []
        axs[i].set_ylabel(f"{ax} error (deg)")
        axs[i].grid(alpha=0.3)
    pc.mark_events(axs, runs[0][1], legend_ax=axs[0])
    axs[0].legend(loc="upper right", fontsize=8)
    axs[0].set_title(f"{title}: tracking errors")
    axs[-1].set_xlabel("time (s)")
    save(fig, os.path.join(args.out, "errors" + ext))

    fig, axs = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    for i, ax in enumerate(AXES):
        c, s = runs[0]
        axs[i].plot(c["t_s"], c["dist_true_" + ax + "_radps2"], "k", lw=1.2, label="true lumped disturbance", zorder=3)
        shown = [c["dist_true_" + ax + "_radps2"]]
        for n, (c, s) in enumerate(runs):
            est = c["eso_dist_" + ax + "_radps2"]
            colour = f"C{n}"
            if many_runs:
                # Three noisy estimates over one another read as one smear: each as its 50 ms mean,
                # its raw samples faint behind it.
                axs[i].plot(c["t_s"], est, lw=0.5, alpha=0.25, color=colour)
                axs[i].plot(c["t_s"], pc.moving_mean(c["t_s"], est, 0.05), lw=1.2, color=colour,
                            label=f"ESO estimate, {label(s, many)} (50 ms mean; raw faint)")
            else:
                axs[i].plot(c["t_s"], est, lw=1.0, alpha=0.9, color=colour, label=f"ESO estimate, {label(s, many)}")
            shown.append(est)
        pc.set_robust_ylim(axs[i], shown)
        axs[i].set_ylabel(f"{ax} (rad/s²)")
        axs[i].grid(alpha=0.3)
    pc.mark_events(axs, runs[0][1], legend_ax=axs[0])
    axs[0].legend(loc="upper right", fontsize=8)
    axs[0].set_title(f"{title}: ESO disturbance estimate against the truth")
    axs[-1].set_xlabel("time (s)")
    save(fig, os.path.join(args.out, "eso" + ext))

    cut_runs = [(c, s) for c, s in runs if s["cut"]["attempted"]]
    if cut_runs:
        fig, axs = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
        for c, s in cut_runs:
            lab = label(s, many)
            axs[0].plot(c["t_s"], c["cutting_force_N"], lw=1.2, label=f"cutting force Fx, {lab}")
            axs[0].plot(c["t_s"], c["feed_force_N"], lw=1.0, ls=":", label=f"feed force Fy, {lab}")
            axs[1].plot(c["t_s"], [w * 60 / (2 * math.pi) for w in c["blade_speed_radps"]], lw=1.2, label=lab)
            axs[2].plot(c["t_s"], [d * 1000 for d in c["cut_depth_m"]], lw=1.2, label=lab)
            failure = s["cut"].get("failure")
            if s["cut"].get("failure_time_s") is not None and failure not in (None, "none"):
                # The failure named on its line, in each panel's top corner beside it.
                for a in axs:
                    a.annotate(str(failure), xy=(s["cut"]["failure_time_s"], 1.0), xycoords=("data", "axes fraction"),
                               xytext=(3, -3), textcoords="offset points", ha="left", va="top",
                               color=pc.OKABE_ITO["vermillion"], fontsize=8, rotation=90)
        pc.mark_events(axs, cut_runs[0][1], legend_ax=axs[2])
        pc.set_robust_ylim(axs[0], [c["cutting_force_N"] for c, _ in cut_runs] + [c["feed_force_N"] for c, _ in cut_runs])
        axs[0].set_ylabel("force (N)")
        axs[1].set_ylabel("blade speed (rpm)")
        axs[2].set_ylabel("cut depth (mm)")
        for a in axs:
            a.grid(alpha=0.3)
            a.legend(loc="upper right", fontsize=8)
        axs[0].set_title(f"{title}: the cut")
        axs[-1].set_xlabel("time (s)")
        save(fig, os.path.join(args.out, "cut" + ext))
    print(f"plots written to {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
