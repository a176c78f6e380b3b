"""The Learn tab: estimator, θ threshold slider (re-decides at once), Learn, the θ panel, the θ
histogram, and the learned spec drawn in the world.

Eq. 7 of the paper: θ = λ_c,1 / λ_c,2; θ above the threshold -> one compliant axis, else two.
The histogram shows θ over batches of 4 demonstrations, like the paper's Fig. 5. Demonstrations
without a detected in-contact phase are skipped (the notification names them).

Intents: LEARN, RELEARN (a setting changed: learn again when there is a spec, redraw).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Callable

import numpy as np
import viser

from app.palette import BLUE, GREEN, MUTED, RED, hex_color
from learner.combine import DEFAULT_ESTIMATOR, ESTIMATORS
from learner.errors import ComplyError
from learner.evaluation import direction_error_deg
from learner.spec import DEFAULT_THETA_THRESHOLD

from ..intents import Intent, Kind, LearnSettings
from ..state import Panel
from ..widgets import assign

if TYPE_CHECKING:
    from ..studio import Studio

BATCH_SIZE = 4
NO_SPEC_TEXT = "Learn from the kept demonstrations to see θ."


@dataclass
class LearnPanel:
    estimator: viser.GuiDropdownHandle
    threshold: viser.GuiSliderHandle
    learn: viser.GuiButtonHandle
    theta: viser.GuiMarkdownHandle
    histogram: viser.GuiImageHandle
    show_demo_arrows: viser.GuiCheckboxHandle
    show_ellipsoids: viser.GuiCheckboxHandle


def build(gui: viser.GuiApi) -> LearnPanel:
    estimators = tuple(sorted(ESTIMATORS, key=lambda e: e != DEFAULT_ESTIMATOR))  # default first
    estimator = gui.add_dropdown("Estimator", options=estimators, initial_value=DEFAULT_ESTIMATOR,
                                 hint="robust: mean direction of v_f; paper: Eq. 6 as printed; "
                                      "uncentred: top eigenvector of 1/N Σ v_f v_fᵀ.")
    threshold = gui.add_slider("θ threshold", min=1.0, max=30.0, step=0.1,
                               initial_value=DEFAULT_THETA_THRESHOLD,
                               hint="Eq. 7: θ above it means one compliant axis, else two.")
    learn = gui.add_button("Learn", color="green", icon=viser.Icon.BRAIN)
    theta = gui.add_markdown(NO_SPEC_TEXT)
    histogram = gui.add_image(theta_histogram_png((), DEFAULT_THETA_THRESHOLD, None),
                              label="θ over batches of 4", format="png")
    show_demo_arrows = gui.add_checkbox("Per-demo v_f, v_c arrows", initial_value=True)
    show_ellipsoids = gui.add_checkbox("Σ_f, Σ_c ellipsoids", initial_value=True)
    return LearnPanel(estimator, threshold, learn, theta, histogram, show_demo_arrows,
                      show_ellipsoids)


def read_settings(panel: LearnPanel) -> LearnSettings:
    """The tab's settings as they are now (what a click carries)."""
    return LearnSettings(str(panel.estimator.value), float(panel.threshold.value),
                         bool(panel.show_demo_arrows.value), bool(panel.show_ellipsoids.value))


def wire(panel: LearnPanel, submit: Callable[[Intent], None]) -> None:
    panel.learn.on_click(lambda e: submit(Intent(Kind.LEARN, read_settings(panel), e.client)))
    for widget in (panel.threshold, panel.estimator, panel.show_demo_arrows,
                   panel.show_ellipsoids):
        widget.on_update(lambda e: submit(Intent(Kind.RELEARN, read_settings(panel))))


