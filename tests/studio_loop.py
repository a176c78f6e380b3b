"""Driving a studio's loop from a test (``start_loop=False``): tick until a condition holds, or
for a span of simulated time."""

from __future__ import annotations

import time


def drive(studio, until, timeout_s: float = 30.0, dt: float = 1 / 60) -> None:
    """Tick ``studio`` until ``until()`` holds; TimeoutError after ``timeout_s`` of wall time."""
    deadline = time.monotonic() + timeout_s
    while not until():
        if time.monotonic() > deadline:
            raise TimeoutError("the studio did not get there")
        studio.tick(dt)
        time.sleep(0.001)


def run_for(studio, seconds: float, dt: float = 1 / 60) -> None:
    """Tick ``studio`` until ``seconds`` of simulated time have passed."""
    t0 = studio.world.time
    while studio.world.time - t0 < seconds:
        studio.tick(dt)
