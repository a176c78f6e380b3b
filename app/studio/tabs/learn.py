"""The Learn tab: estimator, θ threshold slider (learns again at once), the speed v_des (empty or
0: learned), the stiffness rule, Learn, the θ panel with the spec's warnings beside it, the θ
histogram, and the learned spec drawn in the world.

Eq. 7 of the paper: θ = λ_c,1 / λ_c,2; θ above the threshold -> one compliant axis, else two.
Since issue 19 the default learner counts the axes by θ⊥ (the compliant motion's moments
perpendicular to d, :mod:`learner.perpendicular`) and reports θ beside it, with its threshold
from the slider; the θ panel says which decided. **Stiffness K** ``perpendicular`` (the
default: d stiff, the compliant axes perpendicular to it) or ``paper`` (Eq. 9-11 as printed,
``comply learn --stiffness paper``).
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

On a multi-phase scene (issue 21, ``trough-notch``) **Phases** is ``auto``: Learn learns the
chain (:func:`learner.learn_phases`), and the θ panel lists every phase with its θ, axes and how
it ends, the warnings panel every warning with its phase (:mod:`app.studio.phase_marks`); the
world shows the first phase's spec. ``1`` learns one spec from the whole contact, as elsewhere.

Learning runs off the loop thread (:mod:`app.studio.learning`): a press hands the kept
demonstrations as they are and the settings of the click to a worker, and the physics keeps real
time meanwhile; the answer comes back as LEARNED (or LEARN_FAILED) and the loop adopts it. While
it learns the button says **Learning…** and is disabled; a Learn press that arrives meanwhile
(another tab's, a script's) is ignored, and a setting changed meanwhile is learned again after it
(only the latest). LEARN checks before it changes anything (no kept demonstration: one
notification, nothing changed); RELEARN first keeps the settings, which are what the tab shows,
then learns again when there is a spec.

Intents: LEARN, RELEARN (a setting changed: learn again when there is a spec, redraw), LEARNED,
LEARN_FAILED.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from learner.combine import DEFAULT_ESTIMATOR, ESTIMATORS
from learner.errors import ComplyError
from learner.evaluation import direction_error_deg
from learner.stiffness import DEFAULT_STIFFNESS_RULE, STIFFNESS_RULES

from .. import learning, phase_marks
from ..intents import Intent, Kind, LearnFailed, Learned, LearnSettings
from ..learning import DEFAULT_SETTINGS, LearnRequest
from ..port import StudioPort, Wiring
from ..state import Panel, StudioState
from ..theta_plot import spec_histogram, theta_histogram_png
from ..widgets import assign

NAME, TITLE, ICON, PANEL = "learn", "Learn", viser.Icon.BRAIN, Panel.LEARN
NO_SPEC_TEXT = "Learn from the kept demonstrations to see θ."
DOF_OPTIONS = ("3", "6")
PHASE_OPTIONS = ("1", "auto")
NO_WARNINGS_TEXT = "No warnings: nothing in the data makes this spec doubtful."
LEARN_LABEL, BUSY_LABEL = "Learn", "Learning…"  # the button, and while it learns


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
    phases: viser.GuiDropdownHandle | None = None
    stiffness: viser.GuiDropdownHandle | None = None


def build(gui: viser.GuiApi, state: StudioState) -> LearnPanel:
    """The widgets at :data:`app.studio.learning.DEFAULT_SETTINGS` (what the state starts
    with; :func:`read_settings` of them gives it back)."""
    estimators = tuple(sorted(ESTIMATORS, key=lambda e: e != DEFAULT_ESTIMATOR))  # default first
    estimator = gui.add_dropdown("Estimator", options=estimators,
                                 initial_value=DEFAULT_SETTINGS.estimator,
                                 hint="robust: mean direction of v_f; paper: Eq. 6 as printed; "
                                      "uncentred: top eigenvector of 1/N Σ v_f v_fᵀ.")
    threshold = gui.add_slider("θ threshold", min=1.0, max=30.0, step=0.1,
                               initial_value=DEFAULT_SETTINGS.theta_threshold,
                               hint="Eq. 7: θ above it means one compliant axis, else two "
                                    "(reported beside θ⊥, which decides by default: issue 19).")
    v_des = gui.add_number("Speed v_des [mm/s]", initial_value=0.0, min=0.0, max=1000.0,
                           step=1.0, hint="Eq. 12's speed for the replay. 0: learned from the "
                                          "demonstrations (like comply learn without --v-des).")
    dof = gui.add_dropdown("Degrees of freedom", options=DOF_OPTIONS, initial_value="3",
                           hint="3: the paper's translation only. 6: the rotation too (the "
                                "tool's orientation and the torque about its tip), like comply "
                                "learn --dof 6; the default on a rotational scene (peg-in-hole).")
    phases = gui.add_dropdown("Phases", options=PHASE_OPTIONS, initial_value="1",
                              hint="1: one compliant motion. auto: a task of several in sequence "
                                   "(slide down, then along), cut from the force and the motion, "
                                   "like comply learn --phases auto; the default on a "
                                   "multi-phase scene (trough-notch).")
    stiffness = gui.add_dropdown("Stiffness K", options=STIFFNESS_RULES,
                                 initial_value=DEFAULT_STIFFNESS_RULE,
                                 hint="perpendicular: d stiff, the compliant axes perpendicular to "
                                      "d (the default, issue 19). paper: Eq. 9-11 as printed, the "
                                      "axes from Σ_c's eigenvectors (like comply learn "
                                      "--stiffness paper; docs/method.md).")
    show_demo_arrows = gui.add_checkbox("Per-demo v_f, v_c arrows", initial_value=True)
    show_ellipsoids = gui.add_checkbox("Σ_f, Σ_c ellipsoids", initial_value=True)
    learn = gui.add_button(LEARN_LABEL, color="green", icon=viser.Icon.BRAIN)
    # the texts that grow after a learn come after every control of the learn itself
    theta = gui.add_markdown(NO_SPEC_TEXT)
    warnings = gui.add_markdown("")
    histogram = gui.add_image(theta_histogram_png((), DEFAULT_SETTINGS.theta_threshold, None),
                              label="θ over batches of 4", format="png")
    return LearnPanel(estimator, threshold, learn, theta, warnings, histogram, show_demo_arrows,
                      show_ellipsoids, v_des, dof, phases, stiffness)


def read_settings(panel: LearnPanel) -> LearnSettings:
    """The tab's settings as they are now (what a click carries); v_des 0 (or empty): None."""
    try:
        v = float(panel.v_des_mm_per_s.value)
    except (TypeError, ValueError):
        v = 0.0
    v_des = v / 1000.0 if np.isfinite(v) and v > 0 else None
    dof = 6 if str(panel.dof.value) == "6" else 3
    phases = "auto" if panel.phases is not None and str(panel.phases.value) == "auto" else "1"
    stiffness = ("paper" if panel.stiffness is not None and str(panel.stiffness.value) == "paper"
                 else DEFAULT_STIFFNESS_RULE)
    return LearnSettings(str(panel.estimator.value), float(panel.threshold.value),
                         bool(panel.show_demo_arrows.value), bool(panel.show_ellipsoids.value),
                         v_des, dof, phases, stiffness)


