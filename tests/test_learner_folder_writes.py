"""Issue 23, item 7: a folder is written as a whole (beside, then renamed in), and what a killed
writer left is cleaned up at the next start (``learner.formats.files.write_folder``,
``clean_leftovers``; ``learner.formats.session_write``). A full disk is simulated by making the
atomic writer's ``mkstemp`` fail with ENOSPC after N files, as it does on a full disk; a kill by
SIGKILL of a real writer process."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from learner.errors import WriteError
from learner.formats.files import (PARTIAL_SUFFIX, REPLACED_SUFFIX, clean_leftovers,
                                   write_folder)
from learner.formats.session import load_session
from learner.formats.session_write import write_session
from learner.synthetic import valley_demo

REPO = Path(__file__).resolve().parents[1]
SCENE = {"name": "valley", "params": {"friction": 0.25}}


def _demos(n: int, seed: int = 5):
    rng = np.random.default_rng(seed)
    return [valley_demo(rng, side=1 if i % 2 else -1, name=f"v{i}") for i in range(n)]


def _tree(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` (hidden ones too) with the SHA-256 of its bytes."""
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("n_files", [0, 3, 5])  # the first file, a demonstration, the index
@pytest.mark.parametrize("mode", ["new", "replace", "append"])
def test_a_full_disk_leaves_the_old_session_or_nothing(tmp_path, disk_full_after, mode, n_files):
    folder = tmp_path / "s"
    if mode != "new":
        write_session(folder, "new", SCENE, _demos(3))
    before = _tree(folder) if folder.exists() else None
    disk_full_after(n_files)
    with pytest.raises(WriteError, match="No space left on device") as info:
        write_session(folder, mode, SCENE, _demos(5, seed=6))
    assert ".partial" not in str(info.value) and str(folder) in str(info.value)
    assert [p.name for p in tmp_path.iterdir()] == ([] if mode == "new" else ["s"])
    if before is not None:
        assert _tree(folder) == before
        assert len(load_session(folder).demonstrations) == 3


def test_append_keeps_every_file_and_replace_leaves_only_the_new_session(tmp_path):
    folder = tmp_path / "s"
    write_session(folder, "new", SCENE, _demos(2))
    before = _tree(folder)
    write_session(folder, "append", SCENE, _demos(2, seed=7), meta={"seed": 7})
    after = _tree(folder)
    assert {k: after[k] for k in before if k != "session.json"} == \
        {k: v for k, v in before.items() if k != "session.json"}
    session = load_session(folder)
    assert len(session.demonstrations) == 4 and session.meta["appended"] == [{"seed": 7}]
    write_session(folder, "replace", SCENE, _demos(1, seed=8))
    assert sorted(_tree(folder)) == ["demos/000-v0.npz", "session.json"]
    assert [p.name for p in tmp_path.iterdir()] == ["s"]


def test_folders_are_made_with_the_users_umask(tmp_path):
    old = os.umask(0o022)
    try:
        write_session(tmp_path / "s", "new", SCENE, _demos(1))
    finally:
        os.umask(old)
    assert (tmp_path / "s").stat().st_mode & 0o777 == 0o755  # not mkdtemp's 0700


_WRITER = """
import sys, time
from pathlib import Path
from learner.formats.files import write_folder

def fill(tmp):
    (tmp / "half.txt").write_text("half")
    print("ready", flush=True)
    time.sleep(120)

write_folder(Path(sys.argv[1]), fill)
"""


def _writer(target: Path) -> subprocess.Popen:
    """A real writer process, stopped half-way through its folder (it prints ``ready``)."""
    proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(target)], cwd=REPO,
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc


