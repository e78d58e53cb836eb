#!/usr/bin/python3
"""Plot a calibration trace: the estimates over time with their uncertainty, and their errors.

    plot.py TRACE [--truth TRUTH.json] [--sigma K] [--bias-unit radps|mradps|dps]
            [--title TEXT] -o OUT.png|OUT.svg|OUT.pdf

TRACE is the CSV written by `imucal replay --trace` / `imucal sim`: a header naming at least
    time_s, scale_{x,y,z}, scale_sigma_{x,y,z}, bias_{x,y,z}_radps, bias_sigma_{x,y,z}_radps
(further columns are ignored; empty cells are gaps). TRUTH is a JSON object with
"scale": [3] and/or "bias_radps": [3]; a calibration object (docs/contracts.md §3) works as well.

One panel per estimate (scale and bias, x/y/z) with a +-K sigma band and the truth line; with a
truth, an error panel (estimate - truth) beside each, the band centred on zero, so that an honest
filter keeps its error inside the band about 68 % of the time for K = 1.

Exit status: 0 written, 1 the output could not be written, 2 bad arguments or bad input.
"""

import argparse
import csv
import json
import math
import os
import sys

AXES = ("x", "y", "z")
KINDS = {
    # kind: (estimate column, sigma column, truth key, panel title)
    "scale": ("scale_{}", "scale_sigma_{}", "scale", "scale factor h"),
    "bias": ("bias_{}_radps", "bias_sigma_{}_radps", "bias_radps", "bias"),
}
BIAS_UNITS = {  # name: (factor from rad/s, axis label)
    "radps": (1.0, "rad/s"),
    "mradps": (1e3, "mrad/s"),
    "dps": (180.0 / math.pi, "deg/s"),
}
FORMATS = (".png", ".svg", ".pdf")

# Colours per axis as in most IMU plots: x red, y green, z blue.
AXIS_COLOURS = {"x": "#d62728", "y": "#2ca02c", "z": "#1f77b4"}


class InputProblem(Exception):
    """Bad input file or argument; reported as one line, exit status 2."""


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="imucal plot",
        description="Plot a calibration trace (estimates with +-sigma bands, and errors "
                    "against a known truth).")
    p.add_argument("trace", metavar="TRACE", help="trace CSV (time_s, scale_*, bias_*_radps, ...)")
    p.add_argument("--truth", metavar="TRUTH.json",
                   help='JSON with "scale":[3] and/or "bias_radps":[3]')
    p.add_argument("-o", "--output", metavar="OUT", required=True,
                   help="output image, .png, .svg or .pdf")
    p.add_argument("--sigma", metavar="K", type=float, default=1.0,
                   help="band half-width in standard deviations (default 1)")
    p.add_argument("--bias-unit", choices=sorted(BIAS_UNITS), default="radps",
                   help="unit for the bias panels (default radps)")
    p.add_argument("--title", help="figure title (default: the trace file name)")
    args = p.parse_args(argv)
    if not (args.sigma > 0 and math.isfinite(args.sigma)):
        p.error("--sigma must be a positive number")
    if os.path.splitext(args.output)[1].lower() not in FORMATS:
        p.error(f"{args.output}: output must end in {', '.join(FORMATS)}")
    return args


def required_columns():
    cols = ["time_s"]
    for est, sig, _, _ in KINDS.values():
        cols += [est.format(a) for a in AXES] + [sig.format(a) for a in AXES]
    return cols


