"""The human-like teacher (scenes/human_teacher.py): seeded, imperfect in the ways a person is,
blind to the ground-truth goal, and honest about its failures in the meta."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import run_comply
from learner.formats.session import load_session
from scenes.human_teacher import HumanParams, draw_plan, human_demonstration
from scenes.teacher import TeacherError, scripted_batch
from scenes.world import build_world


@pytest.fixture(scope="module")
def valley():
    return build_world("valley")


@pytest.fixture(scope="module")
def demo(valley):
    return human_demonstration(valley, np.random.default_rng([7, 3]), side=1, failure=None)


def _speed(demo) -> np.ndarray:
    return np.r_[0.0, np.linalg.norm(np.diff(demo.x, axis=0), axis=1) / np.diff(demo.t)]


def test_the_same_seed_gives_the_same_demonstration_and_another_seed_another(valley):
    a = human_demonstration(valley, np.random.default_rng(11), side=-1)
    b = human_demonstration(valley, np.random.default_rng(11), side=-1)
    c = human_demonstration(valley, np.random.default_rng(12), side=-1)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.f, b.f) and a.meta == b.meta
    assert a.n_samples != c.n_samples or not np.allclose(a.x, c.x)
    assert a.meta["aim_error_deg"] != c.meta["aim_error_deg"]


def test_the_aim_error_is_drawn_per_demonstration_with_the_given_rms():
    rng = np.random.default_rng(0)
    errors = np.array([draw_plan(rng, 6.0, HumanParams(), None).aim_error_deg
                       for _ in range(2000)])
    assert np.sqrt(np.mean(errors ** 2)) == pytest.approx(6.0, rel=0.05)
    assert errors.std() > 2.0  # a distribution, not a constant tilt


def test_a_demonstration_rests_pushing_at_the_bottom_then_lifts_off(valley, demo):
    m = demo.meta
    assert m["teacher"] == "human" and m["reached_goal"] and not m["failed"]
    t, f = demo.t, np.linalg.norm(demo.f, axis=1)
    rest = (t >= m["phases"]["rest"]) & (t < m["phases"]["release"])
    assert t[rest][-1] - t[rest][0] >= 1.0  # 1-4 s
    assert np.all(_speed(demo)[rest] < 0.005) and np.all(f[rest] > 2.0)  # still, pushing
    assert valley.scene.goal_distance(demo.x[rest][-1]) < valley.scene.tolerance
    after = t >= m["phases"]["after"]
    assert np.all(f[after] < 0.5) and not demo.contact[after].any()  # lifted off
    assert demo.x[-1, 2] > demo.x[rest][-1, 2] + 0.015


def test_a_hesitation_mid_slide_shows_in_the_speed(demo):
    t0, t1 = demo.meta["hesitation"]
    t_touch = demo.meta["touch_time"]
    v, t = _speed(demo), demo.t
    before = v[(t >= t_touch) & (t < t0)]
    pause = v[(t >= t0 + 0.15) & (t < t1)]  # the tool coasts to a stop first
    after = v[(t >= t1) & (t < demo.meta["phases"]["rest"])]
    assert pause.min() < 0.2 * np.median(before)
    assert after.max() > 3 * pause.min()  # the slide resumes


def test_the_speed_varies_within_a_demonstration(demo):
    v = _speed(demo)[(demo.t > 0.5) & (demo.t < demo.meta["touch_time"])]  # the approach
    assert v.max() > 1.5 * v.min() + 0.005


def test_the_hand_trembles_at_8_to_12_hz(demo):
    m = demo.meta
    t = demo.t
    rest = (t >= m["phases"]["rest"]) & (t < m["phases"]["release"])
    a = demo.channels["anchor"][rest]
    a = a - a.mean(axis=0)
    spectrum = np.abs(np.fft.rfft(a, axis=0)).sum(axis=1)
    freqs = np.fft.rfftfreq(a.shape[0], d=0.01)
    peak = freqs[1:][np.argmax(spectrum[1:])]
    assert 8.0 <= peak <= 12.0
    assert np.ptp(a, axis=0).max() < 1.0e-3  # small: a fraction of a millimetre


@pytest.mark.parametrize("mode", ["stuck_on_wall", "beside_opening", "gave_up"])
def test_a_failed_demonstration_is_flagged_in_its_meta(valley, mode):
    demo = human_demonstration(valley, np.random.default_rng(9), side=1, failure=mode)
    m = demo.meta
    assert m["failed"] and m["failure"] == m["failed_why"] == mode
    assert not m["reached_goal"]
    assert demo.contact.any()
    end = demo.x[np.flatnonzero(demo.contact)[-1]]
    assert valley.scene.goal_distance(end) > 0.01


def test_the_teacher_never_reads_the_goal(valley):
    """The same demonstration in a world whose registry puts the goal elsewhere: the hand moves
    exactly the same (it decides it has arrived from what it feels)."""
    elsewhere = dataclasses.replace(valley.scene, goal=valley.scene.goal + [0.3, 0.3, 0.3])
    moved = dataclasses.replace(valley, scene=elsewhere)
    a = human_demonstration(valley, np.random.default_rng(5), side=-1, failure=None)
    b = human_demonstration(moved, np.random.default_rng(5), side=-1, failure=None)
    assert np.array_equal(a.x, b.x)
    assert a.meta["reached_goal"] and not b.meta["reached_goal"]  # judged afterwards only


def test_a_batch_by_the_human_teacher_and_bad_settings(valley):
    demos = scripted_batch(valley, 2, seed=1, teacher="human")
    assert [d.meta["teacher"] for d in demos] == ["human", "human"]
    assert [d.meta["side"] for d in demos] == [1, -1]
    with pytest.raises(TeacherError, match="teacher"):
        scripted_batch(valley, 1, teacher="robot")
    with pytest.raises(TeacherError, match="failure"):
        human_demonstration(valley, np.random.default_rng(0), failure="fell asleep")


def test_comply_teach_with_the_human_teacher_writes_its_parameters(tmp_path):
    out = tmp_path / "human"
    r = run_comply("teach", "--scene", "funnel", "--scripted", "2", "--out", out, "--seed", "4",
                   "--teacher", "human")
    assert r.returncode == 0, r.stderr
    session = load_session(out)
    assert session.meta["teacher"] == "human"
    for d in session.demonstrations:
        assert {"aim_error_deg", "failed", "failure", "human"} <= set(d.meta)


def _drift_deg(info, demo) -> float:
    """How far the in-contact path drifts from straight across the valley [deg]."""
    c = np.flatnonzero(demo.contact)
    dx = demo.x[c[-1]] - demo.x[c[0]]
    region = info.start_region
    return float(np.degrees(np.arctan2(abs(dx @ region.v_dir), abs(dx @ region.u_dir))))


def test_an_indirect_demonstration_drifts_at_least_the_minimum_angle(valley):
    """Issue 19: the drift for drift_s alone left this path 12.5° from a direct slide; the
    teacher keeps drifting until it is at least min_drift_deg (20°) off, and a direct slide
    is the same with either setting."""
    def run(style, **kw):
        return human_demonstration(valley, np.random.default_rng([19, 0]), style=style,
                                   failure=None, params=HumanParams(**kw))
    assert _drift_deg(valley.scene, run("indirect", min_drift_deg=0.0)) < 15.0
    drifted = run("indirect")
    assert _drift_deg(valley.scene, drifted) >= HumanParams().min_drift_deg
    assert drifted.meta["reached_goal"]
    a, b = run("direct"), run("direct", min_drift_deg=0.0)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.f, b.f)
