"""What a click asks the studio's loop to do: an :class:`Intent` of one :class:`Kind`, with a
frozen payload that holds the settings read at the moment of the click.

A GUI callback runs in viser's thread pool; it reads the widgets it needs *then*, builds an
intent and hands it to :meth:`app.studio.Studio.submit`. The loop thread drains the queue and
runs each intent's handler from one table (:func:`app.studio.studio.handler_table`, one entry
per kind); a kind without a handler raises :class:`UnknownIntent`. Because the payload was read
at the click, a widget changed while the work runs (the "Stiff baseline" checkbox toggled during
a replay) cannot change what the work was asked to be.

Positions are world frame [m], as tuples (frozen all the way down).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Any


class UnknownIntent(LookupError):
    """The studio has no handler for an intent's kind (a bug, not a user's mistake)."""


Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]  # w, x, y, z (viser's and MuJoCo's order)


def vec3(p) -> Vec3:
    """``p`` (3,) as a tuple of three floats (positions in payloads are world frame [m])."""
    x, y, z = (float(v) for v in p)
    return (x, y, z)


def quat4(q) -> Quat:
    """``q`` (4,) w, x, y, z as a tuple of four floats."""
    w, x, y, z = (float(v) for v in q)
    return (w, x, y, z)


# ---- payloads (one per kind that carries settings) ------------------------------------------
@dataclass(frozen=True)
class SceneChoice:
    """Scene picker: the fixture to teach on, with the friction slider's value."""

    name: str
    friction: float


@dataclass(frozen=True)
class WorldParams:
    """Friction or tilt slider moved: the scene and both values as shown then."""

    scene: str
    friction: float
    tilt_deg: float


@dataclass(frozen=True)
class Pause:
    paused: bool


@dataclass(frozen=True)
class HandMove:
    """The spring's anchor to ``position_m``; ``from_gizmo``: the gizmo already shows it (a drag),
    else (a script) the gizmo is moved there too. ``gizmo_wxyz``: the gizmo's orientation then
    (its rotation rings; the tool orientation asked for is
    :func:`app.studio.orientation.tool_rotation_from_gizmo` of it), used only when the guiding
    mode lets the hand turn the tool; None: the orientation is left as it is."""

    position_m: Vec3
    from_gizmo: bool = False
    gizmo_wxyz: Quat | None = None


@dataclass(frozen=True)
class ToolDrag:
    """The tool itself dragged: the grab point and the pointer on the drag plane (facing the
    camera); ``camera_m``: the dragging tab's camera then (the pointer ray starts there), None
    when unknown."""

    phase: str  # "start" | "update" | "end"
    grab_m: Vec3
    pointer_m: Vec3
    camera_m: Vec3 | None = None


@dataclass(frozen=True)
class GuideChoice:
    """The Teach tab's guiding mode (:data:`app.studio.guiding.MODES`) and whether the hand may
    turn the tool (``rotation``: the Hand rotation dropdown's "with rotation")."""

    mode: str
    rotation: bool = False


@dataclass(frozen=True)
class Nudge:
    """Move the hand by ``step_m`` [m] along world axis ``axis`` (0, 1, 2) in direction ``sign``
    (+1 or -1)."""

    axis: int
    sign: int
    step_m: float


@dataclass(frozen=True)
class Tilt:
    """The hand's tilt as typed in the Teach tab: roll and pitch [deg] about the world x and y
    axes from pointing down (the tool's twist kept at none)."""

    roll_deg: float
    pitch_deg: float


@dataclass(frozen=True)
class Toggle:
    """A checkbox as it was clicked (X-ray fixture, Place the replay start)."""

    on: bool


@dataclass(frozen=True)
class DemoRef:
    """The demonstration picked in the Teach tab's list (by name) when the button was pressed."""

    name: str


@dataclass(frozen=True)
class KeepFlag:
    name: str
    kept: bool


