"""``comply export``: every target's files, read back into the simulated impedance controller,
replay like the spec itself; export.json says what was clamped and what a target cannot express;
bad input is one line and exit code 2, and nothing is half-written."""

from __future__ import annotations

import json
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml

from app.cli import main
from app.export import TARGETS, target
from app.export.folder import export_files, write_folder
from app.export.plan import build_plan
from app.export.readback import load_export, replay_params
from learner import learn
from learner.controller import K_ROT_HOLD
from learner.orientation import matrix_from_rpy
from learner.formats.session import load_session
from learner.formats.spec_json import load_spec, save_spec
from scenes.impedance import ImpedanceParams
from scenes.replay import run_replay
from scenes.world import build_world

ROOT = Path(__file__).resolve().parents[1]
#: spec (a shipped session) -> (scene, a start inside its opening)
CASES = {"funnel": ("funnel", (0.58, 0.02, 0.20)), "valley-direct": ("valley", (0.58, 0.03, 0.20))}
EXACT = [t for t in TARGETS if t != "franka-ros2"]  # franka-ros2 clamps 0 N/m to 10 N/m


@pytest.fixture(scope="module")
def specs():
    return {name: learn(load_session(ROOT / "sessions" / name).kept_demonstrations)
            for name in CASES}


@pytest.fixture(scope="module")
def exports(specs, tmp_path_factory):
    """(spec name, target) -> (plan, export folder)."""
    root = tmp_path_factory.mktemp("exports")
    out = {}
    for name, spec in specs.items():
        for t in TARGETS:
            plan = build_plan(spec, target(t), f"sessions/{name}")
            out[name, t] = plan, write_folder(export_files(plan), root / f"{name}-{t}")
    return out


@pytest.fixture(scope="module")
def spec_replays(specs):
    out = {}
    for name, (scene, start) in CASES.items():
        out[name] = run_replay(build_world(scene), specs[name], start)
    return out


@pytest.fixture
def spec_file(specs, tmp_path):
    path = tmp_path / "funnel.json"
    save_spec(specs["funnel"], path)
    return path


def cli(capsys, *args) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


# ---- export.json ------------------------------------------------------------------------------
@pytest.mark.parametrize("t", list(TARGETS))
def test_export_json_holds_the_issue_keys_and_R_diag_RT_is_the_spec_K(exports, specs, t):
    plan, folder = exports["funnel", t]
    m = json.loads((folder / "export.json").read_text())
    for key in ("target", "files", "units", "stiffness_6x6", "damping_6x6", "stiffness_frame",
                "motion", "clamped", "cannot_express"):
        assert key in m, key
    assert m["target"] == t
    assert all((folder / f).is_file() for f in m["files"]) and "export.json" not in m["files"]
    K6 = np.array(m["stiffness_6x6"])
    np.testing.assert_array_equal(K6[:3, :3], specs["funnel"].stiffness)  # the spec's K
    R = np.array(m["stiffness_frame"]["rotation"])
    diag = np.array(m["stiffness_frame"]["diagonal"])
    assert np.linalg.det(R) == pytest.approx(1.0) and len(diag) == 6
    P = np.kron(np.eye(2), R)
    np.testing.assert_allclose(P @ np.diag(diag) @ P.T, K6, atol=1e-9)
    np.testing.assert_array_equal(diag[:2], [0, 0])  # the funnel's two compliant axes first
    assert m["motion"]["direction"] == pytest.approx(list(specs["funnel"].direction))
    assert m["motion"]["speed_m_per_s"] == pytest.approx(specs["funnel"].speed)
    assert m["motion"]["stopping_rule"]["push_limit_n"] == 10.0
    assert any(c["what"] == "motion" for c in m["cannot_express"])


def test_a_json_key_per_damping_convention(exports):
    crisp_d = json.loads((exports["funnel", "crisp"][1] / "export.json").read_text())
    np.testing.assert_allclose(np.diag(crisp_d["damping_6x6"]),
                               [2 * np.sqrt(500)] * 3 + [2 * np.sqrt(60)] * 3)
    sunrise = json.loads((exports["funnel", "sunrise"][1] / "export.json").read_text())
    np.testing.assert_allclose(np.diag(sunrise["damping_6x6"]), [0.7] * 6)  # a ratio
    assert "ratio" in sunrise["units"]["damping_6x6"]
    for t in ("ur", "franka-ros2", "fzi"):
        m = json.loads((exports["funnel", t][1] / "export.json").read_text())
        assert m["damping_6x6"] is None
        assert any(c["what"] in ("damping", "damping matrix") for c in m["cannot_express"])


# ---- read back --------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("t", list(TARGETS))
def test_every_target_reads_back_what_it_wrote(exports, name, t):
    plan, folder = exports[name, t]
    back = load_export(folder)
    expected = plan.written_6x6
    if t == "ur":  # no stiffness in UR's files: k along the unselected axes, 0 along the others
        diag = np.where(plan.compliant_mask()[:3], 0.0, plan.spec.k)
        np.testing.assert_allclose(back.stiffness, plan.frame.matrix(np.r_[diag, 0, 0, 0])[:3, :3],
                                   atol=1e-9)
    else:
        np.testing.assert_allclose(back.readback.stiffness_6x6, expected, atol=1e-9)
    assert back.rotational_stiffness == pytest.approx(60.0)
    assert set(back.readback.files) <= set(json.loads((folder / "export.json").read_text())
                                           ["files"])


