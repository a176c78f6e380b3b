"""Where a sweep's batches run: this machine's processes, or Ray (local or a cluster).

Both engines take the same batches (lists of :class:`~app.sweep.plan.RunParams`) and yield each
batch's result as it finishes, in whatever order they finish; the runner puts runs back in
order by their index. :meth:`Engine.close` with ``abort`` stops the workers at once (Ctrl-C):
what finished was already yielded.

- :class:`LocalEngine`: ``workers`` spawned processes (a ``ProcessPoolExecutor`` with the
  ``spawn`` method, as the bench's pool; at most ``4 ×`` workers batches queued; they ignore
  SIGINT so that Ctrl-C reaches only the runner, which terminates them; a worker that dies is
  :class:`WorkerLost`, never a hang); ``workers=1`` runs in this process.
- :class:`RayEngine`: Ray tasks, one per batch, at most ``4 ×`` the cluster's CPUs in flight;
  the spec travels once (``ray.put``). Without ``address`` it starts a local Ray for the run
  (``ray.init(num_cpus=workers)``) and stops it afterwards; with ``address`` it joins that
  cluster (``ray start --head`` on one machine, ``ray start --address=HEAD:PORT`` on the
  others) and ships this checkout's ``app``, ``scenes`` and ``learner`` packages to it, so the
  cluster runs the very code of the driver (its nodes need the dependencies installed).
  An address is first probed over TCP (refused: one line at once), then joined by a child
  process that is killed after ``CONNECT_TIMEOUT_S`` (``ray.init`` on a port that accepts but
  is not Ray waits for minutes and cannot be interrupted from a thread); only then does this
  process join.

Both engines' :meth:`Engine.start` return once their workers have loaded the simulation
(:func:`app.sweep.worker.warm`), so a sweep's start-up time is the engine's and its workers'.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import signal
import socket
import subprocess
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable, Iterator, Sequence

from learner.errors import ComplyError

RAY_INSTALL_HINT = ("--engine ray needs Ray: pip install -e '.[ray]' (from a checkout) or "
                    "pip install 'ray>=2.60'")
CONNECT_TIMEOUT_S = 30.0  # [s] the longest a Ray cluster may take to accept us
PROBE_TIMEOUT_S = 5.0  # [s] the TCP probe of --address


class WorkerLost(ComplyError):
    """A worker process (or a Ray node) died under a batch: a crash of the simulator, the
    machine's memory. What finished is kept; ``--resume`` runs the rest again."""


class Engine:
    name = "engine"

    def __init__(self, workers: int):
        self.workers = int(workers)

    def start(self) -> None:
        """Get ready (start or join a cluster); a :class:`ComplyError` if it cannot."""

    @property
    def cpus(self) -> int:
        return self.workers

    def run(self, fn: Callable, common: tuple, batches: Sequence[list]) -> Iterator[Any]:
        """``fn(*common, batch)`` for every batch, yielded as each finishes."""
        raise NotImplementedError

    def close(self, abort: bool = False) -> None:
        """Release the workers; ``abort``: stop them without waiting."""

    def describe(self) -> dict:
        return {"engine": self.name, "workers": self.cpus}


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _lost(batch: list) -> WorkerLost:
    first, last = batch[0][0], batch[-1][0]
    return WorkerLost(f"a worker died while running runs {first}-{last} (a crash of the "
                      f"simulator, or out of memory); the finished runs are kept: run the same "
                      f"command with --resume to run the rest")


class LocalEngine(Engine):
    name = "local"

    def __init__(self, workers: int):
        super().__init__(workers)
        self._pool: ProcessPoolExecutor | None = None

    def start(self) -> None:
        if self.workers > 1:
            from .worker import warm
            self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn"),
                                             initializer=_ignore_sigint)
            list(self._pool.map(warm, [0.3] * self.workers))

    def run(self, fn, common, batches):
        if self._pool is None:
            for b in batches:
                yield fn(*common, b)
            return
        todo = list(batches)[::-1]
        pending: dict = {}
        while todo or pending:
            while todo and len(pending) < 4 * self.workers:
                b = todo.pop()
                pending[self._pool.submit(fn, *common, b)] = b
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                batch = pending.pop(fut)
                try:
                    yield fut.result()
                except BrokenProcessPool:
                    raise _lost(batch) from None

    def close(self, abort: bool = False) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if not abort:
            pool.shutdown(wait=True)
            return
        procs = list(getattr(pool, "_processes", {}).values())  # 3.11 has no terminate_workers
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.terminate()
        for p in procs:
            p.join(5)


def parse_address(address: str) -> tuple[str, int] | None:
    """``(host, port)`` of ``HOST:PORT`` or ``ray://HOST:PORT``; None for ``auto``."""
    if address == "auto":
        return None
    rest = address.removeprefix("ray://")
    host, sep, port = rest.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ComplyError(f"--address: expected HOST:PORT (e.g. 127.0.0.1:6379), ray://HOST:PORT "
                          f"or auto, got {address!r}")
    return host.strip("[]"), int(port)


