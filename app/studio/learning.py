"""Learn (and its θ check) off the loop thread, and the learning rules the studio shares.

:func:`learned` is the studio's learn: :func:`learner.learn` with ``skip_unusable=True`` on the
kept demonstrations (the rule of ``comply learn --skip-unusable``), and θ over batches of 4 for
the histogram. It touches no state; the Learn tab's handlers call it through :func:`start`, and
:mod:`app.studio.session_reader` calls it in its own worker.

:func:`start` (called by a handler, on the loop) takes plain values (the kept demonstrations as
they are at the press, the tab's settings) and starts one thread, which learns, draws the θ
histogram (:mod:`app.studio.theta_plot`, so the tab's view finds it drawn) and submits
``Intent(Kind.LEARNED, Learned(...))``, or ``Intent(Kind.LEARN_FAILED, LearnFailed(...))`` with
the one line of a :class:`~learner.errors.ComplyError`. The loop keeps the :class:`Learning` in
``state.learning`` until its answer arrives, and adopts it; the worker never touches
``StudioState``, so the physics keeps real time while it learns. Which request runs when is the
Learn tab's rule (:mod:`app.studio.tabs.learn`).
"""

from __future__ import annotations

import itertools
import threading
import traceback
from dataclasses import dataclass
from typing import Any, Callable

from learner.combine import DEFAULT_ESTIMATOR
from learner.errors import ComplyError
from learner.spec import DEFAULT_THETA_THRESHOLD

from .intents import Intent, Kind, LearnFailed, Learned, LearnSettings
from .theta_plot import BATCH_SIZE, spec_histogram

#: The Learn tab's settings as it opens (its widgets are built from these).
DEFAULT_SETTINGS = LearnSettings(DEFAULT_ESTIMATOR, DEFAULT_THETA_THRESHOLD)


def default_dof(scene_name: str | None) -> int:
    """6 on a rotational scene (``rotational: true`` in :mod:`scenes.registry`), else 3."""
    from scenes.registry import SCENES

    info = SCENES.get(scene_name) if isinstance(scene_name, str) else None
    return 6 if info is not None and info.rotational else 3


def default_phases(scene_name: str | None) -> str:
    """``"auto"`` on a multi-phase scene (``phases`` in :mod:`scenes.registry`), else ``"1"``."""
    from scenes.registry import SCENES

    info = SCENES.get(scene_name) if isinstance(scene_name, str) else None
    return "auto" if info is not None and info.phases else "1"


def learned(kept: list, settings: LearnSettings) -> tuple:
    """``(spec, θ over batches of 4)`` from the demonstrations ``kept`` with ``settings``, by the
    rule of ``comply learn --skip-unusable`` (:func:`learner.learn` leaves out those without
    contact or sliding and names them in the warnings); ``settings.phases`` ``"auto"``: a
    multi-phase task (:func:`learner.learn_phases`, no θ histogram); no state is touched."""
    from learner import learn, learn_phases
    from learner.calibration import thetas

    kwargs = dict(estimator=settings.estimator, theta_threshold=settings.theta_threshold,
                  v_des=settings.v_des_m_per_s, skip_unusable=True, dof=settings.dof,
                  stiffness=settings.stiffness)
    if settings.phases != "1":
        spec = learn_phases(kept, settings.phases, **kwargs)
        if getattr(spec, "phases", None) is not None:
            return spec, ()
    else:
        spec = learn(kept, **kwargs)
    names = set(spec.demonstrations)
    used = [d for d in kept if d.name in names]
    batches: tuple[float, ...] = ()
    if len(used) >= BATCH_SIZE:
        try:
            batches = tuple(float(v) for v in thetas(used, BATCH_SIZE))
        except ComplyError:
            batches = ()
    return spec, batches


@dataclass(frozen=True)
class LearnRequest:
    """What to learn with: the tab's settings, whether the result is announced (a Learn press;
    a RELEARN is silent), and the tab that asked."""

    settings: LearnSettings
    announce: bool
    client: Any = None


class Learning:
    """One learn under way (the loop keeps it in ``state.learning`` until its intent arrives)."""

    def __init__(self, job: int, request: LearnRequest, thread: threading.Thread):
        self.job, self.request, self.thread = job, request, thread

    def alive(self) -> bool:
        return self.thread.is_alive()


_JOBS = itertools.count(1)


def start(submit: Callable[[Intent], None], kept: list, request: LearnRequest) -> Learning:
    """Learn from ``kept`` with ``request.settings`` in a worker thread; its result comes back
    through ``submit`` as LEARNED or LEARN_FAILED, tagged with the returned job's number."""
    job = next(_JOBS)
    kept = list(kept)  # the list as it is now: the loop may add or drop demonstrations meanwhile

    def work() -> None:
        try:
            spec, batches = learned(kept, request.settings)
            spec_histogram(spec, batches)  # drawn here, off the loop: the view finds it cached
        except ComplyError as exc:
            submit(Intent(Kind.LEARN_FAILED, LearnFailed(job, str(exc)), request.client))
        except BaseException as exc:  # a bug (or out of memory): say so, keep serving
            traceback.print_exc()
            submit(Intent(Kind.LEARN_FAILED, LearnFailed(job, f"{type(exc).__name__}: {exc}",
                                                         bug=True), request.client))
        else:
            submit(Intent(Kind.LEARNED, Learned(job, spec, batches, len(kept), request.announce),
                          request.client))

    thread = threading.Thread(target=work, name="comply-learn", daemon=True)
    learning = Learning(job, request, thread)
    thread.start()
    return learning
