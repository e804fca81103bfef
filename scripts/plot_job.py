#!/usr/bin/python3
"""Top view of a pruning job from its run folder: the tree (trunk, limbs, branches), the power line
with its clearance, the route flown (coloured by target), and where each cut piece landed.

  scripts/plot_job.py RUN_DIR [OUT.png|OUT.svg|OUT.pdf] [--format png|svg|pdf]
                                             # RUN_DIR: telemetry.csv, summary.json, scenario.yaml

Pieces that entered the line's clearance are marked in vermillion, with the time they did. The
legend stands outside the data, right of the map.
"""
import csv
import json
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import plot_common as pc  # noqa: E402


def main():
    argv = list(sys.argv)
    fmt = None
    if "--format" in argv:
        i = argv.index("--format")
        if i + 1 >= len(argv) or argv[i + 1] not in pc.FORMATS:
            sys.exit("plot_job: --format expects png, svg or pdf")
        fmt = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    if len(argv) not in (2, 3):
        sys.exit(__doc__)
    run = pathlib.Path(argv[1])
    out = pathlib.Path(argv[2]) if len(argv) == 3 else run / "plots" / "job_top_view.png"
    out = pathlib.Path(pc.output_path(str(out), fmt))
    summary = json.loads((run / "summary.json").read_text())
    scenario = yaml.safe_load((run / "scenario.yaml").read_text())
    job = summary["job"]
    tree = scenario["tree"]
    cx, cy = tree["trunk_base_m"][0], tree["trunk_base_m"][1]

    xs, ys, targets = [], [], []
    with open(run / "telemetry.csv") as f:
        for row in csv.DictReader(f):
            xs.append(float(row["x_m"]))
            ys.append(float(row["y_m"]))
            targets.append(int(row["target"]))

    fig, ax = plt.subplots(figsize=(9.5, 7.0))
    # The line and its clearance (a band of the clearance's half-width either side, seen from above).
    line = scenario["power_line"]
    pts = line["points_m"]
    for a, b in zip(pts, pts[1:]):
        dx, dy = b[0] - a[0], b[1] - a[1]
        n = math.hypot(dx, dy) or 1.0
        nx, ny = -dy / n * line["clearance_m"], dx / n * line["clearance_m"]
        ax.fill([a[0] + nx, b[0] + nx, b[0] - nx, a[0] - nx], [a[1] + ny, b[1] + ny, b[1] - ny, a[1] - ny],
                color="#f4c542", alpha=0.35, lw=0, label="line clearance (horizontal)")
        ax.plot([a[0], b[0]], [a[1], b[1]], color="#8a5a00", lw=2.0, label="power line")
    # The tree: trunk, limbs and branches (base to tip), each labelled with its index.
    ax.add_patch(plt.Circle((cx, cy), tree["trunk_diameter_m"] / 2, color="#6b4a2b", zorder=3))
    for i, b in enumerate(tree["branches"]):
        az = math.radians(b["azimuth_deg"])
        bx, by = cx + tree["limb_length_m"] * math.cos(az), cy + tree["limb_length_m"] * math.sin(az)
        length = b["length_m"] if b.get("length_m") else 1.02 * (100 * b["diameter_m"]) ** 0.78
        lean = math.radians(b["lean_deg"])
        tx, ty = bx - length * math.sin(lean) * math.cos(az), by - length * math.sin(lean) * math.sin(az)
        ax.plot([cx, bx], [cy, by], color="#6b4a2b", lw=3, zorder=3)
        ax.plot([bx, tx], [by, ty], color="#2e7d32", lw=1.5 + 60 * b["diameter_m"], zorder=3)
        outcome = {t["branch"]: t for t in summary["job"]["targets"]}.get(i, {})
        note = "" if outcome.get("result") in (None, "cut") else f"\n{outcome['result']}: {outcome.get('failure')}"
        ax.annotate(f"branch {i}\n{100 * b['diameter_m']:.1f} cm, h {b['height_m']:.1f} m{note}", (bx, by),
                    xytext=(cx + 2.9 * math.cos(az), cy + 2.9 * math.sin(az)), fontsize=8, ha="center", va="center",
                    arrowprops={"arrowstyle": "-", "color": "0.6", "lw": 0.6}, zorder=5)
    # The route flown, a colour per target (grey: before the first and the return).
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    start = 0
    for k in range(1, len(xs) + 1):
        if k == len(xs) or targets[k] != targets[start]:
            t = targets[start]
            colour = "0.55" if t < 0 else colours[t % len(colours)]
            label = "return" if t < 0 else f"to branch {t} and its cut"
            ax.plot(xs[start:k + 1], ys[start:k + 1], color=colour, lw=1.6, label=label, zorder=4)
            start = k
    ax.plot(xs[0], ys[0], "k^", ms=8, label="start", zorder=6)
    # Where each piece landed; those that entered the clearance in red.
    for t in job["targets"]:
        p = t["piece_final_position_m"]
        if p is None:
            continue
        hit = t["piece_hit_line_s"] is not None
        ax.plot(p[0], p[1], "X", ms=11, color=pc.OKABE_ITO["vermillion"] if hit else pc.OKABE_ITO["bluish_green"], mec="k", zorder=7,
                label="piece in the line's clearance" if hit else "cut piece landed")
        if hit:
            ax.annotate(f"piece {t['branch']} in clearance at {t['piece_hit_line_s']:.2f} s", (p[0], p[1]),
                        xytext=(p[0] + 0.3, p[1] - 0.6), color=pc.OKABE_ITO["vermillion"], fontsize=8, zorder=7)
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    ax.legend(unique.values(), unique.keys(), loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8,
              frameon=False, borderaxespad=0.0)
    cut = job["targets_cut"]
    mind = job["min_line_distance_m"]
    ax.set_title(f"{summary['scenario']}: {cut}/{job['targets_total']} cut, {job['energy_Wh']:.1f} Wh, "
                 f"robot-line min {mind:.2f} m" if mind is not None else summary["scenario"], fontsize=10)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    allx = xs + [p[0] for p in pts]
    ally = ys + [p[1] + s * line["clearance_m"] for p in pts for s in (-1, 1)] + [cy - 3.3, cy + 3.3]
    ax.set_xlim(max(min(allx), cx - 7) - 0.5, min(max(allx), cx + 7) + 0.5)
    ax.set_ylim(max(min(ally), cy - 7) - 0.5, min(max(ally), cy + 7) + 0.5)
    ax.grid(alpha=0.3)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    pc.save(fig, str(out), dpi=120)
    print(out)


if __name__ == "__main__":
    main()
