"""Issue 19: K built with d stiff and the compliant axes perpendicular to it, and the axis count
θ⊥ computed in that plane (learner/perpendicular.py, learner/stiffness.py)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import run_comply
from learner import Demonstration, LearnedSpec, learn
from learner.errors import ComplyError, FileFormatError
from learner.evaluation import axis_error_deg, make_batches
from learner.perpendicular import DEFAULT_AXIS_THRESHOLD, perpendicular
from learner.stiffness import (perpendicular_frame, right_handed, stiff_subspace_angle_deg,
                               stiffness_matrix)
from learner.synthetic import funnel_demo, peg_demo, valley_demo

DOWN = np.array([0.0, 0.0, -1.0])
SESSIONS = Path(__file__).resolve().parent.parent / "sessions"


# ------------------------------------------------------------------ known answers of the maths

def test_perpendicular_frame_puts_d_last_and_the_largest_spread_first():
    d = np.array([0.0, 0.6, -0.8])
    moment = np.diag([4.0, 1.0, 9.0])  # most spread along z, which is mostly along d
    R, values = perpendicular_frame(d, moment)
    np.testing.assert_allclose(R[:, 2], d)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    # in the plane ⊥ d: x (4) and (0, 0.8, 0.6) (1·0.64 + 9·0.36 = 3.88)
    assert axis_error_deg(R[:, 0], [1, 0, 0]) < 1e-9
    assert axis_error_deg(R[:, 1], [0, 0.8, 0.6]) < 1e-9
    np.testing.assert_allclose(values, [4.0, 3.88])


def test_two_axes_give_k_d_dT_and_one_axis_k_c2_c2T_plus_d_dT():
    d = np.array([0.0, 0.6, -0.8])
    R, _ = perpendicular_frame(d, np.diag([4.0, 1.0, 9.0]))
    c2 = R[:, 1]
    np.testing.assert_allclose(stiffness_matrix(R, 2, 500), 500 * np.outer(d, d), atol=1e-12)
    np.testing.assert_allclose(stiffness_matrix(R, 1, 500),
                               500 * (np.outer(c2, c2) + np.outer(d, d)), atol=1e-12)
    np.testing.assert_allclose(stiffness_matrix(R, 0, 500), 500 * np.eye(3), atol=1e-12)


def test_stiff_subspace_angle_known_answers():
    d = np.array([0.0, 0.0, -1.0])
    assert stiff_subspace_angle_deg(500 * np.outer(d, d), d) == pytest.approx(0.0, abs=1e-6)
    tilted = np.array([np.sin(np.radians(25)), 0.0, -np.cos(np.radians(25))])
    assert stiff_subspace_angle_deg(500 * np.outer(tilted, tilted), d) == pytest.approx(25.0)
    assert stiff_subspace_angle_deg(np.diag([0, 500, 500.0]), [1.0, 0, 0]) == pytest.approx(90.0)
    assert stiff_subspace_angle_deg(500 * np.eye(3), d) == pytest.approx(0.0, abs=1e-6)


def test_theta_perp_is_the_uncentred_ratio_in_the_plane_perpendicular_to_d():
    """v_c (1, 0, 0.5) and (-1, 0, 0.5) and (0, ±0.5, 0.5): the parts along d = -z are left out,
    nothing is centred: μ = (1/2, 1/8) [per demonstration (1 + 1)/4, (0.25 + 0.25)/4]."""
    v_c = np.array([[1.0, 0, 0.5], [-1.0, 0, 0.5], [0, 0.5, 0.5], [0, -0.5, 0.5]])
    p = perpendicular(v_c, DOWN)
    np.testing.assert_allclose(p.eigenvalues, [0.5, 0.125])
    assert p.ratio == pytest.approx(4.0)
    assert axis_error_deg(p.rotation[:, 0], [1, 0, 0]) < 1e-9
    assert perpendicular(v_c[:2], DOWN).ratio == float("inf")  # one line: μ2 = 0


def test_a_batch_seen_from_one_side_keeps_its_compliance():
    """Four slides across the valley from one side: centring on μ_c (Eq. 7 as printed) leaves
    only their spread, θ⊥ keeps what they share: one axis, across."""
    rng = np.random.default_rng(3)
    demos = [valley_demo(rng, side=1, noise_deg=5) for _ in range(4)]
    spec = learn(demos)
    assert spec.axis_ratio > DEFAULT_AXIS_THRESHOLD and spec.n_compliant_axes == 1
    assert axis_error_deg(spec.compliant_axes[0], [0, 1, 0]) < 10


def test_a_demonstration_with_little_compliant_motion_cannot_add_a_second_axis():
    """The uncentred moment weighs each demonstration by its compliant motion squared: one push
    aimed nearly at the goal among three slides across the valley leaves one axis (unit vectors
    of P v_c, weighing all alike, called two in 12 of 20 such batches: docs/method.md)."""
    rng = np.random.default_rng(4)
    for _ in range(5):
        demos = [valley_demo(rng, side=1 if i % 2 else -1, noise_deg=5) for i in range(3)]
        spec = learn(demos + [valley_demo(rng, side=1, aim=0.95, noise_deg=5)])
        assert spec.n_compliant_axes == 1 and spec.axis_ratio > DEFAULT_AXIS_THRESHOLD


def test_paper_rule_is_eq_9_to_11_as_printed(valley_indirect):
    spec = learn(valley_indirect, stiffness="paper")
    R = right_handed(spec.eigenvectors_compliant)
    np.testing.assert_allclose(spec.rotation, R)
    np.testing.assert_allclose(spec.stiffness, stiffness_matrix(R, spec.n_compliant_axes, 500))
    assert spec.stiffness_rule == "paper"


def test_theta_still_decides_when_asked(valley_indirect):
    a = learn(valley_indirect, axis_count="theta", theta_threshold=1.0)
    assert a.n_compliant_axes == 1 and a.axis_count == "theta"
    b = learn(valley_indirect, axis_count="perpendicular", axis_threshold=1e6, theta_threshold=1.0)
    assert b.n_compliant_axes == 2 and np.isfinite(b.theta) and b.theta > 1.0


@pytest.mark.parametrize("bad", [{"stiffness": "stiff"}, {"axis_count": "guess"},
                                 {"axis_threshold": 0.5}, {"axis_threshold": float("nan")}])
def test_bad_rule_or_threshold_is_one_line(valley_direct, bad):
    with pytest.raises(ComplyError) as err:
        learn(valley_direct, **bad)
    assert "\n" not in str(err.value)


# ------------------------------------------------ every spec the default learner writes: d stiff

def _friction_valley(rng, side, style):
    return valley_demo(rng, side=side, style=style, mu=0.25)


def _batches():
    rng = np.random.default_rng(19)
    sides = (1, -1, 1, -1, 1, -1)
    out = {}
    for style in ("direct", "indirect"):
        demos = [valley_demo(rng, side=s, style=style, noise_deg=10) for s in sides]
        out[f"valley {style}"] = demos
        out[f"valley {style}, friction cone"] = [_friction_valley(rng, s, style) for s in sides]
    out["valley, one side"] = [valley_demo(rng, side=1, noise_deg=10) for _ in range(4)]
    out["funnel"] = [funnel_demo(rng, noise_deg=10) for _ in range(5)]
    out["funnel, friction cone"] = [funnel_demo(rng, mu=0.25) for _ in range(4)]
    out["aiming at the goal (no compliance)"] = [funnel_demo(rng, aim=1.0) for _ in range(4)]
    t = np.arange(200) * 0.01
    plunge = Demonstration(t, np.column_stack([0 * t, 0 * t, -0.03 * t]),
                           np.tile([0.0, 0.0, -5.0], (200, 1)), name="plunge")
    out["straight down (zero axes)"] = [plunge] * 3
    return out


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6])
def test_every_default_spec_is_stiff_along_d(n):
    """Synthetic batches of every kind, N = 1, 2, 3+, 0/1/2 axes: d within 1° of K's stiff
    subspace (the perpendicular rule; Eq. 9-11 as printed miss it by up to 77° on the bench's
    batches, docs/method.md)."""
    counts = set()
    for name, demos in _batches().items():
        spec = learn(demos[:n])
        counts.add(spec.n_compliant_axes)
        assert spec.stiffness_rule == "perpendicular"
        assert stiff_subspace_angle_deg(spec.stiffness, spec.direction) < 1.0, name
        again = LearnedSpec.from_dict(json.loads(spec.to_json()))
        assert stiff_subspace_angle_deg(again.stiffness, again.direction) < 1.0, name
    assert counts >= ({0, 1} if n == 1 else {0, 1, 2} if n >= 3 else {0, 1})


def test_the_shipped_sessions_learn_specs_stiff_along_d():
    from learner.formats.session import load_session
    for path in sorted(p for p in SESSIONS.iterdir() if (p / "session.json").exists()):
        demos = load_session(path).kept_demonstrations
        for batch in [demos] + make_batches(demos, 4):
            spec = learn(batch)
            assert stiff_subspace_angle_deg(spec.stiffness, spec.direction) < 1.0, path.name


def test_a_6d_spec_is_stiff_along_d_in_its_translational_half():
    rng = np.random.default_rng(14)
    demos = [peg_demo(rng, azimuth=a) for a in np.linspace(0, 2 * np.pi, 6, endpoint=False)]
    spec = learn(demos, dof=6)
    assert spec.dof == 6
    assert stiff_subspace_angle_deg(spec.stiffness, spec.direction) < 1.0


# ------------------------------------------------------------------------ the spec file's keys

def test_the_spec_records_which_rules_made_it_and_old_files_read_as_the_paper(valley_direct):
    spec = learn(valley_direct)
    data = json.loads(spec.to_json())
    assert data["stiffness_rule"] == "perpendicular" and data["axis_count"] == "perpendicular"
    assert data["axis_ratio"] == pytest.approx(spec.axis_ratio)
    assert data["axis_threshold"] == DEFAULT_AXIS_THRESHOLD
    assert data["theta"] == pytest.approx(spec.theta) and data["theta_threshold"] == 8.4
    for key in ("stiffness_rule", "axis_count", "axis_ratio", "axis_threshold",
                "eigenvalues_perpendicular"):
        del data[key]
    old = LearnedSpec.from_dict(data)
    assert old.stiffness_rule == "paper" and old.axis_count == "theta"
    np.testing.assert_allclose(old.stiffness, spec.stiffness)


def test_a_perpendicular_spec_whose_k_is_not_stiff_along_d_is_refused(valley_indirect):
    data = json.loads(learn(valley_indirect).to_json())
    tilted = np.array([np.sin(0.3), 0.0, -np.cos(0.3)])
    data["stiffness"] = (500 * np.outer(tilted, tilted)).tolist()
    data["compliant_axes"] = []
    with pytest.raises(FileFormatError, match="stiffness: expected d in the stiff subspace"):
        LearnedSpec.from_dict(data, source="s.json")
    data["stiffness_rule"] = "paper"  # Eq. 9-11 as printed make no such promise
    LearnedSpec.from_dict(data)
    for key, value in (("stiffness_rule", "soft"), ("axis_count", 3), ("axis_threshold", 0.2),
                       ("axis_ratio", "big")):
        bad = dict(data, **{key: value})
        with pytest.raises(FileFormatError, match=key):
            LearnedSpec.from_dict(bad, source="s.json")


# ----------------------------------------------------------------------------- command line

def test_comply_learn_stiffness_and_axis_count_options(valley_indirect, tmp_path):
    from learner.formats.session import save_session
    save_session(tmp_path / "s", {"name": "valley"}, valley_indirect)
    paper = json.loads(run_comply("learn", tmp_path / "s", "--json", "--stiffness",
                                  "paper").stdout)
    assert paper["stiffness_rule"] == "paper"
    default = run_comply("learn", tmp_path / "s")
    assert "theta_perp" in default.stdout and "theta (Eq. 7)" in default.stdout
    assert "compliant axes perpendicular to d" in default.stdout
    by_theta = json.loads(run_comply("learn", tmp_path / "s", "--json", "--axis-count", "theta",
                                     "--theta-threshold", "1").stdout)
    assert by_theta["axis_count"] == "theta" and by_theta["n_compliant_axes"] == 1
    r = run_comply("learn", tmp_path / "s", "--axis-threshold", "0")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "axis threshold" in r.stderr


def test_comply_calibrate_chooses_theta_perp_by_the_same_rule(rng, tmp_path):
    from learner.calibration import choose_threshold
    from learner.formats.session import save_session
    direct = [valley_demo(rng, side=1 if i % 2 else -1, style="direct") for i in range(16)]
    indirect = [valley_demo(rng, side=1 if i % 2 else -1, style="indirect") for i in range(16)]
    save_session(tmp_path / "d", {"name": "valley"}, direct)
    save_session(tmp_path / "i", {"name": "valley"}, indirect)
    r = run_comply("calibrate", "--one-axis", tmp_path / "d", "--two-axes", tmp_path / "i",
                   "--json")
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)["axis_ratio"]
    want = [learn(b).axis_ratio for b in make_batches(direct, 4)]
    np.testing.assert_allclose(res["one_axis"], want)
    again = choose_threshold(res["one_axis"], res["two_axes"])
    assert res["threshold"] == pytest.approx(again.threshold)
    assert res["separable"] == again.separable


def test_choose_threshold_takes_the_widest_best_gap_when_the_sets_overlap():
    from learner.calibration import choose_threshold
    sep = choose_threshold([40.0, 60.0], [3.0, 10.0])
    assert sep.separable and sep.threshold == 25.0  # the paper's midpoint
    # one-axis 2, 50, 60; two-axes 3, 5: every threshold in (5, 50) gets 4 of 5 right
    cal = choose_threshold([2.0, 50.0, 60.0], [3.0, 5.0])
    assert not cal.separable and cal.threshold == pytest.approx(27.5)
    # two equally good gaps, 2-9 and 20-40: the wider one, as far from both sets as it gets
    cal = choose_threshold([1.5, 9.0, 40.0], [2.0, 20.0])
    assert not cal.separable and cal.threshold == pytest.approx(30.0)
