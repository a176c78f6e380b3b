"""A spec says when it is doubtful: every check fires on a case built to be wrong, and a good
batch has no warning ("a wrong spec without a warning is a bug")."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import run_comply
from learner import Demonstration, LearnedSpec, LearningError, learn
from learner.checks import (direction_against_force, direction_away_from_motion,
                            direction_spread, ends_apart, no_compliant_motion, one_line,
                            one_sided,
                            speed_too_small)
from learner.errors import FileFormatError
from learner.evaluation import direction_error_deg
from learner.formats.io import save_demonstration
from learner.segmentation import contact_phase
from learner.synthetic import funnel_demo, valley_demo

DOWN = np.array([0.0, 0.0, -1.0])


def _funnel(seed=0, **options):
    """Four demonstrations, one per quadrant of the opening."""
    rng = np.random.default_rng(seed)
    return [funnel_demo(rng, azimuth=(q + rng.uniform(0.1, 0.9)) * np.pi / 2, name=f"f{q}",
                        **options) for q in range(4)]


def _valley(seed=0, sides=(1, -1, 1, -1), **options):
    rng = np.random.default_rng(seed)
    return [valley_demo(rng, side=s, name=f"v{i}", **options) for i, s in enumerate(sides)]


def _air(name="air"):
    t = np.arange(100) * 0.01
    return Demonstration(t, np.zeros((100, 3)), np.full((100, 3), 0.1), name=name)


def _has(spec, start):
    return [w for w in spec.warnings if w.startswith(start)]


# ---------------------------------------------------------------- each check, known answers

def test_speed_check_compares_travel_time_with_the_replay_budget():
    assert speed_too_small(0.01, 0.05) == []  # 5 s
    (w,) = speed_too_small(0.001, 0.05, "given")  # 50 s
    assert "given v_des = 1 mm/s needs 50 s" in w and "15 s" in w


def test_ends_check_names_the_demonstration_that_stopped_short():
    ends = np.array([[0, 0, 0.0], [0.1, 0, 0.0], [0, 0.05, 0.03]])
    (w,) = ends_apart(DOWN, ends, ["a", "b", "c"])
    assert w.startswith("ends: c ended 26 mm short")  # 30 mm, less tan(5°) · 50 mm sideways
    # 10 cm apart along the bottom line with d 3° off: not a shortfall
    tilted = np.array([0.0, np.sin(np.radians(3)), -np.cos(np.radians(3))])
    assert ends_apart(tilted, ends[:2] + [[0, 0, 0], [0, 0.1, 0]], ["a", "b"]) == []


def test_compliance_check_all_or_some():
    v = np.array([[0, 0, -1.0], [0.5, 0, -1.0]])
    assert no_compliant_motion(v, np.zeros((2, 3)), ["a", "b"])[0].startswith(
        "no compliant motion seen")
    (w,) = no_compliant_motion(v, np.array([[0, 0, 0], [0.5, 0, 0]]), ["a", "b"])
    assert w.startswith("no compliant motion in a:")
    assert no_compliant_motion(v, np.array([[0.3, 0, 0], [0.5, 0, 0]]), ["a", "b"]) == []


def test_direction_checks_against_force_and_motion():
    f_hat = np.array([[0, 0, -1.0], [0, 0.1, -1.0]])
    assert direction_against_force(DOWN, f_hat) == []
    assert "against the mean force" in direction_against_force(-DOWN, f_hat)[0]
    side = np.array([np.sin(np.radians(40)), 0, -np.cos(np.radians(40))])
    assert "40° from the mean force" in direction_against_force(side, f_hat)[0]
    v = np.array([[0.1, 0, -0.1], [-0.1, 0, -0.1]])
    assert direction_away_from_motion(DOWN, v) == []
    assert direction_away_from_motion(np.array([0, 1.0, 0]), v)[0].startswith("d points away")


def test_spread_check_uses_the_standard_error_of_the_mean_direction():
    def fan(deg):
        a = np.radians(deg)
        return np.array([[np.sin(a), 0, -np.cos(a)], [-np.sin(a), 0, -np.cos(a)],
                         [0, np.sin(a), -np.cos(a)], [0, -np.sin(a), -np.cos(a)]])
    assert direction_spread(fan(45)) == []  # 45° rms / sqrt(4) = 22.5°
    assert "spread 55° (rms)" in direction_spread(fan(55))[0]  # 27.5°


def test_one_sided_check():
    v = np.tile([0.0, 0.0, -0.1], (4, 1))
    one_side = np.array([[0, -0.1, 0], [0.02, -0.1, 0], [-0.03, -0.08, 0], [0, -0.05, 0]])
    assert one_sided(one_side, v)[0].startswith("one-sided batch")
    both = one_side * [[1], [-1], [1], [-1]]
    assert one_sided(both, v) == []


# ------------------------------------------------------- end to end: learn() says it itself

@pytest.mark.parametrize("fixture", ["valley_direct", "valley_indirect", "funnel_all_around"])
def test_a_good_batch_has_no_warning(fixture, request):
    spec = learn(request.getfixturevalue(fixture))
    assert spec.warnings == ()
    assert learn(_funnel(3)).warnings == ()


@pytest.mark.parametrize("make", [_funnel, _valley])
def test_aiming_at_the_goal_warns_no_compliant_motion(make):
    """Issue 11: a teacher who pushes along the tool's own motion shows no compliance."""
    spec = learn(make(1, aim=1.0))
    assert spec.n_compliant_axes == 0  # wrong: the fixture needs compliance
    assert _has(spec, "no compliant motion seen")


