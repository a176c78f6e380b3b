"""A chain replayed in simulation (issue 21): the phase changes when its learned rule fires on
the measured force and motion, or when its motion settles; the result names the phase it ended
in. One chain learned from the shared trough session, a few replays."""

from __future__ import annotations

from dataclasses import replace

import pytest

from learner import learn_phases
from learner.formats.session import load_session
from scenes.chain_replay import ChainReplayRun, run_chain_replay
from scenes.world import build_world

pytestmark = pytest.mark.slow
START = (0.54, 0.06, 0.19)


@pytest.fixture(scope="module")
def chain(trough_session):
    return learn_phases(load_session(trough_session).kept_demonstrations, "auto")


def test_the_chain_moves_on_by_its_learned_rule_and_reaches_the_goal(chain):
    r = run_chain_replay(build_world("trough-notch"), chain, START)
    assert r.success and r.phase == 2 and r.n_phases == 2
    assert [s["rule"] for s in r.switches] == ["forward"]
    assert r.to_dict()["phase"] == 2


def test_the_settle_rule_alone_moves_on_later_and_a_forward_rule_that_never_fires_stays(chain):
    world = build_world("trough-notch")
    forward = run_chain_replay(world, chain, START)
    settled = run_chain_replay(world, chain, START, rules="settled")
    assert settled.success and settled.switches[0]["rule"] == "settled"
    assert settled.switches[0]["t"] > forward.switches[0]["t"]
    never = replace(chain.phases[0].transition, probability=1.0, dwell_s=9.0)  # unreachable
    stuck = replace(chain, phases=(replace(chain.phases[0], transition=never),
                                   chain.phases[1]))
    run = ChainReplayRun(world, stuck, START, max_duration=6.0, rules="forward")
    while not run.done:
        run.tick()
    r = run.result()
    assert r.phase == 1 and not r.switches and not r.success  # it says where it stopped
