"""The Learn tab: estimator, θ threshold slider (re-decides at once), the speed v_des (empty or 0:
learned), Learn, the θ panel with the spec's warnings beside it, the θ histogram, and the learned
spec drawn in the world.

Eq. 7 of the paper: θ = λ_c,1 / λ_c,2; θ above the threshold -> one compliant axis, else two.
The histogram shows θ over batches of 4 demonstrations, like the paper's Fig. 5. Learning is
:func:`learner.learn` with ``skip_unusable=True`` on the kept demonstrations, the rule of
``comply learn --skip-unusable``: a demonstration without contact or sliding is left out and
named in the spec's warnings, which the tab shows as they are.

Beyond the paper (issue 14), **Degrees of freedom** 6 learns the rotation too (``comply learn
--dof 6``, :mod:`learner.spec6`: the tool's orientation and the torque about its tip give a
rotational direction, rotational compliant axes by θ_r, and K_rot); it is the default on a
rotational scene (``peg-in-hole``), 3 elsewhere. A 6-D learn on demonstrations without the
orientation and torque channels is one notification naming the demonstration. The θ panel then
shows the rotational part beside the translational one.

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
DOF_OPTIONS = ("3", "6")
NO_WARNINGS_TEXT = "No warnings: nothing in the data makes this spec doubtful."


@dataclass
class LearnPanel:
    estimator: viser.GuiDropdownHandle
    threshold: viser.GuiSliderHandle
    learn: viser.GuiButtonHandle
    theta: viser.GuiMarkdownHandle
    warnings: viser.GuiMarkdownHandle
    histogram: viser.GuiImageHandle
    show_demo_arrows: viser.GuiCheckboxHandle
    show_ellipsoids: viser.GuiCheckboxHandle
    v_des_mm_per_s: viser.GuiNumberHandle
    dof: viser.GuiDropdownHandle


def build(gui: viser.GuiApi) -> LearnPanel:
    estimators = tuple(sorted(ESTIMATORS, key=lambda e: e != DEFAULT_ESTIMATOR))  # default first
    estimator = gui.add_dropdown("Estimator", options=estimators, initial_value=DEFAULT_ESTIMATOR,
                                 hint="robust: mean direction of v_f; paper: Eq. 6 as printed; "
                                      "uncentred: top eigenvector of 1/N Σ v_f v_fᵀ.")
    threshold = gui.add_slider("θ threshold", min=1.0, max=30.0, step=0.1,
                               initial_value=DEFAULT_THETA_THRESHOLD,
                               hint="Eq. 7: θ above it means one compliant axis, else two.")
    v_des = gui.add_number("Speed v_des [mm/s]", initial_value=0.0, min=0.0, max=1000.0,
                           step=1.0, hint="Eq. 12's speed for the replay. 0: learned from the "
                                          "demonstrations (like comply learn without --v-des).")
    dof = gui.add_dropdown("Degrees of freedom", options=DOF_OPTIONS, initial_value="3",
                           hint="3: the paper's translation only. 6: the rotation too (the "
                                "tool's orientation and the torque about its tip), like comply "
                                "learn --dof 6; the default on a rotational scene (peg-in-hole).")
    learn = gui.add_button("Learn", color="green", icon=viser.Icon.BRAIN)
    theta = gui.add_markdown(NO_SPEC_TEXT)
    warnings = gui.add_markdown("")
    histogram = gui.add_image(theta_histogram_png((), DEFAULT_THETA_THRESHOLD, None),
                              label="θ over batches of 4", format="png")
    show_demo_arrows = gui.add_checkbox("Per-demo v_f, v_c arrows", initial_value=True)
    show_ellipsoids = gui.add_checkbox("Σ_f, Σ_c ellipsoids", initial_value=True)
    return LearnPanel(estimator, threshold, learn, theta, warnings, histogram, show_demo_arrows,
                      show_ellipsoids, v_des, dof)


def read_settings(panel: LearnPanel) -> LearnSettings:
    """The tab's settings as they are now (what a click carries); v_des 0 (or empty): None."""
    try:
        v = float(panel.v_des_mm_per_s.value)
    except (TypeError, ValueError):
        v = 0.0
    v_des = v / 1000.0 if np.isfinite(v) and v > 0 else None
    dof = 6 if str(panel.dof.value) == "6" else 3
    return LearnSettings(str(panel.estimator.value), float(panel.threshold.value),
                         bool(panel.show_demo_arrows.value), bool(panel.show_ellipsoids.value),
                         v_des, dof)


