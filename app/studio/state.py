"""Everything the studio's loop owns, in one typed object: :class:`StudioState`.

Only the loop thread writes it (the intent handlers and the per-step work); callbacks never do,
they submit intents. The drawing reads it. It has slots, so a field that is not declared here
cannot be created by accident. A handler that changes what a panel shows adds that panel to
:attr:`StudioState.dirty`; after the intents (and the physics) of a tick, the studio redraws the
dirty panels from the state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

from scenes.replay import ReplayRun

from .demo_store import DemoStore
from .guiding import Guiding
from .intents import LearnSettings, ReplaySettings
from .learning import DEFAULT_SETTINGS, Learning, LearnRequest
from .replay_batch import ReplayBatch
from .session_reader import SessionReading
from .world_link import WorldLink


class Panel(Enum):
    """The parts of the control panel a handler can mark for redrawing."""

    WORLD = "world"
    TEACH = "teach"
    LEARN = "learn"
    EXPORT = "export"  # the Learn tab's export block
    REPLAY = "replay"
    SESSIONS = "sessions"


@dataclass(frozen=True)
class Recording:
    """A demonstration being recorded (the samples are in the simulator's recorder)."""

    name: str
    meta: dict


@dataclass(frozen=True)
class AnchorPathRerun:
    """A recorded hand path being played back through the spring (Re-run anchor path)."""

    t_s: np.ndarray  # (N,) [s] from the path's first sample
    anchor_m: np.ndarray  # (N, 3) [m] world frame
    source: str  # the demonstration it comes from
    t0_s: float  # world time [s] when the playback started
    #: (N, 4) w, x, y, z: the recorded orientation anchor, played back too (a loose grip), or
    #: None (the tool held pointing down, as the recording did)
    anchor_wxyz: np.ndarray | None = None


@dataclass(frozen=True)
class ActiveReplay:
    """The replay running on the live world, with the settings of the click that started it."""

    run: ReplayRun
    settings: ReplaySettings


@dataclass(frozen=True)
class ReplayOutcome:
    """One finished replay, labelled from the settings it was started with."""

    success: bool
    stiff: bool
    message: str
    start_m: np.ndarray  # (3,) [m]
    trajectory_m: np.ndarray  # (N, 3) [m] tool tip at 100 Hz


@dataclass(frozen=True)
class SavePrompt:
    """Save session under a name that exists, waiting for the tab that asked (a dialog:
    Overwrite when ``can_overwrite``, Save as ``new_name``, Cancel)."""

    client: Any
    name: str
    new_name: str
    can_overwrite: bool
    why: str  # "is already saved", "is a shipped example and is read-only", ...


@dataclass(frozen=True)
class SessionPrompt:
    """A new session waiting for the tab that asked to confirm it (its demonstrations are not
    saved under a name): on ``scene`` (the scene picker's choice, or the scene as it is for New
    session) with ``friction``; ``question`` is what the dialog says."""

    client: Any
    scene: str
    friction: float
    question: str


@dataclass(slots=True)
class RateCounter:
    """Frames drawn and simulated seconds per wall second, over windows of 1 s."""

    t_wall: float = field(default_factory=time.perf_counter)
    frames: int = 0
    sim_s: float = 0.0
    fps: float = 0.0
    real_time_factor: float = 0.0

    def update(self, frames: int, sim_s: float) -> None:
        now = time.perf_counter()
        if now - self.t_wall >= 1.0:
            self.fps = (frames - self.frames) / (now - self.t_wall)
            self.real_time_factor = (sim_s - self.sim_s) / (now - self.t_wall)
            self.t_wall, self.frames, self.sim_s = now, frames, sim_s


@dataclass(slots=True)
class StudioState:
    """The loop-owned fields, grouped by who changes them."""

    world: WorldLink  # the scene and its simulator (replaced when the world is rebuilt)
    store: DemoStore  # the demonstrations of the working session, with keep flags
    #: the Learn tab's settings as of its last intent
    learn_settings: LearnSettings = DEFAULT_SETTINGS
    # ---- the loop -------------------------------------------------------------------------
    paused: bool = False
    steps_requested: int = 0  # Step presses while paused, not yet run
    sim_debt_s: float = 0.0  # wall time not yet simulated [s]
    last_tick_s: float = field(default_factory=time.perf_counter)
    sim_time_total_s: float = 0.0  # simulated time since the studio started [s]
    frames_drawn: int = 0
    rates: RateCounter = field(default_factory=RateCounter)
    dirty: set[Panel] = field(default_factory=lambda: set(Panel))
    notifications: list[tuple[str, str]] = field(default_factory=list)  # (title, body): a log
    # ---- the hand ---------------------------------------------------------------------------
    tool_grab_offset_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    guiding: Guiding = field(default_factory=Guiding)  # where the hand may move (Teach tab)
    # ---- what the scene shows -----------------------------------------------------------------
    xray: bool = False  # the fixture drawn see-through
    placing_start: bool = False  # the replay-start gizmo shown instead of the hand's
    force_contact: bool = False  # contact as the learner reads it: |f| with its hysteresis
    # ---- Teach ------------------------------------------------------------------------------
    recording: Recording | None = None
    journal: Any = None  # the recording's journal on disk (app.studio.journal.Journal), or None
    #: recordings a killed studio left, offered to keep or discard (app.studio.recovery.Offer),
    #: the first one shown
    recovery: list = field(default_factory=list)
    rerun: AnchorPathRerun | None = None
    teach_message: str = "Not recording."
    selected_demo: str | None = None
    #: a multi-phase scene's recordings cut into phases (issue 21): labels by demonstration name
    phase_labels: dict = field(default_factory=dict)
    phase_note: str = ""  # why there are none, or how many phases were found
    phase_job: int | None = None  # the segmentation under way off the loop
    # ---- Learn ------------------------------------------------------------------------------
    spec: Any = None  # learner.LearnedSpec of the kept demonstrations, or None
    theta_batches: tuple[float, ...] = ()  # θ over batches of 4 (the histogram, Fig. 5)
    learning: Learning | None = None  # the learn under way off the loop (the button is busy)
    learn_queued: LearnRequest | None = None  # a RELEARN asked meanwhile: it runs next
    export_message: str = ""  # the export block's last download (of the current spec), or why not
    last_controller_export: bytes | None = None  # the latest controller zip (tests, tools)
    last_spec_export: bytes | None = None  # the latest spec JSON download (tests, tools)
    # ---- Replay -----------------------------------------------------------------------------
    replay: ActiveReplay | None = None
    outcomes: list[ReplayOutcome] = field(default_factory=list)
    batch: ReplayBatch | None = None
    replay_note: str | None = None  # shown instead of the latest outcome ("Replaying…")
    #: the start gizmo's tilt as it last reported it (roll, pitch, yaw [deg]; None: no rings)
    start_rpy_deg: tuple[float, float, float] | None = None
    # ---- Sessions ---------------------------------------------------------------------------
    session_labels: dict[str, Path] = field(default_factory=dict)  # label -> folder
    selected_session: str | None = None
    sessions_message: str = ""
    last_export: bytes | None = None  # the latest exported zip (tests, tools)
    save_prompt: SavePrompt | None = None  # a Save waiting for "overwrite?" to be answered
    reading: SessionReading | None = None  # a Load or Import read off the loop
    session_prompt: SessionPrompt | None = None  # a new session waiting for "start it?"

    def place_start(self, on: bool) -> None:
        """The replay-start gizmo shown instead of the hand's (``on``), or the hand's again; the
        panels that show it redraw: the Teach tab's note, the Replay tab's checkbox, and the
        learned spec's arrows, which step aside meanwhile so the start gizmo is not hidden
        among them."""
        if bool(on) != self.placing_start:
            self.placing_start = bool(on)
            self.dirty |= {Panel.REPLAY, Panel.TEACH, Panel.LEARN}

    def adopt_spec(self, spec: Any, theta_batches=()) -> None:
        """``spec`` (None: none) is now the current one: the Learn tab redraws it, and what the
        export block downloaded of the old one is no longer shown as if current."""
        self.spec, self.theta_batches = spec, tuple(theta_batches)
        self.export_message = ""
        self.dirty |= {Panel.LEARN, Panel.EXPORT}
