#!/usr/bin/env python3
"""Flies the paper's simulation scenarios with each controller and prints the comparison table.

For every scenarios/paper_*.yaml and every controller (nftsm, mpc, pid) it runs
`skyprune run SCENARIO --set controller.type=C`, reads summary.json (RMS attitude errors) and, for
the step scenario, telemetry.csv (overshoot past the final reference). Prints a Markdown table and
writes it to OUT/table.md.

Usage: scripts/paper_table.py [--binary build/skyprune] [--out out/paper]
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

SCENARIOS = ["paper_step", "paper_sine", "paper_disturbance", "paper_inertia_error"]
CONTROLLERS = ["nftsm", "mpc", "pid"]
AXES = ["roll", "pitch", "yaw"]


def overshoot_pct(telemetry):
    with open(telemetry, newline="") as fh:
        rows = list(csv.DictReader(fh))
    worst = -math.inf
    for ax in AXES:
        final = float(rows[-1][ax + "_ref_rad"])
        if final == 0.0:
            continue
        peak = max(math.copysign(1.0, final) * float(r[ax + "_rad"]) for r in rows)
        worst = max(worst, (peak - abs(final)) / abs(final) * 100.0)
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", default="build/skyprune")
    ap.add_argument("--out", default="out/paper")
    ap.add_argument("--scenarios-dir", default="scenarios")
    args = ap.parse_args()

    results = {}
    for scn in SCENARIOS:
        for ctl in CONTROLLERS:
            out = os.path.join(args.out, f"{scn}_{ctl}")
            cmd = [args.binary, "run", os.path.join(args.scenarios_dir, scn + ".yaml"), "--out", out,
                   "--set", f"controller.type={ctl}", "--no-progress"]
            proc = subprocess.run(cmd, capture_output=True, text=True)
            if proc.returncode == 2:
                sys.stderr.write(proc.stderr)
                return 2
            with open(os.path.join(out, "summary.json")) as fh:
                summary = json.load(fh)
            results[(scn, ctl)] = (summary, out)
            print(f"  ran {scn:22s} {ctl:5s} {summary['exit_status']}", file=sys.stderr)

    lines = ["| scenario | controller | RMS roll (deg) | RMS pitch (deg) | RMS yaw (deg) | "
             "NFTSM advantage (worst axis) | step overshoot (%) |",
             "|---|---|---|---|---|---|---|"]
    for scn in SCENARIOS:
        ref = results[(scn, "nftsm")][0]["attitude"]
        for ctl in CONTROLLERS:
            summary, out = results[(scn, ctl)]
            a = summary["attitude"]
            rms = [a[f"rms_{ax}_error_deg"] for ax in AXES]
            if ctl == "nftsm":
                adv = "-"
            else:
                adv = f"{min(a[f'rms_{ax}_error_deg'] / ref[f'rms_{ax}_error_deg'] for ax in AXES):.1f}x"
            osh = f"{overshoot_pct(os.path.join(out, 'telemetry.csv')):.2f}" if scn == "paper_step" else "-"
            status = "" if summary["exit_status"] == "completed" else f" ({summary['exit_status']})"
            lines.append(f"| {scn} | {ctl}{status} | {rms[0]:.3f} | {rms[1]:.3f} | {rms[2]:.3f} | {adv} | {osh} |")
    table = "\n".join(lines) + "\n"
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "table.md"), "w") as fh:
        fh.write(table)
    print(table)
    print(f"table written to {os.path.join(args.out, 'table.md')}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