def wire(panel: LearnPanel, wiring: Wiring) -> None:
    submit = wiring.submit
    panel.learn.on_click(lambda e: submit(Intent(Kind.LEARN, read_settings(panel), e.client)))
    for widget in (panel.threshold, panel.estimator, panel.show_demo_arrows,
                   panel.show_ellipsoids, panel.v_des_mm_per_s, panel.dof, panel.phases,
                   panel.stiffness):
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
    ratio = float(spec.axis_ratio)
    r_txt = "n/a" if np.isnan(ratio) else "∞" if np.isinf(ratio) else f"{ratio:.2f}"
    r_side = ">" if ratio > float(spec.axis_threshold) else "≤"
    if spec.axis_count == "perpendicular":  # θ⊥ decides (issue 19), θ is reported beside it
        head = [f"**θ⊥ = {r_txt}** {r_side} threshold {float(spec.axis_threshold):.1f} → "
                f"{decision}", "", f"θ = {th_txt} (Eq. 7, threshold {threshold:.1f}: reported)  "]
    else:
        head = [f"**θ = {th_txt}** {side} threshold {threshold:.1f} → {decision}", "",
                f"θ⊥ = {r_txt} (threshold {float(spec.axis_threshold):.1f}: reported)  "]
    return "\n".join(head + [
        f"stiffness: {spec.stiffness_rule}  ",
        f"λ_c = {', '.join(f'{v:.2e}' for v in lam_c)}  ",
        f"λ_f = {', '.join(f'{v:.2e}' for v in lam_f)}  ",
        f"d (the red arrow, ending at the goal) = ({d[0]:+.3f}, {d[1]:+.3f}, {d[2]:+.3f}), "
        f"{tilt:.1f}° from straight down; compliant axes: the green arrows, both ways  ",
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


def warnings_markdown(spec) -> str:
    """The spec's warnings as they are (plain sentences), or that there are none."""
    if not spec.warnings:
        return NO_WARNINGS_TEXT
    return "\n".join([f"**⚠ {len(spec.warnings)} warning{'s' if len(spec.warnings) > 1 else ''}**",
                      ""] + [f"- {w}" for w in spec.warnings])


def show(panel: LearnPanel, studio: StudioPort) -> None:
    """The θ panel, the warnings and the histogram, and in the world the spec (d, compliant
    axes, stiffness, per-demo v_f and v_c, Σ ellipsoids) with the trails of the demonstrations
    it was learned from."""
    s, overlays = studio.state, studio.overlays
    spec = s.spec
    assign(panel.dof, "value", str(s.learn_settings.dof))
    if panel.phases is not None:
        assign(panel.phases, "value", s.learn_settings.phases)
    if spec is None:
        assign(panel.theta, "content", NO_SPEC_TEXT)
        assign(panel.warnings, "content", "")
        overlays.spec.hide()
        overlays.demo_trails.hide()
        return
    chain, spec = phase_marks.is_chain(spec), phase_marks.primary(spec)
    assign(panel.theta, "content", phase_marks.phases_markdown(s.spec) if chain
           else theta_markdown(spec))
    assign(panel.warnings, "content", phase_marks.chain_warnings_markdown(
        s.spec, NO_WARNINGS_TEXT) if chain else warnings_markdown(spec))
    if s.placing_start:  # the start gizmo shows: the spec's arrows step aside meanwhile
        overlays.spec.hide()
        overlays.demo_trails.hide()
        return
    image = spec_histogram(spec, s.theta_batches)  # drawn off the loop, by the learn worker
    if panel.histogram.image is not image:  # viser encodes a PNG at every assignment
        panel.histogram.image = image
    store = s.store
    used = set(s.spec.demonstrations)
    kept = [(d, m) for d, m, k in zip(store.demos, store.masks, store.kept)
            if k and m.any() and d.name in used]
    starts = np.array([d.x[np.argmax(m)] for d, m in kept]).reshape(-1, 3)
    overlays.spec.show(spec, studio.world.goal(), starts, s.learn_settings.show_demo_arrows,
                       s.learn_settings.show_ellipsoids, studio.world.fixture_size_m())
    overlays.demo_trails.set_many([d.x for d, _ in kept], [m for _, m in kept])


def draw(panel: LearnPanel, studio: StudioPort, frame: int) -> None:
    """The Learn button while a learn runs: **Learning…**, an hourglass, disabled (each frame
    compares; only a change is sent)."""
    busy = studio.state.learning is not None
    assign(panel.learn, "label", BUSY_LABEL if busy else LEARN_LABEL)
    assign(panel.learn, "icon", viser.Icon.HOURGLASS if busy else viser.Icon.BRAIN)
    assign(panel.learn, "disabled", busy)


def learned_message(spec, n_kept: int) -> str:
    """The "Learned" notification: θ and the decision, how many demonstrations were used and
    left out, and what to do next (a chain's: its phases)."""
    if phase_marks.is_chain(spec):
        return phase_marks.learned_chain_message(spec, n_kept)
    used = len(spec.demonstrations)
    left_out = n_kept - used
    extra = f", {left_out} left out (see the warnings)" if left_out else ""
    doubt = f"; {len(spec.warnings)} warning(s)" if spec.warnings and not left_out else ""
    rot = getattr(spec, "rotational", None)
    rot_txt = ("" if rot is None else
               f", θ_r = {rot.theta:.2f} → {rot.n_compliant_axes} rotational compliant axes")
    return (f"θ = {spec.theta:.2f} → {spec.n_compliant_axes} compliant axes{rot_txt} from {used} "
            f"demonstrations{extra}{doubt}. Next: the **Replay** tab, press **Replay**.")


# ---- the work (loop thread) -----------------------------------------------------------------
def start_learning(studio: StudioPort, request: LearnRequest) -> None:
    """Hand the kept demonstrations and ``request`` to a learn worker (:func:`app.studio.
    learning.start`); no kept demonstration: ComplyError, nothing changed."""
    s = studio.state
    kept = s.store.kept_demos()
    if not kept:
        raise ComplyError("no kept demonstrations: record (or load) some first")
    s.learning = learning.start(studio.submit, kept, request)  # the button shows it (draw)


def _next_queued(studio: StudioPort) -> None:
    """After a learn: the RELEARN asked meanwhile, if any; dropped when there is no spec to
    learn again (the first learn failed) or nothing is kept any more."""
    s = studio.state
    request, s.learn_queued = s.learn_queued, None
    if request is not None and s.spec is not None and s.store.kept_demos():
        start_learning(studio, request)


def _answers_the_learn_under_way(studio: StudioPort, job: int) -> bool:
    """A LEARNED or LEARN_FAILED for the learn under way (else one the loop gave up on: a
    session was adopted meanwhile)."""
    s = studio.state
    if s.learning is None or s.learning.job != job:
        return False
    s.learning = None
    return True


# ---- handlers (run in the loop thread) ------------------------------------------------------
def on_learn(studio: StudioPort, intent: Intent) -> None:
    """Learn with the settings of the press, off the loop; a press while a learn runs does
    nothing (the button says it is busy)."""
    s = studio.state
    if s.learning is not None:
        return
    if not s.store.kept_demos():  # checked before anything changes
        raise ComplyError("no kept demonstrations: record (or load) some first")
    s.learn_settings = intent.payload
    start_learning(studio, LearnRequest(intent.payload, announce=True, client=intent.client))


def on_relearn(studio: StudioPort, intent: Intent) -> None:
    """A setting changed: keep it (it is what the tab shows), and when there is a spec learn
    again, silently; while a learn runs, after it (only the latest such request)."""
    s = studio.state
    s.learn_settings = intent.payload
    s.dirty.add(Panel.LEARN)
    request = LearnRequest(intent.payload, announce=False, client=intent.client)
    if s.learning is not None:  # a spec is on its way (maybe the first): learn this after it
        s.learn_queued = request
    elif s.spec is not None:
        start_learning(studio, request)


def on_learned(studio: StudioPort, intent: Intent) -> None:
    """Adopt a learn done off the loop: the spec and θ over batches (the histogram is drawn)."""
    r: Learned = intent.payload
    if not _answers_the_learn_under_way(studio, r.job):
        return
    s = studio.state
    s.adopt_spec(r.spec, r.theta_batches)  # the export block's line is about this one now
    if r.announce:
        studio.notify("Learned", learned_message(r.spec, r.n_kept), client=intent.client)
    _next_queued(studio)


def on_learn_failed(studio: StudioPort, intent: Intent) -> None:
    """A learn off the loop failed: the spec is unchanged; one notification says why."""
    p: LearnFailed = intent.payload
    if not _answers_the_learn_under_way(studio, p.job):
        return
    _next_queued(studio)
    if p.bug:
        studio.notify("Studio error", p.message, client=intent.client, error=True)
        return
    raise ComplyError(p.message)


HANDLERS = {Kind.LEARN: on_learn, Kind.RELEARN: on_relearn, Kind.LEARNED: on_learned,
            Kind.LEARN_FAILED: on_learn_failed}
