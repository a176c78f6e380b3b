"""Multi-phase tasks on the command line (issue 21): ``comply scenes --json`` lists the phases,
``comply learn --phases auto`` writes the chain (a one-phase learn keeps today's format),
``comply replay`` runs it and says the phase it ended in, ``comply export`` writes the sequence
and ``comply replay DIR`` replays it from the files; bad counts are one line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import run_comply
from learner.evaluation import direction_error_deg
from scenes.registry import SCENES

pytestmark = pytest.mark.slow
START = ("0.54", "0.06", "0.19")


@pytest.fixture(scope="module")
def chain_file(trough_session, tmp_path_factory):
    out = tmp_path_factory.mktemp("chain") / "chain.json"
    r = run_comply("learn", trough_session, "--phases", "auto", "--json", "--out", out)
    assert r.returncode == 0, r.stderr
    return out, json.loads(r.stdout)


def test_scenes_json_lists_every_scenes_phases():
    rows = {row["name"]: row for row in json.loads(run_comply("scenes", "--json").stdout)}
    assert set(rows) == set(SCENES)
    trough = rows["trough-notch"]
    assert trough["n_phases"] == 2
    assert [p["direction"] for p in trough["phases"]] == [[0, 0, -1], [1, 0, 0]]
    assert all(r["n_phases"] == 1 and len(r["phases"]) == 1 for n, r in rows.items()
               if n != "trough-notch")


def test_learn_phases_auto_writes_the_chain_with_each_phases_fields(chain_file):
    path, d = chain_file
    assert json.loads(path.read_text()) == d
    assert d["format_version"] == 2 and d["n_phases"] == 2
    truth = [p.direction for p in SCENES["trough-notch"].phases]
    for entry, want in zip(d["phases"], truth):
        assert {"direction", "speed", "stiffness", "n_compliant_axes", "warnings",
                "transition"} <= set(entry)
        assert direction_error_deg(np.array(entry["direction"]), want) < 10
    assert d["phases"][0]["transition"]["rule"] == "forward-or-settled"
    assert d["phases"][1]["transition"] == {"rule": "settled"}


def test_learn_without_phases_keeps_todays_format(trough_session):
    d = json.loads(run_comply("learn", trough_session, "--json").stdout)
    assert "phases" not in d and d["format_version"] == 1


def test_replay_runs_the_chain_and_says_the_phase_it_ended_in(chain_file):
    r = run_comply("replay", chain_file[0], "--scene", "trough-notch", "--start", *START,
                   "--json")
    out = json.loads(r.stdout)
    assert r.returncode == 0 and out["success"] and out["phase"] == 2 and out["n_phases"] == 2
    assert [s["from_phase"] for s in out["switches"]] == [1]


def test_export_writes_the_sequence_and_replay_reads_it_back(chain_file, tmp_path):
    folder = tmp_path / "lf"
    r = run_comply("export", chain_file[0], "--target", "libfranka", "--out", folder)
    assert r.returncode == 0, r.stderr
    top = json.loads((folder / "export.json").read_text())
    assert top["format_version"] == 2 and [p["folder"] for p in top["phases"]] == \
        ["phase-1", "phase-2"]
    assert "header per phase" in top["sequence"]["target_takes"]
    assert json.loads((folder / "phase-2" / "export.json").read_text())["sequence"]["phase"] == 2
    r = run_comply("replay", folder, "--scene", "trough-notch", "--start", *START)
    assert r.returncode == 0 and "ended in phase 2 of 2" in r.stdout
    assert "same outcome" in r.stdout


@pytest.mark.parametrize("bad", ["0", "x", "9"])
def test_a_bad_phase_count_is_one_line_and_exit_2(trough_session, bad):
    r = run_comply("learn", trough_session, "--phases", bad)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "phases" in r.stderr


def test_every_target_writes_a_sequence_it_reads_back(chain_file, tmp_path):
    """Each target says what it takes of a sequence, and its phase folders read back as its own
    exports; writing over a previous sequence (--force) replaces only what it wrote."""
    from app.export import TARGETS
    from app.export.chain import SEQUENCE, chain_export_files, load_chain_export
    from app.export.folder import write_folder
    from learner import load_any_spec

    assert set(SEQUENCE) == set(TARGETS)
    chain = load_any_spec(chain_file[0])
    for name, t in TARGETS.items():
        files, _ = chain_export_files(chain, t, "chain.json")
        folder = write_folder(files, tmp_path / name)
        back = load_chain_export(folder)
        assert [p.target.name for p in back.phases] == [name, name]
        assert back.files_chain().n_phases == 2
        (folder / "mine.txt").write_text("the user's")
        write_folder(files, folder, force=True)
        assert (folder / "mine.txt").exists() and load_chain_export(folder).model.n_phases == 2
