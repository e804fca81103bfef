#!/usr/bin/env python3
"""What a Python attitude controller costs per control tick, against the built-in law.

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [SCENARIO.yaml] [--repeat N]

Runs the scenario (default scenarios/paper_disturbance.yaml, 8 s: 4000 control ticks at 500 Hz)
headless with Simulation.run(), best of N (default 5) each:

  A  the scenario's own law (ESO-NFTSM), in C++;
  B  a trivial Python controller: it replays A's torque commands, one per call (a list lookup), so
     it flies A's trajectory tick for tick and both runs do the same work but for the call;
  C  a PD law in Python on numpy (40 e - 12 rate, scaled by the inertia): what a few small numpy
     operations add (another trajectory, the same number of ticks).

Prints the wall time of each, the cost over A per control tick in microseconds (target for B:
at most 5 us) and a last line that scripts can parse:
  bench_python: scenario=... control_ticks=... builtin_us_per_tick=... python_us_per_tick=...
  overhead_us_per_tick=... ratio=... pd_numpy_overhead_us_per_tick=...
It exits 0 whatever the figures are (targets are reported, not asserted).
"""

import argparse
import os
import sys
import time

import numpy as np

import skyprune


class Replay:
    """Returns the torques it was given, one per control tick: a controller that costs next to nothing.

    uses_observer: it replays ESO-NFTSM, so the stack treats it as it treats that law (the bumpless
    observer shift at the contact switch)."""

    uses_observer = True

    def __init__(self, torques):
        self.torques = torques
        self.i = 0

    def reset(self, obs):
        self.i = 0

    def update(self, obs):
        tau = self.torques[self.i]
        self.i += 1
        return tau


class NumpyPd:
    def update(self, obs):
        e = obs.reference_rad - obs.attitude_rad
        return obs.inertia_kgm2 @ (40.0 * e - 12.0 * obs.rate_radps)


def best_run(scenario, make_controller, repeat):
    best, summary, sim = float("inf"), None, None
    for _ in range(repeat):
        sim = skyprune.Simulation(scenario, controller=make_controller())
        t0 = time.perf_counter()
        summary = sim.run()
        best = min(best, time.perf_counter() - t0)
    return best, summary, sim


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("scenario", nargs="?", default=skyprune.scenario_path("paper_disturbance.yaml"))
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    # Every control tick in the telemetry: the replayed torques are the law's, tick for tick.
    scenario = skyprune.load_scenario(args.scenario, {"output.telemetry_rate_hz": 0})
    t_a, summary_a, sim_a = best_run(scenario, lambda: None, args.repeat)
    tel = sim_a.telemetry
    torques = [np.array(t) for t in zip(tel["torque_cmd_x_Nm"], tel["torque_cmd_y_Nm"], tel["torque_cmd_z_Nm"])]
    ticks = len(torques)
    t_b, summary_b, sim_b = best_run(scenario, lambda: Replay(torques), args.repeat)
    t_c, summary_c, _ = best_run(scenario, NumpyPd, args.repeat)

    same = np.array_equal(sim_b.telemetry["roll_rad"], tel["roll_rad"]) and summary_b["exit_status"] == summary_a["exit_status"]
    if not same:
        print("bench_python: warning: the replay did not fly the built-in law's trajectory", file=sys.stderr)
    if summary_c["sim_time_s"] != summary_a["sim_time_s"]:
        print("bench_python: warning: the numpy PD run ended early; its figure covers fewer ticks", file=sys.stderr)

    us = 1e6 / ticks
    print(f"scenario {os.path.basename(args.scenario)}: {summary_a['sim_time_s']} s, {ticks} control ticks, best of {args.repeat}")
    print(f"  A built-in law       {t_a * 1e3:8.2f} ms  {t_a * us:6.2f} us per control tick")
    print(f"  B Python (trivial)   {t_b * 1e3:8.2f} ms  {t_b * us:6.2f} us per control tick  "
          f"(+{(t_b - t_a) * us:.2f} us, x{t_b / t_a:.2f}; same trajectory: {same})")
    print(f"  C Python numpy PD    {t_c * 1e3:8.2f} ms  {t_c * us:6.2f} us per control tick  (+{(t_c - t_a) * us:.2f} us)")
    print(f"target: B adds at most 5 us per control tick: {'met' if (t_b - t_a) * us <= 5.0 else 'NOT met'}")
    print(
        f"bench_python: scenario={os.path.basename(args.scenario)} control_ticks={ticks} "
        f"builtin_us_per_tick={t_a * us:.3f} python_us_per_tick={t_b * us:.3f} "
        f"overhead_us_per_tick={(t_b - t_a) * us:.3f} ratio={t_b / t_a:.3f} "
        f"pd_numpy_overhead_us_per_tick={(t_c - t_a) * us:.3f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
