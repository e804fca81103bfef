#!/usr/bin/python3
"""The cutting envelope from a sweep's results.csv: the outcome of every run over branch diameter x
approach speed, one panel per controller and feed mode (when the sweep varies controller.type or
mission.feed.mode); each square carries the feed achieved in the cut (cm/s, summary.cut.feed_speed_mps).

Speed and diameter are numeric axes (the speed's logarithmic, as sweeps space it); each outcome
has a colour of Okabe and Ito's colour-blind-safe set and a marker shape of its own, so that it
reads in grey too.

Uses Debian's python3-matplotlib (hence /usr/bin/python3).
Usage: scripts/plot_envelope.py RESULTS.csv OUT.png|OUT.svg|OUT.pdf [--format png|svg|pdf]
"""
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
except ImportError:  # exit 3 tells skyprune sweep that matplotlib is what is missing
    print("plot_envelope: needs matplotlib (Debian: python3-matplotlib)", file=sys.stderr)
    sys.exit(3)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402

_C = pc.OKABE_ITO
# outcome -> (colour, marker): the two successes filled squares, each failure a shape of its own.
STYLES = {"cut_through": (_C["bluish_green"], "s"), "snapped": (_C["sky_blue"], "s"), "stall": (_C["vermillion"], "X"),
          "bind": (_C["orange"], "^"), "pinch": (_C["reddish_purple"], "v"), "gullet_overload": (_C["yellow"], "D"),
          "missed": ("#999999", "o"), "depth_limit": (_C["blue"], "P"), "error": (_C["black"], "x")}


def main(argv):
    fmt = None
    if "--format" in argv:
        i = argv.index("--format")
        if i + 1 >= len(argv) or argv[i + 1] not in pc.FORMATS:
            print("plot_envelope: --format expects png, svg or pdf", file=sys.stderr)
            return 2
        fmt = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    if len(argv) != 3:
        print(__doc__.strip())
        return 2
    with open(argv[1], newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows or "branch.diameter_m" not in rows[0] or "mission.approach_speed_mps" not in rows[0]:
        print("plot_envelope: the sweep must vary branch.diameter_m and mission.approach_speed_mps", file=sys.stderr)
        return 2
    order = ["nftsm", "mpc", "pid"]
    panel_of = lambda r: (r.get("controller.type", "nftsm"), r.get("mission.feed.mode") or r.get("cut.feed_mode") or "speed")
    panels = sorted({panel_of(r) for r in rows}, key=lambda p: (order.index(p[0]) if p[0] in order else 9, p[1] != "speed", p[1]))
    show_mode = len({p[1] for p in panels}) > 1
    diameters = sorted({float(r["branch.diameter_m"]) for r in rows})
    speeds = sorted({float(r["mission.approach_speed_mps"]) for r in rows})
    fig, axs = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 6.4), squeeze=False)
    for ax, panel in zip(axs[0], panels):
        seen = set()
        for r in rows:
            if panel_of(r) != panel:
                continue
            outcome = r["cut.separation"] or r["cut.failure"] or ("error" if r["exit_status"] != "completed" else "missed")
            x = float(r["mission.approach_speed_mps"]) * 100
            y = float(r["branch.diameter_m"]) * 100
            colour, marker = STYLES.get(outcome, ("#bbbbbb", "o"))
            ax.scatter(x, y, s=120, marker=marker, color=colour, edgecolors="k", linewidths=0.5,
                       label=outcome if outcome not in seen else None, zorder=3)
            feed = r.get("cut.feed_speed_mps")
            if feed:
                ax.annotate(f"{float(feed) * 100:.1f}", (x, y), xytext=(0, -7), textcoords="offset points",
                            ha="center", va="top", fontsize=6, color="0.2")
            seen.add(outcome)
        xs = [u * 100 for u in speeds]
        ax.set_xscale("log" if len(xs) > 1 and max(xs) / min(xs) > 4 else "linear")
        ax.set_xticks(xs, [f"{u:g}" for u in xs])
        ax.minorticks_off()
        ax.set_yticks([d * 100 for d in diameters], [f"{d * 100:g}" for d in diameters])
        scale = " (log scale)" if ax.get_xscale() == "log" else ""
        ax.set_xlabel(f"approach speed asked (cm/s{scale.replace(' (', ', ').rstrip(')')})")
        ax.set_ylabel("branch diameter (cm)")
        ax.set_title(f"{panel[0]}, feed {panel[1]}: outcome" if show_mode else f"{panel[0]}: outcome of the cut")
        if len(xs) > 1 and ax.get_xscale() == "log":
            ax.set_xlim(min(xs) / 1.35, max(xs) * 1.35)
        else:
            span = (max(xs) - min(xs)) or 1.0
            ax.set_xlim(min(xs) - 0.12 * span, max(xs) + 0.12 * span)
        ys = [d * 100 for d in diameters]
        yspan = (max(ys) - min(ys)) or 1.0
        ax.set_ylim(min(ys) - 0.12 * yspan, max(ys) + 0.12 * yspan)
        ax.grid(alpha=0.3, zorder=0)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=8, frameon=False,
                  title="outcome; the number under each run: feed achieved (cm/s)", title_fontsize=7.5)
    fig.tight_layout()
    pc.save(fig, pc.output_path(argv[2], fmt))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
