#!/usr/bin/env python3
"""Two policies in the cut environment (skyprune.env.CutEnv on scenarios/paper_cut_45mm.yaml).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/cut_env.py [--episodes N] [--seed S]

- scripted: a zero residual torque, i.e. the project's ESO-NFTSM alone: the paper's cut;
- random: residual torques drawn uniformly from the action space (+-5 N m roll and pitch, +-1 N m
  yaw), a new one every 20 ms: the roll it adds tilts the blade in its kerf.

Prints each episode's return, length and outcome (cut through or snapped, or the failure), and each
policy's mean return. Exits with 1 unless the scripted policy cuts the branch in every episode.
"""

import argparse
import sys

import numpy as np

from skyprune.env import CutEnv


def episode(env, policy, seed):
    obs, info = env.reset(seed=seed)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        steps += 1
        if terminated or truncated:
            return total, steps, info


def main():
    parser = argparse.ArgumentParser(description="A random and a scripted policy in CutEnv.")
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1, help="episode i is reset with seed + i")
    args = parser.parse_args()

    env = CutEnv()
    zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    policies = {"scripted (zero residual)": lambda obs: zero, "random": lambda obs: env.action_space.sample()}
    print(f"CutEnv: action {env.action_space.shape} N m, observation {env.observation_space.shape}, "
          f"step {env.step_s} s")
    successes = {}
    for name, policy in policies.items():
        returns, cut = [], 0
        for i in range(args.episodes):
            total, steps, info = episode(env, policy, args.seed + i)
            outcome = f"cut ({info['separation']})" if info["success"] else (
                f"failed: {info['failure'] or info['exit_status']}" if info["failure"] or info["exit_status"] != "running"
                else "not cut by the end")
            print(f"{name:26s} seed {args.seed + i}: return {total:8.4f} in {steps:4d} steps "
                  f"({info['t_s']:.2f} s), {outcome}")
            returns.append(total)
            cut += info["success"]
        successes[name] = cut
        print(f"{name:26s} mean return {np.mean(returns):.4f}, cut {cut}/{args.episodes}")
    env.close()
    if successes["scripted (zero residual)"] != args.episodes:
        print("FAIL: the scripted policy did not cut the branch every time", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
