"""A multi-phase task in the studio (issue 21): the recordings cut into phases after every Stop,
their colours and timeline, the Learn tab's list of phases, the phase a replay is in.

**After Stop** on a multi-phase scene (:attr:`scenes.registry.SceneInfo.phases`, e.g.
``trough-notch``), a worker cuts the kept demonstrations into phases as Learn will
(:func:`learner.phases.segment.segment`, ``phases="auto"``, from the force and the motion only:
never the recording's contact flag) and decodes every demonstration of the session with that
model (:func:`learner.phases.segment.decode_demo`); the labels come back as ``PHASES_FOUND``
and the Teach tab colours the selected demonstration's trail by phase (:data:`app.palette.
PHASE_COLORS`) and draws its **timeline** (:func:`timeline_image`: one coloured band per phase
along the recording's time, grey out of contact). A segmentation asked meanwhile replaces the
one under way (its answer is dropped). Without hmmlearn the tab says so in one line.

**Learn** on such a scene learns the chain (:func:`learner.learn_phases`): the θ panel lists
every phase with its d, θ, compliant axes, speed and how it ends (:func:`phases_markdown`), the
warnings panel every warning with its phase; the world shows the first phase's spec.

**Replay** of a chain is :class:`scenes.chain_replay.ChainReplayRun` on the live simulator: the
progress line says which phase it is in (:func:`replay_phase_text`), live, and the outcome the
phase it ended in.
"""

from __future__ import annotations

import itertools
import threading
import traceback

import numpy as np

from app.palette import GREY, PHASE_COLORS
from learner.errors import ComplyError

from .intents import Intent, Kind, PhasesFound
from .port import StudioPort
from .state import Panel

_JOBS = itertools.count(1)
TIMELINE_SIZE = (14, 360)  # [px] height, width of the timeline image


def is_chain(spec) -> bool:
    """Whether ``spec`` is a multi-phase spec (:class:`learner.LearnedChain`)."""
    return getattr(spec, "phases", None) is not None


def primary(spec):
    """The one spec a single-spec view draws: a chain's first phase's, else ``spec``."""
    return spec.phases[0].spec if is_chain(spec) else spec


def multi_phase(studio: StudioPort) -> bool:
    """Whether the current scene is a multi-phase task."""
    return bool(getattr(studio.world.info, "phases", ()))


def phase_color(j: int) -> tuple[int, int, int]:
    return PHASE_COLORS[j % len(PHASE_COLORS)]


# ---- after Stop: the recordings cut into phases, off the loop --------------------------------
def start(studio: StudioPort) -> None:
    """On a multi-phase scene: cut the kept demonstrations into phases in a worker (module
    docstring); nothing on another scene or with nothing kept."""
    s = studio.state
    if not multi_phase(studio):
        return
    kept, demos = list(s.store.kept_demos()), list(s.store.demos)
    if not kept:
        return
    job = s.phase_job = next(_JOBS)
    submit = studio.submit

    def work() -> None:
        labels, n, note = {}, 0, ""
        try:
            from learner.phases.segment import decode_demo, segment
            seg = segment(kept, "auto", skip_unusable=True)
            labels = {d.name: decode_demo(seg.model, d) for d in demos}
            n = seg.n_phases
            note = f"{n} phase{'s' if n != 1 else ''} found in {len(seg.demos)} kept " \
                   f"demonstration{'s' if len(seg.demos) != 1 else ''}"
        except ComplyError as exc:
            note = f"phases not found: {exc}"
        except Exception as exc:  # a bug: say so, keep serving
            traceback.print_exc()
            note = f"phases not found ({type(exc).__name__}: {exc})"
        submit(Intent(Kind.PHASES_FOUND, PhasesFound(job, labels, n, note)))

    threading.Thread(target=work, name="comply-phases", daemon=True).start()


def on_found(studio: StudioPort, intent: Intent) -> None:
    """Adopt the phases found off the loop (an answer to an older job is dropped)."""
    p: PhasesFound = intent.payload
    s = studio.state
    if p.job != s.phase_job:
        return
    s.phase_job = None
    s.phase_labels, s.phase_note = dict(p.labels), p.note
    s.dirty.add(Panel.TEACH)


