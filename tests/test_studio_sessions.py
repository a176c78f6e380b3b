"""Sessions in the studio (issue 10): bad names are one notification, saving never silently
overwrites, the shipped examples are read-only, working folders are unique, Load and Import run
off the loop thread. The real studio and its server; the dialog in Chromium is
``tests/test_studio_browser.py``."""

from __future__ import annotations

import io
import shutil
import threading
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from app.studio.intents import (DemoRef, Intent, Kind, SaveAnswer, SessionChoice, SessionName,
                               Upload)
from learner.synthetic import funnel_demo
from studio_client import notified, viser_client, wait

ROOT = Path(__file__).resolve().parents[1]


def demos(n: int = 4, seed: int = 0, prefix: str = "syn"):
    rng = np.random.default_rng(seed)
    return [funnel_demo(rng, azimuth=a).with_name(f"{prefix}{i}")
            for i, a in enumerate(np.linspace(0, 2 * np.pi, n, endpoint=False))]


@pytest.fixture
def studio(tmp_path):
    from app.studio import Studio

    s = Studio(port=0, sessions_dir=tmp_path / "sessions", examples_dir=None, start_loop=False)
    for d in demos(3):
        s.state.store.add(d)
    yield s
    s.stop()


def submit_and_wait(studio, intent: Intent) -> tuple[str, str]:
    """Submit, tick until one more notification, return it (title, body)."""
    n = len(studio.state.notifications)
    studio.submit(intent)
    notified(studio, n)
    time.sleep(0.05)
    for _ in range(3):
        studio.tick(1 / 60, draw=False)
    assert len(studio.state.notifications) == n + 1, studio.state.notifications[n:]
    return studio.state.notifications[-1]


def folder_bytes(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


# ---- names -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["x" * 300, "", "   ", "..", ".", ".hidden", "a/b", "../up",
                                  "/etc", "a\\b", "a\x00b", "tab\there", "new\nline", "what?",
                                  "a:b"])
def test_a_bad_session_name_is_one_notification_and_nothing_is_written(studio, name):
    title, body = submit_and_wait(studio, Intent(Kind.SAVE, SessionName(name)))
    assert title == "Not done" and body.startswith("session name"), body
    assert "\n" not in body and len(body) < 200
    listed = [p.name for p in studio.sessions_dir.iterdir() if not p.name.startswith("studio-")]
    assert listed == []


def test_a_name_with_spaces_is_saved_with_dashes(studio):
    title, body = submit_and_wait(studio, Intent(Kind.SAVE, SessionName("my first try")))
    assert title == "Saved" and (studio.sessions_dir / "my-first-try" / "session.json").is_file()


# ---- saving never silently overwrites --------------------------------------------------------
def test_saving_onto_a_name_that_exists_from_a_script_saves_under_a_new_name(studio):
    submit_and_wait(studio, Intent(Kind.SAVE, SessionName("mine")))
    first = folder_bytes(studio.sessions_dir / "mine")
    studio.state.store.add(demos(1, seed=5, prefix="more")[0])
    title, body = submit_and_wait(studio, Intent(Kind.SAVE, SessionName("mine")))
    assert title == "Saved" and "saved as `mine-2`" in body, body
    assert folder_bytes(studio.sessions_dir / "mine") == first
    from learner.formats.session import load_session
    assert len(load_session(studio.sessions_dir / "mine-2").demonstrations) == 4
    assert not [p for p in studio.sessions_dir.iterdir() if p.name.startswith(".")]


def _dialog_button(client, label: str):
    for handle in list(client.gui._gui_input_handle_from_uuid.values()):
        if getattr(handle, "label", None) == label:
            return handle
    raise AssertionError(f"no button {label!r} in the dialog")


