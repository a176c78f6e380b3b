"""Seeded sets of simulated demonstrations, kept on disk between runs of a study.

:func:`cached_sets` is :func:`app.bench.demos.generate` (on an engine of :mod:`app.fanout`)
with a folder: a set already there
(``done`` written after its last file) is read back instead of simulated; one that is not is
simulated (one pool pass for all of them) and written, one ``.npz`` per demonstration
(:func:`learner.formats.io.write_npz`, an exact round trip: what was recorded, contact flag and
meta included). The folder's name holds everything that seeds the set and a fingerprint of the
human-like teacher's parameters, so a request finds only its own demonstrations. Without a
folder nothing is kept.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, replace
from pathlib import Path
from typing import NamedTuple

from app.fanout import Engine
from learner.formats.files import atomic_write
from learner.formats.io import read_npz, write_npz

from .config import Setup
from .demo_task import demo_from_arrays, run_demo
from .demos import DemoSet, demo_tasks


class Request(NamedTuple):
    """One set: ``n`` demonstrations of ``setup`` seeded from ``seed`` (and their index), at
    friction ``mu`` (None: the scene's own), by ``teacher`` with aim error ``noise_deg``."""

    setup: Setup
    n: int
    seed: tuple[int, ...]
    mu: float | None = None
    noise_deg: float = 6.0
    teacher: str = "human"

    def folder_name(self) -> str:
        mu = "default" if self.mu is None else f"{self.mu:g}"
        seed = "_".join(str(s) for s in self.seed)
        return (f"{self.setup.name}-n{self.n}-seed{seed}-mu{mu}-{self.teacher}{self.noise_deg:g}"
                f"-{teacher_fingerprint()}")


def teacher_fingerprint() -> str:
    """A short hash of the human-like teacher's default parameters
    (:class:`scenes.human_teacher.HumanParams`), so that a changed teacher is simulated afresh
    rather than read stale."""
    from scenes.human_teacher import HumanParams
    text = json.dumps(asdict(HumanParams()), sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:8]


def cached_sets(requests: list[Request], engine: Engine, cache: str | Path | None = None,
                desc: str = "demonstrations") -> list[DemoSet]:
    """One :class:`DemoSet` per request, in order (module docstring)."""
    folders = [None if cache is None else Path(cache) / r.folder_name() for r in requests]
    todo, owner = [], []
    for k, (req, folder) in enumerate(zip(requests, folders)):
        if folder is not None and (folder / "done").exists():
            continue
        tasks = demo_tasks(req.setup, req.n, req.noise_deg, req.seed, req.teacher)
        todo += [t if req.mu is None else replace(t, friction=float(req.mu)) for t in tasks]
        owner += [k] * len(tasks)
    results = engine.map(run_demo, todo, desc) if todo else []
    out = []
    for k, (req, folder) in enumerate(zip(requests, folders)):
        mine = [r for r, o in zip(results, owner) if o == k]
        if not mine and folder is not None:  # read back
            demos = tuple(read_npz(p) for p in sorted(folder.glob("*.npz")))
            out.append(DemoSet(req.setup, demos, (), req.noise_deg, req.teacher, 0.0))
            continue
        ok = [r for r in mine if r["ok"]]
        demos = tuple(demo_from_arrays(r) for r in ok)
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)
            for i, demo in enumerate(demos):
                write_npz(demo, folder / f"{i:03d}.npz")
            atomic_write(folder / "done", f"{len(demos)} of {len(mine)} ran\n".encode())
        out.append(DemoSet(req.setup, demos, tuple(f"{r['name']}: {r['error']}"
                                                   for r in mine if not r["ok"]),
                           req.noise_deg, req.teacher, float(sum(r["wall_s"] for r in ok))))
    return out
