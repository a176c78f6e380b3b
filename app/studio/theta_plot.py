"""The θ histogram of the Learn tab (the paper's Fig. 5): θ over batches of :data:`BATCH_SIZE`
kept demonstrations, the threshold line and the spec's own θ, as an RGB image.

Drawing it takes matplotlib tens of milliseconds, so the learn worker (:mod:`app.studio.learning`)
draws it off the loop as soon as it has learned; the tab's view then finds the same image in the
cache (:func:`theta_histogram_png` is a cache on its arguments)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from app.palette import BLUE, GREEN, MUTED, RED, hex_color

BATCH_SIZE = 4  # demonstrations per θ of the histogram


@lru_cache(maxsize=8)
def theta_histogram_png(thetas: tuple[float, ...], threshold: float,
                        current: float | None) -> np.ndarray:
    """An RGB image (H, W, 3) of the θ histogram with the threshold line (Fig. 5 of the paper);
    the same arguments give the same (cached, read-only) image."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.4, 1.7), dpi=100)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    finite = np.asarray([t for t in thetas if np.isfinite(t)], dtype=float)
    if finite.size:
        hi = max(float(finite.max()), threshold) * 1.15
        ax.hist(finite, bins=np.linspace(0.0, hi, 16), color=hex_color(BLUE), alpha=0.8)
    else:
        ax.text(0.5, 0.5, f"needs ≥ {BATCH_SIZE} kept demos", ha="center", va="center",
                transform=ax.transAxes, fontsize=8, color=hex_color(MUTED))
        ax.set_xlim(0, max(2 * threshold, 1.0))
    ax.axvline(threshold, color=hex_color(RED), lw=1.5, ls="--")
    if current is not None and np.isfinite(current):
        ax.axvline(current, color=hex_color(GREEN), lw=1.5)
    ax.set_xlabel("θ", fontsize=8)
    ax.set_ylabel("batches", fontsize=8)
    ax.tick_params(labelsize=7)
    fig.tight_layout(pad=0.3)
    canvas.draw()
    image = np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
    image.setflags(write=False)
    return image


def spec_histogram(spec, batches: tuple[float, ...]) -> np.ndarray:
    """The histogram the Learn tab shows for ``spec`` learned with θ ``batches`` (a
    multi-phase spec: its first phase's θ)."""
    if getattr(spec, "phases", None) is not None:
        spec = spec.phases[0].spec
    return theta_histogram_png(tuple(batches), float(spec.theta_threshold), float(spec.theta))
