"""Simulated demonstration sets saved once and reused (issue 19's measurements).

The measurements of the axis count, the stiffness rule and the warnings
(:mod:`app.bench.axis_count`) learn the same simulated demonstrations many times over; simulating
them is what costs. :func:`cached_sets` runs each set once through the bench's own generator
(:func:`app.bench.demos.generate`: the human-like teacher, the teacher picks every start) and keeps
it as one ``.npz`` file per set under a cache folder (``/tmp/i19-cache`` unless given): arrays
``t<i>``, ``x<i>``, ``f<i>``, ``c<i>`` (the contact flag, for scoring only) per demonstration and a
JSON text ``index`` (names, meta, failures). No pickle: a file is read with
``allow_pickle=False``. A file is named after everything that decides its content (setup, count,
noise, seed, teacher) and the teacher's parameters' fingerprint, so a changed teacher is simulated
afresh rather than read stale.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from app.fanout import Engine
from learner.demonstration import Demonstration

from .config import Setup
from .demos import DemoSet, generate

DEFAULT_CACHE = Path("/tmp/i19-cache")


def teacher_fingerprint() -> str:
    """A short hash of the human-like teacher's default parameters (:class:`HumanParams`)."""
    from scenes.human_teacher import HumanParams
    text = json.dumps(asdict(HumanParams()), sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:8]


def set_path(cache: Path, setup: Setup, n: int, noise_deg: float, seed: tuple[int, ...],
             teacher: str) -> Path:
    seed_text = "-".join(str(s) for s in seed)
    return Path(cache) / (f"{setup.name}_n{n}_noise{noise_deg:g}_seed{seed_text}_{teacher}_"
                          f"{teacher_fingerprint()}.npz")


def save_set(path: Path, demo_set: DemoSet) -> None:
    arrays: dict[str, np.ndarray] = {}
    for i, d in enumerate(demo_set.recorded):
        arrays[f"t{i}"], arrays[f"x{i}"], arrays[f"f{i}"] = d.t, d.x, d.f
        arrays[f"c{i}"] = (np.zeros(0, dtype=bool) if d.contact is None
                           else np.asarray(d.contact, dtype=bool))
    index = {"names": [d.name for d in demo_set.recorded],
             "meta": [dict(d.meta) for d in demo_set.recorded],
             "failed": list(demo_set.failed), "noise_deg": demo_set.noise_deg,
             "teacher": demo_set.teacher, "wall_s": demo_set.wall_s}
    arrays["index"] = np.array(json.dumps(index, default=float))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, **arrays)
    tmp.replace(path)


def load_set(path: Path, setup: Setup) -> DemoSet:
    with np.load(path, allow_pickle=False) as z:
        index = json.loads(str(z["index"]))
        demos = []
        for i, (name, meta) in enumerate(zip(index["names"], index["meta"])):
            c = z[f"c{i}"]
            demos.append(Demonstration(z[f"t{i}"], z[f"x{i}"], z[f"f{i}"],
                                       None if c.size == 0 else c, {}, name, meta))
    return DemoSet(setup, tuple(demos), tuple(index["failed"]), float(index["noise_deg"]),
                   index["teacher"], float(index["wall_s"]))


def cached_sets(requests: list[tuple[Setup, int, float, tuple[int, ...]]], engine: Engine,
                cache: Path = DEFAULT_CACHE, teacher: str = "human",
                desc: str = "demonstrations") -> list[DemoSet]:
    """:func:`app.bench.demos.generate` for ``(setup, n, noise_deg, seed)`` requests, each set read
    from ``cache`` when it is there and simulated (all missing sets in one pool pass) and saved
    when it is not."""
    paths = [set_path(cache, s, n, noise, seed, teacher) for s, n, noise, seed in requests]
    missing = [k for k, p in enumerate(paths) if not p.exists()]
    if missing:
        made = generate([requests[k] for k in missing], engine, desc, teacher)
        for k, demo_set in zip(missing, made):
            save_set(paths[k], demo_set)
    return [load_set(p, req[0]) for p, req in zip(paths, requests)]