def read_trace(path):
    """Returns {column: list of float} for the required columns; NaN for empty cells."""
    try:
        f = open(path, newline="", encoding="utf-8")
    except OSError as e:
        raise InputProblem(f"{path}: cannot open: {e.strerror}")
    with f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise InputProblem(f"{path}: empty file, expected a header line")
        except (csv.Error, UnicodeDecodeError) as e:
            raise InputProblem(f"{path}:1: not a CSV header: {e}")
        header = [h.strip().lstrip("\ufeff") for h in header]
        index = {}
        for i, name in enumerate(header):
            index.setdefault(name, i)
        missing = [c for c in required_columns() if c not in index]
        if missing:
            raise InputProblem(f"{path}:1: header lacks column(s): {', '.join(missing)}")
        wanted = [(c, index[c]) for c in required_columns()]
        need = max(i for _, i in wanted) + 1
        data = {c: [] for c, _ in wanted}
        try:
            for row in reader:
                if not row or all(not cell.strip() for cell in row):
                    continue
                line = reader.line_num
                if len(row) < need:
                    raise InputProblem(
                        f"{path}:{line}: row has {len(row)} columns, expected at least {need}")
                for c, i in wanted:
                    cell = row[i].strip()
                    if not cell:
                        if c == "time_s":
                            raise InputProblem(f"{path}:{line}: column time_s is empty")
                        data[c].append(math.nan)
                        continue
                    try:
                        v = float(cell)
                    except ValueError:
                        raise InputProblem(f"{path}:{line}: column {c}: not a number: {cell!r}")
                    if not math.isfinite(v):
                        raise InputProblem(f"{path}:{line}: column {c}: not finite: {cell!r}")
                    data[c].append(v)
        except (csv.Error, UnicodeDecodeError) as e:
            raise InputProblem(f"{path}:{reader.line_num}: {e}")
    if not data["time_s"]:
        raise InputProblem(f"{path}: no data rows after the header")
    return data


def read_truth(path):
    """Returns {"scale": [3] or None, "bias_radps": [3] or None}."""
    try:
        with open(path, encoding="utf-8") as f:
            obj = json.load(f)
    except OSError as e:
        raise InputProblem(f"{path}: cannot open: {e.strerror}")
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise InputProblem(f"{path}: not valid JSON: {e}")
    if not isinstance(obj, dict):
        raise InputProblem(f"{path}: expected a JSON object")
    truth = {}
    for key in ("scale", "bias_radps"):
        v = obj.get(key)
        if v is None:
            truth[key] = None
            continue
        if (not isinstance(v, list) or len(v) != 3
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                           and math.isfinite(x) for x in v)):
            raise InputProblem(f"{path}: key {key!r} must be an array of 3 finite numbers")
        truth[key] = [float(x) for x in v]
    if truth["scale"] is None and truth["bias_radps"] is None:
        raise InputProblem(f'{path}: has neither "scale" nor "bias_radps"')
    return truth


def robust_limits(np, t, lo_curve, hi_curve, centre, extra=()):
    """Y limits that resolve the settled estimate instead of the wide initial prior.

    The range is taken from the second half of the run (estimate, band and truth) and widened
    so that the approach to it stays visible; earlier excursions beyond that are clipped.
    """
    late = t >= t[0] + 0.5 * (t[-1] - t[0])
    if late.sum() < 2:
        late = np.ones_like(t, dtype=bool)
    pts = [float(x) for x in extra]
    for curve, q in ((centre, None), (lo_curve, 2), (hi_curve, 98)):
        c = curve[late]
        c = c[np.isfinite(c)]
        if not c.size:
            continue
        if q is None:
            pts += [float(c.min()), float(c.max())]
        else:
            pts.append(float(np.percentile(c, q)))
    if not pts:
        return None
    lo, hi = min(pts), max(pts)
    span = hi - lo
    if not span > 0:
        span = max(abs(hi), 1.0) * 1e-3
    return lo - 0.75 * span, hi + 0.75 * span


def fmt(v, digits=5):
    """Compact number for the panel notes."""
    return f"{v:.{digits}g}"


