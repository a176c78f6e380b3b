"""A session belongs to one scene (issue 25). Changing the scene starts a new session, and so does
New session; nothing of the old session's work stays: its demonstrations (kept or not), the spec
with its arrows and θ panel, the replay outcomes and markers, the export block's and the Teach
tab's messages. A session file therefore never mixes scenes (and loading one that does is
refused: :mod:`app.studio.session_reader`).

When the current session holds demonstrations not saved under a name (:attr:`app.studio.
demo_store.DemoStore.unsaved`), the tab that asked confirms first: :func:`ask_or_start` puts a
:class:`app.studio.state.SessionPrompt` in the state and the Sessions tab's view opens the dialog
from it; its answer comes back as SESSION_ANSWER (:func:`answer`). Asked from Python (no tab to
ask) it goes ahead. Nothing is lost either way: every demonstration was autosaved into the
working folder the moment it ended, and that folder stays in the Sessions tab's list.
"""

from __future__ import annotations

from . import phase_marks, replays
from .demo_store import working_store
from .port import StudioPort
from .session_list import refresh_session_list
from .state import Panel, SessionPrompt


def forget_session(studio: StudioPort) -> None:
    """What belonged to the session goes: the spec (its arrows and θ panel), a learn under way
    (its answer is dropped), a batch of replays, the outcomes, the phases found, the messages,
    the selection."""
    s = studio.state
    s.adopt_spec(None)
    s.learning = s.learn_queued = None
    if s.batch is not None:
        s.batch.cancel()
        s.batch = None
    replays.clear(studio)
    phase_marks.clear(studio)  # a multi-phase scene's cuts were of the old demonstrations
    s.teach_message = "Not recording."
    s.selected_demo = None
    s.save_prompt = s.session_prompt = None
    studio.overlays.trail.hide()
    s.dirty |= {Panel.TEACH, Panel.LEARN, Panel.EXPORT, Panel.REPLAY, Panel.SESSIONS}


def begin_session(studio: StudioPort) -> None:
    """A fresh working session on the world as it is (its folder claimed at its first
    demonstration); the old one's folder stays on disk and in the list."""
    s = studio.state
    old = s.store
    forget_session(studio)
    s.store = working_store(studio.sessions_dir, studio.world.scene_dict())
    kept_in = (f" The last one's {len(old)} demonstrations are in `{old.folder.name}` "
               "(Sessions tab)." if old.folder is not None and len(old) else "")
    s.sessions_message = f"New session on {studio.world.name}.{kept_in}"
    refresh_session_list(studio)  # the old working folder is listed


def start_new_session(studio: StudioPort, scene: str, friction: float) -> None:
    """A new session on ``scene``: the world is rebuilt when it is another scene (a recording
    under way is saved into the old session first)."""
    if scene != studio.world.name:
        studio.change_scene(scene, friction, new_session=True)
    else:
        studio.end_activity()
        begin_session(studio)
    studio.notify("New session", studio.state.sessions_message)


def question(studio: StudioPort, scene: str) -> str:
    """What the dialog asks: how many demonstrations are not saved under a name, and where
    they stay."""
    store = studio.state.store
    n = store.unsaved
    where = f" (autosaved in `{store.folder.name}`)" if store.folder is not None else ""
    change = ("" if scene == studio.world.name else
              f"Changing the scene to **{scene}** starts a new session: a session holds one "
              "scene's demonstrations. ")
    return (f"{change}This {studio.world.name} session has **{n}** demonstration"
            f"{'s' if n != 1 else ''} not saved under a name{where}; they stay on disk and in "
            "the Sessions tab's list. To keep them under a name, cancel and **Save session** "
            "first.")


def ask_or_start(studio: StudioPort, scene: str, friction: float, client) -> None:
    """Start a new session on ``scene``, or, when demonstrations would be left unsaved and a
    tab asked, ask it first (the scene picker shows the scene as it is meanwhile)."""
    s = studio.state
    if s.store.unsaved and client is not None:
        s.session_prompt = SessionPrompt(client, scene, float(friction), question(studio, scene))
        s.dirty |= {Panel.SESSIONS, Panel.WORLD}
        return
    start_new_session(studio, scene, friction)


def answer(studio: StudioPort, scene: str, choice: str) -> None:
    """The dialog's answer: "new" starts the session asked about; an old dialog's, or
    "cancel", changes nothing."""
    s = studio.state
    prompt, s.session_prompt = s.session_prompt, None
    s.dirty |= {Panel.SESSIONS, Panel.WORLD}
    if prompt is None or prompt.scene != scene or choice != "new":
        return
    start_new_session(studio, prompt.scene, prompt.friction)