def wire(panel: LearnPanel, submit: Callable[[Intent], None]) -> None:
    panel.learn.on_click(lambda e: submit(Intent(Kind.LEARN, read_settings(panel), e.client)))
    for widget in (panel.threshold, panel.estimator, panel.show_demo_arrows,
                   panel.show_ellipsoids, panel.v_des_mm_per_s, panel.dof):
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
        f"speed {1e3 * float(spec.speed):.1f} mm/s ({spec.speed_source}) · stiffness eig [N/m] = "
        f"{', '.join(f'{abs(v):.0f}' for v in np.sort(k))} · estimator {spec.estimator}",
    ] + rotational_lines(spec))


def _vec(v) -> str:
    v = np.asarray(v, dtype=float)
    return f"({v[0]:+.3f}, {v[1]:+.3f}, {v[2]:+.3f})"


def rotational_lines(spec) -> list[str]:
    """The θ panel's rotational part of a 6-D spec (none for a 3-D one): θ_r against its
    threshold and the decision, the rotational direction d_r, the rotational compliant axes,
    K_rot's eigenvalues, how many demonstrations turned and by how much."""
    rot = getattr(spec, "rotational", None)
    if rot is None:
        return []
    th = float(rot.theta)
    th_txt = "∞" if not np.isfinite(th) else f"{th:.2f}"
    side = ">" if th > float(rot.theta_threshold) else "≤"
    n = int(rot.n_compliant_axes)
    decision = {0: "no rotational compliance (stiff about every axis)",
                1: "**1 rotational compliant axis**",
                2: "**2 rotational compliant axes** (free to pivot, like a peg the chamfer "
                   "rights)"}.get(n, f"{n} axes")
    if rot.direction is None:
        applied = sum(bool(a) for a in rot.torque_applied)
        d_r = (f"d_r: none, no intended rotation ({applied} of {len(rot.torque_applied)} "
               "demonstrations drove their turn)")
    else:
        d_r = f"d_r = {_vec(rot.direction)} at {float(rot.speed):.3f} rad/s"
    axes = "; ".join(_vec(a) for a in np.asarray(rot.compliant_axes).reshape(-1, 3)) or "none"
    k_rot = np.linalg.eigvalsh(np.asarray(rot.stiffness, dtype=float))
    turned = np.asarray(rot.turn_deg, dtype=float)
    turn = (f" · turned {turned.min():.1f}-{turned.max():.1f}° while moving" if turned.size
            else "")
    return ["", "**Rotation (6-D)**, world axes, torques about the tool tip  ",
            f"**θ_r = {th_txt}** {side} threshold {float(rot.theta_threshold):.1f} → {decision}  ",
            f"{d_r}  ",
            f"rotational compliant axes: {axes}  ",
            f"K_rot eig [N·m/rad] = {', '.join(f'{abs(v):.1f}' for v in np.sort(k_rot))}"
            f"{turn}"]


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


def warnings_markdown(spec) -> str:
    """The spec's warnings as they are (plain sentences), or that there are none."""
    if not spec.warnings:
        return NO_WARNINGS_TEXT
    return "\n".join([f"**⚠ {len(spec.warnings)} warning{'s' if len(spec.warnings) > 1 else ''}**",
                      ""] + [f"- {w}" for w in spec.warnings])


