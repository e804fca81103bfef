#!/usr/bin/env python3
"""Tunes three NFTSM gains with scipy.optimize on the paper's disturbance scenario, through overrides.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/tune_nftsm.py [--out DIR] [--quick]

The gains tuned, the same for roll and pitch (yaw keeps its own): controller.nftsm.k2 (the terminal
term's weight), controller.nftsm.k (the proportional reaching rate) and controller.nftsm.epsilon
(the constant reaching rate), searched in log space by Nelder-Mead from the scenario's values.

The cost of a run (scenarios/paper_disturbance.yaml, cut to its first 6 s: the sine references
under the three torque steps, 4 s with --quick) is

    rms roll error + rms pitch error (deg)  +  0.05 * rms tick-to-tick change of the roll and
    pitch torque commands (N m)

the second term a small price on chattering, which high reaching gains buy lower errors with. A
run that does not complete costs 1000; a gain the scenario's validation refuses (ScenarioError)
costs infinity.

Prints the cost before and after and the gains found, and saves DIR/tune_nftsm.png (default
out/python): the roll and pitch errors over time, before and after. --quick (the test): fewer
evaluations on a shorter run. Exits with 1 if the cost did not improve.
"""

import argparse
import math
import os
import sys

import numpy as np
import scipy.optimize

import skyprune

GAINS = ("k2", "k", "epsilon")
SMOOTHNESS_WEIGHT = 0.05  # deg of rms error per N m of rms torque change per tick


def overrides(log_gains, duration_s):
    o = {"duration_s": duration_s, "output.telemetry_rate_hz": 0}
    defaults = {"k2": 0.5, "k": 50.0, "epsilon": 10.0}  # yaw's, kept
    for name, x in zip(GAINS, log_gains):
        g = math.exp(x)
        o[f"controller.nftsm.{name}"] = [g, g, defaults[name]]
    return o


def run(path, log_gains, duration_s):
    sim = skyprune.Simulation(skyprune.load_scenario(path, overrides(log_gains, duration_s)))
    return sim.run(), sim.telemetry


def cost_of(summary, tel):
    if summary["exit_status"] != "completed":
        return 1000.0
    a = summary["attitude"]
    chatter = math.sqrt(np.mean(np.diff(tel["torque_cmd_x_Nm"]) ** 2) + np.mean(np.diff(tel["torque_cmd_y_Nm"]) ** 2))
    return a["rms_roll_error_deg"] + a["rms_pitch_error_deg"] + SMOOTHNESS_WEIGHT * chatter


def plot(path_png, before, after, labels):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for ax, axis, torque in zip(axes, ("roll", "pitch"), ("dist_torque_x_Nm", "dist_torque_y_Nm")):
        acting = np.flatnonzero(np.abs(before[torque]) > 0.0)
        if acting.size:  # shade the span the scenario's disturbance torques act on this axis
            ax.axvspan(before["t_s"][acting[0]], before["t_s"][acting[-1]], color="0.92",
                       label=f"disturbance torque on {axis}")
        for tel, label, style in ((before, labels[0], "-"), (after, labels[1], "-")):
            err_deg = np.degrees(tel[f"{axis}_rad"] - tel[f"{axis}_ref_rad"])
            ax.plot(tel["t_s"], err_deg, style, lw=0.9, label=label)
        ax.set_ylabel(f"{axis} error (deg)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle("ESO-NFTSM on paper_disturbance: attitude error before and after tuning k2, k, epsilon")
    fig.tight_layout()
    fig.savefig(path_png, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description="Tune NFTSM gains with scipy.optimize.")
    parser.add_argument("--out", default=os.path.join("out", "python"), help="folder for tune_nftsm.png")
    parser.add_argument("--quick", action="store_true", help="a short run and few evaluations (the test)")
    args = parser.parse_args()
    duration_s, max_evaluations = (4.0, 12) if args.quick else (6.0, 60)
    path = skyprune.scenario_path("paper_disturbance.yaml")

    sc = skyprune.load_scenario(path)
    x0 = np.log([0.15, 50.0, 10.0])  # the scenario's roll/pitch gains (controller.nftsm defaults)
    evaluations = []

    def cost(x):
        try:
            c = cost_of(*run(path, x, duration_s))
        except skyprune.ScenarioError:
            c = math.inf
        evaluations.append(c)
        return c

    start_summary, start_tel = run(path, x0, duration_s)
    start_cost = cost_of(start_summary, start_tel)
    simplex = np.array([x0, x0 + [0.7, 0, 0], x0 + [0, 0.7, 0], x0 + [0, 0, 0.7]])
    result = scipy.optimize.minimize(
        cost, x0, method="Nelder-Mead", options={"maxfev": max_evaluations, "initial_simplex": simplex, "xatol": 0.02}
    )
    best_summary, best_tel = run(path, result.x, duration_s)
    best_cost = cost_of(best_summary, best_tel)

    print(f"scenario {sc.name}, first {duration_s} s; {len(evaluations)} evaluations (Nelder-Mead, log gains)")
    print(f"{'gain (roll, pitch)':20s}{'before':>10s}{'after':>10s}")
    for name, a, b in zip(GAINS, np.exp(x0), np.exp(result.x)):
        print(f"{'controller.nftsm.' + name:20s}{a:10.4g}{b:10.4g}")
    for key in ("rms_roll_error_deg", "rms_pitch_error_deg"):
        print(f"{key:20s}{start_summary['attitude'][key]:10.4f}{best_summary['attitude'][key]:10.4f}")
    improvement = (start_cost - best_cost) / start_cost
    print(f"cost: {start_cost:.4f} -> {best_cost:.4f} ({100.0 * improvement:.1f} % lower)")

    os.makedirs(args.out, exist_ok=True)
    png = os.path.join(args.out, "tune_nftsm.png")
    fmt = "k2 {:.3g}, k {:.3g}, epsilon {:.3g}"
    plot(png, start_tel, best_tel, ("before: " + fmt.format(*np.exp(x0)), "after: " + fmt.format(*np.exp(result.x))))
    print(f"plot: {png}")
    if not best_cost < start_cost:
        print("FAIL: the cost did not improve", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
