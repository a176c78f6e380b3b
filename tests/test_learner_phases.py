"""Multi-phase tasks (issue 21): the segmentation recovers known phases from the wrench and the
motion only, each phase is learned by the single-phase learner, the chain's JSON round-trips and
refuses what it must, bad batches are named, and the transition rule fires online at a phase's
end. Synthetic demonstrations (``learner.synthetic_phases``): no physics, a few seconds in all."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from learner import LearnedChain, LearnedSpec, learn, learn_phases, load_any_spec, load_spec
from learner.errors import ComplyError, FileFormatError
from learner.evaluation import direction_error_deg, phase_agreement, teacher_phase_labels
from learner.formats.chain_json import save_chain, spec_from_dict
from learner.phases.segment import segment, visited_phases
from learner.phases.transition import PhaseTracker, first_firing
from learner.synthetic import valley_demo
from learner.synthetic_phases import PHASES, phased_batch, phased_demo

ROOT = Path(__file__).resolve().parents[1]
DOWN, ALONG = PHASES["down"], PHASES["along"]


@pytest.fixture(scope="module")
def batch():
    return phased_batch(6, seed=1)


@pytest.fixture(scope="module")
def chain(batch):
    return learn_phases(batch, "auto")


def test_the_hmm_recovers_the_phases_from_wrench_and_motion(batch):
    seg = segment(batch, "auto")
    assert seg.n_phases == 2 and seg.bic is not None and seg.bic[2] < seg.bic[1]
    agree = [phase_agreement(dp.labels(), teacher_phase_labels(dp.demo)) for dp in seg.demos]
    assert sum(a for a, _ in agree) / sum(n for _, n in agree) >= 0.95
    assert seg.warnings == ()


def test_each_phase_is_learned_by_the_single_phase_learner(chain, batch):
    assert isinstance(chain, LearnedChain) and chain.n_phases == 2
    assert direction_error_deg(chain.phases[0].spec.direction, DOWN) < 5
    assert direction_error_deg(chain.phases[1].spec.direction, ALONG) < 5
    for p in chain.phases:  # a phase spec is a whole single-phase spec: axes, K, warnings
        assert p.spec.n_compliant_axes >= 1
        assert p.spec.n_demonstrations == len(batch)
    # the synthetic batch slides down in one plane (every demonstration at the same x) and along
    # on one height into one apex, so each one-axis phase says that nothing showed a start off
    # that line (issue 19's one line of approach, c2 = x, then z); nothing else warns
    for p in chain.phases:
        assert {w.split(":")[0] for w in p.spec.warnings} <= {"one line of approach"}
    assert [p.transition.rule for p in chain.phases] == ["forward-or-settled", "settled"]
    assert chain.phases[0].transition.agreement["fired"] == len(batch)


def test_a_one_phase_batch_learns_todays_spec_exactly():
    rng = np.random.default_rng(4)
    valley = [valley_demo(rng, side=1 if i % 2 else -1) for i in range(6)]
    spec = learn_phases(valley, "auto")
    assert isinstance(spec, LearnedSpec)
    assert spec.to_json() == learn(valley).to_json()
    assert learn_phases(valley, 1).to_json() == learn(valley).to_json()


def test_the_chain_json_round_trips_and_load_spec_names_it(chain, tmp_path):
    path = tmp_path / "chain.json"
    save_chain(chain, path)
    again = load_any_spec(path)
    assert isinstance(again, LearnedChain) and again.to_json() == chain.to_json()
    d = json.loads(path.read_text())
    assert d["format_version"] == 2 and d["n_phases"] == 2 and len(d["phases"]) == 2
    for entry in d["phases"]:  # every single-phase key, and the transition
        assert {"direction", "speed", "stiffness", "n_compliant_axes", "warnings",
                "transition"} <= set(entry)
    with pytest.raises(FileFormatError, match="multi-phase spec"):
        load_spec(path)
    rng = np.random.default_rng(3)
    one = learn([valley_demo(rng, side=s) for s in (1, -1, 1)])  # a single spec, either way
    assert isinstance(spec_from_dict(one.to_dict()), LearnedSpec)


def _edited(chain, edit):
    d = json.loads(chain.to_json())
    edit(d)
    return d


@pytest.mark.parametrize("edit, words", [
    (lambda d: d["segmentation_model"]["transmat"][2].__setitem__(0, 0.5), "transmat"),
    (lambda d: d["segmentation_model"].__setitem__("n_phases", 3), "shape"),
    (lambda d: d["segmentation_model"]["covars"][0][0].__setitem__(0, -1.0), "covars"),
    (lambda d: d["segmentation_model"].__setitem__("v_scale_m_per_s", True), "v_scale"),
    (lambda d: d["phases"][0]["transition"].__setitem__("rule", "clock"), "rule"),
    (lambda d: d["phases"][0]["transition"].__setitem__("end_states", [0]), "end_states"),
    (lambda d: d["phases"][1]["transition"].__setitem__("rule", "forward-or-settled"),
     "settled"),
    (lambda d: d["phases"][1].__setitem__("speed", 5.0), "phases[1]: speed"),
    (lambda d: d["phases"][0].pop("transition"), "transition"),
    (lambda d: d.__setitem__("format_version", 1), "format_version"),
    (lambda d: d.__setitem__("phases", d["phases"][:1]), "phases"),
])
def test_a_bad_chain_file_is_one_line_naming_the_key(chain, edit, words):
    with pytest.raises(FileFormatError, match=words.replace("[", r"\[").replace("]", r"\]")) \
            as err:
        spec_from_dict(_edited(chain, edit), "chain.json")
    assert "\n" not in str(err.value) and str(err.value).startswith("chain.json")


def test_a_demonstration_missing_a_phase_is_named_and_left_out(batch):
    rng = np.random.default_rng(9)
    short = phased_demo(rng, 1, order=("down",), name="only-down")
    chain = learn_phases(batch[:4] + [short], 2)
    assert any(w.startswith("only-down: no phase 2 found") and "left out" in w
               for w in chain.warnings)
    assert "only-down" not in chain.demonstrations and len(chain.demonstrations) == 4


def test_phases_in_another_order_are_named_and_left_out(batch):
    rng = np.random.default_rng(9)
    swapped = phased_demo(rng, -1, order=("along", "down"), name="swapped")
    chain = learn_phases(batch[:4] + [swapped], "auto")
    assert chain.n_phases == 2
    assert any(w.startswith("swapped: its phases come in the order 2, 1") for w in chain.warnings)
    assert "swapped" not in chain.demonstrations


def test_fewer_demonstrations_than_phases_warns_naming_them(batch):
    chain = learn_phases(batch[:1], 2)
    assert any("2 phases from 1 demonstration (phased-00)" in w for w in chain.warnings)


def test_a_batch_mostly_missing_a_phase_names_each_never_a_silent_chain(batch):
    """Told to find 2 phases in 3 demonstrations of one, the model splits their slide from
    their rest; the push does not turn between them, so each is named and left out."""
    rng = np.random.default_rng(2)
    shorts = [phased_demo(rng, 1, order=("down",), name=f"d{i}") for i in range(3)]
    chain = learn_phases(shorts + batch[:1], 2)
    for name in ("d0", "d1", "d2"):
        assert any(w.startswith(f"{name}: ") and "left out" in w for w in chain.warnings), name
    assert chain.demonstrations == ("phased-00",)
    with pytest.raises(ComplyError):  # none of them shows both
        learn_phases(shorts, 2)


def test_bad_phase_counts_are_one_line(batch):
    for bad in ("x", 0, 9, "2.5", True):
        with pytest.raises(ComplyError, match="phases: expected auto or an integer"):
            learn_phases(batch, bad)


def test_visited_phases_drops_short_runs_and_merges():
    p = np.array([0] * 20 + [1] * 3 + [0] * 20 + [1] * 15)
    assert visited_phases(p) == [0, 1]
    assert visited_phases(np.array([1] * 12 + [0] * 12)) == [1, 0]


def test_the_transition_fires_online_at_the_first_phases_end(chain, batch):
    """The forward algorithm, one sample at a time as a replay runs it, moves on at the first
    phase's end (its rest, or the travel after it), never earlier than the last 0.1 s of the
    slide down (the velocity's window)."""
    for demo in batch:
        tracker = PhaseTracker(chain.model)
        fired = None
        for t, x, f in zip(demo.t, demo.x, demo.f):
            tracker.update(t, x, f)
            if tracker.ended(0, chain.phases[0].transition, t):
                fired = t
                break
        labels = teacher_phase_labels(demo)
        slide_end = demo.t[np.flatnonzero(labels == 1)[0]] - 0.3  # the rest is 0.3 s
        assert fired is not None and fired >= slide_end - 0.1, (demo.name, fired, slide_end)


def test_first_firing_needs_the_dwell():
    t = np.arange(10) * 0.01
    assert first_firing(np.array([0, 1, 1, 0, 1, 1, 1, 1, 1, 1.0]), t, 0.9, 0.03) == 7
    assert first_firing(np.zeros(10), t, 0.9, 0.03) is None


def test_without_hmmlearn_a_multi_phase_learn_is_one_line_and_single_learns_still_run():
    code = ("import sys; sys.modules['hmmlearn'] = None\n"
            "from learner import learn, learn_phases\n"
            "from learner.synthetic_phases import phased_batch\n"
            "demos = phased_batch(2, seed=1)\n"
            "learn(demos)\n"
            "try:\n    learn_phases(demos, 'auto')\nexcept Exception as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    assert out.stdout.strip() == ("the multi-phase learner needs hmmlearn (not installed): "
                                  "pip install -e '.[phases]'")


def test_importing_the_learner_loads_no_hmmlearn():
    mods = subprocess.run(
        [sys.executable, "-c", "import sys, learner, learner.phases.fit, learner.phases.segment,"
         " learner.formats.chain_learning; print('hmmlearn' in sys.modules, 'sklearn' in "
         "sys.modules)"], capture_output=True, text=True, cwd=ROOT, check=True)
    assert mods.stdout.split() == ["False", "False"]