def draw(args, data, truth):
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["agg.path.chunksize"] = 20000
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.ticker import ScalarFormatter

    t = np.asarray(data["time_s"], dtype=float)
    k = args.sigma
    bias_factor, bias_label = BIAS_UNITS[args.bias_unit]
    with_errors = truth is not None
    # A short trace would otherwise draw nothing visible.
    marker = dict(marker="o", markersize=3) if t.size < 50 else {}
    kinds = list(KINDS)
    columns = []  # (kind, is_error)
    for kind in kinds:
        columns.append((kind, False))
        if with_errors and truth[KINDS[kind][2]] is not None:
            columns.append((kind, True))

    plt.rcParams.update({"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9,
                         "legend.fontsize": 8})
    fig, axs = plt.subplots(3, len(columns), sharex=True, squeeze=False,
                            figsize=(4.2 * len(columns) + 0.6, 8.0),
                            layout="constrained")
    title = args.title or os.path.basename(args.trace)
    fig.suptitle(f"{title} — band ±{k:g}σ", fontsize=12)

    for col, (kind, is_error) in enumerate(columns):
        est_c, sig_c, truth_key, name = KINDS[kind]
        factor = bias_factor if kind == "bias" else 1.0
        unit = bias_label if kind == "bias" else ""
        for row, axis in enumerate(AXES):
            ax = axs[row][col]
            colour = AXIS_COLOURS[axis]
            est = np.asarray(data[est_c.format(axis)]) * factor
            sig = np.asarray(data[sig_c.format(axis)]) * factor
            tv = None
            if truth is not None and truth[truth_key] is not None:
                tv = truth[truth_key][AXES.index(axis)] * factor
            last = np.flatnonzero(np.isfinite(est))
            final_i = last[-1] if last.size else None

            if not is_error:
                ax.fill_between(t, est - k * sig, est + k * sig, color=colour, alpha=0.22,
                                linewidth=0, label=f"±{k:g}σ")
                ax.plot(t, est, color=colour, linewidth=1.2, label="estimate", **marker)
                extra = ()
                if tv is not None:
                    ax.axhline(tv, color="black", linestyle="--", linewidth=1.0, label="truth")
                    extra = (tv,)
                lim = robust_limits(np, t, est - k * sig, est + k * sig, est, extra)
                heading = f"{name} {axis}" + (f" ({unit})" if unit else "")
                if final_i is not None:
                    note = f"final {fmt(est[final_i])} ± {fmt(sig[final_i], 2)}"
                    if tv is not None:
                        note += f"\ntruth {fmt(tv)}"
                    ax.text(0.98, 0.04, note, transform=ax.transAxes, ha="right", va="bottom",
                            fontsize=8, bbox=dict(boxstyle="round,pad=0.3", fc="white",
                                                  ec="0.8", alpha=0.9))
            else:
                err = est - tv
                ax.fill_between(t, -k * sig, k * sig, color="0.55", alpha=0.25, linewidth=0,
                                label=f"±{k:g}σ")
                ax.axhline(0.0, color="black", linewidth=0.8)
                ax.plot(t, err, color=colour, linewidth=1.2, label="estimate − truth", **marker)
                lim = robust_limits(np, t, -k * sig, k * sig, err, (0.0,))
                heading = f"{name} error {axis}" + (f" ({unit})" if unit else "")
                ok = np.isfinite(err) & np.isfinite(sig)
                if final_i is not None and ok.any():
                    inside = float(np.mean(np.abs(err[ok]) <= k * sig[ok])) * 100
                    ratio = err[final_i] / sig[final_i] if sig[final_i] > 0 else math.inf
                    note = (f"final {fmt(err[final_i], 2)} ({ratio:+.2f}σ)\n"
                            f"inside band {inside:.0f} % of rows")
                    ax.text(0.98, 0.04, note, transform=ax.transAxes, ha="right", va="bottom",
                            fontsize=8, bbox=dict(boxstyle="round,pad=0.3", fc="white",
                                                  ec="0.8", alpha=0.9))
            if lim is not None:
                ax.set_ylim(*lim)
            ax.set_title(heading, loc="left")
            ax.grid(True, color="0.9", linewidth=0.6)
            fmtr = ScalarFormatter(useOffset=False)
            fmtr.set_powerlimits((-5, 5))
            ax.yaxis.set_major_formatter(fmtr)
            if row == 2:
                ax.set_xlabel("time (s)")
            if row == 0:
                ax.legend(loc="upper right", frameon=True, framealpha=0.9)
    axs[0][0].set_xlim(t[0], t[-1] if t[-1] > t[0] else t[0] + 1)

    try:
        fig.savefig(args.output, dpi=150)
    except OSError as e:
        print(f"imucal plot: {args.output}: cannot write: {e.strerror}", file=sys.stderr)
        return 1
    finally:
        plt.close(fig)
    return 0


def main(argv):
    args = parse_args(argv)
    try:
        data = read_trace(args.trace)
        truth = read_truth(args.truth) if args.truth else None
    except InputProblem as e:
        print(f"imucal plot: {e}", file=sys.stderr)
        return 2
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
    except ImportError as e:
        print(f"imucal plot: needs matplotlib and numpy (Debian: apt install python3-matplotlib):"
              f" {e}", file=sys.stderr)
        return 1
    return draw(args, data, truth)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
