#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Twist curve of a ctrfe results file: alpha(L) against the motor input alpha_m, per sweep.

Usage: plot_twist.py RESULTS.h5 > OUT.png

The PNG goes to standard output and nowhere else: `ctrfe plot` and `ctrfe run` read it and write
it through ctrfe's one safe writer (io/safe_output.hpp: no link followed, no device replaced, the
file complete or absent), so this script opens no file for writing.

Left panel: the relative distal twist alpha(L) [deg] against alpha_m [deg] for the CW and CCW sweeps
(the paper's Fig. 2 and 7-9), snaps marked, the identity alpha(L) = alpha_m for reference, and the
snap angles and maximum hysteresis from /summary. Right panel: the tip trajectory projected on x-y.
The file layout is described in docs/results.md. Prints the path of the PNG it wrote.
"""

import argparse
import io
import math
import sys

import matplotlib

matplotlib.use("Agg")  # no display: the plot goes to a file, also on headless CI machines

import h5py  # noqa: E402  (after the backend choice, like pyplot)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MultipleLocator  # noqa: E402

SWEEP_STYLE = {"cw": ("CW", "tab:blue"), "ccw": ("CCW", "tab:orange")}
OTHER_COLOURS = ["tab:green", "tab:red", "tab:purple", "tab:brown"]
FULL_TURN_DEG = 360.0
TICK_DEG = 60.0


class ResultsError(Exception):
    """The results file cannot be read or lacks what the plot needs."""


def as_text(value):
    """h5py gives str for UTF-8 attributes; older files or tools may give bytes."""
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def read_sweep(group):
    """One /sweeps/<direction> group as numpy arrays."""
    snaps = group["snaps"]
    return {
        "alpha_m": np.asarray(group["alpha_m_deg"][()], dtype=float),
        "alpha_L": np.asarray(group["alpha_L_deg"][()], dtype=float),
        "tip": np.asarray(group["tip_position"][()], dtype=float).reshape(-1, 3),
        "snap_m": np.asarray(snaps["alpha_m_deg"][()], dtype=float),
        "snap_before": np.asarray(snaps["alpha_L_before_deg"][()], dtype=float),
        "snap_after": np.asarray(snaps["alpha_L_after_deg"][()], dtype=float),
    }


def read_results(path):
    """Everything the plot shows, read from the results file at `path`."""
    try:
        with h5py.File(path, "r") as f:
            if as_text(f.attrs.get("format", "")) != "ctrfe-results":
                raise ResultsError("not a ctrfe results file (no format = 'ctrfe-results')")
            summary = f["summary"].attrs
            return {
                "scene_name": as_text(f.attrs["scene_name"]),
                "fidelity": as_text(f.attrs["fidelity"]),
                # Group iteration follows creation order (the writer tracks it): CW before CCW.
                "sweeps": {name: read_sweep(group) for name, group in f["sweeps"].items()},
                "snap_cw": float(summary["snap_cw_deg"]),
                "snap_ccw": float(summary["snap_ccw_deg"]),
                "max_hysteresis": float(summary["max_hysteresis_deg"]),
                # Dynamic runs only (absent from older files, empty for quasi-static runs).
                "series": ({name: f["time_series"][name][()] for name in f["time_series"]}
                           if "time_series" in f else {}),
                # A cheaper model's sweeps of the same scene (a robot's shell run: kinematic).
                "reference": ({name: read_sweep(group) for name, group in f["reference"].items()}
                              if "reference" in f else {}),
                "reference_fidelity": (as_text(f["reference"].attrs["fidelity"])
                                       if "reference" in f else ""),
            }
    except (OSError, KeyError, ValueError, TypeError) as error:
        raise ResultsError(str(error)) from error


def sweep_style(direction, index):
    """Legend name and colour of a sweep; directions other than cw/ccw get spare colours."""
    if direction in SWEEP_STYLE:
        return SWEEP_STYLE[direction]
    return direction, OTHER_COLOURS[index % len(OTHER_COLOURS)]


def spans_full_turn(values):
    """True when the inputs run over 0..360 deg, where the paper's fixed axes fit."""
    return values.size > 0 and values.min() >= -1e-6 and values.max() <= FULL_TURN_DEG + 1e-6 \
        and values.max() - values.min() >= FULL_TURN_DEG - 1.0


def mark_snaps(ax, sweep, label, colour, text_on_left):
    """A marker where the branch ends and a dashed segment across the jump, with its angle. The
    CCW labels go to the left of their jump and the others to the right, so that the CW and CCW
    labels of a loop, whose snaps often lie a few degrees apart, do not overprint each other."""
    offset, align = (-6, "right") if text_on_left else (6, "left")
    for m, before, after in zip(sweep["snap_m"], sweep["snap_before"], sweep["snap_after"]):
        ax.plot([m, m], [before, after], linestyle="--", linewidth=1.0, color=colour)
        ax.plot([m], [before], marker="o", markersize=6, color=colour, markeredgecolor="black")
        ax.annotate(f"{label} snap {m:.1f}°", xy=(m, 0.5 * (before + after)), xytext=(offset, 0),
                    textcoords="offset points", fontsize=8, color=colour, ha=align, va="center")


def summary_text(data):
    def angle(value):
        return "none" if math.isnan(value) else f"{value:.1f}°"
    return (f"CW snap: {angle(data['snap_cw'])}\n"
            f"CCW snap: {angle(data['snap_ccw'])}\n"
            f"max hysteresis: {data['max_hysteresis']:.1f}°")


def draw_twist_panel(ax, data):
    all_m = np.concatenate([s["alpha_m"] for s in data["sweeps"].values()] or [np.empty(0)])
    all_L = np.concatenate([s["alpha_L"] for s in data["sweeps"].values()] or [np.empty(0)])
    full_turn = spans_full_turn(all_m)
    reference = [0.0, FULL_TURN_DEG] if full_turn or all_m.size == 0 else [all_m.min(), all_m.max()]
    ax.plot(reference, reference, color="grey", linewidth=0.7, label="α(L) = α_m")

    for index, (direction, sweep) in enumerate(data["reference"].items()):
        label, colour = sweep_style(direction, index)
        ax.plot(sweep["alpha_m"], sweep["alpha_L"], color=colour, linewidth=0.9, linestyle=":",
                label=f"{label} ({data['reference_fidelity']})")
    for index, (direction, sweep) in enumerate(data["sweeps"].items()):
        label, colour = sweep_style(direction, index)
        ax.plot(sweep["alpha_m"], sweep["alpha_L"], color=colour, linewidth=1.6, label=label)
        mark_snaps(ax, sweep, label, colour, text_on_left=(direction == "ccw"))

    if full_turn:
        ax.set_xlim(0.0, FULL_TURN_DEG)
        if all_L.size == 0 or (all_L.min() >= 0.0 and all_L.max() <= FULL_TURN_DEG):
            ax.set_ylim(0.0, FULL_TURN_DEG)
    if all_m.size and all_m.max() - all_m.min() >= 2 * TICK_DEG:
        # The paper's 60 deg grid; a short sweep keeps matplotlib's own ticks.
        ax.xaxis.set_major_locator(MultipleLocator(TICK_DEG))
        ax.yaxis.set_major_locator(MultipleLocator(TICK_DEG))
    ax.set_xlabel("motor input α_m [deg]")
    ax.set_ylabel("distal relative twist α(L) [deg]")
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="lower right", fontsize=9)
    ax.text(0.03, 0.97, summary_text(data), transform=ax.transAxes, va="top", ha="left",
            fontsize=9, bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85})


