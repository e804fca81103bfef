#!/usr/bin/env python3
"""A PD attitude law written in Python, flying the paper's step scenario (scenarios/paper_step.yaml).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/pd_controller.py [--out DIR]

Per axis i of [roll, pitch, yaw], the law of examples/pd_plugin in Python:

    tau_i = J_i (kp e_i + kd (ref_rate_i - rate_i) + ref_accel_i),    e = ref - attitude (yaw wrapped)

with J the nominal inertia of the allocation frame: kp = 40 1/s^2, kd = 12 1/s give a natural
frequency of 6.3 rad/s and a damping ratio of 0.95 on each axis. It ignores the disturbance
observer, so it is not meant to beat ESO-NFTSM: the script prints both.

It exits with 1 unless the run completes, passes the scenario's checks (no overshoot beyond
12 deg) and settles within 0.5 deg of every reference by the end.
"""

import argparse
import math
import sys

import numpy as np

import skyprune


class PD:
    """obs is valid only during the call: the law keeps nothing of it."""

    def __init__(self, kp=40.0, kd=12.0):
        self.kp, self.kd = kp, kd

    def update(self, obs):
        e = obs.reference_rad - obs.attitude_rad
        e[2] = (e[2] + math.pi) % (2.0 * math.pi) - math.pi  # e is a new array: ours to change
        accel = self.kp * e + self.kd * (obs.reference_rate_radps - obs.rate_radps) + obs.reference_accel_radps2
        return obs.inertia_kgm2 @ accel  # (3, 3) diagonal @ (3,): body torques in N m


def final_error_deg(sim):
    tel = sim.telemetry
    err = [tel[f"{a}_ref_rad"][-1] - tel[f"{a}_rad"][-1] for a in ("roll", "pitch", "yaw")]
    return np.degrees(np.abs(err))


def main():
    parser = argparse.ArgumentParser(description="A Python PD attitude law on paper_step.")
    parser.add_argument("--out", help="write the run's output folder here")
    args = parser.parse_args()

    scenario = skyprune.load_scenario(skyprune.scenario_path("paper_step.yaml"))
    pd_sim = skyprune.Simulation(scenario, controller=PD())
    pd = pd_sim.run(out_dir=args.out)
    builtin_sim = skyprune.Simulation(scenario)
    builtin = builtin_sim.run()

    print(f"{'':24s}{'python pd':>12s}{'nftsm':>12s}")
    for key in ("max_abs_roll_deg", "max_abs_pitch_deg", "rms_roll_error_deg", "rms_pitch_error_deg", "rms_yaw_error_deg"):
        print(f"{key:24s}{pd['attitude'][key]:12.3f}{builtin['attitude'][key]:12.3f}")
    final = final_error_deg(pd_sim)
    print(f"{'final error (deg)':24s}{np.array2string(final, precision=3):>24s}")
    print(f"exit status: {pd['exit_status']}; the scenario's checks passed: {pd['passed']}")

    failures = []
    if pd["exit_status"] != "completed":
        failures.append(f"the run ended as {pd['exit_status']}: {pd['exit_reason']}")
    if not pd["passed"]:
        failures += [f"check {c['name']}: {c['value']} (limit {c['limit']})" for c in pd["checks"] if not c["passed"]]
    if np.any(final > 0.5):
        failures.append(f"not settled within 0.5 deg of the references: {final} deg")
    for f in failures:
        print(f"FAIL: {f}", file=sys.stderr)
    print("PASS" if not failures else "FAIL")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