def test_franka_ros2_takes_the_base_frames_diagonal_with_the_rotation_doubled(exports, specs):
    """Issue 22: the hardware node's Cartesian stiffness is never applied (joint impedance);
    jazzy's cartesian_impedance_example_controller takes six values along the base frame, and
    its orientation error is about half the angle."""
    plan, folder = exports["valley-direct", "franka-ros2"]
    m = json.loads((folder / "export.json").read_text())
    assert m["files"] == ["cartesian_impedance_example_controller.yaml",
                          "set_cartesian_stiffness.yaml"]
    assert m["clamped"] == []  # no 10 N/m floor any more: a compliant axis is 0
    req = yaml.safe_load((folder / "set_cartesian_stiffness.yaml").read_text())
    K = specs["valley-direct"].stiffness
    # to the µN/m the diagonal is written at (learner.controller snaps it to 6 decimals)
    np.testing.assert_allclose(req["cartesian_stiffness"][:3], np.diag(K), atol=5e-7)
    assert req["cartesian_stiffness"][3:] == [120.0] * 3  # 2 x 60: the error is about θ/2
    assert m["rotational_error"]["written_factor"] == 2.0
    lost = [c for c in m["cannot_express"] if c["what"] == "off-diagonal stiffness outside the "
            "base frame"]
    assert bool(lost) == (np.abs(K - np.diag(np.diag(K))).max() > 1e-9 * 500)
    back = load_export(folder)
    np.testing.assert_allclose(back.stiffness, np.diag(np.diag(K)), atol=5e-7)
    assert back.rotational_stiffness == pytest.approx(60.0)  # what acts


def test_crisp_takes_six_values_along_a_link_every_version_reads(exports):
    """Issue 22: the 36-value topic exists only in an unmerged version; the parameters do in
    every version read, along the end-effector frame (use_local_jacobian), no higher than
    variable_max_stiffness (500 > 498 was clamped at configure)."""
    plan, folder = exports["valley-direct", "crisp"]
    m = json.loads((folder / "export.json").read_text())
    assert m["files"] == ["cartesian_controller.yaml", "comply_stiffness_frame.urdf.xacro"]
    p = yaml.safe_load((folder / "cartesian_controller.yaml").read_text())
    p = p["cartesian_impedance_controller"]["ros__parameters"]
    assert p["use_local_jacobian"] is True and p["variable_stiffness"]["enabled"] is False
    link = ET.parse(folder / "comply_stiffness_frame.urdf.xacro").getroot().find("link")
    assert p["end_effector_frame"] == link.get("name") == "tool0_comply_stiffness"
    k = [p["task"][f"k_pos_{a}"] for a in "xyz"]
    np.testing.assert_allclose(k, plan.frame.diagonal[:3], atol=1e-9)
    assert p["variable_max_stiffness"]["translational"] >= max(k)
    assert p["variable_max_stiffness"]["rotational"] >= p["task"]["k_rot_x"] == 60.0
    assert p["task"]["d_pos_x"] == pytest.approx(2 * np.sqrt(500))  # not -1: 0 along compliant
    assert any("frames.ee_rotation" in n for n in load_export(folder).readback.notes)


def test_crisp_clamps_to_variable_max_stiffness_as_it_does_at_configure(exports, tmp_path):
    import shutil

    copy = shutil.copytree(exports["funnel", "crisp"][1], tmp_path / "c")
    data = yaml.safe_load((copy / "cartesian_controller.yaml").read_text())
    p = data["cartesian_impedance_controller"]["ros__parameters"]
    p["variable_max_stiffness"]["translational"] = 498.0  # below task.k_pos_z = 500
    (copy / "cartesian_controller.yaml").write_text(yaml.safe_dump(data))
    back = load_export(copy)
    assert np.linalg.eigvalsh(back.stiffness).max() == pytest.approx(498.0)
    assert any("clamps task.k_pos_z" in n for n in back.readback.notes)


def test_libfranka_writes_twice_the_rotational_block_so_the_learned_one_acts(exports):
    from app.export.libfranka import _read_array

    plan, folder = exports["funnel", "libfranka"]
    text = (folder / "comply_impedance.h").read_text()
    assert "2 x the learned one" in text and "half the angle" in text
    K_file = _read_array(text, "kStiffness", "h")
    np.testing.assert_array_equal(np.diag(K_file)[3:], [120.0] * 3)
    assert load_export(folder).rotational_stiffness == pytest.approx(60.0)


def test_the_fzi_urdf_joint_carries_the_stiffness_frame_as_rpy(exports):
    plan, folder = exports["funnel", "fzi"]
    root = ET.parse(folder / "comply_stiffness_frame.urdf.xacro").getroot()
    joint = root.find("joint")
    assert joint.get("type") == "fixed" and joint.find("parent").get("link") == "tool0"
    rpy = [float(v) for v in joint.find("origin").get("rpy").split()]
    np.testing.assert_allclose(plan.R_base_ee @ matrix_from_rpy(rpy), plan.frame.rotation,
                               atol=1e-12)
    params = yaml.safe_load((folder / "cartesian_compliance_controller.yaml").read_text())
    p = params["cartesian_compliance_controller"]["ros__parameters"]
    assert p["compliance_ref_link"] == joint.find("child").get("link") == p["end_effector_link"]


