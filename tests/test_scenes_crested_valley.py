"""The crested valley, the scene where the axis count matters: the scripted teacher holds the
tool along the valley and the learner (force segmentation) finds one compliant axis across it;
that spec stays on the crest where K = k d dᵀ along the same d runs out to a stop."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from scenes.measure_axis_scene import (CONTROLLERS, bench_section, controller_specs,
                                       format_report, learned_specs, rate, teach)
from scenes.registry import SCENES
from scenes.replay import run_replay
from scenes.teacher import scripted_batch, scripted_demonstration
from scenes.teacher_hand import followed
from scenes.world import build_world

NAME = "crested-valley"


@pytest.fixture(scope="module")
def world():
    return build_world(NAME)


@pytest.fixture(scope="module")
def specs(world):
    demos = scripted_batch(world, 8, seed=0)  # x sides alternate; the teacher holds y
    assert all(d.meta["reached_goal"] for d in demos)
    return [s for _i, s, _why in learned_specs(demos, 2)]


def test_the_registry_publishes_the_runouts_beyond_the_goal_and_the_held_direction(world):
    info = world.scene
    d = info.to_dict()
    assert d["expected_compliant_axes"] == 1 and d["teacher_holds"] == [0.0, 1.0, 0.0]
    assert len(d["runout"]) == 2
    for p in info.runout:  # one stop at each end, clear of the goal's tolerance
        assert info.goal_distance(p) > info.tolerance + 0.004
    assert info.runout[0][1] == pytest.approx(-info.runout[1][1])
    assert info.friction == SCENES[NAME].params["friction"] == 0.1


def test_the_hand_follows_the_tool_everywhere_but_along_the_held_direction(world):
    offset = np.array([0.01, 0.02, 0.0])
    assert SCENES["valley"].teacher_holds is None
    assert followed(None, offset) is offset  # the other scenes: unchanged
    assert np.allclose(followed(world.scene.teacher_holds, offset), [0.01, 0.0, 0.0])


def test_a_teacher_who_follows_the_tool_along_the_valley_runs_out_to_a_stop(world):
    free = dataclasses.replace(world, scene=dataclasses.replace(world.scene, teacher_holds=None))
    start = world.scene.start_region.center + [0.03, 0.008, 0.03]
    demo = scripted_demonstration(free, np.random.default_rng(0), start=start)
    assert not demo.meta["reached_goal"]
    assert np.linalg.norm(world.scene.runout - demo.x[-1], axis=1).min() < 0.006


@pytest.mark.xfail(strict=True, reason="issue 19, open: θ⊥ (15.0 on the first batch, threshold "
                   "21.8) counts two axes on the crested valley; a fix shows as a pass")
def test_the_scripted_teachers_batches_learn_one_axis_across_the_valley(world, specs):
    assert len(specs) == 2
    for spec in specs:  # learned from t, x, f only (force segmentation)
        assert spec.n_compliant_axes == 1
        assert abs(spec.compliant_axes[0] @ [1.0, 0, 0]) > 0.95
        assert spec.direction @ world.scene.expected_direction > np.cos(np.deg2rad(8.0))


def test_the_learned_axis_stays_on_the_crest_where_k_ddt_runs_out_to_a_stop(world, specs):
    r = world.scene.start_region
    for spec, (a, b) in zip(specs, ((0.5, 0.75), (-0.5, -0.75))):
        start = r.center + a * r.half_u * r.u_dir + b * r.half_v * r.v_dir + 0.035 * r.axis
        made = controller_specs(spec)
        learned = run_replay(world, made["learned"][0], start)
        free = run_replay(world, made["ddT"][0], start)
        assert learned.success, learned.to_dict()
        assert not free.success
        assert np.linalg.norm(world.scene.runout - free.final_position, axis=1).min() < 0.006


def test_a_set_of_demonstrations_reads_back_from_the_cache_as_simulated(tmp_path):
    first = teach(NAME, "scripted", 1, seed=3, cache_dir=tmp_path)
    assert len(list(tmp_path.glob("*.npz"))) == 1
    again = teach(NAME, "scripted", 1, seed=3, cache_dir=tmp_path)
    assert np.array_equal(first[0].x, again[0].x) and np.array_equal(first[0].f, again[0].f)
    assert again[0].meta["reached_goal"] == first[0].meta["reached_goal"]
    assert again[0].contact is None  # what was kept is what a robot records


def test_rates_carry_wilson_intervals_and_the_bench_section_its_two_controllers():
    r = rate(9, 10)
    assert r["success_rate"] == 0.9 and r["ci95"] == pytest.approx([0.5958, 0.9821], abs=1e-4)
    assert rate(0, 0)["ci95"] is None
    result = {"scene": NAME, "teacher": "human", "friction": 0.1, "n_demonstrations": 8,
              "seed": 0, "reached_goal": 7, "starts": 4, "grid": 2, "refused": [], "specs": [],
              **{name: {**rate(k, 4), "ran_out": 0} for k, name in enumerate(CONTROLLERS)}}
    section = bench_section(result)
    assert set(section) == {"scene", "learned", "ddT"}
    assert section["learned"]["success_rate"] == 0.0 and section["ddT"]["success"] == 1
    assert "ddT" in format_report(result)