def test_aiming_at_the_goal_in_some_demonstrations_names_them():
    demos = _valley(2)[:2] + _valley(3, aim=1.0, noise_deg=1.0)[2:]
    spec = learn(demos)
    (w,) = _has(spec, "no compliant motion in")
    assert "v2" in w and "v3" in w and "v0" not in w


def test_moving_against_the_force_warns():
    """The tool slid up the wall while the teacher pushed down (pulled back in contact)."""
    demos = []
    for d in _valley(4):
        x = d.x.copy()
        phase = contact_phase(d)
        x[phase] = x[phase][::-1]
        demos.append(Demonstration(d.t, x, d.f, name=d.name))
    spec = learn(demos)
    assert direction_error_deg(spec.direction, DOWN) > 90
    assert _has(spec, "d points against the mean force")


def test_eq_6_as_printed_pointing_sideways_warns():
    """Where ``paper`` errs by tens of degrees the spec says d is not where the teacher pushed."""
    rng = np.random.default_rng(7)
    demos = [valley_demo(rng, side=1 if i % 2 else -1) for i in range(40)]
    for i in range(0, 40, 4):
        spec = learn(demos[i:i + 4], estimator="paper")
        if direction_error_deg(spec.direction, DOWN) > 25:
            assert _has(spec, "d is"), spec.warnings


def test_d_away_from_every_motion_warns():
    """v_f all point down while every demonstration moves up and sideways (v̄ · f̂ > 0 is
    impossible then, so build the Eq. 1-3 inputs directly): d leads where none went."""
    v = np.array([[0.1, 0, 0.01], [-0.1, 0, 0.01]])
    assert direction_away_from_motion(DOWN, v)


def test_a_wide_spread_of_v_f_warns():
    """Forces tilted 60° about each slide's own direction, alternately either way: the v_f fan
    out 60° (rms) across the compliant motions, which no lean with the slide explains: about
    30° of standard error for four."""
    from scipy.spatial.transform import Rotation

    demos = []
    for i, d in enumerate(_funnel(5)):
        phi = d.meta["azimuth"]
        R = Rotation.from_rotvec(np.radians(60) * np.array([np.cos(phi), np.sin(phi), 0.0])
                                 * (-1) ** i).as_matrix()
        demos.append(Demonstration(d.t, d.x, d.f @ R.T, name=d.name))
    assert _has(learn(demos), "d is uncertain")
    assert not _has(learn(_funnel(5)), "d is uncertain")


@pytest.mark.parametrize("make, limit_deg", [(_funnel, 15), (_valley, 8)])
def test_forces_on_the_friction_cone_of_a_balanced_batch_do_not_warn(make, limit_deg):
    """Issue 19: a wrist that reads the force on the wall (on its friction cone, 31° from the
    push on a 45° wall at μ 0.25) leans every slide's force away from the bottom, the opposite
    way on opposite sides. A balanced batch cancels it (the funnel's quadrants only roughly):
    d stays within a few degrees, and neither "d is uncertain" (the lean is taken out of the
    spread) nor "one-sided batch" (the compliant motions are compared perpendicular to d) may
    fire (before issue 19 "d is uncertain" fired on 6 of these 8 batches, "one-sided" on 2)."""
    for seed in range(4):
        spec = learn(make(seed, mu=0.25))
        assert direction_error_deg(spec.direction, DOWN) < limit_deg
        assert spec.warnings == (), spec.warnings


def test_a_one_sided_batch_warns():
    spec = learn(_valley(6, sides=(1, 1, 1, 1)))
    assert _has(spec, "one-sided batch")
    assert not _has(learn(_valley(6)), "one-sided batch")


def test_one_line_check_known_answers():
    c2 = np.array([1.0, 0, 0])
    ends = np.array([[0.003, 0.05, 0.0], [-0.004, -0.04, 0.0], [0.0, 0.01, 0.0]])
    (w,) = one_line(ends, 1, c2)
    assert w.startswith("one line of approach: the 3 demonstrations ended within 7 mm")
    assert one_line(ends, 2, c2) == [] and one_line(ends, 0, c2) == []
    assert one_line(ends + [[0.01, 0, 0], [0, 0, 0], [0, 0, 0]], 1, c2) == []  # 14 mm apart
    assert one_line(ends[:1], 1, c2)[0].startswith("one line of approach: one demonstration")