def show(studio: Studio) -> None:
    """The θ panel, the warnings and the histogram, and in the world the spec (d, compliant axes,
    stiffness, per-demo v_f and v_c, Σ ellipsoids) with the trails of the demonstrations it was
    learned from."""
    s, panel, overlays = studio.state, studio.gui.learn, studio.overlays
    spec = s.spec
    assign(panel.dof, "value", str(s.learn_settings.dof))
    if spec is None:
        assign(panel.theta, "content", NO_SPEC_TEXT)
        assign(panel.warnings, "content", "")
        overlays.spec.hide()
        overlays.demo_trails.hide()
        return
    assign(panel.theta, "content", theta_markdown(spec))
    assign(panel.warnings, "content", warnings_markdown(spec))
    panel.histogram.image = theta_histogram_png(s.theta_batches, float(spec.theta_threshold),
                                                float(spec.theta))
    store = s.store
    used = set(spec.demonstrations)
    kept = [(d, m) for d, m, k in zip(store.demos, store.masks, store.kept)
            if k and m.any() and d.name in used]
    starts = np.array([d.x[np.argmax(m)] for d, m in kept]).reshape(-1, 3)
    overlays.spec.show(spec, studio.world.goal(), starts, s.learn_settings.show_demo_arrows,
                       s.learn_settings.show_ellipsoids, studio.world.fixture_size_m())
    overlays.demo_trails.set_many([d.x for d, _ in kept], [m for _, m in kept])


# ---- the work (loop thread) -----------------------------------------------------------------
def default_dof(scene_name: str | None) -> int:
    """6 on a rotational scene (``rotational: true`` in :mod:`scenes.registry`), else 3."""
    from scenes.registry import SCENES

    info = SCENES.get(scene_name) if isinstance(scene_name, str) else None
    return 6 if info is not None and info.rotational else 3


def learned(kept: list, settings: LearnSettings) -> tuple:
    """``(spec, θ over batches of 4)`` from the demonstrations ``kept`` with ``settings``, by the
    rule of ``comply learn --skip-unusable`` (:func:`learner.learn` leaves out those without
    contact or sliding and names them in the warnings); no state is touched (also called off the
    loop, by :mod:`app.studio.session_reader`)."""
    from learner import learn
    from learner.calibration import thetas

    spec = learn(kept, estimator=settings.estimator, theta_threshold=settings.theta_threshold,
                 v_des=settings.v_des_m_per_s, skip_unusable=True, dof=settings.dof)
    names = set(spec.demonstrations)
    used = [d for d in kept if d.name in names]
    batches: tuple[float, ...] = ()
    if len(used) >= BATCH_SIZE:
        try:
            batches = tuple(float(v) for v in thetas(used, BATCH_SIZE))
        except ComplyError:
            batches = ()
    return spec, batches


def learn_now(studio: Studio, client=None, announce: bool = True) -> None:
    """Learn from the kept demonstrations (:func:`learned`), with the tab's settings of its last
    intent; a user's mistake raises ComplyError and changes nothing."""
    s = studio.state
    kept = s.store.kept_demos()
    if not kept:
        raise ComplyError("no kept demonstrations: record (or load) some first")
    spec, batches = learned(kept, s.learn_settings)
    s.spec, s.theta_batches = spec, batches
    s.dirty.add(Panel.LEARN)
    if announce:
        used = len(spec.demonstrations)
        left_out = len(kept) - used
        extra = f", {left_out} left out (see the warnings)" if left_out else ""
        doubt = f"; {len(spec.warnings)} warning(s)" if spec.warnings and not left_out else ""
        rot = getattr(spec, "rotational", None)
        rot_txt = ("" if rot is None else
                   f", θ_r = {rot.theta:.2f} → {rot.n_compliant_axes} rotational compliant axes")
        studio.notify("Learned", f"θ = {spec.theta:.2f} → {spec.n_compliant_axes} compliant "
                      f"axes{rot_txt} from {used} demonstrations{extra}{doubt}. Next: the "
                      "**Replay** tab, press **Replay**.", client=client)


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
