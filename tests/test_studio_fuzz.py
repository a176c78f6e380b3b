"""Fuzz the studio's Import zip with the generated malformed inputs of ``comply learn``'s fuzz
test (:mod:`fuzzcorpus`), each as the upload a user could make of it: a zip as it is, a CSV or
NPZ inside a session zip that lists it, a folder zipped (a symlink in it as a zip symlink).
FIFOs and devices cannot be uploaded and are left out. And (issue 23) every widget of every tab
with the values a forged tab sends (:func:`fuzzcorpus.forged_widget_values`), over the studio's
WebSocket as viser's page sends a value.

Every upload goes through the studio's real import path (the IMPORT intent, the reader thread,
the result intent, the loop's handler) in a fresh interpreter, which reports after each: the
notifications it caused, whether an exception escaped the loop, whether the studio's state
changed, and its peak resident memory. Each must give exactly one notification, no exception,
and bounded memory; a refused one must leave the state unchanged.
"""

from __future__ import annotations

import io
import json
import os
import stat
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import pytest

from fuzzcorpus import HUGE_TEXT_CHARS, forged_widget_values, make_corpus
from studio_client import received, send, viser_client, wait
from zipcraft import Member, raw_zip

REPO = Path(__file__).resolve().parents[1]
TEMP = tempfile.gettempdir()  # a message never names the temporary unpacked copy
MAX_GROWTH_MB = 150  # peak resident memory above the studio's own, over all uploads
#: Inputs that ``comply learn`` refuses but the studio imports, with the reason: the studio loads
#: a session it cannot learn from (and says why), as it does with its own recordings.
IMPORTED = {"csv-no-contact-phase": "no kept demonstration with an in-contact phase"}


def _zip_tree(folder: Path, prefix: str = "session/") -> bytes | None:
    """A folder as a zip: files, folders, and symlinks as zip symlinks (what ``zip -y`` makes);
    None when it holds a FIFO or a device, which no upload can."""
    members = []
    for p in sorted(folder.rglob("*")):
        name = prefix + p.relative_to(folder).as_posix()
        mode = os.lstat(p).st_mode
        if stat.S_ISLNK(mode):
            members.append(Member(name, os.readlink(p).encode(), mode=0o120777))
        elif stat.S_ISDIR(mode):
            members.append(Member(name + "/", b"", mode=0o040755))
        elif stat.S_ISREG(mode):
            members.append(Member(name, p.read_bytes()))
        else:
            return None
    return raw_zip(members)


def _session_around(name: str, data: bytes) -> bytes:
    """A session zip whose one demonstration is the file ``name`` holding ``data``."""
    rel = f"demos/000-{name}"
    index = {"format": "comply-session", "format_version": 1, "scene": {"name": "valley"},
             "demonstrations": [{"file": rel, "name": "d", "kept": True}], "specs": {}}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("session/session.json", json.dumps(index))
        zf.writestr("session/" + rel, data)
    return buf.getvalue()


def as_upload(path: Path) -> tuple[str, bytes] | None:
    """What a user could upload of ``path`` (see the module docstring), or None."""
    mode = os.lstat(path).st_mode
    if stat.S_ISDIR(mode):
        data = _zip_tree(path)
        return None if data is None else (f"{path.name}.zip", data)
    if not stat.S_ISREG(mode):
        return None
    if path.suffix == ".zip":
        return path.name, path.read_bytes()
    return f"{path.stem}-in-session.zip", _session_around(path.name, path.read_bytes())