@pytest.mark.parametrize("choice", ["overwrite", "new", "cancel"])
def test_saving_onto_a_name_that_exists_asks_the_tab_that_asked(studio, choice):
    submit_and_wait(studio, Intent(Kind.SAVE, SessionName("mine")))
    first = folder_bytes(studio.sessions_dir / "mine")
    studio.state.store.add(demos(1, seed=5, prefix="more")[0])
    with viser_client(studio, studio.server.get_port()):
        client = next(iter(studio.server.get_clients().values()))
        studio.submit(Intent(Kind.SAVE, SessionName("mine"), client))
        wait(lambda: (studio.tick(1 / 60, draw=False), studio.gui.sessions.save_dialog.modal)[1] is not None)
        prompt = studio.state.save_prompt
        assert prompt.name == "mine" and prompt.new_name == "mine-2" and prompt.can_overwrite
        assert folder_bytes(studio.sessions_dir / "mine") == first  # nothing yet
        label = {"overwrite": "Overwrite", "new": "Save as mine-2", "cancel": "Cancel"}[choice]
        n = len(studio.state.notifications)
        _dialog_button(client, label).value = True  # the click (fires its callback)
        wait(lambda: (studio.tick(1 / 60, draw=False), studio.state.save_prompt)[1] is None)
        studio.tick(1 / 60, draw=False)
        assert studio.gui.sessions.save_dialog.modal is None  # closed
    from learner.formats.session import load_session
    mine = load_session(studio.sessions_dir / "mine")
    if choice == "overwrite":
        assert len(mine.demonstrations) == 4 and "overwritten" in studio.state.notifications[-1][1]
        assert not [p for p in studio.sessions_dir.iterdir() if p.name.startswith(".")]
    else:
        assert folder_bytes(studio.sessions_dir / "mine") == first
    assert (studio.sessions_dir / "mine-2").exists() == (choice == "new")
    assert len(studio.state.notifications) == n + (choice != "cancel")


# ---- the shipped examples are read-only ------------------------------------------------------
def test_the_shipped_example_names_are_the_ones_make_examples_writes():
    from app.studio.session_list import SHIPPED_EXAMPLES
    from tools.make_examples import EXAMPLES

    assert SHIPPED_EXAMPLES == tuple(e[0] for e in EXAMPLES)
    shipped = sorted(p.parent.name for p in (ROOT / "sessions").glob("*/session.json"))
    assert shipped == sorted(SHIPPED_EXAMPLES)


@pytest.fixture
def repo_like(tmp_path):
    """A studio run from a checkout: its sessions folder is the one holding the examples."""
    from app.studio import Studio

    folder = tmp_path / "sessions"
    folder.mkdir()
    shutil.copytree(ROOT / "sessions" / "funnel", folder / "funnel")
    s = Studio(port=0, sessions_dir=folder, examples_dir=folder, start_loop=False)
    yield s
    s.stop()


def test_an_example_cannot_be_overwritten_from_the_studio(repo_like):
    s = repo_like
    example = s.sessions_dir / "funnel"
    before = folder_bytes(example)
    assert "example: funnel" in s.state.session_labels
    for d in demos(2):
        s.state.store.add(d)
    title, body = submit_and_wait(s, Intent(Kind.SAVE, SessionName("funnel")))
    assert "shipped example" in body and "saved as `funnel-2`" in body, body
    with viser_client(s, s.server.get_port()):
        client = next(iter(s.server.get_clients().values()))
        s.submit(Intent(Kind.SAVE, SessionName("funnel"), client))
        wait(lambda: (s.tick(1 / 60, draw=False), s.state.save_prompt)[1] is not None)
        assert not s.state.save_prompt.can_overwrite and "read-only" in s.state.save_prompt.why
        with pytest.raises(AssertionError, match="no button"):
            _dialog_button(client, "Overwrite")
        # a forged answer cannot overwrite it either
        title, body = submit_and_wait(s, Intent(Kind.SAVE_ANSWER, SaveAnswer("funnel",
                                                                            "overwrite")))
        assert title == "Not done"
    assert folder_bytes(example) == before


def test_loading_an_example_copies_it_and_changes_to_it_never_reach_it(repo_like):
    s = repo_like
    example = s.sessions_dir / "funnel"
    before = folder_bytes(example)
    title, body = submit_and_wait(s, Intent(Kind.LOAD, SessionChoice("example: funnel")))
    assert title == "Loaded" and len(s.state.store) == 30 and s.state.spec is not None
    working = s.state.store.folder
    assert working != example and working.name.startswith("studio-")
    s.submit(Intent(Kind.DISCARD, DemoRef(s.state.store.demos[0].name)))
    for _ in range(5):
        s.tick(1 / 60, draw=False)
    assert s.state.store.kept[0] is False
    assert folder_bytes(example) == before


