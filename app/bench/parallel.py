"""Spread tasks over worker processes (spawn-safe) with a progress bar.

Workers are started with the ``spawn`` method (the same on Linux, macOS and Windows): a task is a
picklable object and the function a module-level one. Results come back in the order of the
tasks, whichever worker ran them. ``workers=1`` runs in this process (tests, debugging).
"""

from __future__ import annotations

import multiprocessing as mp
from typing import Callable, Iterable, Sequence, TypeVar

from tqdm import tqdm

T = TypeVar("T")
R = TypeVar("R")

_POOL: dict = {}


def _pool(workers: int):
    pool = _POOL.get(workers)
    if pool is None:
        pool = mp.get_context("spawn").Pool(workers)
        _POOL[workers] = pool
    return pool


def shutdown(terminate: bool = False) -> None:
    """Close the worker pools this process started (``terminate``: without waiting for their
    tasks, after an error or Ctrl-C)."""
    for pool in _POOL.values():
        if terminate:
            pool.terminate()
        else:
            pool.close()
        pool.join()
    _POOL.clear()


def run_all(fn: Callable[[T], R], tasks: Sequence[T], workers: int, desc: str,
            quiet: bool = False) -> list[R]:
    """``[fn(t) for t in tasks]`` over ``workers`` processes, in task order."""
    tasks = list(tasks)
    bar = tqdm(total=len(tasks), desc=desc, unit="run", disable=quiet or not tasks, leave=False)
    try:
        if workers <= 1 or len(tasks) <= 1:
            out = []
            for t in tasks:
                out.append(fn(t))
                bar.update()
            return out
        out: list = [None] * len(tasks)
        it: Iterable = _pool(workers).imap_unordered(_indexed, [(fn, i, t) for i, t in
                                                                 enumerate(tasks)])
        for i, r in it:
            out[i] = r
            bar.update()
        return out
    finally:
        bar.close()


def _indexed(args):
    fn, i, t = args
    return i, fn(t)