def draw_tip_panel(ax, data):
    for index, (direction, sweep) in enumerate(data["sweeps"].items()):
        label, colour = sweep_style(direction, index)
        tip = sweep["tip"]
        if tip.shape[0] == 0:
            continue
        ax.plot(tip[:, 0], tip[:, 1], color=colour, linewidth=1.2, label=label)
        ax.plot(tip[:1, 0], tip[:1, 1], marker="s", markersize=4, color=colour)  # start of sweep
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("tip x [mm]")
    ax.set_ylabel("tip y [mm]")
    ax.set_title("tip trajectory (x-y)", fontsize=10)
    ax.grid(True, linewidth=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)


def draw_series_panel(ax, series):
    """A dynamic run in time: the distal section's lag behind the input, and the solver's work."""
    time = series["time"]
    lag = np.abs(series["lag_deg"])
    ax.semilogy(time[1:], np.maximum(lag[1:], 1e-12), color="tab:red", lw=1.2,
                label="|lag| = |alpha_m - alpha_L|")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("|lag| [deg]", color="tab:red")
    ax.grid(True, alpha=0.4)
    work = ax.twinx()
    work.plot(time[1:], series["newton_iterations"][1:], color="tab:blue", lw=0.8,
              label="Newton iterations per step")
    if np.any(series["cuts"] > 0):
        cut = series["cuts"] > 0
        work.plot(time[cut], series["newton_iterations"][cut], "kx", label="step cut")
    work.set_ylabel("Newton iterations per step", color="tab:blue")
    work.set_ylim(bottom=0)
    ax.set_title("time series")


def plot(data, out):
    """Renders the figure as PNG bytes into the binary stream `out`."""
    series = data.get("series", {})
    dynamic = all(k in series and len(series[k]) > 1
                  for k in ("time", "lag_deg", "newton_iterations", "cuts"))
    if dynamic:
        fig, (ax_twist, ax_tip, ax_series) = plt.subplots(
            1, 3, figsize=(17, 5.5), gridspec_kw={"width_ratios": [2.2, 1.0, 1.4]})
        draw_series_panel(ax_series, series)
    else:
        fig, (ax_twist, ax_tip) = plt.subplots(1, 2, figsize=(12, 5.5),
                                               gridspec_kw={"width_ratios": [2.2, 1.0]})
    draw_twist_panel(ax_twist, data)
    draw_tip_panel(ax_tip, data)
    fig.suptitle(f"{data['scene_name']} ({data['fidelity']})")
    fig.tight_layout()
    fig.savefig(out, format="png", dpi=150)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", help="results file written by ctrfe (HDF5)")
    args = parser.parse_args(argv)
    if sys.stdout.isatty():
        print("plot_twist.py: the PNG goes to standard output; redirect it, or use `ctrfe plot`",
              file=sys.stderr)
        return 2
    try:
        data = read_results(args.results)
    except ResultsError as error:
        print(f"plot_twist.py: cannot read {args.results}: {error}", file=sys.stderr)
        return 2
    image = io.BytesIO()
    plot(data, image)
    try:
        sys.stdout.buffer.write(image.getvalue())
        sys.stdout.buffer.flush()
    except OSError as error:
        print(f"plot_twist.py: cannot write the PNG: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