def test_a_killed_writers_folder_is_removed_at_the_next_start_and_a_live_one_is_not(tmp_path):
    killed, live = _writer(tmp_path / "a"), _writer(tmp_path / "b")
    try:
        killed.send_signal(signal.SIGKILL)
        killed.wait(30)
        left = sorted(p.name for p in tmp_path.iterdir())
        assert len(left) == 2 and all(n.endswith(PARTIAL_SUFFIX) for n in left), left
        done = clean_leftovers(tmp_path, grace_s=0)
        assert len(done) == 1 and done[0].startswith(".a.") and done[0].endswith("removed")
        remaining = [p.name for p in tmp_path.iterdir()]
        assert len(remaining) == 1 and remaining[0].startswith(".b.")  # its writer holds it
    finally:
        live.kill()
        live.wait(30)
    assert clean_leftovers(tmp_path, grace_s=0) and not list(tmp_path.iterdir())


def test_a_young_unlocked_partial_folder_is_left_for_its_writer(tmp_path):
    young = tmp_path / f".s.0123abcd{PARTIAL_SUFFIX}"
    young.mkdir()  # a writer between its mkdir and its lock
    assert clean_leftovers(tmp_path) == [] and young.exists()
    os.utime(young, (time.time() - 60, time.time() - 60))
    assert clean_leftovers(tmp_path) == [f"{young.name}: removed"] and not young.exists()


def test_a_crash_between_the_two_renames_of_a_replace_puts_the_old_folder_back(tmp_path):
    write_session(tmp_path / "s", "new", SCENE, _demos(2))
    before = _tree(tmp_path / "s")
    aside = tmp_path / f".s.89abcdef{REPLACED_SUFFIX}"
    os.rename(tmp_path / "s", aside)  # the old one went aside, the new one never arrived
    assert clean_leftovers(tmp_path) == [f"{aside.name}: put back as s (its replacement "
                                         "never arrived)"]
    assert _tree(tmp_path / "s") == before
    (aside / "x").mkdir(parents=True)  # the crash came after the new one was in place
    assert clean_leftovers(tmp_path) == [f"{aside.name}: removed"] and not aside.exists()


def test_write_folder_refuses_a_folder_that_is_not_empty_unless_replacing(tmp_path):
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "keep.txt").write_text("mine")
    with pytest.raises(WriteError, match="exists and is not empty"):
        write_folder(tmp_path / "s", lambda tmp: (tmp / "a").write_text("a"))
    assert [p.name for p in (tmp_path / "s").iterdir()] == ["keep.txt"]
    assert [p.name for p in tmp_path.iterdir()] == ["s"]


def test_the_current_folder_or_a_file_is_refused_before_anything_is_written(tmp_path,
                                                                            monkeypatch):
    (tmp_path / "f").write_text("a file")
    with pytest.raises(WriteError, match="is a file"):
        write_session(tmp_path / "f", "new", SCENE, _demos(1))
    (tmp_path / "here").mkdir()
    monkeypatch.chdir(tmp_path / "here")  # renamed over, the shell's folder would be replaced
    for target in (".", "../here", "sub/.."):
        with pytest.raises(WriteError, match="is the current folder"):
            write_session(target, "new", SCENE, _demos(1))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f", "here"]
    assert list((tmp_path / "here").iterdir()) == []


def test_no_session_is_written_with_more_demonstrations_than_one_is_read_with(tmp_path,
                                                                              monkeypatch):
    import learner.formats.session as session
    from learner.errors import LimitError
    from learner.formats.limits import Limits

    monkeypatch.setattr(session, "DEFAULT_LIMITS", Limits(max_demonstrations=3))
    monkeypatch.setattr(session._check_count, "__defaults__", (Limits(max_demonstrations=3),))
    with pytest.raises(LimitError, match="a session of 4 demonstrations"):
        session.save_session(tmp_path / "a", SCENE, _demos(4))
    session.save_session(tmp_path / "b", SCENE, _demos(2))
    with pytest.raises(LimitError, match="max_demonstrations = 3"):
        session.add_demonstrations(tmp_path / "b", _demos(2, seed=9))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]
    assert len(load_session(tmp_path / "b").demonstrations) == 2