def clear(studio: StudioPort) -> None:
    """No phases shown (a new world, another session)."""
    s = studio.state
    s.phase_labels, s.phase_note, s.phase_job = {}, "", None


# ---- what the tabs draw ---------------------------------------------------------------------
def timeline_image(t: np.ndarray, labels: np.ndarray, size=TIMELINE_SIZE) -> np.ndarray:
    """(H, W, 3) uint8: the recording's time left to right, each column coloured by the phase of
    its samples (grey out of contact)."""
    h, w = size
    t = np.asarray(t, dtype=float)
    labels = np.asarray(labels, dtype=int)
    img = np.empty((h, w, 3), dtype=np.uint8)
    img[:] = GREY
    if t.size < 2:
        return img
    cols = np.clip(((t - t[0]) / max(t[-1] - t[0], 1e-9) * (w - 1)).astype(int), 0, w - 1)
    for c, lab in zip(cols, labels):
        if lab >= 0:
            img[:, c] = phase_color(int(lab))
    return img


def timeline_text(t: np.ndarray, labels: np.ndarray) -> str:
    """The timeline in words: each phase's span [s]."""
    t, labels = np.asarray(t, dtype=float), np.asarray(labels, dtype=int)
    spans = []
    for j in sorted({int(v) for v in labels if v >= 0}):
        when = t[labels == j] - t[0]
        spans.append(f"phase {j + 1}: {when.min():.2f}-{when.max():.2f} s")
    return " · ".join(spans) or "no phase in contact"


def phases_markdown(chain) -> str:
    """The θ panel for a chain: how it was cut, then every phase's d, θ, axes, speed, end."""
    sel = chain.selection.get("chosen_by")
    lines = [f"**{chain.n_phases} phases** ({'chosen by BIC' if sel == 'bic' else 'given'}) "
             f"from {len(chain.demonstrations)} demonstrations", ""]
    for j, p in enumerate(chain.phases):
        s, t = p.spec, p.transition
        th = "∞" if not np.isfinite(float(s.theta)) else f"{float(s.theta):.2f}"
        d = np.asarray(s.direction, dtype=float)
        end = ("ends settled (the last)" if t.rule == "settled" else
               f"ends when P(its end) ≥ {t.probability:g} for {t.dwell_s:g} s, or settled")
        lines.append(f"**Phase {j + 1}**: d = ({d[0]:+.2f}, {d[1]:+.2f}, {d[2]:+.2f}) · θ = {th} "
                     f"→ {s.n_compliant_axes} compliant axes · {1e3 * float(s.speed):.0f} mm/s "
                     f"· {end} · {len(s.warnings)} warning(s)  ")
    return "\n".join(lines)


def chain_warnings_markdown(chain, none_text: str) -> str:
    """Every warning of a chain, the batch's and each phase's (named)."""
    ws = chain.all_warnings()
    if not ws:
        return none_text
    return "\n".join([f"**⚠ {len(ws)} warning{'s' if len(ws) > 1 else ''}**", ""]
                     + [f"- {w}" for w in ws])


def learned_chain_message(chain, n_kept: int) -> str:
    """The "Learned" notification for a chain."""
    axes = ", ".join(str(p.spec.n_compliant_axes) for p in chain.phases)
    ws = len(chain.all_warnings())
    return (f"{chain.n_phases} phases (compliant axes {axes}) from {len(chain.demonstrations)} "
            f"of {n_kept} kept demonstrations{f'; {ws} warning(s)' if ws else ''}. Next: the "
            "**Replay** tab, press **Replay**.")


def replay_phase_text(run) -> str:
    """Which phase a chain's replay is in, for its progress line ("" for one spec)."""
    phase = getattr(run, "phase", None)
    if phase is None:
        return ""
    switches = getattr(run, "switches", [])
    last = f" (moved on at {switches[-1]['t']:.2f} s, {switches[-1]['rule']})" if switches else ""
    return f" · **phase {phase + 1} of {run.chain.n_phases}**{last}"


__all__ = ["start", "on_found", "clear", "is_chain", "primary", "multi_phase", "timeline_image",
           "timeline_text", "phases_markdown", "chain_warnings_markdown", "learned_chain_message",
           "replay_phase_text", "phase_color"]
