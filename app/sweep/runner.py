"""Run a sweep: check everything, plan it, run the missing runs on an engine, stream them into
``DIR/results.json``, then summarise and draw.

Order matters for bad input: the spec is read and validated, the plan drawn (every list and
scene checked), ``DIR`` checked (a file in the way, a sweep already there without ``--resume``,
another sweep's results with it) and the engine started (Ray installed, the cluster answers)
*before* ``DIR`` is created or anything written in it. Then results arrive batch by batch and
``results.json`` is rewritten atomically every ``SAVE_EVERY_S`` seconds (or less often when the
file grows: never more than a tenth of the time goes to writing it); Ctrl-C (or SIGTERM) stops
the workers, writes what finished and leaves ``complete: false`` for ``--resume``.

Batches: ``ceil(missing / (8 × cpus))`` runs each, between 1 and 32 (``batch`` overrides): at
~0.1 s a run, a batch of a large sweep is ~3 s of work, against a Ray task's few milliseconds,
and eight batches per worker keep the progress bar and its time-left estimate moving.
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from tqdm import tqdm

from app.fanout import Engine, WorkerLost, make_engine
from learner.errors import ComplyError
from learner.formats.files import ensure_folder
from learner.formats.chain_json import load_any_spec

from .plan import SweepRequest, make_plan, spec_digest
from .report import robustness_map, write_report
from .results import document, load_for_resume, results_path, save
from .worker import run_batch

SAVE_EVERY_S = 2.0  # [s]
MAX_BATCH = 32


@dataclass(frozen=True)
class SweepOutcome:
    results: dict  # the results document as written
    computed: int  # runs computed by this call
    interrupted: bool
    out: Path


def batch_size(missing: int, cpus: int, requested: int | None = None) -> int:
    if requested is not None:
        if requested < 1:
            raise ComplyError(f"--batch: expected at least 1 run per batch, got {requested}")
        return requested
    return max(1, min(MAX_BATCH, math.ceil(missing / (8 * max(cpus, 1)))))


@contextmanager
def _sigterm_as_interrupt():
    """SIGTERM stops a sweep as Ctrl-C does (keeping what finished)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _lost(exc: WorkerLost, batches: list[list]) -> WorkerLost:
    """The engine's :class:`WorkerLost`, said in the sweep's terms (which runs, ``--resume``)."""
    where = ""
    if exc.index is not None:
        batch = batches[exc.index]
        where = f" while running runs {batch[0][0]}-{batch[-1][0]}"
    return WorkerLost(f"a worker died{where} (a crash of the simulator, or out of memory); the "
                      f"finished runs are kept: run the same command with --resume to run the "
                      f"rest", exc.index)


def _previous(out: Path, plan, resume: bool) -> tuple[dict[int, dict], list[dict]]:
    """The runs and sessions already in ``out`` (``resume``), after checking ``out``."""
    if out.exists() and not out.is_dir():
        raise ComplyError(f"--out {out}: is a file, expected a folder for the sweep's results")
    if not results_path(out).exists():
        return {}, []
    if not resume:
        raise ComplyError(f"--out {out} already holds a sweep ({results_path(out).name}); "
                          f"add --resume to finish it, or choose another --out")
    done, sessions, note = load_for_resume(out, plan)
    if note is not None:
        print(f"comply: {note}", file=sys.stderr)
    return done, sessions


def _start(eng: Engine, missing: list, out: Path) -> float:
    """Start ``eng`` (when there is something to run), then create ``out``: its start-up [s]."""
    t0 = time.perf_counter()
    try:
        if missing:
            eng.start()  # Ray not installed, an address that does not answer: nothing written
        startup_s = time.perf_counter() - t0
        ensure_folder(out)
    except BaseException:  # Ctrl-C while starting too: stop what started
        eng.close(abort=True)
        raise
    return startup_s