# ---- working folders -------------------------------------------------------------------------
def test_two_studios_started_in_the_same_second_never_share_a_working_folder(tmp_path):
    from app.studio import Studio
    from app.studio.demo_store import claim_working_folder

    folder = tmp_path / "sessions"
    a = Studio(port=0, sessions_dir=folder, examples_dir=None, start_loop=False)
    b = Studio(port=0, sessions_dir=folder, examples_dir=None, start_loop=False)
    try:
        a.state.store.add(demos(1)[0])
        b.state.store.add(demos(1)[0])
        assert a.state.store.folder != b.state.store.folder
        assert a.state.store.folder.parent == b.state.store.folder.parent == folder
    finally:
        a.stop()
        b.stop()
    claimed = {claim_working_folder(folder) for _ in range(40)}  # within a second or two
    assert len(claimed) == 40


# ---- Load and Import off the loop ------------------------------------------------------------
def test_an_import_is_read_off_the_loop_and_the_physics_keeps_running(studio, monkeypatch):
    from app.files import session_zip
    from app.files.session_zip import export_zip

    data = export_zip({"name": "funnel"}, demos(4, seed=9, prefix="up"))
    release, started, reader = threading.Event(), threading.Event(), []
    real = session_zip.import_zip

    def slow_import(raw, label="upload"):  # a large upload, made deterministic
        reader.append(threading.current_thread())
        started.set()
        release.wait(30)
        return real(raw, label)
    monkeypatch.setattr("app.studio.tabs.sessions.import_zip", slow_import)
    before = [d.name for d in studio.state.store.demos]
    studio.submit(Intent(Kind.IMPORT, Upload("big.zip", data)))
    t0 = time.perf_counter()
    studio.tick(1 / 60, draw=False)  # the handler only starts the reader
    assert time.perf_counter() - t0 < 1.0 and started.wait(10)
    assert reader[0] is not threading.current_thread()
    sim0 = studio.state.sim_time_total_s
    for _ in range(30):  # the loop keeps stepping while the upload is read
        studio.tick(1 / 60)
    assert studio.state.sim_time_total_s - sim0 == pytest.approx(0.5, abs=0.02)
    assert [d.name for d in studio.state.store.demos] == before  # the state is the loop's
    title, body = submit_and_wait(studio, Intent(Kind.IMPORT, Upload("second.zip", data)))
    assert "still being read" in body
    n = len(studio.state.notifications)
    release.set()
    assert notified(studio, n).startswith("big.zip: 4 demonstrations")
    assert [d.name for d in studio.state.store.demos] == ["up0", "up1", "up2", "up3"]
    assert studio.state.spec is not None and studio.state.reading is None


def test_an_upload_in_millimetres_is_refused_with_the_hint(studio):
    from app.files.session_zip import export_zip
    from learner import Demonstration

    mm = [Demonstration(d.t, d.x * 1000, d.f, name=d.name) for d in demos(4)]
    title, body = submit_and_wait(studio, Intent(Kind.IMPORT, Upload("mm.zip",
                                                                     export_zip({}, mm))))
    assert title == "Not done" and body.startswith("mm.zip:") and "millimetres" in body, body
    assert [d.name for d in studio.state.store.demos] == ["syn0", "syn1", "syn2"]


def test_an_upload_that_cannot_be_learned_from_is_loaded_with_the_reason(studio):
    from app.files.session_zip import export_zip
    from learner import Demonstration

    t = np.arange(200) * 0.01
    still = Demonstration(t, np.tile([0.5, 0.0, 0.2], (200, 1)), np.zeros((200, 3)), name="air")
    title, body = submit_and_wait(studio, Intent(Kind.IMPORT, Upload("air.zip",
                                                                     export_zip({}, [still]))))
    assert title == "Imported" and "no kept demonstration with an in-contact phase" in body
    assert [d.name for d in studio.state.store.demos] == ["air"] and studio.state.spec is None


def test_an_upload_larger_than_the_limit_from_a_script_is_refused(studio):
    from learner.formats.limits import DEFAULT_LIMITS

    big = b"PK" + bytes(DEFAULT_LIMITS.max_upload_bytes)
    title, body = submit_and_wait(studio, Intent(Kind.IMPORT, Upload("huge.zip", big)))
    assert "max_upload_bytes" in body and body.startswith("huge.zip:")


def test_the_working_copy_of_an_import_is_a_session_comply_learn_reads(studio, tmp_path):
    from app.cli import main
    from app.files.session_zip import export_zip

    data = export_zip({"name": "funnel"}, demos(4, seed=2, prefix="w"))
    submit_and_wait(studio, Intent(Kind.IMPORT, Upload("w.zip", data)))
    folder = studio.state.store.folder
    assert folder.parent == studio.sessions_dir and folder.name.startswith("studio-")
    assert main(["learn", str(folder)]) == 0
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        assert "session.json" in zf.namelist()


