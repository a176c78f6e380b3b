"""Every value a tab sends for a widget, checked against the widget's own definition before viser
keeps it.

Why this module exists: viser 1.1 trusts what a tab sends. Its handler of ``GuiUpdateMessage``
(``viser/_gui_api.py``, ``_handle_gui_updates``) sets any attribute the message names on the
widget's state (not only its value: ``removed``, ``update_cb``, ...), casts the value to the
type of the current one (``int(1e9)`` for a slider, ``str(...)`` for a dropdown, ``bool("false")``
is True) and keeps it, broadcasts it to every other tab and every tab that opens later, and calls
the widget's callbacks. The page never sends a value outside a slider's range or a dropdown's
options, but anything that speaks viser's protocol can: "Random starts" set to 10⁹ (the page
offers 2 to 30) froze the studio in Replay many, a guiding mode outside its list raised in a
handler, a 40 MB session name was kept and sent to every new tab.

:class:`ValueCheck` sits in front of that handler, on viser's event loop, and lets an update
through only when it sets ``value`` alone to a value the widget itself allows
(:func:`value_problem`): a slider's number within its min and max and on its step, a number
box's within its min and max, a dropdown's or a button group's one of its options, a checkbox's
true or false, a text of at most :data:`MAX_TEXT_CHARS` characters, a button's press; numbers
finite, of the right type (a bool is not a number). Anything else is refused: viser never sees
it, so the widget keeps its last good value (on the server and, sent back, in the page that sent
it), no callback runs, nothing is broadcast, and ``on_refused(client_id, label, reason)`` is
called. (A number box's value is not sent back: the page sends each keystroke, "0" on the way
to "0.7" in a box whose minimum is 0.5, and clamps the number when the box loses focus; sending
the kept value back would overwrite what is being typed.) The studio turns each refusal into
one notification, at most :data:`NOTICE_BURST` at once and :data:`NOTICES_PER_S` a second per
tab (:class:`Notices`).

The scene's messages from a tab (a gizmo moved or turned, the tool dragged or clicked, the
pointer) are checked the same way before viser's handlers see them (:func:`scene_problem`):
their positions, rays and screen points finite numbers within ±:data:`MAX_SCENE_ABS` (a hand
gizmo at 1e308 m overflowed the teaching spring and MuJoCo reset the arm without a word).

:func:`check_widget_values` raises RuntimeError when viser's handler is not where viser 1.1.1
registers it (``tests/test_studio_guard.py``), rather than serve unchecked.
"""

from __future__ import annotations

import inspect
import math
import threading
import time
from typing import Callable

from viser import _messages

from learner.errors import ComplyError

from .intents import Kind

MAX_TEXT_CHARS = 256  # any text a tab types (a session name is at most 64 of them)
MAX_ID_CHARS = 64  # a widget's id (viser's are 36-character UUIDs)
NOTICE_BURST = 20  # refusal notifications one tab gets at once ...
NOTICES_PER_S = 2.0  # ... and then per second (a flood of refusals is refused quietly)
MAX_LOGGED = 1000  # refusals kept in ValueCheck.refused
STEP_TOLERANCE = 1e-6  # of a step: how far off the step grid a slider's value may be (rounding)
MAX_SCENE_ABS = 1e6  # [m] a position a tab reports (a gizmo, a drag, a ray; screen points too)
#: the scene messages a tab sends, their fields of numbers and how many each holds (None: a
#: list of screen points, each 2)
SCENE_FIELDS = {"TransformControlsUpdateMessage": (("wxyz", 4), ("position", 3)),
                "SceneNodeDragMessage": (("start_position", 3), ("end_position", 3),
                                         ("start_screen_pos", 2), ("end_screen_pos", 2)),
                "SceneNodeClickMessage": (("ray_origin", 3), ("ray_direction", 3),
                                          ("screen_pos", 2)),
                "ScenePointerMessage": (("ray_origin", 3), ("ray_direction", 3),
                                        ("screen_pos", None))}
Refused = Callable[[int, str, str], None]


def shown(value) -> str:
    """A value for a message, short (a 40 MB string is not repeated)."""
    text = repr(value)
    return text if len(text) <= 40 else text[:40] + "..."


