"""``comply bench`` on a tiny configuration: every section runs, the files hold what they promise.

One run of ``comply bench --tiny`` (a handful of simulated demonstrations and replays on two
workers) is shared by the tests of this module; the numbers are checked for sanity, not speed.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import run_comply


@pytest.fixture(scope="module")
def bench_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    # ~4 min at a load of 7 on 2 cores (every section, the 6-D one included): a generous limit
    r = run_comply("bench", "--tiny", "--out", out / "report", "--rerun", out / "rrd",
                   timeout=900)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return out, r


@pytest.fixture(scope="module")
def results(bench_run):
    out, _r = bench_run
    return json.loads((out / "report" / "results.json").read_text())


def test_results_json_has_the_promised_keys(results):
    assert results["missing"] == []
    for setup in ("valley-direct", "valley-indirect", "funnel", "funnel-tilted"):
        for est in ("robust", "paper", "uncentred"):
            e = results["direction_error"][setup][est]
            assert set(e) >= {"mean", "std", "ci95"}
            assert 0.0 <= e["mean"] <= 180.0
            lo, hi = e["ci95"]
            assert 0.0 <= lo <= e["mean"] <= hi <= 180.0
    assert set(results["theta"]) >= {"min_direct", "max_indirect", "threshold"}
    for scene, r in results["reproduction"].items():
        for ctrl in ("impedance", "isotropic", "stiff"):
            assert 0.0 <= r[ctrl]["success_rate"] <= 1.0
            assert "outside" in r[ctrl]
    assert results["speed"]["sim_steps_per_s"] > 0
    assert results["speed"]["raw_mj_step_per_s"] > 0


def test_results_json_has_issue_21s_phases_part(results):
    """The chain against one spec on the same starts, the segmentation against the teacher's
    labels, each with its Wilson interval (the tiny run: 4 demonstrations, 1 start)."""
    ph = results["phases"]
    assert ph["scene"] == "trough-notch" and ph["teacher"] == "human"
    for part in ("chain", "single", "segmentation_agreement"):
        r = ph[part]
        assert 0.0 <= r["success_rate"] <= 1.0 and len(r["ci95"]) == 2
    assert ph["segmentation_agreement"]["n"] > 0 and len(ph["direction_error_deg"]) >= 1
    assert set(ph["by_teacher"]) == {"human"}


def test_results_json_has_issue_11s_keys(results):
    # the interface issue 11 spells out, added beside every key that was there before
    assert results["segmentation"] == "force"
    for scene in ("valley", "funnel", "funnel-tilted"):
        c = results["contact"][scene]
        assert 0.0 <= c["dropout_fraction"] <= 1.0 and c["peak_impact_force"] > 0.0
    for scene, b in results["baselines"].items():
        for ctrl in ("isotropic", "stiff"):
            assert 0.0 <= b[ctrl]["success_rate"] <= 1.0
            lo, hi = b[ctrl]["ci95"]
            assert lo <= b[ctrl]["success_rate"] <= hi
    assert 0.0 <= results["theta"]["heldout_accuracy"] <= 1.0
    assert 0.0 <= results["theta"]["insample_accuracy"] <= 1.0
    fr = results["friction"]
    assert max(fr["mu"]) >= 1.5 and fr["mu"] == sorted(fr["mu"])
    assert 0.0 <= fr["eq13_agreement"] <= 1.0
    for setup, row in results["direction_error"].items():
        for est in ("paper", "robust", "uncentred"):
            assert len(row[est]["ci95"]) == 2


def test_results_json_has_issue_19s_keys(results):
    """The keys issue 19 spells out, beside today's: the headline spec's rate, one rate per spec
    of the first batches, the k d dᵀ baseline, the crested valley, and the default axis count
    on fresh batches with its Wilson lower bound."""
    for scene, r in results["reproduction"].items():
        assert 0.0 <= r["impedance"]["success_rate"] <= 1.0
        assert r["spec"]["stiffness_rule"] == "perpendicular"
        assert r["spec"]["axis_count"] == "perpendicular"
    for scene, b in results["baselines"].items():
        assert 0.0 <= b["ddT"]["success_rate"] <= 1.0
    for scene, r in results["reproduction_by_batch"].items():
        rates = r["success_rates"]
        assert len(rates) == len(r["specs"]) >= 1 and all(0.0 <= x <= 1.0 for x in rates)
    a = results["axis_scene"]
    assert a["scene"] == "crested-valley"
    for ctrl in ("learned", "ddT"):
        assert 0.0 <= a[ctrl]["success_rate"] <= 1.0
    t = results["theta"]
    assert 0.0 <= t["heldout_wilson_low"] <= t["heldout_accuracy"] <= 1.0
    assert t["heldout_statistic"] == "theta_perp" and t["heldout_batches"] >= 4
    assert set(t["heldout_by_batching"]) == {"taught", "sides"}
    assert 0.0 <= t["kfold_heldout_accuracy"] <= 1.0


def test_every_demonstration_was_taught_by_the_human_teacher_and_none_removed_by_its_flag(results):
    dm = results["demonstrations"]
    assert results["teacher"] == "human"
    for setup, d in dm.items():
        assert d["teacher"] == "human"
        lo = d["learner"]
        # the learner got every demonstration, the failed ones included
        assert lo["demos"] == d["n"] == 8 and lo["failed"] == d["flagged_failed"]
        assert lo["left_out"] == lo["failed_left_out"] + lo["ok_left_out"]


def test_batchings_segmentation_and_warnings_are_reported(results):
    for batching in ("taught", "balanced", "one-sided"):
        for setup in ("valley-direct", "funnel"):
            assert "ci95" in results["batchings"][batching][setup]["robust"]
    seg = results["segmentation_comparison"]["setups"]["valley-direct"]
    assert seg["force"]["n"] > 0 and seg["flag"]["n"] > 0
    assert results["warnings"]["valley-direct"]["batches"] >= 1
    aim = results["warnings"]["aim_goal"]["funnel"]
    assert aim["aim_goal"]["batches"] >= 1 and aim["aim_direction"]["batches"] >= 1


def test_the_robust_direction_follows_the_task_on_the_slides(results):
    # The human-like teacher aims along the fixture's axis with 6° RMS of error; friction tilts
    # the force of a slide by 15-25°, which batches from all sides cancel only in part. Two
    # batches per setup: a loose bound.
    for setup in ("valley-indirect", "funnel", "funnel-tilted"):
        assert results["direction_error"][setup]["robust"]["mean"] < 25.0


def test_paper_numbers_are_shown_beside_ours_not_instead(results):
    assert results["paper"]["theta"]["threshold"] == 8.4
    assert results["theta"]["threshold"] != results["paper"]["theta"]["threshold"]
    assert results["paper"]["direction_error"]["funnel"]["mean"] == 12.3


def test_the_reproduction_classes_its_starts_and_runs_three_controllers(results):
    r = results["reproduction"]["funnel"]
    classes = {s["class"] for s in r["starts"]}
    assert {"inside", "outside", "far"} <= classes
    for s in r["starts"]:
        if s["class"] == "far":
            assert s["controller"] == "impedance"  # far starts: the learned impedance only
    assert r["impedance"]["outside"]["n"] >= 4  # the starts just beyond the rim
    assert set(results["reproduction_by_batch"]["funnel"]) >= {"impedance", "isotropic",
                                                                "stiff", "specs"}


def test_report_and_figures_are_written(bench_run, results):
    out, r = bench_run
    report = (out / "report" / "report.md").read_text()
    for title in ("Headline figures", "Table I", "Fig. 5", "Batch size", "Reproduction",
                  "Repeatability over seeds", "Teacher noise", "Contact", "What batching does",
                  "Force segmentation against the contact flag", "Sanity checks",
                  "Demonstrations and what the learner left out",
                  "Friction (Eq. 13)", "Axis count matters: the crested valley", "Speed"):
        assert f"## {title}" in report
    assert "paper" in report
    for name in results["figures"].values():
        png = out / "report" / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "Table I" in r.stdout  # the tables are printed too
    assert list((out / "rrd").glob("*.rrd"))


def test_six_d_section_learns_both_parts_and_replays_the_learned_and_uniform_wrists(bench_run,
                                                                                   results):
    # issues 14 and 24: the human-like teacher on blade-in-slot, the demonstrations the
    # learner's ends check names left out, the learn part of both halves, and the same tilted
    # starts for the learned 6-D spec, the 3-D spec's stiff wrist and uniformly soft wrists
    sd = results["six_d"]
    assert sd["scene"] == "blade-in-slot" and sd["n_demos"] == 4 and sd["n_starts"] == 1
    assert sd["teacher"] == "human" and "human-like" in sd["teacher_detail"]
    assert sd["n_kept"] + len(sd["discarded"]) == 4 and sd["n_kept"] >= 1
    for key in ("learned", "stiff_wrist", "soft_wrist_2", "soft_wrist_0_5", "soft_wrist_0_1"):
        rate = sd[key]
        assert rate["n"] == 1 and rate["success"] in (0, 1) and len(rate["ci95"]) == 2
        assert rate["success_rate"] == rate["success"] / rate["n"] and rate["label"]
    b, whole = sd["learn"]["batches"], sd["learn"]["all"]
    assert b["n"] == sd["n_kept"] // 4 and len(b["theta_r"]) == b["n"]
    for key in ("direction_error_deg", "plane_error_deg", "rotational_plane_error_deg"):
        if b[key]["mean"] is not None:
            lo, hi = b[key]["ci95"]
            assert 0.0 <= lo <= b[key]["mean"] <= hi <= 180.0
    for key in ("translational_two_axes", "rotational_two_axes", "rotational_axes_right"):
        assert b[key]["n"] == b["n"]  # no batch of 4 when fewer are kept: no interval
        assert (b[key]["ci95"] is None) if b["n"] == 0 else len(b[key]["ci95"]) == 2
    assert whole["n_demos"] == sd["n_kept"] and whole["n"] in (0, 1, 2)
    assert whole["n_rot"] in (0, 1, 2) and sd["learn"]["expected_rotational_compliant_axes"] == 1
    if sd["n_kept"] >= 3:  # the tiny run may keep one (a spec from it pointed up: 172°)
        assert whole["d"] < 45.0  # the blade is pushed down the slot, roughly
    assert set(sd["controllers"]) == {"learned_6d", "3d_stiff_wrist", "soft_wrist",
                                      "soft_wrist_0_5", "soft_wrist_0_1"}
    starts = set()
    for key, c in sd["controllers"].items():
        w = c["went_in"]
        assert w["n"] == 1 and w["success"] in (0, 1)
        lo, hi = w["ci95"]
        assert lo <= w["success_rate"] <= hi
        # a spec from one kept demonstration may never touch (0 N): a real outcome, kept
        assert c["peak_force_n"]["max"] >= c["peak_force_n"]["mean"] >= 0.0
        assert c["peak_torque_nm"]["max"] >= c["peak_torque_nm"]["mean"] >= 0.0
        assert c["tilt_left_deg"]["mean"] >= 0.0
        starts.add(len(c["starts"]))
    assert starts == {1}
    out, r = bench_run
    report = (out / "report" / "report.md").read_text()
    assert "## 6-D, blade-in-slot: what the learner found" in report
    assert "## 6-D, blade-in-slot: tilted starts, the learned wrist and uniform ones" in report
    assert "6-D, blade-in-slot" in r.stdout


def test_six_d_replay_table_reads_its_results():
    # python -m app.bench.six_d and comply bench both draw these rows (app.bench.six_d.section)
    from app.bench import six_d
    from app.bench.six_d.section import replay_rows

    fake_c = {"label": "x", "went_in": {"success": 1, "n": 2, "success_rate": 0.5,
                                        "ci95": [0.1, 0.9]},
              "distance_mm": {"min": 0.1, "max": 9.0}, "peak_force_n": {"mean": 5.0, "max": 9.0},
              "peak_torque_nm": {"mean": 0.5, "max": 1.0},
              "tilt_left_deg": {"mean": 1.0, "std": 0.5}, "simulated_s": 3.0, "wall_s": 4.0}
    res = {"six_d": {"scene": six_d.SCENE, "seed": 14, "n_demos": 4, "teacher": six_d.TEACHER,
                     "teacher_tilt_max_deg": 15.0, "reached_bottom": 4, "n_starts": 2,
                     "replay_tilt_deg": [5.0, 15.0], "controllers": {"learned_6d": fake_c}}}
    text = replay_rows(res).markdown()
    assert "| x | 1/2 (50% [10, 90]) | 0.1-9.0 | 5.0 (max 9.0) | 0.50 (max 1.00) |" in text
    assert "tilted 5-15°" in text and "(Wilson" not in text.split("|")[0]


def test_friction_sweep_marks_eq_13s_prediction(results):
    fr = results["friction"]["funnel"]
    assert fr["eq13_agreement"] == pytest.approx(np.mean([p["agreement_push"]
                                                          for p in fr["points"]]))
    assert fr["mu_predicted"] == pytest.approx(np.tan(np.deg2rad(fr["alpha_deg"])))
    assert [p["predicted_slides"] for p in fr["points"]] == [p["mu"] < fr["mu_predicted"]
                                                             for p in fr["points"]]


def test_grid_starts_are_classed_against_the_scene_region():
    from app.bench.reproduction_starts import OUTSIDE_BAND_M, grid_starts, outside_starts
    from scenes.registry import scene_info
    info = scene_info("funnel")
    region = info.start_region
    starts = grid_starts("funnel", 11)
    assert len(starts) == 121
    classes = {c for _p, c, _uv in starts}
    assert classes == {"inside", "margin", "outside", "far"}
    for p, c, (u, v) in starts:
        assert (c == "inside") == region.contains(p)
        r = np.hypot(u, v)
        if c == "margin":
            assert region.half_u < r <= info.opening_radius
        if c == "outside":
            assert info.opening_radius < r <= info.opening_radius + OUTSIDE_BAND_M + 1e-9
    ring = outside_starts("funnel", 8)
    assert [c for _p, c, _uv in ring] == ["outside"] * 8
    valley = outside_starts("valley", 8)
    assert all(c == "outside" and abs(u) > 0.07 for _p, c, (u, _v) in valley)


@pytest.mark.parametrize("flags, words", [(["--workers", "0"], "--workers"),
                                          (["--engine", "spark"], "--engine"),
                                          (["--address", "127.0.0.1:1"], "--address")])
def test_bench_rejects_bad_workers_and_engines_in_one_line(flags, words, tmp_path, capsys):
    from app.cli import main
    assert main(["bench", *flags, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert not (tmp_path / "out").exists()


def test_a_new_claim_is_one_section_in_the_list(tmp_path):
    """What issues 19-24 add: a section's part lands in results.json, its table in report.md
    and on the console, its headline row in the headline, its figure beside; a step that cannot
    run is `missing` and the next section still runs."""
    from rich.console import Console

    from app.bench.config import BenchConfig
    from app.bench.runner import run_bench
    from app.bench.section import Figure, Section, Table
    from app.fanout import LocalEngine
    from learner.errors import ComplyError

    def run(ctx):
        return {"my_claim": {"rate": ctx.step("my_step", lambda: 0.5)}}

    def broken(ctx):
        ctx.step("broken_step", lambda: (_ for _ in ()).throw(ComplyError("no scene")))
        return None

    def draw(res, path):
        path.write_bytes(b"\x89PNG\r\n\x1a\n")

    mine = Section("my_claim", run, (lambda res: Table("My claim", ["rate"],
                                                        [[str(res["my_claim"]["rate"])]],
                                                        "A note."),),
                   lambda res: [["my claim", "0.5", "the paper's"]],
                   Figure("my_claim", "my_claim.png", draw))
    console = Console(record=True, width=120)
    res = run_bench(BenchConfig.tiny(), tmp_path, console, engine=LocalEngine(1),
                    sections=(Section("broken", broken), mine))
    saved = json.loads((tmp_path / "results.json").read_text())
    assert saved["my_claim"] == {"rate": 0.5} and res["figures"] == {"my_claim": "my_claim.png"}
    assert [m["section"] for m in saved["missing"]] == ["broken_step"]
    assert set(saved["timings_s"]) == {"broken_step", "my_step", "total"}
    report = (tmp_path / "report.md").read_text()
    assert "| my claim | 0.5 | the paper's |" in report and "## My claim" in report
    assert "![my_claim](my_claim.png)" in report and "My claim" in console.export_text()


def test_a_push_straight_down_meets_a_45_degree_wall_at_45_degrees():
    from app.bench.eq13 import push_angle_deg, wall_normal
    from scenes.registry import scene_info
    for scene in ("valley", "funnel"):
        info = scene_info(scene)
        region = info.start_region
        for s in (1, -1):
            start = region.center + s * 0.5 * region.half_u * region.u_dir + 0.03 * region.axis
            assert push_angle_deg([0, 0, -1.0], info, start) == pytest.approx(45.0)
            n = wall_normal(info, start)
            assert n @ region.axis > 0 and s * (n @ region.u_dir) < 0  # up, facing the middle


def test_bench_says_when_out_is_not_a_folder(tmp_path):
    f = tmp_path / "file"
    f.write_text("")
    r = run_comply("bench", "--tiny", "--out", f)
    assert r.returncode == 2 and "not a folder" in r.stderr and "Traceback" not in r.stderr


def test_speed_benchmark_returns_its_figures():
    from app.bench.speed import bench_speed

    r = bench_speed(steps=300, repeats=1)
    assert set(r) >= {"sim_steps_per_s", "raw_mj_step_per_s", "ratio"}
    assert r["sim_steps_per_s"] > 0 and r["raw_mj_step_per_s"] > 0
    assert r["ratio"] == pytest.approx(r["raw_mj_step_per_s"] / r["sim_steps_per_s"])