class _Stream:
    """The runs as they arrive: into ``done`` and this call's ``session``, ``results.json``
    rewritten every ``SAVE_EVERY_S`` (less often once writing takes more than a tenth)."""

    def __init__(self, plan, request, out: Path, done: dict, sessions: list, command: str):
        self.plan, self.request, self.out, self.command = plan, request, out, command
        self.done, self.sessions = done, sessions
        self.session: dict = {}
        self.t0 = time.perf_counter()  # before the engine starts: a session's wall time has it
        self._last_save, self._save_cost = self.t0, 0.0

    def open_session(self, eng: Engine, startup_s: float) -> None:
        self.session = {**eng.describe(), "runs": 0, "wall_s": 0.0, "busy_s": 0.0, "cpu_s": 0.0,
                        "startup_s": startup_s,
                        "started": datetime.now(timezone.utc).isoformat(timespec="seconds")}
        self.sessions.append(self.session)

    def add(self, result: dict) -> None:
        for r in result["runs"]:
            self.done[r["index"]] = r
        for key in ("busy_s", "cpu_s"):
            self.session[key] += float(result[key])
        self.session["runs"] += len(result["runs"])
        if time.perf_counter() - self._last_save >= max(SAVE_EVERY_S, 10.0 * self._save_cost):
            ts = time.perf_counter()
            self.write()
            self._save_cost = time.perf_counter() - ts
            self._last_save = time.perf_counter()

    def write(self) -> dict:
        if self.session:
            self.session["wall_s"] = time.perf_counter() - self.t0
        doc = document(self.plan, self.done, self.sessions, self.command, self.request.spec_path)
        save(self.out, doc)
        return doc


def _run(eng: Engine, stream: _Stream, batches: list[list], spec, scene: str, bar) -> bool:
    """Run ``batches`` on ``eng`` into ``stream``; True when Ctrl-C (or SIGTERM) stopped it."""
    with _sigterm_as_interrupt():
        try:
            for _i, result in eng.imap(run_batch, batches, common=(spec, scene)):
                stream.add(result)
                bar.update(len(result["runs"]))
            eng.close()
        except KeyboardInterrupt:
            eng.close(abort=True)
            return True
        except WorkerLost as exc:
            eng.close(abort=True)
            stream.write()
            raise _lost(exc, batches) from None
        except BaseException:
            eng.close(abort=True)
            stream.write()  # a bug in a worker loses no finished run
            raise
        finally:
            bar.close()
    return False


def run_sweep(request: SweepRequest, out: str | Path, engine: str = "local",
              workers: int | None = None, address: str | None = None, resume: bool = False,
              batch: int | None = None, command: str = "comply sweep",
              quiet: bool = False) -> SweepOutcome:
    """Run (or finish, with ``resume``) the sweep ``request`` into ``out`` (module docstring)."""
    spec = load_any_spec(request.spec_path)  # one compliant motion, or a chain of them
    plan = make_plan(request, spec_digest(request.spec_path))
    out = Path(out)
    done, sessions = _previous(out, plan, resume)
    eng = make_engine(engine, workers, address)
    batch_size(1, 1, batch)  # a bad --batch: before any engine starts
    missing = [p for p in plan.runs if p.index not in done]
    stream = _Stream(plan, request, out, done, sessions, command)
    startup_s = _start(eng, missing, out)
    if missing:
        stream.open_session(eng, startup_s)
    size = batch_size(len(missing), eng.cpus, batch)
    batches = [list(missing[i:i + size]) for i in range(0, len(missing), size)]
    bar = tqdm(total=len(plan.runs), initial=len(done), unit="run", desc=f"sweep ({eng.name})",
               disable=quiet or not missing, mininterval=0.5, dynamic_ncols=True,
               file=sys.stderr)
    interrupted = _run(eng, stream, batches, spec, request.scene, bar)
    doc = stream.write()
    if not interrupted:
        robustness_map(doc, out / "map.png")
        write_report(doc, out / "report.md")
    return SweepOutcome(doc, stream.session.get("runs", 0), interrupted, out)


__all__ = ["run_sweep", "SweepOutcome", "batch_size"]
