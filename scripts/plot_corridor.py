#!/usr/bin/python3
"""Top and side views of a cleared corridor from its run folder (mission.type clear_corridor):
before (every branch as planned, those intruding into the clearance in orange, the planned cut
points) and after (what stands at the end of the run, the routes flown, a colour per sortie, and
where each cut piece landed).

  scripts/plot_corridor.py RUN_DIR [OUT.png]     # RUN_DIR: summary.json, scenario.yaml

The side view looks along the line's first span; the clearance is drawn as the union of spheres
along each span (a band from above, a disc or a stadium from the side).
"""
import json
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    run = pathlib.Path(sys.argv[1])
    out = pathlib.Path(sys.argv[2]) if len(sys.argv) == 3 else run / "plots" / "corridor_views.png"
    summary = json.loads((run / "summary.json").read_text())
    scenario = yaml.safe_load((run / "scenario.yaml").read_text())
    if "corridor" not in summary:
        sys.exit(f"{run}: summary.json has no corridor section (mission.type clear_corridor)")
    c = summary["corridor"]
    line = scenario["power_line"]["points_m"]
    trunk = scenario["tree"]["trunk_base_m"]

    # Side view: across the first span (horizontal, perpendicular to it) and up.
    dx, dy = line[1][0] - line[0][0], line[1][1] - line[0][1]
    n = math.hypot(dx, dy) or 1.0
    ux, uy = -dy / n, dx / n  # the across axis

    def top(p):
        return p[0], p[1]

    def side(p):
        return (p[0] - trunk[0]) * ux + (p[1] - trunk[1]) * uy, p[2]

    views = [("top view (x, y)", top, "x (m)", "y (m)"), ("side view, along the first span", side,
                                                         "across the line (m)", "z (m)")]
    fig, axes = plt.subplots(2, 2, figsize=(13, 13))
    intruding = set(c["intruding_before_branches"])
    remaining = set(c["intruding_after_branches"])
    targets = {t["branch"]: t for t in c["targets"]}
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, (title, proj, xl, yl) in enumerate(views):
        for col, when in enumerate(("before", "after")):
            ax = axes[row][col]
            # The clearance: spheres along each span, projected.
            for a, b in zip(line, line[1:]):
                length = math.dist(a, b)
                steps = max(2, int(length / (c["clearance_m"] / 4)))
                for k in range(steps + 1):
                    p = [a[i] + (b[i] - a[i]) * k / steps for i in range(3)]
                    ax.add_patch(plt.Circle(proj(p), c["clearance_m"], color="#f4c542", alpha=0.08, lw=0))
                pa, pb = proj(a), proj(b)
                ax.plot([pa[0], pb[0]], [pa[1], pb[1]], color="#8a5a00", lw=2.0)
            ax.plot([], [], color="#8a5a00", lw=2.0, label="power line")
            ax.add_patch(plt.Rectangle((0, 0), 0, 0, color="#f4c542", alpha=0.5, label=f"clearance {c['clearance_m']} m (projected)"))
            # The trunk.
            tb, tt = proj(trunk), proj([trunk[0], trunk[1], max(b["tip_m"][2] for b in c["tree"])])
            ax.plot([tb[0], tt[0]], [tb[1], tt[1]], color="#6b4a2b", lw=4, zorder=3)
            for b in c["tree"]:
                i = b["branch"]
                width = 1.0 + 40 * b["diameter_m"]
                if when == "before":
                    colour = "#e65100" if i in intruding else "#2e7d32"
                    p0, p1 = proj(b["base_m"]), proj(b["tip_m"])
                    ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=colour, lw=width, zorder=3)
                    t = targets.get(i)
                    if t is not None:
                        cp = proj(t["cut_point_m"])
                        cut = t["result"] == "cut"
                        ax.plot(*cp, "kx" if cut else "rx", ms=7, mew=1.6, zorder=6)
                        if not cut and row == 0:  # the reasons once, from above
                            ax.annotate(f"{i}: {t['reason'] or t['result']}", cp, fontsize=7, color="r",
                                        xytext=(4, 4 + 8 * (i % 3)), textcoords="offset points", zorder=7)
                else:
                    colour = "#e65100" if i in remaining else "#2e7d32"
                    for p0, p1 in b["standing_m"]:
                        q0, q1 = proj(p0), proj(p1)
                        ax.plot([q0[0], q1[0]], [q0[1], q1[1]], color=colour, lw=width, zorder=3)
            if when == "after":
                seen = set()
                for r in c["routes"]:
                    s = r["sortie"]
                    pts = [proj(p) for p in r["points_m"]]
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], color=colours[(s - 1) % len(colours)],
                            lw=2.2 - 0.5 * (s - 1), ls=("-", "--", ":", "-.")[(s - 1) % 4], alpha=0.8, label=None if s in seen else f"routes, sortie {s}", zorder=4)
                    seen.add(s)
                landed = [proj(t["piece_final_position_m"]) for t in c["targets"] if t["piece_final_position_m"]]
                if landed:
                    ax.plot([p[0] for p in landed], [p[1] for p in landed], "o", color="#795548", ms=6,
                            label="pieces landed", zorder=6)
                ax.plot(*proj(scenario["initial"]["position_m"]), "k^", ms=8, label="start", zorder=6)
            else:
                ax.plot([], [], color="#e65100", lw=2, label="intruding")
                ax.plot([], [], color="#2e7d32", lw=2, label="clear of the clearance")
                ax.plot([], [], "kx", label="cut point (cut)")
                ax.plot([], [], "rx", label="not cut (reason)")
            n_in = len(intruding) if when == "before" else len(remaining)
            ax.set_title(f"{when}: {title}\n{n_in} branch(es) inside the clearance", fontsize=10)
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
            ax.set_aspect("equal")
            ax.grid(alpha=0.3)
            # Below the map, so that it hides no route, branch or landed piece.
            ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, framealpha=0.85)
    # The same limits before and after: the tree, the start, the ground and the clearance near the tree.
    pts = [b["base_m"] for b in c["tree"]] + [b["tip_m"] for b in c["tree"]] + [scenario["initial"]["position_m"]]
    pts += [t["piece_final_position_m"] for t in c["targets"] if t["piece_final_position_m"]]
    pts += [p for r in c["routes"] for p in r["points_m"]]
    near = [p for p in line if math.dist(p[:2], trunk[:2]) < 6.0] or [line[0]]
    pad = 0.5
    r = c["clearance_m"]
    for row, (_, proj, _, _) in enumerate(views):
        xs = [proj(p)[0] for p in pts]
        ys = [proj(p)[1] for p in pts]
        if row == 1:  # the line's discs from the side, and the ground
            xs += [proj(p)[0] + k * r for p in near for k in (-1, 1)]
            ys += [proj(p)[1] + k * r for p in near for k in (-1, 1)] + [0.0]
        else:
            ys += [proj(p)[1] + k * r for p in near for k in (-1, 1)]
        for col in range(2):
            axes[row][col].set_xlim(min(xs) - pad, max(xs) + pad)
            axes[row][col].set_ylim(min(ys) - pad, max(ys) + pad)
    fig.suptitle(f"{summary['scenario']}: {c['intruding_before']} intruding before, {c['intruding_after']} after; "
                 f"{c['batteries_used']} battery(ies), {c['time_s']} s, {c['energy_Wh']:.1f} Wh; "
                 f"residual {c['residual_encroachment_m']:.2f} m", fontsize=11)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