def test_the_replay_reads_the_target_files_not_export_json(exports, tmp_path):
    import shutil

    _, folder = exports["funnel", "sunrise"]
    copy = shutil.copytree(folder, tmp_path / "edited")
    java = (copy / "ComplyImpedance.java").read_text()
    java = re.sub(r"(CartDOF\.[XYZ]\)\.setStiffness\()[^)]*", r"\g<1>300.0", java)
    (copy / "ComplyImpedance.java").write_text(java)
    back = load_export(copy)
    np.testing.assert_allclose(back.stiffness, 300.0 * np.eye(3), atol=1e-9)  # the file, edited
    learned, _ = back.learned()
    assert np.abs(learned.stiffness - back.stiffness).max() > 100  # export.json's is apart


# ---- verified before it leaves ----------------------------------------------------------------
@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("t", list(TARGETS))
def test_every_target_replays_like_the_spec(exports, spec_replays, name, t):
    """The issue's check: same outcome, final tip within 1 mm of the spec's own replay (franka:
    its 10 N/m floor on the compliant axes; UR: k from export.json along its unselected axes)."""
    scene, start = CASES[name]
    exported = load_export(exports[name, t][1])
    result = run_replay(build_world(scene), exported.motion(), start,
                        params=ImpedanceParams(k_rot=exported.rotational_stiffness))
    reference = spec_replays[name]
    assert reference.success
    assert result.success == reference.success
    assert np.linalg.norm(result.final_position - reference.final_position) < 1e-3


def test_comply_replay_of_an_export_folder_compares_the_files_with_the_learned_k(exports,
                                                                               capsys):
    folder = exports["funnel", "ur"][1]
    code, out, _ = cli(capsys, "replay", folder, "--scene", "funnel", "--start", 0.58, 0.02, 0.2)
    assert code == 0
    assert "ur: read back comply_force_mode.script, set_force_mode.yaml" in out
    assert "verifies the task frame and the selection vector only" in out
    assert "same outcome, final tips" in out
    code, out, _ = cli(capsys, "replay", folder, "--scene", "funnel", "--start", 0.58, 0.02, 0.2,
                       "--json")
    data = json.loads(out)
    assert data["success"] and data["export"]["same_outcome"]
    assert data["export"]["tip_difference_m"] < 1e-3


# ---- the command line -------------------------------------------------------------------------
def test_comply_export_writes_the_folder_and_says_what_it_did(spec_file, tmp_path, capsys):
    out_dir = tmp_path / "out"
    code, out, err = cli(capsys, "export", spec_file, "--target", "sunrise", "--out", out_dir,
                         "--rotational-stiffness", "30", "--base-frame", "lbr_base")
    assert code == 0, err
    assert sorted(p.name for p in out_dir.iterdir()) == ["ComplyImpedance.java", "export.json"]
    assert "sunrise: wrote ComplyImpedance.java and export.json" in out
    assert "verify: comply replay" in out
    m = json.loads((out_dir / "export.json").read_text())
    assert m["frames"]["base"] == "lbr_base"
    np.testing.assert_array_equal(np.array(m["stiffness_6x6"])[3:, 3:], 30 * np.eye(3))
    assert load_export(out_dir).rotational_stiffness == pytest.approx(30.0)  # the Java file


@pytest.mark.parametrize("args, message", [
    (["--target", "kuka"], "target: expected one of crisp, franka-ros2, fzi, libfranka, "
                           "sunrise, ur, got 'kuka'"),
    (["--target", "crisp", "--rotational-stiffness", "nan"], "rotational stiffness: expected "
                                                             "a finite positive number"),
    (["--target", "crisp", "--rotational-stiffness", "-5"], "finite positive"),
    (["--target", "crisp", "--rotational-stiffness", "0"], "finite positive"),
    (["--target", "crisp", "--rotational-stiffness", "stiff"], "finite positive"),
    (["--target", "crisp", "--rotational-stiffness", "inf"], "finite positive"),
    (["--target", "fzi", "--ee-frame", "tool0\"/><x"], "end-effector frame"),
    (["--target", "fzi", "--ee-rpy", "0", "x", "0"], "--ee-rpy"),
    # issue 23, item 6: finite but huge was a LinAlgError traceback
    (["--target", "crisp", "--rotational-stiffness", "1e308"], "finite positive number at most "
                                                               "10000 N·m/rad, got '1e308'"),
    (["--target", "fzi", "--ee-rpy", "0", "1e308", "0"], "--ee-rpy: expected three finite angles "
                                                         "in rad within ±2π"),
    (["--target", "ur", "--base-frame", "world"], "UR's script pose is in the controller's Base"),
    (["--target", "sunrise", "--java-package", "my-app"], "--java-package: expected a Java "
                                                          "package name"),
])
def test_bad_input_is_one_line_and_exit_2_and_writes_nothing(spec_file, tmp_path, capsys, args,
                                                             message):
    out_dir = tmp_path / "out"
    code, out, err = cli(capsys, "export", spec_file, "--out", out_dir, *args)
    assert code == 2
    assert err.count("\n") == 1 and message in err, err
    assert not out_dir.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["funnel.json"]  # no temporary folder either