def test_a_funnel_approached_along_one_diameter_warns():
    """Issue 19: the one-axis specs that failed on the bench were tilted funnels approached
    along one line; a valley approached from starts spread along it is not warned."""
    rng = np.random.default_rng(21)
    demos = [funnel_demo(rng, azimuth=a, name=f"f{i}")
             for i, a in enumerate((0.0, np.pi, 0.0, np.pi))]
    spec = learn(demos)
    assert spec.n_compliant_axes == 1 and _has(spec, "one line of approach")
    assert not _has(learn(_valley(6)), "one line of approach")


def test_a_one_sided_batch_with_two_axes_is_noted_not_warned():
    """Seen from one quadrant of a funnel, the spec has two compliant axes (K = k d dᵀ,
    compliant all around): the one-sidedness goes into the notes."""
    rng = np.random.default_rng(22)
    demos = [funnel_demo(rng, azimuth=a, name=f"f{i}")
             for i, a in enumerate(np.radians([0.0, 25.0, 50.0, 75.0]))]
    spec = learn(demos)
    assert spec.n_compliant_axes == 2
    assert not _has(spec, "one-sided batch")
    assert [n for n in spec.notes if n.startswith("one-sided batch")]


def test_a_demonstration_that_stopped_half_way_is_noted():
    """Named in the spec's notes, not its warnings: the specs of the bench's batches with such
    a demonstration all reached the goal (issue 19, docs/method.md)."""
    demos = _valley(8)
    d = demos[1]
    phase = contact_phase(d)
    half = (phase.start + phase.stop) // 2
    x = d.x.copy()
    x[half:] = x[half]  # stuck on the wall, still pushing
    demos[1] = Demonstration(d.t, x, d.f, name="stuck")
    spec = learn(demos)
    (w,) = [n for n in spec.notes if n.startswith("ends:")]
    assert "stuck" in w and "v0" not in w and not _has(spec, "ends:")


def test_a_tiny_speed_warns():
    assert _has(learn(_valley(9), v_des=1e-4), "speed: the given v_des")
    assert not _has(learn(_valley(9)), "speed")


def test_too_little_motion_warns_or_is_skipped():
    rng = np.random.default_rng(10)
    t = np.arange(300) * 0.01
    pressed = Demonstration(t, rng.normal(0, 5e-5, (300, 3)), np.tile([0, 0, -6.0], (300, 1)),
                            name="pressed")
    demos = _valley(10) + [pressed]
    (w,) = _has(learn(demos), "pressed: little motion in contact")
    spec = learn(demos, skip_unusable=True)
    assert spec.n_demonstrations == 4 and "pressed" not in spec.demonstrations
    assert _has(spec, "skipped pressed: the tool moved for")


def test_no_contact_fails_unless_skipped():
    demos = _valley(11) + [_air()]
    with pytest.raises(LearningError, match="air: no in-contact phase"):
        learn(demos)
    spec = learn(demos, skip_unusable=True)
    assert spec.n_demonstrations == 4
    assert _has(spec, "skipped air: no in-contact phase")
    with pytest.raises(LearningError, match="no usable demonstration: skipped air"):
        learn([_air()], skip_unusable=True)


# ------------------------------------------------------------------- the file and the CLI

def test_warnings_survive_json_and_old_specs_load(valley_direct):
    spec = learn(valley_direct, v_des=1e-4)
    data = json.loads(spec.to_json())
    assert data["warnings"] == list(spec.warnings) and data["warnings"]
    assert LearnedSpec.from_dict(data).warnings == spec.warnings
    del data["warnings"]
    assert LearnedSpec.from_dict(data).warnings == ()
    with pytest.raises(FileFormatError, match="s.json: warnings: expected a list of strings"):
        LearnedSpec.from_dict({**data, "warnings": "oops"}, source="s.json")


def test_comply_learn_prints_warnings_on_stderr_and_exits_0(tmp_path):
    paths = []
    for d in _valley(12) + [_air()]:
        paths.append(tmp_path / f"{d.name}.csv")
        save_demonstration(d, paths[-1])
    r = run_comply("learn", *paths)
    assert r.returncode == 2 and "air.csv: no in-contact phase" in r.stderr
    r = run_comply("learn", *paths, "--skip-unusable", "--v-des", "0.0001")
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 2 and all(line.startswith("comply: warning: ") for line in lines)
    assert "skipped" in lines[0] and "air.csv" in lines[0] and "v_des" in lines[1]
