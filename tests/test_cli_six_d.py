"""6-D from the command line: ``comply scenes --json``'s rotational keys, ``comply teach
--tilt-start-deg``, ``comply learn --dof 6``, ``comply replay --start-rpy``, and their bad input
(one line, exit 2)."""

from __future__ import annotations

import json

import pytest

from conftest import run_comply
from scenes.registry import SCENES

PEG = "peg-in-hole"
BLADE = "blade-in-slot"


def _one_line_exit_2(r, *words):
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_scenes_json_says_which_scenes_are_rotational():
    r = run_comply("scenes", "--json")
    assert r.returncode == 0, r.stderr
    rows = {row["name"]: row for row in json.loads(r.stdout)}
    assert set(rows) == set(SCENES)
    for name, row in rows.items():
        assert row["rotational"] is (name in (PEG, BLADE))
    assert rows[PEG]["expected_rotational_compliant_axes"] == 2
    assert rows[BLADE]["expected_rotational_compliant_axes"] == 1
    assert rows[BLADE]["rotational_axis"] == rows[BLADE]["start_tilt_axis"] == [1.0, 0.0, 0.0]
    assert rows[PEG]["tool"] == "peg" and rows["funnel"]["tool"] == "pen"
    assert "expected_rotational_compliant_axes" not in rows["funnel"]
    text = run_comply("scenes").stdout
    assert "rotational" in text and PEG in text and BLADE in text


@pytest.fixture(scope="module")
def peg_session(tmp_path_factory):
    out = tmp_path_factory.mktemp("six") / "peg"
    r = run_comply("teach", "--scene", PEG, "--scripted", "4", "--out", out, "--seed", "5",
                   "--tilt-start-deg", "15")
    assert r.returncode == 0, r.stderr
    assert "tilted up to 15°" in r.stdout
    spec6, spec3 = out.parent / "six.json", out.parent / "three.json"
    r = run_comply("learn", out, "--dof", "6", "--out", spec6)
    assert r.returncode == 0, r.stderr
    assert "rotation (6-D" in r.stdout and "K_rot" in r.stdout
    assert run_comply("learn", out, "--out", spec3).returncode == 0
    return out, spec3, spec6


def test_learn_dof_6_writes_the_rotational_keys_and_dof_3_writes_none(peg_session):
    _, spec3, spec6 = peg_session
    six, three = json.loads(spec6.read_text()), json.loads(spec3.read_text())
    assert six["dof"] == 6 and "dof" not in three
    assert six["n_rotational_compliant_axes"] == 2 and six["rotational_direction"] is None
    assert len(six["rotational_stiffness"]) == 3 and "rotational_theta" in six
    assert not any(k.startswith("rotational") for k in three)
    assert six["stiffness"] == three["stiffness"]


def test_replay_with_a_tilted_start_the_6d_spec_goes_in_the_3d_spec_jams(peg_session):
    _, spec3, spec6 = peg_session
    start = [str(v) for v in SCENES[PEG].opening_center + [0.001, -0.001, 0.015]]
    args = ["--scene", PEG, "--start", *start, "--start-rpy", "-6", "8", "0", "--json"]
    six = run_comply("replay", spec6, *args)
    assert six.returncode == 0, six.stderr
    res = json.loads(six.stdout)
    assert res["success"] and res["start_rpy_deg"] == [-6.0, 8.0, 0.0]
    assert res["final_tilt_deg"] < 2 and res["max_tip_torque"] > 0
    three = json.loads(run_comply("replay", spec3, *args).stdout)
    assert not three["success"] and three["final_tilt_deg"] > 8


@pytest.mark.parametrize("rpy, words", [(("10", "nan", "0"), ("--start-rpy", "three finite")),
                                         (("10", "0"), ("--start-rpy", "three finite")),
                                         (("a", "b", "c"), ("--start-rpy",)),
                                         (("0", "95", "0"), ("start-rpy", "within ±90")),
                                         (("0", "90", "0"), ("out of the arm's reach",
                                                             "tilted 90°"))])
def test_a_bad_start_rpy_is_one_line_and_exit_2(peg_session, rpy, words):
    _, _, spec6 = peg_session
    start = [str(v) for v in SCENES[PEG].opening_center + [0.0, 0.0, 0.015]]
    r = run_comply("replay", spec6, "--scene", PEG, "--start", *start, "--start-rpy", *rpy)
    _one_line_exit_2(r, *words)


@pytest.mark.parametrize("dof", ["4", "x", "6.0"])
def test_a_bad_dof_is_one_line_and_exit_2(peg_session, dof):
    out, _, _ = peg_session
    _one_line_exit_2(run_comply("learn", out, "--dof", dof), "--dof: expected 3 or 6")


def test_a_6d_learn_on_a_3d_csv_is_one_line_naming_the_file(tmp_path):
    path = tmp_path / "plain.csv"
    rows = ["t,x,y,z,fx,fy,fz"] + [f"{i * 0.01:.2f},0.45,0.06,{0.11 - 0.0005 * i:.4f},0,0,-5"
                                   for i in range(60)]
    path.write_text("\n".join(rows) + "\n")
    _one_line_exit_2(run_comply("learn", path, "--dof", "6"), "plain.csv",
                     "a 6-D learn needs the channels quat_tool")
    assert run_comply("learn", path).returncode == 0


def test_the_human_like_teacher_teaches_tilted_starts(tmp_path):
    out = tmp_path / "human"
    r = run_comply("teach", "--scene", BLADE, "--scripted", "1", "--out", out, "--teacher",
                   "human", "--tilt-start-deg", "12", "--seed", "2")
    assert r.returncode == 0, r.stderr
    assert "(human teacher), starts tilted up to 12°" in r.stdout
    from learner.formats.session import load_session
    (demo,) = load_session(out).demonstrations
    assert demo.meta["hold"] == "loose" and 4.0 <= demo.meta["start_tilt_deg"] <= 12.0


@pytest.mark.parametrize("extra, words", [(("--tilt-start-deg", "60"), ("tilt-start-deg",)),
                                           (("--tilt-start-deg", "-1", "--teacher", "human"),
                                            ("tilt-start-deg", "0..45"))])
def test_bad_tilt_start_is_one_line_and_exit_2(tmp_path, extra, words):
    r = run_comply("teach", "--scene", PEG, "--scripted", "1", "--out", tmp_path / "x", *extra)
    _one_line_exit_2(r, *words)