def test_a_spec_that_fails_validation_is_one_line(spec_file, tmp_path, capsys):
    data = json.loads(spec_file.read_text())
    data["speed"] = 7.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    code, _, err = cli(capsys, "export", bad, "--target", "crisp", "--out", tmp_path / "o")
    assert code == 2 and err.count("\n") == 1 and "bad.json: speed" in err
    assert not (tmp_path / "o").exists()


def test_an_out_folder_that_is_not_empty_needs_force(spec_file, tmp_path, capsys):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "mine.txt").write_text("keep me")
    code, _, err = cli(capsys, "export", spec_file, "--target", "libfranka", "--out", out_dir)
    assert code == 2 and "exists and is not empty (add --force" in err
    assert (out_dir / "mine.txt").read_text() == "keep me"
    (tmp_path / "file").write_text("x")
    code, _, err = cli(capsys, "export", spec_file, "--target", "ur", "--out", tmp_path / "file")
    assert code == 2 and "is a file" in err
    code, _, err = cli(capsys, "export", spec_file, "--target", "libfranka", "--out", out_dir,
                       "--force")
    assert code == 0, err  # mine.txt was not written by an export: it stays (issue 23, item 9)
    assert sorted(p.name for p in out_dir.iterdir()) == ["comply_impedance.h", "export.json",
                                                         "mine.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "funnel.json", "out"]


def test_force_removes_only_what_a_previous_export_wrote(spec_file, tmp_path, capsys):
    """Issue 23, item 9: `export --force` over a folder deleted a precious.txt it never wrote.
    It replaces the files the previous export.json lists, and nothing else."""
    out_dir = tmp_path / "out"
    assert cli(capsys, "export", spec_file, "--target", "crisp", "--out", out_dir)[0] == 0
    (out_dir / "precious.txt").write_text("mine")
    (out_dir / "notes").mkdir()
    code, _, err = cli(capsys, "export", spec_file, "--target", "sunrise", "--out", out_dir,
                       "--force")
    assert code == 0, err
    assert sorted(p.name for p in out_dir.iterdir()) == ["ComplyImpedance.java", "export.json",
                                                         "notes", "precious.txt"]
    assert (out_dir / "precious.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["funnel.json", "out"]  # no leftovers
    # a file of the user's with the name of a file to write: one line, nothing touched
    (out_dir / "comply_impedance.h").write_text("my own header")
    code, _, err = cli(capsys, "export", spec_file, "--target", "libfranka", "--out", out_dir,
                       "--force")
    assert code == 2 and err.count("\n") == 1
    assert "comply_impedance.h is there and was not written by a previous export" in err
    assert (out_dir / "comply_impedance.h").read_text() == "my own header"
    assert (out_dir / "ComplyImpedance.java").is_file()


def test_an_export_folder_gets_the_users_umask_not_0700(spec_file, tmp_path, capsys):
    """Issue 23, item 9: exported folders were 0700 (a temporary folder, renamed)."""
    import os
    import stat

    old = os.umask(0o022)
    try:
        assert cli(capsys, "export", spec_file, "--target", "fzi", "--out", tmp_path / "o")[0] == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "o").stat().st_mode) == 0o755
    assert {stat.S_IMODE(p.stat().st_mode) for p in (tmp_path / "o").iterdir()} == {0o644}


