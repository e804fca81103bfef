#!/usr/bin/python3
"""The paper's fig. 14 for a cut run: attitude errors and body rates around contact, with the
phases shaded (forward flight, entry transient, steady cut, exit), and the entry transient's
figures printed.

The entry transient is measured, not assumed: the background is each axis's peak |error| over the
second before contact; on each axis the transient lasts from contact until the last tick before
separation at which its |error| exceeds both twice its background and a fifth of its peak in the
first second after contact (the steady cut's own wobble is not the transient); the shaded span is
that of the axis whose first-second peak stands highest above its background.

Uses Debian's python3-matplotlib (hence /usr/bin/python3).

Usage: scripts/plot_entry.py RUN_DIR --out FILE.png|FILE.svg|FILE.pdf [--format png|svg|pdf] [--before S] [--after S]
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
RATES = {"roll": "p_radps", "pitch": "q_radps", "yaw": "r_radps"}


def load(run_dir):
    with open(os.path.join(run_dir, "telemetry.csv"), newline="") as fh:
        rows = list(csv.DictReader(fh))
    with open(os.path.join(run_dir, "summary.json")) as fh:
        summary = json.load(fh)
    keep = ["t_s"] + [a + s for a in AXES for s in ("_rad", "_ref_rad")] + list(RATES.values())
    cols = {k: [float(r[k]) for r in rows] for k in keep}
    return cols, summary


def errors_deg(c, ax):
    return [math.remainder(a - b, 2 * math.pi) * DEG for a, b in zip(c[ax + "_rad"], c[ax + "_ref_rad"])]


def entry_transient(c, t_contact, t_end):
    """Per axis (deg, s): background peak, peak in the first second, transient end, peak rate."""
    t = c["t_s"]
    out = {}
    for ax in AXES:
        err = errors_deg(c, ax)
        background = max((abs(e) for ti, e in zip(t, err) if t_contact - 1.0 <= ti < t_contact), default=0.0)
        first_second = max((abs(e) for ti, e in zip(t, err) if t_contact <= ti < t_contact + 1.0), default=0.0)
        threshold = max(2.0 * background, 0.2 * first_second)
        end = t_contact
        for ti, e in zip(t, err):
            if t_contact <= ti < t_end and abs(e) > threshold:
                end = ti
        rate = max((abs(w) * DEG for ti, w in zip(t, c[RATES[ax]]) if t_contact <= ti <= end), default=0.0)
        out[ax] = {"background": background, "first_second": first_second, "end": end, "rate": rate}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--out", required=True)
    pc.add_format_argument(ap)
    ap.add_argument("--before", type=float, default=2.2, help="seconds shown before contact (the paper's 2.2)")
    ap.add_argument("--after", type=float, default=2.8, help="seconds shown after contact (the paper's to 5 s)")
    args = ap.parse_args()
    c, s = load(args.run)
    cut = s["cut"]
    t_contact = cut.get("contact_time_s")
    if t_contact is None:
        print("no contact in this run", file=sys.stderr)
        return 1
    t_sep = cut.get("separation_time_s") or cut.get("failure_time_s") or c["t_s"][-1]
    tr = entry_transient(c, t_contact, t_sep)
    lead = max(AXES, key=lambda a: tr[a]["first_second"] / max(tr[a]["background"], 1e-6))
    t_entry_end = tr[lead]["end"]

    t0, t1 = t_contact - args.before, t_contact + args.after
    idx = [i for i, ti in enumerate(c["t_s"]) if t0 <= ti <= t1]
    t_rel = [c["t_s"][i] - t0 for i in idx]  # time axis as the paper's: forward flight from 0
    fig, axs = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    for k, ax in enumerate(AXES):
        e = errors_deg(c, ax)
        axs[k].plot(t_rel, [e[i] for i in idx], lw=1.0, color="C%d" % k)
        axs[k].set_ylabel(f"{ax} error (deg)")
        # Scaled to what comes before separation: the exit (the freed airframe, a falling piece)
        # may run off the panel, as the label says.
        before = [abs(e[i]) for i in idx if c["t_s"][i] < t_sep]
        lim = 1.3 * max(before + [0.05])
        if max(abs(e[i]) for i in idx) > lim:
            axs[k].set_ylim(-lim, lim)
            axs[k].set_ylabel(f"{ax} error (deg)\n(exit clipped)")
    for ax, col in zip(AXES, ("C0", "C1", "C2")):
        axs[3].plot(t_rel, [c[RATES[ax]][i] * DEG for i in idx], lw=0.9, color=col, label=ax + " rate")
    axs[3].set_ylabel("body rate (deg/s)")
    axs[3].legend(loc="upper right", fontsize=8)
    spans = [(0.0, t_contact - t0, "#e3f2fd", "forward flight"),
             (t_contact - t0, t_entry_end - t0, "#ffe0b2", "entry transient"),
             (t_entry_end - t0, t_sep - t0, "#e8f5e9", "steady cut"),
             (t_sep - t0, t1 - t0, "#f3e5f5", "exit")]
    for a in axs:
        for lo, hi, colour, _ in spans:
            if hi > lo:
                a.axvspan(lo, hi, color=colour, lw=0)
        a.grid(alpha=0.3)
    for lo, hi, _, name in spans:
        if hi > lo:
            axs[0].annotate(name, xy=((lo + hi) / 2, 1.0), xycoords=("data", "axes fraction"), xytext=(0, -3),
                            textcoords="offset points", ha="center", va="top", fontsize=8)
    axs[0].set_title(f"{s['scenario']} ({s['controller']}): attitude around contact "
                     f"(contact at {t_contact - t0:.2f} s, separation at {t_sep - t0:.2f} s)")
    axs[-1].set_xlabel(f"time (s), from {t0:.2f} s of the run")
    fig.tight_layout()
    pc.save(fig, pc.output_path(args.out, args.format))
    plt.close(fig)
    fmt = lambda key: " / ".join(f"{tr[a][key]:.2f}" for a in AXES)  # noqa: E731
    print(f"contact {t_contact:.3f} s, separation {t_sep:.3f} s (cut {t_sep - t_contact:.3f} s)")
    print(f"background peak |error| roll / pitch / yaw, 1 s before contact: {fmt('background')} deg")
    print(f"peak |error| in the first second after contact: {fmt('first_second')} deg")
    print("entry transient per axis (s after contact): " +
          " / ".join(f"{tr[a]['end'] - t_contact:.3f}" for a in AXES) +
          f"; peak rate in it {fmt('rate')} deg/s; shaded ({lead}) on the plot's axis from {t_contact - t0:.2f} "
          f"to {t_entry_end - t0:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
