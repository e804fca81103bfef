"""What the plot scripts share: robust axis limits, the cut's events marked on a time axis, a
colour-blind-safe palette and writing a figure as PNG, SVG or PDF (under a temporary name, then
renamed).

Uses Debian's python3-matplotlib and python3-numpy (hence /usr/bin/python3).
"""
import math
import os

import numpy as np

FORMATS = ("png", "svg", "pdf")

# Okabe and Ito's eight colours ("Color Universal Design", 2002): told apart under the common
# colour-vision deficiencies (protan, deutan, tritan).
OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky_blue": "#56B4E9", "bluish_green": "#009E73",
             "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00", "reddish_purple": "#CC79A7"}

# The events of a cut as every time plot marks them: the summary.cut key, colour, line style, name.
EVENTS = (("contact_time_s", OKABE_ITO["bluish_green"], "--", "contact"),
          ("separation_time_s", OKABE_ITO["blue"], "-.", "separation"),
          ("failure_time_s", OKABE_ITO["vermillion"], ":", "failure"),
          ("piece_strike_time_s", OKABE_ITO["reddish_purple"], (0, (1, 2)), "piece strikes the robot"))


def robust_limits(series, tail=0.0025, pad=0.08):
    """y limits of the samples of every series in `series` that one sample (or a few) cannot set:
    the `tail` quantiles at both ends, widened by `pad` of the range. Returns (lo, hi, clipped),
    clipped the number of samples left outside."""
    v = np.concatenate([np.asarray(s, dtype=float).ravel() for s in series]) if series else np.array([])
    v = v[np.isfinite(v)]
    if v.size == 0:
        return -1.0, 1.0, 0
    lo, hi = np.quantile(v, [tail, 1.0 - tail])
    if hi - lo < 1e-12 * max(1.0, abs(hi)):
        lo, hi = lo - 0.5, hi + 0.5
    margin = pad * (hi - lo)
    lo, hi = lo - margin, hi + margin
    clipped = int(np.count_nonzero((v < lo) | (v > hi)))
    return float(lo), float(hi), clipped


def set_robust_ylim(ax, series, tail=0.0025):
    """Sets ax's y limits by robust_limits and says in the panel how many samples are off scale."""
    lo, hi, clipped = robust_limits(series, tail)
    ax.set_ylim(lo, hi)
    if clipped:
        ax.annotate(f"{clipped} sample{'s' if clipped > 1 else ''} off scale", xy=(0.005, 0.02),
                    xycoords="axes fraction", fontsize=7, color="0.35", ha="left", va="bottom")


def cut_events(summary):
    """(time, colour, style, name) of the run's cut events; a job's of every target."""
    out = []
    cut = summary.get("cut") or {}
    if cut.get("attempted"):
        for key, colour, style, name in EVENTS:
            if cut.get(key) is not None:
                out.append((cut[key], colour, style, name))
    job = summary.get("job") or {}
    for t in job.get("targets", []):
        for key, colour, style, name in EVENTS:
            if t.get(key) is not None:
                out.append((t[key], colour, style, name))
    return out


def mark_events(axs, summary, legend_ax=None):
    """Vertical lines at the cut's events on every axis in axs; named once in legend_ax's legend."""
    seen = set()
    for t, colour, style, name in cut_events(summary):
        kind = name
        for a in axs:
            a.axvline(t, color=colour, ls=style, lw=0.9, zorder=1,
                      label=(kind if a is legend_ax and kind not in seen else None))
        seen.add(kind)


def moving_mean(t, v, window_s):
    """Centred moving mean of v over window_s (samples at the steady rate of t)."""
    v = np.asarray(v, dtype=float)
    if len(t) < 3 or window_s <= 0:
        return v
    dt = (t[-1] - t[0]) / (len(t) - 1)
    n = max(1, int(round(window_s / dt)))
    if n <= 1:
        return v
    kernel = np.ones(n) / n
    padded = np.pad(v, (n // 2, n - 1 - n // 2), mode="edge")
    return np.convolve(padded, kernel, mode="valid")


def output_path(path, fmt):
    """path with its extension replaced by fmt's (fmt None: path as it is, its extension the format)."""
    if fmt is None:
        return path
    root, _ = os.path.splitext(path)
    return root + "." + fmt


def save(fig, path, dpi=150):
    """Writes fig to path (format from its extension: png, svg or pdf) under a temporary name first."""
    ext = os.path.splitext(path)[1].lstrip(".").lower() or "png"
    if ext not in FORMATS:
        raise SystemExit(f"{path}: expected a .png, .svg or .pdf file")
    tmp = path + ".tmp." + ext
    fig.savefig(tmp, dpi=dpi, format=ext, bbox_inches="tight")
    os.replace(tmp, path)


def add_format_argument(ap):
    ap.add_argument("--format", choices=FORMATS, default=None,
                    help="file format of the figures (default: png, or the output file's extension)")


def finite(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)
