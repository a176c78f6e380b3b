"""The studio's contracts with its parts, passed in and never imported the other way:

- :class:`StudioPort`: what a tab's view and handlers, the hand's moves and the studio's work
  modules may ask of the studio (the state, the world, the scene's handles, submit, notify, and
  four actions that change the world). :class:`app.studio.studio.Studio` is one; a module that
  takes a ``StudioPort`` imports this module, never ``app.studio.studio``.
- :class:`Wiring`: what a tab's callbacks may use: ``submit`` and the start gizmo they read at a
  click. Nothing else, so a callback cannot reach the state.
- :class:`Tab`: one part of the control panel. Each module of :mod:`app.studio.tabs` is one
  (a module implements the protocol with its module-level names), and ``studio.py`` lists them
  in ``TABS``: it builds, wires, redraws and draws them in that order and gathers their
  handlers, without naming any of them elsewhere.

A tab never imports another tab; what one tab's work needs of another's goes through the port
(``change_scene``) or through the studio's work modules below the tabs (:mod:`app.studio.
recording`, :mod:`app.studio.replays`, :mod:`app.studio.session_list`, :mod:`app.studio.
learning`, :mod:`app.studio.hand_moves`). ``tests/test_layers.py`` holds it: no import circle,
``TYPE_CHECKING`` imports included.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Mapping, Protocol, runtime_checkable

import viser

from learner.formats.limits import Limits

from .draw.overlays import Overlays
from .hand import Hand
from .intents import Intent, Kind
from .state import Panel, StudioState
from .world_link import WorldLink


class StudioPort(Protocol):
    """What a tab (view and handlers) and the studio's work modules may ask of the studio. Run
    on the loop thread only."""

    state: StudioState  # every field the loop decides (app/studio/state.py)
    overlays: Overlays  # the studio's arrows, trails, markers and spec view in the 3-D scene
    hand: Hand  # the hand's gizmo (moved and turned from Python by the hand's moves)
    start_gizmo: viser.TransformControlsHandle  # the Replay tab's start
    sessions_dir: Path  # where sessions are saved and working sessions autosaved
    examples_dir: Path | None  # the shipped example sessions (read-only)
    limits: Limits  # what an upload may be and hold
    server_gui: viser.GuiApi  # the GUI every tab shows (a dialog for all: app.studio.recovery)

    @property
    def world(self) -> WorldLink:
        """The scene and its simulator (``state.world``)."""
        ...

    def submit(self, intent: Intent) -> None:
        """Queue an intent for the loop (any thread)."""
        ...

    def notify(self, title: str, body: str, client: Any = None, error: bool = False) -> None:
        """One notification to ``client`` (or to every tab when None)."""
        ...

    def clients(self) -> list:
        """The tabs (viser clients) open now."""
        ...

    def rebuild_world(self, scene: str, new_session: bool = False, **params: float) -> None:
        """A new world with these parameters; a recording under way is saved first, a replay
        under way ends, the replay outcomes go; ``new_session``: a new session begins on it
        (SceneError: nothing changes)."""
        ...

    def change_scene(self, name: str, friction: float, new_session: bool = False) -> None:
        """A new fixture with ``friction`` and the scene's defaults (its tilt, the hand's
        rotation, the Learn tab's dof), with a new session when ``new_session``; every tab
        looks at it."""
        ...

    def end_activity(self) -> None:
        """Save a recording under way and end a replay under way (before the arm is reset)."""
        ...


class Wiring(Protocol):
    """What a tab's callbacks may use (they run in viser's thread pool)."""

    start_gizmo: viser.TransformControlsHandle  # read at a Replay click

    def submit(self, intent: Intent) -> None:
        ...


#: An intent's handler (loop thread): changes the state and marks the panels it changed.
Handler = Callable[[StudioPort, Intent], None]


@runtime_checkable
class Tab(Protocol):
    """One part of the control panel (a module of :mod:`app.studio.tabs`).

    ``NAME`` is its key in ``studio.gui`` (``studio.gui.learn``); ``TITLE`` the page's tab it
    sits in (None: the always-visible top; parts with the same title share one tab, in order);
    ``ICON`` that tab's icon; ``PANEL`` what a handler marks to have it redrawn; ``HANDLERS``
    its intents' handlers. ``build`` creates its widgets (from the state as the studio opens)
    and returns its panel, a dataclass of handles that ``wire``, ``show`` and ``draw`` are given
    back: ``wire`` attaches callbacks that read the widgets and submit intents, ``show`` writes
    the panel from the state (after the handlers marked it), ``draw`` draws what moves, once a
    frame (40 Hz) inside the frame's ``server.atomic()``."""

    NAME: str
    TITLE: str | None
    ICON: str | None
    PANEL: Panel
    HANDLERS: Mapping[Kind, Handler]

    def build(self, gui: viser.GuiApi, state: StudioState) -> Any:
        ...

    def wire(self, panel: Any, wiring: Wiring) -> None:
        ...

    def show(self, panel: Any, studio: StudioPort) -> None:
        ...

    def draw(self, panel: Any, studio: StudioPort, frame: int) -> None:
        ...