@dataclass(frozen=True)
class LearnSettings:
    """The Learn tab as it was: estimator, θ threshold (Eq. 7), what to draw of the result, and
    the speed v_des to use instead of the learned one (like ``comply learn --v-des``)."""

    estimator: str
    theta_threshold: float
    show_demo_arrows: bool = True
    show_ellipsoids: bool = True
    v_des_m_per_s: float | None = None  # the speed v_des (Eq. 12) given; None: learned
    dof: int = 3  # 3: the paper's translation; 6: rotation too (``comply learn --dof 6``)
    phases: str = "1"  # "1": one compliant motion; "auto": a multi-phase task (issue 21)
    #: how K is built (``comply learn --stiffness``): "perpendicular" (d stiff, the default) or
    #: "paper" (Eq. 9-11 as printed; issue 19)
    stiffness: str = "perpendicular"


@dataclass(frozen=True)
class ControllerChoice:
    """The robot controller picked in the Learn tab's export block (``comply export --target``)."""

    target: str


@dataclass(frozen=True)
class ReplaySettings:
    """One replay from the start gizmo; ``stiff``: the stiff baseline instead of the spec.
    ``start_rpy_deg``: the start's tilt (roll, pitch, yaw [deg] about the world x, y, z from
    pointing straight down, ``comply replay --start-rpy``), read off the start gizmo's rotation
    rings on a rotational scene; None: pointing down, as on the paper's scenes."""

    start_m: Vec3
    stiff: bool
    start_rpy_deg: Vec3 | None = None


@dataclass(frozen=True)
class StartPose:
    """The start gizmo moved: where it is and the tilt its rings show (None: no rings)."""

    start_m: Vec3
    start_rpy_deg: Vec3 | None = None


@dataclass(frozen=True)
class ReplayManySettings:
    """Replays from ``n_starts`` random starts within ±``spread_m`` of ``center_m``."""

    center_m: Vec3
    n_starts: int
    spread_m: float
    stiff: bool
    start_rpy_deg: Vec3 | None = None  # every start tilted so (a rotational scene)


@dataclass(frozen=True)
class SessionName:
    """The name typed for Save / Export."""

    name: str


@dataclass(frozen=True)
class SessionChoice:
    """The label picked in the list of saved and example sessions."""

    label: str


@dataclass(frozen=True)
class Upload:
    """An uploaded file (Import zip): its name and its bytes, unread."""

    filename: str
    data: bytes


@dataclass(frozen=True)
class UploadRefused:
    """An upload refused before its bytes were buffered (:mod:`app.studio.upload_cap`)."""

    filename: str
    size_bytes: int
    reason: str


@dataclass(frozen=True)
class ValueRefused:
    """A value a tab sent for a widget, refused before viser kept it
    (:mod:`app.studio.value_check`): the widget's label and why."""

    label: str
    reason: str


@dataclass(frozen=True)
class RecoveryAnswer:
    """The answer to "A recording was cut off" (:mod:`app.studio.recovery`): the journal's file
    name and whether to keep the demonstration."""

    journal: str
    keep: bool


@dataclass(frozen=True)
class SaveAnswer:
    """The answer to "NAME exists" (Save session): ``choice`` "overwrite" (not offered for a
    shipped example), "new" (save as ``new_name``) or "cancel"."""

    name: str
    choice: str
    new_name: str = ""


@dataclass(frozen=True)
class SessionAnswer:
    """The "start a new session?" dialog answered: ``choice`` "new" (start it, on ``scene``)
    or "cancel"; ``scene`` is the scene the question was about (only the latest counts)."""

    scene: str
    choice: str


@dataclass(frozen=True)
class SessionRead:
    """A session read, checked and learned off the loop (:mod:`app.studio.session_reader`) and
    already copied into the new working folder ``folder``: plain data for the loop to adopt."""

    source: str  # what the user gave (the upload's name, the session's folder)
    verb: str  # "Loaded" | "Imported"
    list_label: str | None  # the session list's label it was loaded from (None: an upload)
    folder: Any  # pathlib.Path of the working copy
    scene: Any  # dict: the scene of the session (or of the world when the session has none)
    demos: tuple  # learner.Demonstration, in the folder's order
    kept: tuple  # bool each
    masks: tuple  # (N,) bool each: the detected in-contact phases
    spec: Any  # learner.LearnedSpec of the kept demonstrations, or None
    theta_batches: tuple  # θ over batches of 4
    note: str  # "" or why nothing was learned