class RayEngine(Engine):
    name = "ray"

    def __init__(self, workers: int, address: str | None = None):
        super().__init__(workers)
        self.address = address
        self._ray = None
        self._pending: list = []
        self._cpus = workers

    @property
    def cpus(self) -> int:
        return self._cpus

    def start(self) -> None:
        try:
            import ray
        except ImportError:
            raise ComplyError(RAY_INSTALL_HINT) from None
        self._ray = ray
        quiet = dict(log_to_driver=False, logging_level=logging.ERROR)
        if self.address is None:
            try:
                ray.init(address="local", num_cpus=self.workers, include_dashboard=False,
                         object_store_memory=200 * 1024 ** 2, **quiet)
            except Exception as exc:  # noqa: BLE001 - Ray raises bare Exceptions here
                if ray.is_initialized():
                    ray.shutdown()
                first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
                raise ComplyError(f"--engine ray: could not start a local Ray ({first}); "
                                  f"--engine local needs no Ray") from None
        else:
            self._join(ray, quiet)
        self._cpus = max(1, int(ray.cluster_resources().get("CPU", self.workers)))
        from .worker import warm
        ray.get([ray.remote(num_cpus=1)(warm).remote(0.5) for _ in range(self._cpus)])

    def _join(self, ray, quiet: dict) -> None:
        hostport = parse_address(self.address)
        if hostport is not None:  # ray.init on a silent address waits for minutes: probe first
            try:
                socket.create_connection(hostport, timeout=PROBE_TIMEOUT_S).close()
            except OSError as exc:
                raise ComplyError(f"--address {self.address}: no Ray cluster answers there "
                                  f"({exc.strerror or exc}); start one with `ray start --head`")
        # ray.init on an address that accepts but never answers as Ray waits for minutes, and
        # cannot be stopped from a thread: try it first in a child process that can be killed
        probe = ("import logging, sys, ray; ray.init(address=sys.argv[1], log_to_driver=False, "
                 "logging_level=logging.ERROR); ray.shutdown()")
        try:
            r = subprocess.run([sys.executable, "-c", probe, self.address], capture_output=True,
                               text=True, timeout=CONNECT_TIMEOUT_S, stdin=subprocess.DEVNULL)
            why = None if r.returncode == 0 else (r.stderr.strip().splitlines() or ["failed"])[-1]
        except subprocess.TimeoutExpired:
            why = f"no answer within {CONNECT_TIMEOUT_S:g} s"
        if why is not None:
            raise ComplyError(f"--address {self.address}: could not join a Ray cluster there "
                              f"({why})")
        import app
        import learner
        import scenes
        ray.init(address=self.address, runtime_env={"py_modules": [app, scenes, learner]},
                 **quiet)

    def run(self, fn, common, batches):
        ray = self._ray
        remote = ray.remote(num_cpus=1, max_retries=0)(fn)
        common = tuple(ray.put(c) if i == 0 else c for i, c in enumerate(common))  # the spec
        todo = list(batches)[::-1]
        limit = 4 * self.cpus
        while todo or self._pending:
            while todo and len(self._pending) < limit:
                self._pending.append(remote.remote(*common, todo.pop()))
            done, self._pending = ray.wait(self._pending, num_returns=1)
            try:
                result = ray.get(done[0])
            except (ray.exceptions.WorkerCrashedError, ray.exceptions.NodeDiedError):
                raise WorkerLost("a Ray worker or node died under a batch; the finished runs "
                                 "are kept: run the same command with --resume to run the "
                                 "rest") from None
            yield result

    def close(self, abort: bool = False) -> None:
        ray, self._ray = self._ray, None
        if ray is None:
            return
        if abort:
            for ref in self._pending:
                try:
                    ray.cancel(ref, force=True)
                except Exception:  # noqa: BLE001 - already finished or gone
                    pass
        self._pending = []
        if ray.is_initialized():
            ray.shutdown()  # stops a Ray started for the run; leaves a cluster

    def describe(self) -> dict:
        return {**super().describe(), "address": self.address}


def make_engine(name: str, workers: int | None, address: str | None) -> Engine:
    """The engine ``name`` (``local`` | ``ray``); ``workers`` default: this machine's cores."""
    if workers is not None and workers < 1:
        raise ComplyError(f"--workers: expected at least 1, got {workers}")
    workers = workers or os.cpu_count() or 1
    if name == "local":
        if address is not None:
            raise ComplyError("--address: only --engine ray joins a cluster")
        return LocalEngine(workers)
    if name == "ray":
        if address is not None:
            parse_address(address)
        return RayEngine(workers, address)
    raise ComplyError(f"--engine: expected local or ray, got {name!r}")


__all__ = ["Engine", "LocalEngine", "RayEngine", "WorkerLost", "make_engine",
           "RAY_INSTALL_HINT"]