def _number(value) -> float | None:
    """``value`` as a finite float, or None (a bool, a string, NaN, inf, an int past float)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        number = float(value)
    except OverflowError:
        return None
    return number if math.isfinite(number) else None


def number_problem(value, low, high, step=None) -> str | None:
    """Why ``value`` is not a number within ``low`` .. ``high`` (None: unbounded) on the grid
    ``low + k * step`` (``step`` None: any), or None."""
    number = _number(value)
    if number is None:
        return f"{shown(value)} is not a finite number"
    if low is not None and number < low:
        return f"{shown(value)} is under the minimum {low:g}"
    if high is not None and number > high:
        return f"{shown(value)} is over the maximum {high:g}"
    if step and low is not None:
        k = (number - low) / step
        if abs(k - round(k)) > STEP_TOLERANCE:
            return f"{shown(value)} is not on the slider's steps of {step:g} from {low:g}"
    return None


def _tuple_problem(value, n: int, each: Callable[[object, int], str | None]) -> str | None:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        return f"{shown(value)} is not {n} values"
    return next((p for i, v in enumerate(value) if (p := each(v, i)) is not None), None)


def _option_problem(value, options) -> str | None:
    if isinstance(value, str) and value in options:
        return None
    return f"{shown(value)} is not one of its options"


def _checks(impl) -> Callable[[object], str | None] | None:
    """The check of a value for the widget whose state is ``impl`` (None: it takes none)."""
    p, m = impl.props, _messages
    if isinstance(p, m.GuiButtonGroupProps):  # a button, its value the option pressed
        return lambda v: _option_problem(v, tuple(p.options))
    if isinstance(p, m.GuiUploadButtonProps):  # its value comes by upload_cap's transfers
        return None
    if impl.is_button:
        return lambda v: None if v is True else f"{shown(v)} is not a press"
    if isinstance(p, m.GuiSliderProps):
        return lambda v: number_problem(v, p.min, p.max, p.step)
    if isinstance(p, m.GuiNumberProps):
        return lambda v: number_problem(v, p.min, p.max)
    if isinstance(p, m.GuiDropdownProps):
        return lambda v: _option_problem(v, tuple(p.options))
    if isinstance(p, m.GuiCheckboxProps):
        return lambda v: None if isinstance(v, bool) else f"{shown(v)} is not true or false"
    if isinstance(p, m.GuiTextProps):
        return lambda v: (f"{shown(v)} is not a text" if not isinstance(v, str) else
                          f"a text of {len(v):,} characters, over the limit of "
                          f"{MAX_TEXT_CHARS}" if len(v) > MAX_TEXT_CHARS else None)
    if isinstance(p, (m.GuiVector2Props, m.GuiVector3Props)):
        n = 2 if isinstance(p, m.GuiVector2Props) else 3
        return lambda v: _tuple_problem(v, n, lambda x, i: number_problem(
            x, None if p.min is None else p.min[i], None if p.max is None else p.max[i]))
    if isinstance(p, (m.GuiRgbProps, m.GuiRgbaProps)):
        n = 3 if isinstance(p, m.GuiRgbProps) else 4
        return lambda v: _tuple_problem(v, n, lambda x, i: None if isinstance(x, int) and
                                        not isinstance(x, bool) and 0 <= x <= 255 else
                                        f"{shown(x)} is not a colour value 0 to 255")
    if isinstance(p, m.GuiMultiSliderProps):
        return lambda v: _tuple_problem(v, len(impl.value),
                                        lambda x, i: number_problem(x, p.min, p.max, p.step))
    return None  # a widget this module does not know: refused


def value_problem(impl, updates) -> str | None:
    """Why ``updates`` (a ``GuiUpdateMessage``'s) for the widget whose viser state is ``impl``
    is refused, or None (see the module docstring)."""
    if not isinstance(updates, dict) or list(updates) != ["value"]:
        return "a tab may set only a widget's value"
    check = _checks(impl)
    if check is None:
        return "this widget takes no value from a tab"
    return check(updates["value"])


class Notices:
    """How many refusal notifications a tab gets: :data:`NOTICE_BURST` at once, then
    :data:`NOTICES_PER_S` a second (a token bucket per tab)."""

    def __init__(self, burst: float = NOTICE_BURST, per_s: float = NOTICES_PER_S):
        self.burst, self.per_s = float(burst), float(per_s)
        self._lock = threading.Lock()
        self._tokens: dict[object, tuple[float, float]] = {}  # client -> (tokens, when)

    def allow(self, client_id) -> bool:
        now = time.monotonic()
        with self._lock:
            tokens, when = self._tokens.get(client_id, (self.burst, now))
            tokens = min(self.burst, tokens + (now - when) * self.per_s)
            allowed = tokens >= 1.0
            self._tokens[client_id] = (tokens - 1.0 if allowed else tokens, now)
            if len(self._tokens) > 1000:  # tabs long gone
                self._tokens = {client_id: self._tokens[client_id]}
            return allowed


def _coordinate_problem(value) -> str | None:
    number = _number(value)
    if number is None or abs(number) > MAX_SCENE_ABS:
        return f"{shown(value)} is not a finite number within ±{MAX_SCENE_ABS:g}"
    return None


def _numbers_problem(value, n: int | None) -> str | None:
    """Why ``value`` is not ``n`` finite numbers within ±:data:`MAX_SCENE_ABS` (``n`` None: a
    list of at most 16 pairs of them), or None."""
    if n is None:
        if not isinstance(value, (list, tuple)) or len(value) > 16:
            return f"{shown(value)} is not a list of screen points"
        return next((p for v in value if (p := _numbers_problem(v, 2))), None)
    return _tuple_problem(value, n, lambda x, i: _coordinate_problem(x))


def scene_problem(message) -> str | None:
    """Why a scene message a tab sent (a gizmo moved, the tool dragged or clicked, a pointer) is
    refused, or None: its positions, rays and screen points finite and within
    ±:data:`MAX_SCENE_ABS`, its node's name a short text."""
    name = getattr(message, "name", "")
    if not (isinstance(name, str) and len(name) <= MAX_TEXT_CHARS):
        return "its node's name is not a short text"
    for field, n in SCENE_FIELDS[type(message).__name__]:
        value = getattr(message, field, None)
        if value is None and field in ("ray_origin", "ray_direction"):
            continue  # a pointer event outside the scene has no ray
        problem = _numbers_problem(value, n)
        if problem is not None:
            return f"{field}: {problem}"
    return None


class ValueCheck:
    """The check in front of viser's ``GuiUpdateMessage`` handler and its scene handlers (see
    the module docstring)."""

    def __init__(self, server, on_refused: Refused):
        self.server, self.on_refused = server, on_refused
        self.refused: list[tuple[str, str]] = []  # (label, reason): the latest refusals
        self.n_refused = 0  # every refusal, counted
        gui, ws = server.gui, server._websock_server
        self._inner = gui._handle_gui_updates
        try:
            ws.unregister_handler(_messages.GuiUpdateMessage, self._inner)
        except (AssertionError, ValueError, KeyError, AttributeError):
            raise RuntimeError("viser's widget update handler is not where viser 1.1.1 "
                               "registers it: the studio cannot check what tabs send; refusing "
                               "to serve") from None
        ws.register_handler(_messages.GuiUpdateMessage, self.handle_update)
        for name in SCENE_FIELDS:  # every handler the scene registered for them, checked
            cls = getattr(_messages, name)
            for handler in list(ws._incoming_handlers.get(cls, ())):
                ws.unregister_handler(cls, handler)
                ws.register_handler(cls, self._scene_checked(handler))

    def _scene_checked(self, handler):
        async def checked(client_id: int, message) -> None:
            problem = scene_problem(message)
            if problem is None:
                result = handler(client_id, message)
                if inspect.isawaitable(result):
                    await result
                return
            name = getattr(message, "name", None)
            self._refused(client_id, f"the scene ({name[:40]})" if isinstance(name, str)
                          else "the scene", problem)
        return checked

    def _refused(self, client_id: int, label: str, problem: str) -> None:
        self.refused.append((label, problem))
        del self.refused[:-MAX_LOGGED]
        self.n_refused += 1
        self.on_refused(client_id, label, problem)

    async def handle_update(self, client_id: int, message) -> None:
        uuid = message.uuid
        if not (isinstance(uuid, str) and len(uuid) <= MAX_ID_CHARS):
            return
        handle = self.server.gui._gui_input_handle_from_uuid.get(uuid)
        if handle is None or handle._impl.removed:
            return  # viser ignores it too
        impl = handle._impl
        problem = value_problem(impl, message.updates)
        if problem is None:
            await self._inner(client_id, message)
            return
        label = str(getattr(impl.props, "label", None) or "a widget")[:80]
        client = self.server.get_clients().get(client_id)
        typed = isinstance(impl.props, _messages.GuiNumberProps)  # see the module docstring
        if client is not None and not impl.is_button and not typed:
            client._websock_connection.queue_message(  # the page shows the kept value again
                _messages.GuiUpdateMessage(uuid, {"value": impl.value}))
        self._refused(client_id, label, problem)


def check_widget_values(server, on_refused: Refused) -> ValueCheck:
    """Install the check on ``server`` (a ``viser.ViserServer``); see the module docstring."""
    return ValueCheck(server, on_refused)


def on_value_refused(studio, intent) -> None:
    """The loop: a value a tab sent was refused (one notification to that tab)."""
    p = intent.payload
    raise ComplyError(f"{p.label}: {p.reason}; it keeps its value")


HANDLERS = {Kind.VALUE_REFUSED: on_value_refused}
