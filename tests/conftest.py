"""Shared fixtures: synthetic demonstrations with known answers, a CLI runner, a full disk."""

from __future__ import annotations

import errno
import os
import subprocess
import sys

import numpy as np
import pytest

from learner.synthetic import funnel_demo, valley_demo


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture
def valley_direct(rng):
    return [valley_demo(rng, side=1 if i % 2 else -1, style="direct", name=f"vd{i}")
            for i in range(8)]


@pytest.fixture
def valley_indirect(rng):
    # Both sides, both drift directions along the valley.
    return [valley_demo(rng, side=1 if i % 2 else -1, style="indirect", name=f"vi{i}")
            for i in range(8)]


@pytest.fixture
def funnel_all_around(rng):
    return [funnel_demo(rng, azimuth=a, name=f"f{i}")
            for i, a in enumerate(np.linspace(0, 2 * np.pi, 8, endpoint=False))]


def run_comply(*args: str, cwd=None, timeout: float = 1200) -> subprocess.CompletedProcess:
    """Run the ``comply`` command line in a fresh interpreter (``timeout`` [s]: a cap on a hang,
    not a timing)."""
    return subprocess.run([sys.executable, "-m", "app.cli", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout)


@pytest.fixture
def disk_full_after(monkeypatch):
    """``disk_full_after(n)``: the atomic writer's ``n + 1``-th new file fails with ENOSPC, as on
    a full disk (``monkeypatch.undo()`` frees the disk again)."""
    import learner.formats.files as files

    real = files.tempfile.mkstemp

    def fill_after(n_files: int) -> None:
        made = []

        def mkstemp(*args, **kwargs):
            if len(made) >= n_files:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            made.append(1)
            return real(*args, **kwargs)

        monkeypatch.setattr(files.tempfile, "mkstemp", mkstemp)
    return fill_after


@pytest.fixture(scope="session")
def trough_session(tmp_path_factory):
    """A session folder of 4 scripted demonstrations of the two-phase ``trough-notch`` (issue
    21), made once for the tests that learn, replay and export its chain."""
    from scenes.teacher import teach_session
    return teach_session("trough-notch", 4, tmp_path_factory.mktemp("trough") / "session",
                         seed=3)
