"""The demonstration being recorded survives a killed studio (issue 23, "Also"): it is written as
it is recorded (``app/studio/journal.py``) and the next studio offers it back, to keep or to
discard (``app/studio/recovery.py``). A real studio process, killed with SIGKILL mid-recording,
and a real restart on the same sessions folder."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from app.studio.journal import FLUSH_EVERY_S, PREFIX, SUFFIX, Journal, read_journal
from studio_client import notified, received, send, viser_client

ROOT = Path(__file__).resolve().parents[1]
HZ = 100  # the recorder's rate

_RECORDING_STUDIO = """
import sys, time
from pathlib import Path
from app.studio import Studio
from app.studio.intents import HandMove, Intent, Kind

s = Studio(port=0, sessions_dir=Path(sys.argv[1]), examples_dir=None)  # with its own loop
tip = s.world.tool_position()
s.submit(Intent(Kind.RECORD))  # a first demonstration, saved at Stop: the session has a folder
time.sleep(1.0)
s.submit(Intent(Kind.STOP))
while len(s.state.store) < 1:
    time.sleep(0.05)
s.submit(Intent(Kind.RECORD))
for k in range(100_000):  # the hand moves down and back while it records
    z = tip[2] - 0.03 * abs(((k * 0.05) % 2.0) - 1.0)
    s.submit(Intent(Kind.ANCHOR, HandMove((float(tip[0]), float(tip[1]), float(z)))))
    print(f"recorded {s.world.n_recorded}", flush=True)
    time.sleep(0.05)