@dataclass(frozen=True)
class ReadFailed:
    """Reading a session or upload off the loop failed: ``message`` is the one line to show;
    ``bug``: not a user's mistake (the traceback was printed)."""

    source: str
    message: str
    bug: bool = False


@dataclass(frozen=True)
class PhasesFound:
    """The phases of the recorded demonstrations, found off the loop (:mod:`app.studio.
    phase_marks`): ``labels`` by demonstration name, (N,) int each (-1 out of contact), the
    count, and a note (why none were found)."""

    job: int
    labels: dict
    n_phases: int
    note: str = ""


@dataclass(frozen=True)
class Learned:
    """A learn done off the loop (:mod:`app.studio.learning`): plain data for the loop to adopt.
    ``job``: the learn it answers (the loop drops an answer to a learn it gave up on, such as one
    of a session replaced meanwhile)."""

    job: int
    spec: Any  # learner.LearnedSpec of the kept demonstrations
    theta_batches: tuple  # θ over batches of 4
    n_kept: int  # the kept demonstrations it was given (the spec names those it used)
    announce: bool  # a Learn press (a notification says what was learned), not a RELEARN


@dataclass(frozen=True)
class LearnFailed:
    """A learn off the loop failed: ``message`` is the one line to show; ``bug``: not a user's
    mistake (the traceback was printed)."""

    job: int
    message: str
    bug: bool = False


class Kind(Enum):
    """Every intent the studio knows; the comment names its payload (None: it carries none)."""

    # the world panel and the hand
    SCENE = "scene"  # SceneChoice
    WORLD_PARAMS = "params"  # WorldParams
    PAUSE = "pause"  # Pause
    STEP = "step"  # None: one physics step while paused
    RESET = "reset"  # None
    ANCHOR = "anchor"  # HandMove
    TOOL_DRAG = "tool_drag"  # ToolDrag
    HAND_REFUSED = "hand_refused"  # None: another tab holds the hand
    DISCONNECT = "disconnect"  # None: the intent's client went away
    # Teach
    RECORD = "record"  # None
    STOP = "stop"  # None
    SELECT = "select"  # DemoRef
    KEEP = "keep"  # KeepFlag
    DISCARD = "discard"  # DemoRef
    RERUN = "rerun"  # DemoRef
    # Learn
    LEARN = "learn"  # LearnSettings
    RELEARN = "relearn"  # LearnSettings: a setting changed; learns again when there is a spec
    LEARNED = "learned"  # Learned: a learn done off the loop
    LEARN_FAILED = "learn_failed"  # LearnFailed
    EXPORT_CONTROLLER = "export_controller"  # ControllerChoice: the spec as a controller's zip
    EXPORT_SPEC = "export_spec"  # None: the learned spec as JSON (what comply learn writes)
    # Replay
    REPLAY = "replay"  # ReplaySettings
    REPLAY_MANY = "replay_many"  # ReplayManySettings
    CLEAR_MAP = "clear_map"  # None
    # Sessions
    SAVE = "save"  # SessionName
    SESSION_PICKED = "session_picked"  # SessionChoice: a pick in the list (kept across refreshes)
    LOAD = "load"  # SessionChoice
    EXPORT = "export"  # SessionName
    IMPORT = "import"  # Upload
    UPLOAD_REFUSED = "upload_refused"  # UploadRefused: too large, before it was buffered
    VALUE_REFUSED = "value_refused"  # ValueRefused: a widget value a tab sent, refused
    RECOVERY_ANSWER = "recovery_answer"  # RecoveryAnswer: keep or discard a cut-off recording
    SAVE_ANSWER = "save_answer"  # SaveAnswer: the "NAME exists" dialog answered
    SESSION_READ = "session_read"  # SessionRead: a Load or Import read off the loop
    READ_FAILED = "read_failed"  # ReadFailed
    NEW_SESSION = "new_session"  # None: New session (asks first when demonstrations are unsaved)
    SESSION_ANSWER = "session_answer"  # SessionAnswer: the "start a new session?" dialog answered
    # teaching by hand (issue 9): guiding modes, nudges, seeing through, the camera
    GUIDE = "guide"  # GuideChoice
    NUDGE = "nudge"  # Nudge
    TOOL_CLICK = "tool_click"  # None: a click on the tool lets go of it
    XRAY = "xray"  # Toggle: the fixture see-through
    FRAME = "frame"  # None: the intent's tab looks at the fixture again
    PLACE_START = "place_start"  # Toggle: the replay-start gizmo instead of the hand's
    # 6-D (issue 14)
    START_POSE = "start_pose"  # StartPose: the start gizmo dragged or turned
    # multi-phase tasks (issue 21)
    PHASES_FOUND = "phases_found"  # PhasesFound: the recordings' phases, found off the loop
    TILT = "tilt"  # Tilt: the hand's tilt typed (issue 25 item 6)


