"""A multi-phase spec replayed as a chain (issue 21): one phase's impedance after the other, each
moving on by the learned transition rule on what the robot measures.

:class:`ChainReplayRun` is a :class:`scenes.replay.ReplayRun` (the same start by IK, the same
Eq. 8/12 controller, the same judge) whose controller changes with the phase. Every 10 ms tick
it steps the physics and hands the measurements a robot has (the tared wrist force and the tool
tip's position from the joint encoders through the kinematics, with the time stamp) to the
chain's forward algorithm (:class:`learner.phases.transition.PhaseTracker`); the current phase
ends when its rule fires (:class:`learner.phases.transition.Transition`: the forward
probability of the phase's end over its threshold for its dwell) or when the phase's motion has
settled (the replay's stopping rule: still for 0.5 s with the push at its limit). The next
phase's controller then starts where the tool is: its target x* from the tip (Eq. 12), holding
the start's orientation. The simulator's state, its contact flag and the clock never decide a
switch. The run ends when the last phase has settled, or at ``max_duration`` (by default the
phases' travel at the slowest phase's speed, twice, plus 3 s each, at most a single replay's
:data:`scenes.replay.MAX_DURATION_S`).

The result is a :class:`scenes.replay.ReplayResult` with ``phase`` (the 1-based phase the run
ended in), ``n_phases`` and ``switches`` (each switch's time [s], the phase it left and the rule
that fired: ``"forward"`` or ``"settled"``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from learner.phases.transition import PhaseTracker

from .replay import MAX_DURATION_S, ReplayResult, ReplayRun, make_controller
from .sim import Simulator
from .world import World

#: ``rules`` of a run: the learned rule with the settle fallback (what a chain spec says), or
#: one of them alone (for measurement, docs/method.md)
RULE_SETS = ("forward-or-settled", "settled", "forward")


class ChainReplayRun(ReplayRun):
    """``chain`` (a :class:`learner.LearnedChain`) replayed from ``start`` (module docstring);
    ``rules``: :data:`RULE_SETS` (default the chain's own). The other arguments are
    :class:`~scenes.replay.ReplayRun`'s."""

    def __init__(self, world: World, chain, start, max_duration: float | None = None,
                 sim: Simulator | None = None, start_rpy_deg=None, params=None,
                 rules: str = "forward-or-settled"):
        if rules not in RULE_SETS:
            raise ValueError(f"rules: expected one of {RULE_SETS}, got {rules!r}")
        first = chain.phases[0].spec
        if max_duration is None:
            travel = float(np.linalg.norm(world.scene.goal - np.asarray(start, dtype=float)))
            slowest = max(min(p.spec.speed for p in chain.phases), 1e-3)
            max_duration = min(MAX_DURATION_S, chain.n_phases * (2.0 * travel / slowest + 3.0))
        super().__init__(world, first, start, None, max_duration, sim, start_rpy_deg, params)
        self.chain = chain
        self.rules = rules
        self.phase = 0
        self.tracker = PhaseTracker(chain.model)
        self.switches: list[dict] = []
        self._params = params
        self._R_hold = self.controller.R_hold

    @property
    def last_phase(self) -> bool:
        return self.phase == self.chain.n_phases - 1

    @property
    def done(self) -> bool:
        return (self.settled and self.last_phase) or self.sim.t >= self.max_duration

    def tick(self) -> None:
        super().tick()  # physics, the trail, the current phase's stopping rule
        sim = self.sim
        self.tracker.update(sim.t, sim.tip_position(), sim.sensor_wrench()[0])
        if self.last_phase:
            return
        rule = None
        transition = self.chain.phases[self.phase].transition
        if self.rules != "settled" and self.tracker.ended(self.phase, transition, sim.t):
            rule = "forward"
        elif self.rules != "forward" and self.settled:
            rule = "settled"
        if rule is not None:
            self._switch(rule)

    def _switch(self, rule: str) -> None:
        """On to the next phase: its controller from where the tool is now."""
        self.switches.append({"t": round(self.sim.t, 3), "from_phase": self.phase + 1,
                              "rule": rule})
        self.phase += 1
        spec = self.chain.phases[self.phase].spec
        self.controller = make_controller(spec, None, self._R_hold, self._params)
        self.sim.set_controller(self.controller)
        self._still = 0.0
        self.settled = False

    def result(self) -> ReplayResult:
        return replace(super().result(), phase=self.phase + 1, n_phases=self.chain.n_phases,
                       switches=tuple(self.switches))


def run_chain_replay(world: World, chain, start, max_duration: float | None = None,
                     start_rpy_deg=None, params=None,
                     rules: str = "forward-or-settled") -> ReplayResult:
    """Replay ``chain`` from ``start`` (3,) [m] to its end (module docstring)."""
    run = ChainReplayRun(world, chain, start, max_duration, start_rpy_deg=start_rpy_deg,
                         params=params, rules=rules)
    while not run.done:
        run.tick()
    return run.result()


def replay_any(world: World, spec, start, baseline: str | None = None, **kwargs) -> ReplayResult:
    """:func:`scenes.replay.run_replay` for a single-phase spec, :func:`run_chain_replay` for a
    chain (a chain has no baselines: they belong to one compliant motion)."""
    from .replay import run_replay
    if getattr(spec, "phases", None) is None:
        return run_replay(world, spec, start, baseline=baseline, **kwargs)
    if baseline is not None:
        from learner.errors import ComplyError
        raise ComplyError(f"baseline {baseline!r}: not for a multi-phase spec (replay one of "
                          "its phases for that)")
    return run_chain_replay(world, spec, start, **kwargs)


__all__ = ["ChainReplayRun", "run_chain_replay", "replay_any", "RULE_SETS"]
