"""``comply calibrate --plot``: θ of the two labelled sets as a PNG histogram like the paper's
Fig. 5 (matplotlib, headless Agg backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learner.calibration import Calibration

from .figure import save_png


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def theta_histogram(cal: Calibration, path: str | Path, title: str = "θ over batches") -> None:
    """A histogram of θ = λc1/λc2 per batch for both sets, with the threshold (the paper's Fig. 5).

    Infinite θ values are drawn at the right edge of the axis.
    """
    plt = _pyplot()
    one = np.array(cal.theta_one_axis, dtype=float)
    two = np.array(cal.theta_two_axes, dtype=float)
    finite = np.concatenate([one[np.isfinite(one)], two[np.isfinite(two)]])
    top = float(finite.max()) * 1.1 if finite.size else 10.0
    one = np.where(np.isfinite(one), one, top)
    two = np.where(np.isfinite(two), two, top)
    bins = np.logspace(0, np.log10(max(top, 2.0)), 25)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    ax.hist(one, bins=bins, color="tab:blue", alpha=0.75, label="one axis (e.g. valley direct)")
    ax.hist(two, bins=bins, color="tab:red", alpha=0.75, label="two axes (e.g. valley indirect)")
    if np.isfinite(cal.threshold):
        ax.axvline(cal.threshold, color="k", ls="--", label=f"threshold {cal.threshold:.2f}")
    ax.set_xscale("log")
    ax.set_xlabel("θ = λc,1 / λc,2")
    ax.set_ylabel("batches")
    ax.set_title(f"{title} (batches of {cal.batch_size})")
    ax.legend()
    fig.tight_layout()
    try:
        save_png(fig, path)
    finally:
        plt.close(fig)