# ---- folders written as a whole, leftovers cleaned at the next start (issue 23, item 7) ------
def test_a_load_that_fails_on_a_full_disk_leaves_nothing_and_the_next_one_works(
        studio, monkeypatch, disk_full_after):
    """The auditor's: every failed Load of the 30-demonstration funnel example on a low disk
    left an 18-demonstration working copy that was never cleaned up (the next Load then failed
    too). Now the copy is written beside and renamed in: the disk full at the 19th file leaves
    nothing in the sessions folder, and the next Load is the whole session."""
    example = ROOT / "sessions" / "funnel"
    studio.state.session_labels["example: funnel"] = example
    before = sorted(p.name for p in studio.sessions_dir.iterdir())
    disk_full_after(18)
    title, body = submit_and_wait(studio, Intent(Kind.LOAD, SessionChoice("example: funnel")))
    assert title == "Not done" and "No space left on device" in body and "\n" not in body, body
    assert ".partial" not in body
    assert sorted(p.name for p in studio.sessions_dir.iterdir()) == before
    monkeypatch.undo()
    title, body = submit_and_wait(studio, Intent(Kind.LOAD, SessionChoice("example: funnel")))
    assert title == "Loaded" and "30 demonstrations" in body, body
    assert len(list((studio.state.store.folder / "demos").iterdir())) == 30


_SLOW_SAVE = """
import sys, time
from pathlib import Path
import numpy as np
import learner.formats.session as session
from app.files.session_folder import save_session_folder
from learner.synthetic import funnel_demo

real = session.write_npz
def slow(demo, path):  # the save stops half-way, as a long one would when it is killed
    real(demo, path)
    if demo.name == "d2":
        print("ready", flush=True)
        time.sleep(120)
session.write_npz = slow
rng = np.random.default_rng(0)
save_session_folder(Path(sys.argv[1]), {"name": "funnel"},
                    [funnel_demo(rng).with_name(f"d{i}") for i in range(4)])
"""


def test_what_a_killed_save_left_is_cleaned_up_when_the_studio_starts(tmp_path):
    """kill -9 during Save left a 28 MB hidden ``.*.saving`` folder forever. A real save killed
    half-way, a leftover of the writer before issue 23 and an empty working folder of a killed
    Load (each a minute old, as at a restart), beside a save under way in another process: the
    next studio removes the three and leaves the save under way alone."""
    import os
    import signal
    import subprocess
    import sys

    from app.studio import Studio

    sessions = tmp_path / "sessions"
    sessions.mkdir()
    procs = [subprocess.Popen([sys.executable, "-c", _SLOW_SAVE, str(sessions / name)],
                              cwd=ROOT, stdout=subprocess.PIPE, text=True)
             for name in ("killed", "alive")]
    try:
        assert [p.stdout.readline().strip() for p in procs] == ["ready", "ready"]
        procs[0].send_signal(signal.SIGKILL)
        procs[0].wait(timeout=30)
        legacy = sessions / ".mine.k2j4_x9a.saving"
        (legacy / "demos").mkdir(parents=True)
        (legacy / "demos" / "000-d.npz").write_bytes(b"\0" * 1000)
        (sessions / "studio-20250101-000000-abcd").mkdir()
        a_minute_ago = time.time() - 60
        for p in sessions.iterdir():
            os.utime(p, (a_minute_ago, a_minute_ago))
        assert len([p for p in sessions.iterdir() if p.name.endswith(".partial")]) == 2
        s = Studio(port=0, sessions_dir=sessions, examples_dir=None, start_loop=False)
        s.stop()
        left = sorted(p.name for p in sessions.iterdir())
        assert len(left) == 1 and left[0].startswith(".alive.") and \
            left[0].endswith(".partial"), left
    finally:
        for p in procs:
            p.kill()
            p.wait(timeout=30)


def test_a_saved_session_folder_has_the_users_permissions(studio):
    import os

    old = os.umask(0o022)
    try:
        submit_and_wait(studio, Intent(Kind.SAVE, SessionName("shared")))
    finally:
        os.umask(old)
    assert (studio.sessions_dir / "shared").stat().st_mode & 0o777 == 0o755  # not 0700