_BATCH = r"""
import json, sys, time, traceback
from pathlib import Path
import numpy as np

def peak_mb():
    with open("/proc/self/status") as fh:
        return next(int(l.split()[1]) for l in fh if l.startswith("VmHWM:")) / 1024

from app.studio import Studio
from app.studio.intents import Intent, Kind, Upload
from learner.synthetic import funnel_demo

work = Path(sys.argv[2])
s = Studio(port=0, sessions_dir=work / "sessions", examples_dir=None, start_loop=False)
rng = np.random.default_rng(0)
for i, a in enumerate(np.linspace(0, 6, 4)):
    s.state.store.add(funnel_demo(rng, azimuth=a).with_name(f"mine{i}"))
s.submit(Intent(Kind.LEARN, s.state.learn_settings))
deadline = time.monotonic() + 60
while s.state.spec is None and time.monotonic() < deadline:  # learned off the loop
    s.tick(1 / 60, draw=False)
    time.sleep(0.002)
assert s.state.spec is not None
base_mb = peak_mb()

def snapshot():
    st = s.state
    return (id(st.store), [d.name for d in st.store.demos], list(st.store.kept), id(st.spec),
            str(st.store.folder), sorted(p.name for p in (work / "sessions").iterdir()),
            st.world.name)

results = []
for name, upload in json.load(open(sys.argv[1])):
    data = Path(upload).read_bytes()
    before, n = snapshot(), len(s.state.notifications)
    escaped = None
    s.submit(Intent(Kind.IMPORT, Upload(name, data)))
    deadline = time.monotonic() + 60
    try:
        while len(s.state.notifications) == n and time.monotonic() < deadline:
            s.tick(1 / 60, draw=False)
            time.sleep(0.002)
        for _ in range(5):  # anything more it would cause
            time.sleep(0.005)
            s.tick(1 / 60, draw=False)
    except BaseException as exc:
        escaped = "".join(traceback.format_exception(exc))
    results.append({"notes": s.state.notifications[n:], "escaped": escaped,
                    "unchanged": snapshot() == before, "reading": s.state.reading is not None,
                    "growth_mb": peak_mb() - base_mb})
s.stop()
print("RESULTS " + json.dumps(results))
"""


@pytest.fixture(scope="module")
def uploads(tmp_path_factory):
    base = tmp_path_factory.mktemp("fuzz-base")
    out = tmp_path_factory.mktemp("uploads")
    made = []
    for i, (name, make) in enumerate(make_corpus(base)):
        folder = base / f"case-{i:03d}"
        folder.mkdir()
        if "fifo" in name:  # a FIFO cannot be uploaded (and reading one would hang)
            continue
        upload = as_upload(make(folder))
        if upload is None:
            continue
        path = out / f"{i:03d}.bin"
        path.write_bytes(upload[1])
        made.append((name, upload[0], str(path)))
    return made


