#!/usr/bin/env python3
"""How a pruning job's cost grows with its number of branches.

  bench/job_scaling.py [--build BUILD] [--counts 1,3,6,12,24] [--window S] [--full] [--crowded N]
                       [--tool callgrind|time] [--keep DIR]

For each count N it writes a job of N branches round one trunk (tiers 2 m apart, six branches to a
tier, 1 m long, 2, 3.5 and 4.5 cm in turn, a power line 6 m north; see branches()) and runs it:

- `--window S` (default 30): the first S seconds simulated (the transit to the first target and its
  cut), reported as instructions per simulated second;
- `--full`: the whole job (a battery large enough for every target, `max_job_time_s` off), reported
  as instructions per target.

`--crowded N` adds the job of N branches crowded into 10 deg and 1 cm (each overlapping its
neighbours) flown for 0.05 s, as the test suite's crowded job.

`--tool callgrind` (the default) counts instructions with valgrind (stable on a shared machine; a run
is 30-60 times slower); `--tool time` reports the process's user CPU time instead. Prints a Markdown
table. Nothing is asserted: the figures are for docs/results.md.
"""
import argparse
import pathlib
import re
import resource
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]

def branches(n):
    """N branches on tiers 2 m apart, six to a tier 60 deg apart (the tiers turned by 30 deg in turn),
    1 m long, 2, 3.5 and 4.5 cm in turn: room for the transit round each (the route keeps the robot's
    reach and a margin from every other branch and limb), so every target is reached and cut."""
    out = []
    for i in range(n):
        tier, slot = divmod(i, 6)
        d = (0.02, 0.035, 0.045)[i % 3]
        az = (60.0 * slot + 30.0 * (tier % 2) + 200.0) % 360.0
        out.append((d, 2.0 + 2.0 * tier, az, 0.4 if d < 0.03 else 0.5))
    return out


def job_yaml(n, duration_s, full):
    y = [f"name: job_scaling_{n}", f"duration_s: {duration_s}", "seed: 1"]
    y.append(f"robot: {{file: {ROOT / 'assets/robots/pruner.yaml'}, power: {{battery_capacity_Wh: 100000.0}}}}"
             if full else f"robot: {ROOT / 'assets/robots/pruner.yaml'}")
    y += ["controller: {type: nftsm}", "contact_detection: {lag_s: 0.05}", "allocation_switching: step",
          "tree:", "  trunk_base_m: [0.0, 0.0, 0.0]", "  trunk_diameter_m: 0.3", "  limb_length_m: 1.0",
          "  branches:"]
    for d, h, az, cut in branches(n):
        y.append(f"    - {{diameter_m: {d}, species: eucalyptus, height_m: {h}, azimuth_deg: {az:.3f}, "
                 f"lean_deg: 10.0, length_m: 1.0, cut_height_m: {cut}}}")
    y += ["power_line:", "  points_m: [[-15.0, 6.0, 5.0], [15.0, 6.0, 5.0]]", "  clearance_m: 1.0",
          f"cutting: {{species_file: {ROOT / 'assets/wood_species.yaml'}}}",
          "initial: {position_m: [0.0, -5.0, 2.5], yaw_rad: 1.5707963}",
          "mission: {type: pruning_job, order: given, approach_speed_mps: 0.03, standoff_m: 0.05, "
          "transit_speed_mps: 0.5}"]
    return "\n".join(y) + "\n"


def crowded_yaml(n, duration_s):
    # tests/scenarios/test_job_scenarios.cpp's crowdedJob with a two-point line
    y = [f"name: crowded_{n}", f"duration_s: {duration_s}", "seed: 1", f"robot: {ROOT / 'assets/robots/pruner.yaml'}",
         "tree:", "  branches:"]
    for i in range(n):
        y.append(f"    - {{diameter_m: 0.03, height_m: {2.0 + 0.001 * (i % 10):.6f}, azimuth_deg: {0.01 * i:.6f}}}")
    y += ["power_line:", "  clearance_m: 1.0", "  points_m: [[-15.0, 3.0, 5.0], [15.0, 3.0, 5.0]]",
          f"cutting: {{species_file: {ROOT / 'assets/wood_species.yaml'}}}",
          "initial: {position_m: [0.0, -5.0, 2.5]}", "mission: {type: pruning_job}"]
    return "\n".join(y) + "\n"


def run(binary, scenario, out_dir, tool):
    cmd = [str(binary), "run", str(scenario), "--out", str(out_dir), "--no-progress"]
    if tool == "callgrind":
        log = out_dir.parent / (out_dir.name + ".callgrind.log")
        cg = [
            "valgrind", "--tool=callgrind", "--trace-children=yes", f"--callgrind-out-file={out_dir}.cg.%p",
            f"--log-file={log}"
        ]
        subprocess.run(cg + cmd, capture_output=True, text=True)
        # The run's instructions: every process of it (run supervises its simulation in a child).
        total = 0
        for line in log.read_text().splitlines():
            m = re.search(r"Collected : (\d+)", line)
            if m:
                total += int(m.group(1))
        return float(total)
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    subprocess.run(cmd, capture_output=True, text=True)
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - before


def summary(out_dir):
    import json
    s = json.loads((out_dir / "summary.json").read_text())
    job = s.get("job") or {}
    cut = sum(1 for t in job.get("targets", []) if (t.get("result") == "cut"))
    return s["sim_time_s"], cut, job.get("min_line_distance_m")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=str(ROOT / "build"))
    ap.add_argument("--counts", default="1,3,6,12,24")
    ap.add_argument("--window", type=float, default=30.0)
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--crowded", type=int, default=0)
    ap.add_argument("--tool", choices=("callgrind", "time"), default="callgrind")
    ap.add_argument("--keep", default=None, help="keep the scenarios and run folders here")
    a = ap.parse_args()
    binary = pathlib.Path(a.build) / "skyprune"
    unit = "instructions" if a.tool == "callgrind" else "user CPU s"
    tmp = pathlib.Path(a.keep) if a.keep else pathlib.Path(tempfile.mkdtemp(prefix="skyprune-job-scaling-"))
    tmp.mkdir(parents=True, exist_ok=True)
    rows = []
    for n in [int(c) for c in a.counts.split(",") if c]:
        duration = 40.0 + 30.0 * n if a.full else a.window
        path = tmp / f"job_{n}.yaml"
        path.write_text(job_yaml(n, duration, a.full))
        out = tmp / f"job_{n}"
        cost = run(binary, path, out, a.tool)
        sim_s, cut, line_m = summary(out)
        rows.append((f"{n} branches", sim_s, cost, cost / sim_s, cost / max(cut, 1) if a.full else None, cut, line_m))
    if a.crowded:
        path = tmp / f"crowded_{a.crowded}.yaml"
        path.write_text(crowded_yaml(a.crowded, 0.05))
        out = tmp / f"crowded_{a.crowded}"
        cost = run(binary, path, out, a.tool)
        sim_s, cut, line_m = summary(out)
        rows.append((f"{a.crowded} crowded", sim_s, cost, cost / sim_s, None, cut, line_m))
    print(f"| job | simulated s | {unit} | per simulated s | per target cut | cut | min line distance m |")
    print("|---|---|---|---|---|---|---|")
    for name, sim_s, cost, per_s, per_t, cut, line_m in rows:
        fmt = (lambda v: f"{v / 1e6:.1f} M") if a.tool == "callgrind" else (lambda v: f"{v:.3f}")
        print(f"| {name} | {sim_s:g} | {fmt(cost)} | {fmt(per_s)} | {fmt(per_t) if per_t else '-'} | {cut} | {line_m} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