"""


def _kill_mid_recording(sessions: Path, samples: int) -> int:
    """A studio process recording its second demonstration, killed with SIGKILL once it has
    recorded at least ``samples``; the samples it had said it recorded then."""
    proc = subprocess.Popen([sys.executable, "-c", _RECORDING_STUDIO, str(sessions)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        seen, deadline = 0, time.monotonic() + 300
        while seen < samples:
            assert time.monotonic() < deadline, "the studio did not record"
            line = proc.stdout.readline()
            assert line, "the studio process ended"
            if line.startswith("recorded "):
                seen = int(line.split()[1])
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        proc.kill()
    return seen


def test_a_recording_killed_mid_way_is_offered_back_and_kept_with_at_most_a_second_lost(
        tmp_path):
    from app.studio import Studio
    from app.studio.recovery import TITLE
    from learner.formats.session import load_session

    sessions = tmp_path / "sessions"
    seen = _kill_mid_recording(sessions, 3 * HZ)
    journals = list(sessions.glob(f"{PREFIX}*{SUFFIX}"))
    assert len(journals) == 1
    working = [p for p in sessions.iterdir() if p.name.startswith("studio-")]
    assert len(working) == 1 and len(load_session(working[0]).demonstrations) == 1
    s = Studio(port=0, sessions_dir=sessions, examples_dir=None, start_loop=False)
    try:
        assert len(s.state.recovery) == 1
        demo = s.state.recovery[0].demo
        assert demo.name == "demo02"
        assert seen - HZ <= demo.n_samples <= seen + 2 * HZ, (seen, demo.n_samples)
        print(f"killed after {seen} samples, {demo.n_samples} offered back")
        assert np.isfinite(demo.x).all() and demo.t[0] == 0.0
        with viser_client(s, s.server.get_port()) as ws:  # a tab that opens is offered it
            messages, _ = received(ws, 3.0)
            modals = [m for m in messages if m.get("type") == "GuiModalMessage"]
            assert [m["title"] for m in modals] == [TITLE], modals
            keep = next(m["uuid"] for m in messages if m.get("type") == "GuiButtonMessage"
                        and m["props"]["label"] == "Keep it")
            n = len(s.state.notifications)
            send(ws, type="GuiUpdateMessage", uuid=keep, updates={"value": True})
            body = notified(s, n)
        assert s.state.notifications[-1][0] == "Kept" and working[0].name in body, body
        kept = load_session(working[0]).demonstrations
        assert [d.name for d in kept] == ["demo01", "demo02"]
        assert kept[1].n_samples == demo.n_samples and np.allclose(kept[1].x, demo.x)
        assert not list(sessions.glob(f"{PREFIX}*")) and s.state.recovery == []
        assert s.state.selected_session == working[0].name
    finally:
        s.stop()


def _left_behind(sessions: Path, seconds: float, name: str = "demo07") -> Path:
    """A journal as a killed studio leaves it (written, its lock released, not removed)."""
    from scenes.sim import RECORDED

    widths = {"t": 1, "contact": 1, "q": 7, "quat_tool": 4, "anchor_quat": 4}
    j = Journal.create(sessions, name, {"source": "studio"}, {"name": "funnel"}, None,
                       [(k, widths.get(k, 3)) for k in RECORDED])
    n = int(seconds * HZ)
    rng = np.random.default_rng(0)
    j.append({k: (np.arange(n) / HZ if k == "t" else rng.random((n, w)) if w > 1 else
                  np.ones(n)) for k, w in j.columns})
    j.close(remove=False)
    return j.path


def test_a_cut_off_recording_can_be_discarded_and_a_cut_row_is_left_out(tmp_path):
    from app.studio import Studio
    from app.studio.intents import Intent, Kind, RecoveryAnswer

    sessions = tmp_path / "sessions"
    path = _left_behind(sessions, 2.0)
    with open(path, "ab") as fh:  # the kill fell inside a row
        fh.write(b"\0" * 13)
    too_short = _left_behind(sessions, 0.05, "demo08")  # what Stop calls too short
    unreadable = sessions / f"{PREFIX}0badbad0{SUFFIX}"
    unreadable.write_bytes(b"not a journal\n")
    assert read_journal(path)[1].n_samples == 2 * HZ
    s = Studio(port=0, sessions_dir=sessions, examples_dir=None, start_loop=False)
    try:
        assert [o.demo.name for o in s.state.recovery] == ["demo07"]
        assert not too_short.exists() and unreadable.with_suffix(".unreadable").exists()
        n = len(s.state.notifications)
        s.submit(Intent(Kind.RECOVERY_ANSWER, RecoveryAnswer(path.name, False)))
        notified(s, n)
        assert s.state.notifications[-1] == ("Discarded", "the cut-off recording demo07")
        assert not path.exists() and s.state.recovery == []
        assert sorted(p.name for p in sessions.iterdir()) == [
            unreadable.with_suffix(".unreadable").name]
    finally:
        s.stop()


def test_a_studio_recording_writes_its_journal_at_least_every_second_and_removes_it_at_stop(
        tmp_path):
    """The journal follows the recording within FLUSH_EVERY_S of wall time, holds what the
    recorder holds, and is gone once Stop has saved the demonstration."""
    from app.studio import Studio
    from app.studio.intents import Intent, Kind

    assert FLUSH_EVERY_S <= 1.0
    s = Studio(port=0, sessions_dir=tmp_path / "s", examples_dir=None, start_loop=False)
    try:
        s.submit(Intent(Kind.RECORD))
        t0 = time.monotonic()
        while time.monotonic() - t0 < 1.5:
            s.tick(0.01, draw=False)
            time.sleep(0.01)
        j = s.state.journal
        assert j is not None and j.path.exists()
        assert s.world.n_recorded - j.written <= HZ * (FLUSH_EVERY_S + 0.1) + 2
        header, demo = read_journal(j.path)
        assert demo.n_samples == j.written and header["name"] == "demo01"
        assert np.allclose(demo.x, s.world.recorded("x")[:j.written])
        s.submit(Intent(Kind.STOP))
        s.tick(0.01, draw=False)
        assert s.state.journal is None and not j.path.exists() and len(s.state.store) == 1
    finally:
        s.stop()


@pytest.mark.parametrize("damage", ["header", "columns", "version"])
def test_a_damaged_journal_is_one_line_naming_it(tmp_path, damage):
    from learner.errors import FileFormatError

    path = _left_behind(tmp_path, 0.5)
    raw = path.read_bytes()
    line, rest = raw.split(b"\n", 1)
    line = {"header": b"{not json", "columns": line.replace(b'"columns": [', b'"columns": [1, '),
            "version": line.replace(b'"format_version": 1', b'"format_version": 9')}[damage]
    path.write_bytes(line + b"\n" + rest)
    with pytest.raises(FileFormatError) as info:
        read_journal(path)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)