# ---- what the tab shows ---------------------------------------------------------------------
def theta_markdown(spec) -> str:
    """The θ panel text for a learned spec (:class:`learner.LearnedSpec`)."""
    threshold = float(spec.theta_threshold)
    lam_c = np.asarray(spec.eigenvalues_compliant, dtype=float)
    lam_f = np.asarray(spec.eigenvalues_direction, dtype=float)
    th = float(spec.theta)
    th_txt = "∞" if not np.isfinite(th) else f"{th:.2f}"
    n = int(spec.n_compliant_axes)
    side = ">" if th > threshold else "≤"
    decision = {0: "no compliance needed (stiff everywhere)",
                1: "**1 compliant axis** (like a valley, direct)",
                2: "**2 compliant axes** (a plane, like a funnel)"}.get(n, f"{n} axes")
    d = np.asarray(spec.direction, dtype=float)
    tilt = direction_error_deg(d, [0.0, 0.0, -1.0])
    k = np.linalg.eigvalsh(np.asarray(spec.stiffness, dtype=float))
    return "\n".join([
        f"**θ = {th_txt}** {side} threshold {threshold:.1f} → {decision}",
        "",
        f"λ_c = {', '.join(f'{v:.2e}' for v in lam_c)}  ",
        f"λ_f = {', '.join(f'{v:.2e}' for v in lam_f)}  ",
        f"d = ({d[0]:+.3f}, {d[1]:+.3f}, {d[2]:+.3f}), {tilt:.1f}° from straight down  ",
        f"speed {float(spec.speed):.3f} m/s · stiffness eig [N/m] = "
        f"{', '.join(f'{abs(v):.0f}' for v in np.sort(k))} · estimator {spec.estimator}",
    ])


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


def show(studio: Studio) -> None:
    """The θ panel and histogram, and in the world the spec (d, compliant axes, stiffness,
    per-demo v_f and v_c, Σ ellipsoids) with every kept demonstration's trail."""
    s, panel, overlays = studio.state, studio.gui.learn, studio.overlays
    spec = s.spec
    if spec is None:  # (the θ panel keeps the last result's text until the next one)
        overlays.spec.hide()
        overlays.demo_trails.hide()
        return
    assign(panel.theta, "content", theta_markdown(spec))
    panel.histogram.image = theta_histogram_png(s.theta_batches, float(spec.theta_threshold),
                                                float(spec.theta))
    store = s.store
    kept = [(d, m) for d, m, k in zip(store.demos, store.masks, store.kept) if k and m.any()]
    starts = np.array([d.x[np.argmax(m)] for d, m in kept]).reshape(-1, 3)
    overlays.spec.show(spec, studio.world.goal(), starts, s.learn_settings.show_demo_arrows,
                       s.learn_settings.show_ellipsoids)
    overlays.demo_trails.set_many([d.x for d, _ in kept], [m for _, m in kept])


# ---- the work (loop thread) -----------------------------------------------------------------
def learned(kept: list, settings: LearnSettings) -> tuple:
    """``(spec, θ over batches of 4)`` from the demonstrations ``kept`` with ``settings``; no
    state is touched (also called off the loop, by :mod:`app.studio.session_reader`)."""
    from learner import learn
    from learner.calibration import thetas

    spec = learn(kept, estimator=settings.estimator, theta_threshold=settings.theta_threshold)
    batches: tuple[float, ...] = ()
    if len(kept) >= BATCH_SIZE:
        try:
            batches = tuple(float(v) for v in thetas(kept, BATCH_SIZE))
        except ComplyError:
            batches = ()
    return spec, batches


def learn_now(studio: Studio, client=None, announce: bool = True) -> None:
    """Learn from the kept demonstrations that have an in-contact phase, with the tab's settings
    of its last intent; a user's mistake raises ComplyError and changes nothing."""
    s = studio.state
    store = s.store
    kept = [d for d, k, m in zip(store.demos, store.kept, store.masks) if k and m.any()]
    skipped = [d.name for d, k, m in zip(store.demos, store.kept, store.masks)
               if k and not m.any()]
    if not kept:
        raise ComplyError("no kept demonstration with an in-contact phase: record one that "
                          "pushes into the fixture (or load a session)" if skipped else
                          "no kept demonstrations: record (or load) some first")
    spec, batches = learned(kept, s.learn_settings)
    s.spec, s.theta_batches = spec, batches
    s.dirty.add(Panel.LEARN)
    if announce:
        extra = f" (skipped, no contact: {', '.join(skipped)})" if skipped else ""
        studio.notify("Learned", f"θ = {spec.theta:.2f} → {spec.n_compliant_axes} compliant "
                      f"axes from {len(kept)} demonstrations{extra}", client=client)


# ---- handlers (run in the loop thread) ------------------------------------------------------
def on_learn(studio: Studio, intent: Intent) -> None:
    studio.state.learn_settings = intent.payload
    learn_now(studio, intent.client, announce=True)


def on_relearn(studio: Studio, intent: Intent) -> None:
    studio.state.learn_settings = intent.payload
    studio.state.dirty.add(Panel.LEARN)
    if studio.state.spec is not None:
        learn_now(studio, intent.client, announce=False)


HANDLERS = {Kind.LEARN: on_learn, Kind.RELEARN: on_relearn}
