"""Load session and Import zip, off the loop thread: a worker reads, checks and learns, and hands
the result back as an intent, so the physics and the picture never stall on a large file.

The loop stays the only owner of the studio's state. :func:`start` (called by a handler, on the
loop) takes what the work needs as plain values (the reader, the Learn tab's settings, the
sessions folder, the world's scene) and starts one thread, which

1. reads the session (``read()``: :func:`app.files.session_zip.import_zip` for an upload,
   :func:`learner.session.load_session` for a folder; within :mod:`learner.limits`);
2. refuses demonstrations implausible for a hand-guided motion (positions in mm, time in ms:
   :func:`learner.plausibility.check_demonstrations`), and a session that mixes scenes (a
   demonstration recorded on another scene than the session's, or on two: :func:`one_scene`;
   a session belongs to one scene, issue 25);
3. finds each one's in-contact phase and learns from the kept ones with the Learn tab's settings
   (:func:`app.studio.learning.learned`, and draws the θ histogram the tab will show); a session
   that cannot be learned from is still loaded, with the reason (except a unit mistake, which
   refuses it);
4. copies it into a new working folder (:func:`app.studio.demo_store.claim_working_folder`), so
   the shipped examples and the user's saved sessions are never written by what follows; the
   copy is written as a whole (:func:`write_working_copy`), so a full disk leaves no half copy;

and submits ``Intent(Kind.SESSION_READ, SessionRead(...))``, or ``Intent(Kind.READ_FAILED,
ReadFailed(...))`` with the one line of a :class:`~learner.errors.ComplyError` (nothing has
changed then). The loop adopts the result (:mod:`app.studio.tabs.sessions`). One read runs at a
time.
"""

from __future__ import annotations

import threading
import traceback
from dataclasses import replace
from pathlib import Path
from typing import Callable

from learner.errors import ComplyError, FileFormatError, ImplausibleError

from .demo_store import claim_working_folder, safe_contact_mask
from .intents import Intent, Kind, LearnSettings, ReadFailed, SessionRead
from .learning import default_dof, default_phases, learned
from .theta_plot import spec_histogram


class SessionReading:
    """One read under way (the loop keeps it in ``state.reading`` until its intent arrives)."""

    def __init__(self, source: str, verb: str, thread: threading.Thread):
        self.source, self.verb, self.thread = source, verb, thread

    def alive(self) -> bool:
        return self.thread.is_alive()


def demo_scene(demo) -> str | None:
    """The scene a demonstration says it was recorded on: ``scene`` in its metadata (``comply
    teach``, the studio), or, in a studio recording from before it wrote ``scene``, the scene
    dict's ``name``; None when it does not say."""
    from scenes.registry import SCENES

    meta = demo.meta
    if isinstance(meta.get("scene"), str):
        return meta["scene"]
    legacy = meta.get("name")
    return legacy if isinstance(legacy, str) and legacy in SCENES else None


def one_scene(source: str, scene: str | None, demos) -> None:
    """Refuse (one line) a session whose demonstrations say they were recorded on another scene
    than the session's ``scene``, or on more than one."""
    expected = scene
    for d in demos:
        got = demo_scene(d)
        if got is None:
            continue
        if expected is None:
            expected = got
        elif got != expected:
            raise FileFormatError(
                f"{source}: mixes scenes: {d.name} was recorded on {got}, the session is "
                f"{expected}'s; a session holds one scene's demonstrations (load the other "
                "scene's demonstrations as a session of their own)")


def read_session(read: Callable, source: str, verb: str, list_label: str | None,
                 settings: LearnSettings, sessions_dir: Path, world_scene: dict) -> SessionRead:
    """Steps 1-4 of the module docstring, in the calling thread; ComplyError on a bad input."""
    from learner.formats.plausibility import check_demonstrations
    from learner.formats.session import save_session

    session = read()
    demos = list(session.demonstrations)
    if not demos:
        raise ComplyError(f"{source}: the session holds no demonstrations")
    check_demonstrations(demos)
    named = session.scene.get("name") if isinstance(session.scene, dict) else None
    one_scene(source, named if isinstance(named, str) else None, demos)
    kept = [bool(k) for k in session.kept]
    masks = [safe_contact_mask(d) for d in demos]
    usable = [d for d, k, m in zip(demos, kept, masks) if k and m.any()]
    scene = dict(session.scene) if isinstance(session.scene, dict) and session.scene \
        else dict(world_scene)
    if scene.get("name") != world_scene.get("name"):  # the scene changes: its default dof
        settings = replace(settings, dof=default_dof(scene.get("name")),
                           phases=default_phases(scene.get("name")))
    spec, batches, note = None, (), ""
    if not usable:
        note = "no kept demonstration with an in-contact phase to learn from"
    else:
        try:
            spec, batches = learned(usable, settings)
            spec_histogram(spec, batches)  # drawn here, off the loop: the view finds it cached
        except ImplausibleError:
            raise
        except ComplyError as exc:
            note = f"not learned: {exc}"
    folder = write_working_copy(sessions_dir, lambda tmp: save_session(
        tmp, scene, demos, kept=kept, meta={"copied_from": source}))
    return SessionRead(source, verb, list_label, folder, scene, tuple(demos), tuple(kept),
                       tuple(masks), spec, tuple(batches), note)


def write_working_copy(sessions_dir: Path, fill: Callable[[Path], object]) -> Path:
    """A new working folder (:func:`claim_working_folder`) written as a whole by ``fill(tmp)``
    (:func:`learner.formats.files.write_folder`: beside, then renamed in): a failure (a full
    disk) leaves nothing, neither half a copy nor the claimed folder, so the next Load has the
    room this one had."""
    from learner.formats.files import write_folder

    folder = claim_working_folder(sessions_dir)
    try:
        return write_folder(folder, fill)
    except BaseException:
        try:
            folder.rmdir()
        except OSError:
            pass
        raise


def start(submit: Callable[[Intent], None], read: Callable, source: str, verb: str,
          list_label: str | None, settings: LearnSettings, sessions_dir: Path,
          world_scene: dict, client=None) -> SessionReading:
    """Run :func:`read_session` in a worker thread; its result comes back through ``submit``."""

    def work() -> None:
        try:
            result = read_session(read, source, verb, list_label, settings, sessions_dir,
                                  world_scene)
        except ComplyError as exc:
            submit(Intent(Kind.READ_FAILED, ReadFailed(source, str(exc)), client))
        except BaseException as exc:  # a bug (or out of memory): say so, keep serving
            traceback.print_exc()
            submit(Intent(Kind.READ_FAILED,
                          ReadFailed(source, f"{type(exc).__name__}: {exc}", bug=True), client))
        else:
            submit(Intent(Kind.SESSION_READ, result, client))

    thread = threading.Thread(target=work, name="comply-session-reader", daemon=True)
    thread.start()
    return SessionReading(source, verb, thread)