def test_every_malformed_upload_is_one_notification_and_changes_nothing(uploads, tmp_path):
    assert len(uploads) >= 200, len(uploads)
    (tmp_path / "uploads.json").write_text(json.dumps([(u, p) for _, u, p in uploads]))
    r = subprocess.run([sys.executable, "-c", _BATCH, str(tmp_path / "uploads.json"),
                        str(tmp_path)], capture_output=True, text=True, cwd=REPO, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    results = json.loads(r.stdout.split("RESULTS ", 1)[1])
    assert len(results) == len(uploads)
    failures = []
    for (case, upload, _), res in zip(uploads, results):
        notes = res["notes"]
        where = f"{case} ({upload})"
        if res["escaped"]:
            failures.append(f"{where}: an exception escaped the loop: {res['escaped'][-500:]}")
        elif len(notes) != 1:
            failures.append(f"{where}: {len(notes)} notifications: {notes}")
        elif res["reading"]:
            failures.append(f"{where}: still being read after 60 s")
        elif res["growth_mb"] > MAX_GROWTH_MB:
            failures.append(f"{where}: the peak memory grew by {res['growth_mb']:.0f} MB")
        else:
            title, body = notes[0]
            if case in IMPORTED:
                if title != "Imported" or IMPORTED[case] not in body:
                    failures.append(f"{where}: expected an import with a note: {notes[0]}")
            elif title != "Not done" or not res["unchanged"]:
                failures.append(f"{where}: {notes[0]}, state unchanged: {res['unchanged']}")
            elif not body.startswith(upload) or "\n" in body or TEMP in body \
                    or "comply-import-" in body or "np.float64" in body or "Traceback" in body:
                failures.append(f"{where}: the line does not name the upload: {body!r}")
    assert not failures, f"{len(failures)} of {len(uploads)}:\n" + "\n".join(failures)
    print(f"{len(uploads)} uploads, peak memory growth "
          f"{max(r['growth_mb'] for r in results):.0f} MB")


# ---- widget values from a forged tab (issue 23, item 3) ----------------------------------------
@pytest.fixture(scope="module")
def studio(tmp_path_factory):
    from app.studio import Studio

    s = Studio(port=0, sessions_dir=tmp_path_factory.mktemp("s"), examples_dir=None,
               start_loop=False)
    yield s
    s.stop()


def widget_kind(impl) -> str:
    """The corpus's name for a viser widget (its props' class)."""
    from viser import _messages as m

    kinds = ((m.GuiSliderProps, "slider"), (m.GuiNumberProps, "number"),
             (m.GuiDropdownProps, "dropdown"), (m.GuiButtonGroupProps, "button_group"),
             (m.GuiCheckboxProps, "checkbox"), (m.GuiTextProps, "text"),
             (m.GuiUploadButtonProps, "upload"), (m.GuiButtonProps, "button"),
             (m.GuiVector2Props, "vector2"))
    return next(name for cls, name in kinds if isinstance(impl.props, cls))


def forged_values(impl) -> list:
    kind, p = widget_kind(impl), impl.props
    if kind in ("slider", "number", "vector2"):
        return forged_widget_values(kind, p.min, p.max, getattr(p, "step", None))
    return forged_widget_values("button" if kind == "upload" else kind)


FORGED_UPDATES = [{"removed": True}, {"update_cb": 5}, {}, {"value": None, "label": "x"},
                  ["value"], "value"]  # not a value alone


def _values(studio) -> dict:
    return {u: h._impl.value for u, h in studio.server.gui._gui_input_handle_from_uuid.items()}


def test_every_forged_widget_value_is_refused_and_the_widget_keeps_its_value(studio):
    """Every slider, number, dropdown, button group, checkbox, text, button and vector (the
    typed Tilt) of every tab,
    with values out of range, off the step, of the wrong type, NaN and infinities, huge numbers
    and strings, and updates of other attributes than the value: each one refused with one
    notification to the tab naming the widget, no widget changes, no callback runs."""
    from app.studio.value_check import Notices

    studio.notices = Notices(burst=10**6)  # one notification for each refusal, here
    widgets = dict(studio.server.gui._gui_input_handle_from_uuid)
    kinds = {widget_kind(h._impl) for h in widgets.values()}
    assert {"slider", "number", "dropdown", "button_group", "checkbox", "text",
            "button", "vector2"} <= kinds, kinds
    before, n_refused = _values(studio), studio.value_check.n_refused
    n_notes, sent = len(studio.state.notifications), 0
    with viser_client(studio, studio.server.get_port()) as ws:
        for uuid, handle in widgets.items():
            for value in forged_values(handle._impl):
                send(ws, type="GuiUpdateMessage", uuid=uuid, updates={"value": value})
                sent += 1
            for updates in FORGED_UPDATES:
                send(ws, type="GuiUpdateMessage", uuid=uuid, updates=updates)
                sent += 1
        text = next(u for u, h in widgets.items() if widget_kind(h._impl) == "text")
        send(ws, type="GuiUpdateMessage", uuid=text, updates={"value": "x" * HUGE_TEXT_CHARS})
        sent += 1
        wait(lambda: studio.value_check.n_refused - n_refused >= sent, timeout_s=120)
        deadline = time.monotonic() + 60
        while len(studio.state.notifications) - n_notes < sent and time.monotonic() < deadline:
            studio.tick(1 / 60, draw=False)
    assert studio.value_check.n_refused - n_refused == sent
    notes = studio.state.notifications[n_notes:]
    assert len(notes) == sent and {t for t, _ in notes} == {"Not done"}, notes[-3:]
    assert all(len(b) < 300 and "\n" not in b and "keeps its value" in b for _, b in notes)
    assert "Random starts: 1000000000 is over the maximum 30" in {b.split(";")[0] for _, b
                                                                   in notes}
    assert _values(studio) == before
    assert all(not h._impl.removed and all(map(callable, h._impl.update_cb))
               for h in widgets.values())
    s = studio.state
    assert s.batch is None and s.recording is None and s.replay is None and not s.paused


def test_a_billion_random_starts_is_refused_and_replay_many_asks_for_the_kept_value(studio):
    """The auditor's: "Random starts" set to 10⁹ by a client (the page offers 2 to 30), then
    Replay from N random starts. Before, the studio froze in the replays' planning; now the
    value is refused, the page is sent the kept value back, and the click asks for 8."""
    from app.studio.intents import Kind

    starts = studio.gui.replay.n_starts
    kept = starts.value
    with viser_client(studio, studio.server.get_port()) as ws:
        received(ws, 1.0)  # what a new tab gets first
        n = studio.value_check.n_refused
        send(ws, type="GuiUpdateMessage", uuid=starts._impl.uuid, updates={"value": 10**9})
        wait(lambda: studio.value_check.n_refused > n)
        back, _ = received(ws, 1.0)
        assert {"type": "GuiUpdateMessage", "uuid": starts._impl.uuid,
                "updates": {"value": kept}} in [{k: m.get(k) for k in ("type", "uuid",
                                                                       "updates")}
                                                for m in back], back
        assert starts.value == kept
        send(ws, type="GuiUpdateMessage", uuid=studio.gui.replay.replay_many._impl.uuid,
             updates={"value": True})
        asked = []

        def replay_many_asked() -> bool:
            while not studio.intents.empty():
                asked.append(studio.intents.get())
            return any(i.kind is Kind.REPLAY_MANY for i in asked)
        wait(replay_many_asked)
    intent = next(i for i in asked if i.kind is Kind.REPLAY_MANY)
    assert intent.payload.n_starts == kept
    with viser_client(studio, studio.server.get_port()) as ws:  # a value the page offers
        send(ws, type="GuiUpdateMessage", uuid=starts._impl.uuid, updates={"value": 12})
        wait(lambda: starts.value == 12)


def test_a_40_mb_session_name_is_refused_and_never_sent_to_another_tab(studio):
    """Issue 23, item 8: a 40 MB session name sent by a client was kept and sent to every new
    tab; now a text over 256 characters is refused before viser keeps it."""
    name = studio.gui.sessions.name
    with viser_client(studio, studio.server.get_port()) as ws:
        n = studio.value_check.n_refused
        send(ws, type="GuiUpdateMessage", uuid=name._impl.uuid,
             updates={"value": "x" * HUGE_TEXT_CHARS})
        wait(lambda: studio.value_check.n_refused > n, timeout_s=120)  # 40 MB on a loaded machine
        assert name.value == "my-session"
        assert "40,000,000 characters, over the limit of 256" in studio.value_check.refused[-1][1]
        with viser_client(studio, studio.server.get_port()) as other:  # a tab that opens now
            messages, nbytes = received(other, 3.0)

    def longest_text(x) -> int:
        if isinstance(x, str):
            return len(x)
        if isinstance(x, dict):
            x = list(x.values())
        return max(map(longest_text, x), default=0) if isinstance(x, (list, tuple)) else 0

    assert messages and longest_text(messages) < 100_000 and nbytes < 20_000_000


def test_a_flood_of_forged_values_gives_a_bounded_number_of_notifications(studio):
    """2,000 refused values from one tab: at most NOTICE_BURST notifications at once, then
    NOTICES_PER_S a second, and the studio still takes a good value."""
    from app.studio.value_check import NOTICE_BURST, NOTICES_PER_S, Notices

    studio.notices = Notices()
    threshold = studio.gui.learn.threshold
    n_notes, n = len(studio.state.notifications), studio.value_check.n_refused
    t0 = time.monotonic()
    with viser_client(studio, studio.server.get_port()) as ws:
        for _ in range(2000):
            send(ws, type="GuiUpdateMessage", uuid=threshold._impl.uuid,
                 updates={"value": float("nan")})
        wait(lambda: studio.value_check.n_refused - n >= 2000, timeout_s=120)
        elapsed = time.monotonic() - t0
        for _ in range(20):
            studio.tick(1 / 60, draw=False)
        send(ws, type="GuiUpdateMessage", uuid=threshold._impl.uuid, updates={"value": 12.5})
        wait(lambda: threshold.value == 12.5)
    notes = len(studio.state.notifications) - n_notes
    assert 1 <= notes <= NOTICE_BURST + NOTICES_PER_S * elapsed + 1, (notes, elapsed)


def test_forged_numbers_in_the_scenes_messages_are_refused_before_the_hand_moves(studio):
    """The hand's gizmo reported at 1e308 m overflowed the teaching spring (NaN torques,
    MuJoCo's "simulation is unstable"), and NaN, a string or a list of 100 reached the hand's
    handlers; now positions, rays and screen points must be finite numbers within ±1e6 before
    viser's scene handlers see them. A good report still moves the hand."""
    from app.studio.intents import Kind

    owner, gizmo = studio.server.scene._owner_id, studio.hand.gizmo
    name, before = gizmo.name, tuple(float(v) for v in gizmo.position)
    bad = [(float("nan"), 0.0, 0.2), (1e308, 0.0, 0.2), (float("inf"),) * 3, "x",
           [0.1] * 100, (0.1, 0.2), (2e6, 0.0, 0.0)]
    # (viser's decoding turns "0.5" and True in a position into floats, and fails on None,
    # which closes that tab's connection)
    drained: list = []

    def take() -> list:
        while not studio.intents.empty():
            drained.append(studio.intents.get())
        return [i for i in drained if i.kind is Kind.ANCHOR]

    with viser_client(studio, studio.server.get_port()) as ws:
        n = studio.value_check.n_refused
        for p in bad:
            send(ws, type="TransformControlsUpdateMessage", name=name, owner=owner,
                 wxyz=(1.0, 0.0, 0.0, 0.0), position=p)
        send(ws, type="TransformControlsUpdateMessage", name=name, owner=owner,
             wxyz=(float("nan"), 0.0, 0.0, 0.0), position=before)
        for p in (float("nan"), 1e308):
            send(ws, type="SceneNodeDragMessage", phase="update", name=name, owner=owner,
                 instance_index=None, start_position=(0.5, 0, 0.2), start_screen_pos=(0, 0),
                 end_position=(p, 0, 0.2), end_screen_pos=(0, 0), button="left",
                 modifier=None)
        wait(lambda: studio.value_check.n_refused - n >= len(bad) + 3, timeout_s=60)
        time.sleep(0.5)
        assert take() == [] and tuple(float(v) for v in gizmo.position) == before
        assert all(r.startswith(("position:", "wxyz:", "end_position:"))
                   for _, r in studio.value_check.refused[-len(bad) - 3:])
        moved = (before[0], before[1], before[2] - 0.01)
        send(ws, type="TransformControlsUpdateMessage", name=name, owner=owner,
             wxyz=tuple(float(v) for v in gizmo.wxyz), position=moved)
        wait(lambda: take() != [])
    assert take()[-1].payload.position_m == pytest.approx(moved)