#: The payload type each kind carries (``type(None)``: none).
PAYLOAD: dict[Kind, type] = {
    Kind.SCENE: SceneChoice, Kind.WORLD_PARAMS: WorldParams, Kind.PAUSE: Pause,
    Kind.STEP: type(None), Kind.RESET: type(None), Kind.ANCHOR: HandMove,
    Kind.TOOL_DRAG: ToolDrag, Kind.HAND_REFUSED: type(None), Kind.DISCONNECT: type(None),
    Kind.RECORD: type(None), Kind.STOP: type(None), Kind.SELECT: DemoRef, Kind.KEEP: KeepFlag,
    Kind.DISCARD: DemoRef, Kind.RERUN: DemoRef,
    Kind.LEARN: LearnSettings, Kind.RELEARN: LearnSettings, Kind.LEARNED: Learned,
    Kind.LEARN_FAILED: LearnFailed,
    Kind.EXPORT_CONTROLLER: ControllerChoice, Kind.EXPORT_SPEC: type(None),
    Kind.REPLAY: ReplaySettings, Kind.REPLAY_MANY: ReplayManySettings,
    Kind.CLEAR_MAP: type(None),
    Kind.SAVE: SessionName, Kind.SESSION_PICKED: SessionChoice, Kind.LOAD: SessionChoice,
    Kind.EXPORT: SessionName, Kind.IMPORT: Upload, Kind.UPLOAD_REFUSED: UploadRefused,
    Kind.VALUE_REFUSED: ValueRefused, Kind.RECOVERY_ANSWER: RecoveryAnswer,
    Kind.SAVE_ANSWER: SaveAnswer, Kind.SESSION_READ: SessionRead, Kind.READ_FAILED: ReadFailed,
    Kind.NEW_SESSION: type(None), Kind.SESSION_ANSWER: SessionAnswer,
    Kind.GUIDE: GuideChoice, Kind.NUDGE: Nudge, Kind.TOOL_CLICK: type(None), Kind.XRAY: Toggle,
    Kind.FRAME: type(None), Kind.PLACE_START: Toggle, Kind.START_POSE: StartPose,
    Kind.PHASES_FOUND: PhasesFound,
    Kind.TILT: Tilt,
}


@dataclass(frozen=True)
class Intent:
    """``kind`` with its payload (:data:`PAYLOAD`), and the viser client that asked (None: from
    Python, a script or a test). A wrong payload type raises ``TypeError`` at once."""

    kind: Kind
    payload: Any = None
    client: Any = None

    def __post_init__(self) -> None:
        if not isinstance(self.kind, Kind):
            raise TypeError(f"Intent.kind: expected a Kind, got {self.kind!r}")
        want = PAYLOAD[self.kind]
        if not isinstance(self.payload, want):
            raise TypeError(f"Intent {self.kind.name}: expected a {want.__name__} payload, got "
                            f"{type(self.payload).__name__}")