def test_export_json_keeps_the_spec_path_as_the_user_gave_it(spec_file, tmp_path, capsys,
                                                              monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli(capsys, "export", "./funnel.json", "--target", "ur", "--out", "o")[0] == 0
    m = json.loads((tmp_path / "o" / "export.json").read_text())
    assert m["spec"]["source"] == "./funnel.json"  # relative stays relative, as typed
    assert str(tmp_path) not in (tmp_path / "o" / "export.json").read_text()


def test_a_failure_half_way_leaves_the_old_folder_and_no_temporary_one(spec_file, tmp_path,
                                                                       monkeypatch):
    import app.export.folder as folder_mod
    from learner.errors import WriteError

    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "old.txt").write_text("old")
    calls = []

    def failing(path, data):
        calls.append(path)
        if len(calls) == 2:
            raise WriteError(f"{path}: disk full")
        Path(path).write_bytes(data)

    monkeypatch.setattr(folder_mod, "atomic_write", failing)
    with pytest.raises(WriteError):
        write_folder({"a.yaml": b"a", "b.yaml": b"b", "export.json": b"{}"}, out_dir, force=True)
    assert [p.name for p in out_dir.iterdir()] == ["old.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["funnel.json", "out"]


def test_without_pyyaml_a_yaml_target_says_in_one_line_how_to_install(spec_file, tmp_path,
                                                                      monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "yaml", None)  # import yaml -> ImportError
    code, _, err = cli(capsys, "export", spec_file, "--target", "crisp", "--out", tmp_path / "o")
    assert code == 2 and err.count("\n") == 1 and "pip install pyyaml" in err
    assert not (tmp_path / "o").exists()
    code, _, err = cli(capsys, "export", spec_file, "--target", "sunrise", "--out",
                       tmp_path / "o")
    assert code == 0, err  # a target without YAML still works


def test_a_stiff_spec_is_clamped_to_each_target_documented_limit(specs):
    from learner.demonstration import Demonstration  # noqa: F401  (spec built by learn)

    stiff = learn(load_session(ROOT / "sessions" / "valley-direct").kept_demonstrations, k=8000)
    got = {t: build_plan(stiff, target(t), "stiff", rotational_stiffness=250).clamped
           for t in TARGETS}
    assert [c["written"] for c in got["crisp"]] == [5000.0, 5000.0, 100.0, 100.0, 100.0]
    assert [c["written"] for c in got["sunrise"]] == [5000.0, 5000.0]
    assert got["franka-ros2"] == []  # the example controller takes any k >= 0
    assert got["libfranka"] == [] and got["fzi"] == [] and got["ur"] == []
    assert all(c["source"] for cs in got.values() for c in cs)


def test_a_broken_export_folder_is_one_line(exports, tmp_path, capsys):
    import shutil

    copy = shutil.copytree(exports["funnel", "fzi"][1], tmp_path / "broken")
    (copy / "comply_stiffness_frame.urdf.xacro").unlink()
    code, _, err = cli(capsys, "replay", copy, "--scene", "funnel", "--start", 0.58, 0.02, 0.2)
    assert code == 2 and err.count("\n") == 1
    assert "comply_stiffness_frame.urdf.xacro: no such file" in err
    m = json.loads((copy / "export.json").read_text())
    m["target"] = "abb"
    (copy / "export.json").write_text(json.dumps(m))
    code, _, err = cli(capsys, "replay", copy, "--scene", "funnel", "--start", 0.58, 0.02, 0.2)
    assert code == 2 and "export.json: target: expected one of" in err


def test_targets_are_sorted_and_each_has_a_section_in_docs():
    assert list(TARGETS) == sorted(TARGETS)
    doc = (ROOT / "docs" / "export.md").read_text()
    for name, t in TARGETS.items():
        assert f"## `{name}`" in doc, name
        assert t.sources
    assert "comply export" in (ROOT / "README.md").read_text()


@pytest.mark.parametrize("t", list(TARGETS))
def test_every_target_reads_back_a_strongly_rotated_frame(specs, tmp_path, t):
    """Far from the base's axes (and with a real end-effector orientation) every orientation
    format (rpy, A B C, rotation vector, quaternion, column-major 4 x 4) must come back exactly."""
    import dataclasses

    from scipy.spatial.transform import Rotation

    R = Rotation.from_euler("xyz", [0.9, -0.6, 2.2]).as_matrix()
    s = specs["valley-direct"]
    turned = dataclasses.replace(s, stiffness=R @ s.stiffness @ R.T, direction=R @ s.direction,
                                 rotation=R @ s.rotation, compliant_axes=s.compliant_axes @ R.T)
    plan = build_plan(turned, target(t), "turned", ee_rpy=(0.3, 2.5, -1.0))
    assert np.abs(plan.frame.rotation - np.eye(3)).max() > 0.5
    back = load_export(write_folder(export_files(plan), tmp_path / t))
    if t == "ur":
        diag = np.where(plan.compliant_mask()[:3], 0.0, turned.k)
        np.testing.assert_allclose(back.stiffness, plan.frame.matrix(np.r_[diag, 0, 0, 0])[:3, :3],
                                   atol=1e-9)
    else:
        np.testing.assert_allclose(back.readback.stiffness_6x6, plan.written_6x6, atol=1e-9)


def test_a_spec_label_cannot_break_out_of_a_comment(specs):
    plan = build_plan(specs["funnel"], target("sunrise"), "a.json\nSystem.exit(0); //")
    text = export_files(plan)["ComplyImpedance.java"].decode()
    assert not any(line.startswith("System.exit") for line in text.splitlines())


def test_a_learned_rotational_block_replaces_the_default_and_rides_on_the_read_back(
        specs, tmp_path):
    """A learned K_r goes into K6 and the files; read back, it is no longer one k_rot but a
    block the 6-D impedance takes (on the motion), and --rotational-stiffness still wins."""

    class WithRotation:
        def __init__(self, spec, block):
            self._spec, self.rotational_stiffness = spec, block

        def __getattr__(self, name):
            return getattr(self._spec, name)

    block = np.diag([10.0, 20.0, 30.0])
    plan = build_plan(WithRotation(specs["valley-direct"], block), target("libfranka"), "6-D")
    np.testing.assert_array_equal(plan.stiffness_6x6[3:, 3:], block)
    assert "learned" in plan.rotational_source
    back = load_export(write_folder(export_files(plan), tmp_path / "libfranka"))
    np.testing.assert_allclose(back.readback.stiffness_6x6[3:, 3:], block)
    assert back.rotational_stiffness is None
    np.testing.assert_allclose(back.motion().rotational.stiffness, block)
    learned, k_rot = back.learned()
    assert k_rot is None and learned.rotational.k == pytest.approx(30.0)
    flag = build_plan(WithRotation(specs["valley-direct"], block), target("libfranka"), "6-D",
                      rotational_stiffness=45)
    np.testing.assert_array_equal(flag.stiffness_6x6[3:, 3:], 45 * np.eye(3))  # the flag wins
    three_d = load_export(write_folder(export_files(flag), tmp_path / "libfranka-45"))
    assert three_d.rotational_stiffness == pytest.approx(45.0)
    assert three_d.motion().rotational is None  # k_rot I: the simulator's orientation hold


@pytest.fixture(scope="module")
def peg():
    """A 6-D peg spec (issue 14) and its own replay from a tilted start."""
    from learner.synthetic import peg_demo
    rng = np.random.default_rng(14)
    demos = [peg_demo(rng, azimuth=a, tilt_azimuth=a + np.pi / 4, name=f"p{i}")
             for i, a in enumerate(np.linspace(0, 2 * np.pi, 8, endpoint=False))]
    spec = learn(demos, dof=6)
    world = build_world("peg-in-hole")
    start, rpy = (0.551, 0.001, 0.155), (10.0, -4.0, 0.0)
    return spec, world, start, rpy, run_replay(world, spec, start, start_rpy_deg=rpy)


@pytest.mark.parametrize("t", TARGETS)
def test_a_6d_spec_exports_its_learned_rotational_block_and_replays_tilted_like_the_spec(
        t, tmp_path, peg):
    """Issue 14: `comply export` carries a learned rotational block into the 6 x 6; the target's
    files, read back, put the peg in from a tilted start as the spec does. Issue 22: UR leaves
    the rotations to the program, which holds them stiffly: read back so, the peg fails."""
    spec, world, start, rpy, ref = peg
    assert spec.rotational.n_compliant_axes == 2
    plan = build_plan(spec, target(t), "peg6")
    np.testing.assert_allclose(plan.stiffness_6x6[3:, 3:], spec.rotational.stiffness, atol=1e-9)
    back = load_export(write_folder(export_files(plan), tmp_path / t))
    K_r = back.readback.stiffness_6x6[3:, 3:]
    if t == "ur":  # position-controlled rotations: held at the start's, as stiff as the hold
        np.testing.assert_allclose(K_r, K_ROT_HOLD * np.eye(3), atol=1e-9)
    else:
        np.testing.assert_allclose(K_r, plan.written_6x6[3:, 3:], atol=1e-6)
    if plan.target.expresses == "full":  # a 6 x 6: the learned block itself
        np.testing.assert_allclose(K_r, spec.rotational.stiffness, atol=1e-6)
    elif t != "ur":  # six values in one frame: what is lost is said
        manifest = json.loads((tmp_path / t / "export.json").read_text())
        lost = [c for c in manifest["cannot_express"] if c["what"].startswith("off-diagonal")]
        assert plan.target_frame.residual[1] == 0 or lost
    if t not in ("libfranka", "ur"):  # the replay is the slow part: one full target, and UR
        return
    res = run_replay(world, back.motion(), start, start_rpy_deg=rpy,
                     params=replay_params(back.rotational_stiffness))
    assert ref.success
    if t == "ur":
        assert not res.success and res.goal_distance > 0.01  # 13 mm: the wrist cannot yield
    else:
        assert res.success
        assert np.linalg.norm(res.final_position - ref.final_position) < 1e-3


def test_the_studio_zip_unpacks_readable_files_not_0600(specs):
    import io
    import zipfile

    from app.export.folder import zip_bytes

    files = export_files(build_plan(specs["funnel"], target("libfranka"), "funnel"))
    zf = zipfile.ZipFile(io.BytesIO(zip_bytes(files, "comply-libfranka")))
    assert {i.external_attr >> 16 for i in zf.infolist()} == {0o644}
    assert sorted(zf.namelist()) == ["comply-libfranka/comply_impedance.h",
                                     "comply-libfranka/export.json"]


# ---- what the robot reads: tampered files change the outcome or are refused (issue 22) -------
def _edit(folder: Path, name: str, fn) -> None:
    (folder / name).write_text(fn((folder / name).read_text()))


def _turn_link_quarter(text: str) -> str:  # the URDF joint's roll + 90°
    m = re.search(r'rpy="([^"]*)"', text)
    rpy = [float(v) for v in m.group(1).split()]
    return text.replace(m.group(1), f"{rpy[0] + np.pi / 2!r} {rpy[1]!r} {rpy[2]!r}")


def _turn_sunrise_quarter(text: str) -> str:  # the reference frame's C (about x) + 90°
    m = re.search(r"getRootFrame\(\), 0\.0, 0\.0, 0\.0, ([^)]*)\)", text)
    a, b, c = (float(v) for v in m.group(1).split(","))
    return text.replace(m.group(1), f"{a!r}, {b!r}, {c + np.pi / 2!r}")


def _swap_libfranka_yz(text: str) -> str:  # kStiffness' y and z rows/columns swapped
    from app.export.libfranka import _read_array

    K = _read_array(text, "kStiffness", "h")
    P = np.eye(6)[[0, 2, 1, 3, 4, 5]]
    block = re.search(r"kStiffness = \{([^}]*)\}", text).group(1)
    return text.replace(block, ", ".join(repr(float(v)) for v in (P @ K @ P.T).reshape(36)))


def _swap_franka_yz(text: str) -> str:
    data = yaml.safe_load(text)
    k = data["cartesian_stiffness"]
    k[1], k[2] = k[2], k[1]
    return yaml.safe_dump(data)


TURNED = {"crisp": ("comply_stiffness_frame.urdf.xacro", _turn_link_quarter),
          "fzi": ("comply_stiffness_frame.urdf.xacro", _turn_link_quarter),
          "sunrise": ("ComplyImpedance.java", _turn_sunrise_quarter),
          "libfranka": ("comply_impedance.h", _swap_libfranka_yz),
          "franka-ros2": ("set_cartesian_stiffness.yaml", _swap_franka_yz)}


@pytest.mark.parametrize("t", sorted(TURNED))
def test_a_file_whose_frame_was_turned_fails_the_replay_as_the_robot_would(exports,
                                                                          spec_replays,
                                                                          tmp_path, t):
    """The funnel's stiff vertical axis turned horizontal in the target's own file (the URDF
    joint, Sunrise's reference frame, the 6 x 6, the six values): the replay reads it and the
    tool ends far from the goal, where the spec's own replay succeeds."""
    import shutil

    copy = shutil.copytree(exports["funnel", t][1], tmp_path / t)
    _edit(copy, *TURNED[t])
    scene, start = CASES["funnel"]
    exported = load_export(copy)
    res = run_replay(build_world(scene), exported.motion(), start,
                     params=replay_params(exported.rotational_stiffness))
    assert spec_replays["funnel"].success and not res.success


def _yaml_set(path: str, value):
    def fn(text: str) -> str:
        data = yaml.safe_load(text)
        node = data
        *parents, last = path.split(".")
        for part in parents:
            node = node[part]
        if value is None:
            del node[last]
        else:
            node[last] = value
        return yaml.safe_dump(data)
    return fn


_CRISP = "cartesian_impedance_controller.ros__parameters."
REFUSED = [
    ("crisp", "cartesian_controller.yaml", _yaml_set(_CRISP + "task.k_pos_z", 6000.0),
     "task.k_pos_z: 6000 is outside its bounds [0, 5000]"),
    ("crisp", "cartesian_controller.yaml", _yaml_set(_CRISP + "task.k_pos_y", None),
     "task.k_pos_y: missing"),
    ("crisp", "cartesian_controller.yaml", _yaml_set(_CRISP + "use_local_jacobian", False),
     "use_local_jacobian: expected true"),
    ("crisp", "cartesian_controller.yaml",
     _yaml_set(_CRISP + "variable_max_stiffness.rotational", 150.0),
     "variable_max_stiffness.rotational: 150 is outside its bounds [0, 100]"),
    ("fzi", "cartesian_compliance_controller.yaml",
     _yaml_set("cartesian_compliance_controller.ros__parameters.stiffness.trans_x", -1.0),
     "stiffness: expected values >= 0"),
    ("fzi", "comply_stiffness_frame.urdf.xacro", lambda x: x.replace('parent link="tool0"',
                                                                      'parent link="flange"'),
     "the joint's parent is 'flange', expected the end effector 'tool0'"),
    ("franka-ros2", "set_cartesian_stiffness.yaml",
     lambda x: re.sub(r"cartesian_stiffness: \[[^,]*,", "cartesian_stiffness: [", x),
     "cartesian_stiffness: expected a list of 6 finite numbers"),
    ("franka-ros2", "set_cartesian_stiffness.yaml",
     lambda x: re.sub(r"cartesian_stiffness: \[[^,]*,", "cartesian_stiffness: [-5.0,", x),
     "a value below 0: the controller refuses the request"),
    ("libfranka", "comply_impedance.h", lambda x: re.sub(r"kStiffness = \{\s*[^,]*,",
                                                         "kStiffness = {", x),
     "kStiffness: expected 36 finite numbers, got 35"),
    ("sunrise", "ComplyImpedance.java", lambda x: x.replace("setStiffness(60.0)",
                                                            "setStiffness(400.0)", 1),
     "setStiffness: outside 0-5000 N/m, 0-300 N m/rad"),
    ("sunrise", "ComplyImpedance.java", lambda x: x.replace("package application;\n", ""),
     "no package line"),
    ("ur", "set_force_mode.yaml", _yaml_set("gain_scaling", 3.0),
     "gain scaling in [0, 2] (the driver refuses the request)"),
    ("ur", "comply_force_mode.script", lambda x: re.sub(r"comply_selection = .*\n", "", x),
     "comply_selection: missing"),
    ("ur", "comply_force_mode.script", lambda x: x.replace("comply_damping = 0.025",
                                                           "comply_damping = 2.5e-2"),
     "comply_damping: missing (expected `comply_damping = a plain decimal number`)"),
]


@pytest.mark.parametrize("t, name, edit, message", REFUSED,
                         ids=[f"{c[0]}-{c[3][:30]}" for c in REFUSED])
def test_a_missing_axis_or_a_value_out_of_range_is_refused_in_one_line(exports, tmp_path,
                                                                       capsys, t, name,
                                                                       edit, message):
    import shutil

    copy = shutil.copytree(exports["funnel", t][1], tmp_path / t)
    _edit(copy, name, edit)
    code, _, err = cli(capsys, "replay", copy, "--scene", "funnel", "--start", 0.58, 0.02, 0.2)
    assert code == 2 and err.count("\n") == 1 and message in err, err
    assert name in err


def _rotvec_line(R) -> str:
    from app.export.ur import urscript_number
    from learner.orientation import rotvec_from_matrix

    return ("comply_task_frame = p[0.0, 0.0, 0.0, "
            + ", ".join(urscript_number(v) for v in rotvec_from_matrix(R)) + "]")


def test_ur_script_is_in_the_controllers_base_and_the_request_in_base_link(specs, tmp_path,
                                                                          capsys):
    """Issue 22: URScript's pose is relative to the controller's Base, which ur_description's
    base_link is not (turned π about z); the request's frame_id is base_link and TF turns it.
    For a tilted frame the two files must tilt it the same way; no exponents in URScript."""
    import dataclasses

    from scipy.spatial.transform import Rotation

    R = Rotation.from_euler("xyz", [0.4, -0.3, 0.2]).as_matrix()
    s = specs["valley-direct"]
    turned = dataclasses.replace(s, stiffness=R @ s.stiffness @ R.T, direction=R @ s.direction,
                                 rotation=R @ s.rotation, compliant_axes=s.compliant_axes @ R.T)
    plan = build_plan(turned, target("ur"), "turned")
    folder = write_folder(export_files(plan), tmp_path / "ur")
    script = (folder / "comply_force_mode.script").read_text()
    assert _rotvec_line(np.diag([-1.0, -1.0, 1.0]) @ plan.R_base_k) in script
    data_lines = [ln for ln in script.splitlines() if not ln.startswith("#")]
    assert not any(re.search(r"\de[-+]?\d", ln) for ln in data_lines)
    req = yaml.safe_load((folder / "set_force_mode.yaml").read_text())
    assert req["task_frame"]["header"]["frame_id"] == "base_link"
    assert req["damping_factor"] == 0.025 and req["gain_scaling"] == 0.5  # not left at 0
    back = load_export(folder)
    K = plan.frame.matrix(np.r_[np.where(plan.compliant_mask()[:3], 0.0, turned.k), 0, 0, 0])
    np.testing.assert_allclose(back.stiffness, K[:3, :3], atol=1e-9)
    # the script written as before (the base_link rotation in a Base pose): refused, both named
    _edit(folder, "comply_force_mode.script",
          lambda x: re.sub(r"comply_task_frame = .*", _rotvec_line(plan.R_base_k), x))
    code, _, err = cli(capsys, "replay", folder, "--scene", "valley", "--start", 0.58, 0.03, 0.2)
    assert code == 2 and err.count("\n") == 1
    assert "comply_force_mode.script and" in err and "set_force_mode.yaml disagree: the task " \
                                                      "frame" in err


def test_a_ur_request_on_the_tool_frame_is_not_replayed_as_a_success(exports, tmp_path, capsys):
    import shutil

    copy = shutil.copytree(exports["funnel", "ur"][1], tmp_path / "ur")
    _edit(copy, "set_force_mode.yaml", _yaml_set("task_frame.header.frame_id", "tool0"))
    code, _, err = cli(capsys, "replay", copy, "--scene", "funnel", "--start", 0.58, 0.02, 0.2)
    assert code == 2 and "frame_id: 'tool0' is not 'base_link' or 'base'" in err


def test_an_export_for_the_franka_hardware_services_is_refused(exports, tmp_path, capsys):
    """Before issue 22 franka-ros2 wrote requests of franka_hardware's service_server, whose
    Cartesian stiffness the robot never applies: such a folder does not replay as a success."""
    import shutil

    copy = shutil.copytree(exports["funnel", "franka-ros2"][1], tmp_path / "old")
    m = json.loads((copy / "export.json").read_text())
    m["files"] = ["set_cartesian_stiffness.yaml", "set_stiffness_frame.yaml"]
    (copy / "set_stiffness_frame.yaml").write_text("transformation: []\n")
    (copy / "export.json").write_text(json.dumps(m))
    code, _, err = cli(capsys, "replay", copy, "--scene", "funnel", "--start", 0.58, 0.02, 0.2)
    assert code == 2 and "never applied (the hardware runs joint impedance)" in err


def test_sunrise_class_has_a_package_line_and_the_option_sets_it(spec_file, tmp_path, capsys):
    code, _, err = cli(capsys, "export", spec_file, "--target", "sunrise", "--out",
                       tmp_path / "s", "--java-package", "com.example.cell")
    assert code == 0, err
    java = (tmp_path / "s" / "ComplyImpedance.java").read_text()
    lines = [ln for ln in java.splitlines() if ln and not ln.startswith("//")]
    assert lines[0] == "package com.example.cell;"  # the first statement, before the imports
    default = export_files(build_plan(load_spec(spec_file), target("sunrise"), "s"))
    assert b"\npackage application;\n" in default["ComplyImpedance.java"]
    code, _, err = cli(capsys, "export", spec_file, "--target", "sunrise", "--out",
                       tmp_path / "t", "--java-package", "com.class")
    assert code == 2 and "--java-package: expected a Java package name" in err
