"""A session belongs to one scene, and every download works or says why (issue 25, items 1-3).

The real studio, its loop ticked by the test; a scripted tab (``tests/studio_client.py``) where a
dialog must be answered. The same journey in Chromium with a real mouse is
``tests/test_studio_teach_browser.py``.
"""

from __future__ import annotations

import json
import sys
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from app.studio.intents import (ControllerChoice, Intent, Kind, SceneChoice, SessionChoice,
                                SessionName)
from learner.synthetic import funnel_demo, valley_demo
from studio_client import notified, viser_client, wait

ROOT = Path(__file__).resolve().parents[1]


def funnel_demos(n: int = 4):
    rng = np.random.default_rng(3)
    return [funnel_demo(rng, azimuth=a).with_name(f"f{i}")
            for i, a in enumerate(np.linspace(0, 2 * np.pi, n, endpoint=False))]


@pytest.fixture
def studio(tmp_path):
    from app.studio import Studio

    s = Studio(port=0, sessions_dir=tmp_path / "sessions", examples_dir=None, start_loop=False)
    yield s
    s.stop()


def tick_until(studio, until, timeout_s: float = 30.0) -> None:
    wait(lambda: (studio.tick(1 / 60, draw=False), until())[1], timeout_s)


def learned(studio) -> None:
    for d in funnel_demos():
        studio.state.store.add(d)
    studio.gui.learn.learn.value = True  # a click
    tick_until(studio, lambda: studio.state.spec is not None)


def test_every_controller_target_works_after_the_readmes_install():
    """``pip install -e .`` brings what every target the studio offers needs (PyYAML)."""
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    assert any(d.lower().startswith("pyyaml") for d in deps), deps


def test_the_export_line_always_tells_the_current_spec(studio):
    assert studio.gui.export.status.content.startswith("Learn first")
    learned(studio)
    assert studio.gui.export.status.content.startswith("Ready: the spec learned from 4")
    studio.gui.export.download.value = True  # crisp, the default
    tick_until(studio, lambda: "Downloaded `comply-crisp.zip`" in studio.gui.export.status.content)
    studio.gui.learn.threshold.value = 2.5  # a new spec: the download was of the old one
    tick_until(studio, lambda: studio.gui.export.status.content.startswith("Ready"))


def test_a_failed_download_says_what_to_do_and_the_old_line_goes(studio, monkeypatch):
    learned(studio)
    studio.gui.export.target.value = "libfranka"
    studio.gui.export.download.value = True
    tick_until(studio, lambda: "comply-libfranka.zip" in studio.gui.export.status.content)
    monkeypatch.setitem(sys.modules, "yaml", None)  # as in an environment without PyYAML
    n = len(studio.state.notifications)
    studio.submit(Intent(Kind.EXPORT_CONTROLLER, ControllerChoice("crisp")))
    body = notified(studio, n)
    assert "pip install pyyaml" in body
    studio.tick(1 / 60, draw=False)
    line = studio.gui.export.status.content
    assert line.startswith("**Not downloaded**") and "libfranka" not in line


def test_the_spec_downloads_as_the_json_comply_learn_writes(studio):
    from learner import LearnedSpec

    learned(studio)
    studio.submit(Intent(Kind.EXPORT_SPEC))
    tick_until(studio, lambda: "funnel-spec.json" in studio.gui.export.status.content)
    data = studio.state.last_spec_export
    assert data == (studio.state.spec.to_json() + "\n").encode()
    back = LearnedSpec.from_dict(json.loads(data), source="download")
    np.testing.assert_array_equal(back.stiffness, studio.state.spec.stiffness)


def test_changing_the_scene_starts_a_new_session_and_nothing_of_the_last_stays(studio):
    learned(studio)
    old_folder = studio.state.store.folder
    studio.submit(Intent(Kind.EXPORT_SPEC))
    assert "middle of the opening" in studio.gui.teach.steps.content  # the funnel's steps
    studio.gui.teach.selected.value = studio.state.store.demos[-1].name  # its plots shown
    tick_until(studio, lambda: np.any(studio.gui.teach.force_plot.data[-1]))  # a demo's |f|
    studio.gui.world.scene.value = "valley"  # from Python: no tab to ask, it goes ahead
    tick_until(studio, lambda: studio.world.name == "valley")
    studio.tick(1 / 60)
    s, gui = studio.state, studio.gui
    assert len(s.store) == 0 and s.store.scene["name"] == "valley" and s.spec is None
    assert gui.teach.demos.content == "No demonstrations yet."
    assert "groove" in gui.teach.steps.content and "opening" not in gui.teach.steps.content
    assert not any(np.any(y) for y in gui.teach.force_plot.data[1:])  # the funnel's plots
    assert not any(np.any(y) for y in gui.teach.speed_plot.data[1:])
    assert gui.learn.theta.content.startswith("Learn from the kept")
    assert gui.export.status.content.startswith("Learn first")
    assert not studio.overlays.spec.direction._handle.visible  # the funnel's d arrow
    assert not studio.overlays.demo_trails._line.visible
    assert not s.outcomes and gui.replay.outcome.content == "No replay yet."
    assert old_folder.name in gui.sessions.info.content  # where the funnel's demos stay
    assert old_folder.name in s.session_labels
    n = len(s.notifications)
    studio.submit(Intent(Kind.EXPORT, SessionName("x")))  # nothing of the funnel's to export
    assert "nothing to export" in notified(studio, n)
    s.store.add(valley_demo(np.random.default_rng(0), side=1, style="direct", name="v0"))
    from learner.formats.session import load_session
    assert load_session(s.store.folder).scene["name"] == "valley"  # a folder of its own


def test_each_scene_has_its_own_teaching_steps():
    from app.studio.teach_steps import steps_markdown
    from scenes.registry import SCENES

    steps = {name: steps_markdown(info.kind) for name, info in SCENES.items()}
    assert "rotation rings" in steps["peg-in-hole"] and "tilt" in steps["peg-in-hole"]
    assert steps["blade-in-slot"] == steps["peg-in-hole"]
    assert "groove" in steps["valley"] and "opening" not in steps["valley"]
    assert "opening" in steps["funnel"] and "opening" in steps["chamfered-hole"]
    assert all(s.startswith("**How to teach") for s in steps.values())


@pytest.mark.parametrize("answer", ["Cancel", "New session on valley"])
def test_a_tab_is_asked_first_when_demonstrations_are_not_saved(studio, answer):
    for d in funnel_demos(2):
        studio.state.store.add(d)
    with viser_client(studio, studio.server.get_port()):
        client = next(iter(studio.server.get_clients().values()))
        studio.submit(Intent(Kind.SCENE, SceneChoice("valley", 0.25), client))
        tick_until(studio, lambda: studio.gui.sessions.session_dialog.modal is not None)
        assert studio.world.name == "funnel" and studio.gui.world.scene.value == "funnel"
        assert "**2** demonstrations not saved" in studio.state.session_prompt.question
        button = next(h for h in client.gui._gui_input_handle_from_uuid.values()
                      if getattr(h, "label", None) == answer)
        button.value = True  # the click
        tick_until(studio, lambda: studio.state.session_prompt is None)
        studio.tick(1 / 60, draw=False)
        assert studio.gui.sessions.session_dialog.modal is None
    if answer == "Cancel":
        assert studio.world.name == "funnel" and len(studio.state.store) == 2
    else:
        assert studio.world.name == "valley" and len(studio.state.store) == 0


def test_a_saved_session_changes_scene_without_asking(studio):
    for d in funnel_demos(2):
        studio.state.store.add(d)
    studio.gui.sessions.save.value = True  # "my-session"
    tick_until(studio, lambda: studio.state.store.unsaved == 0)
    with viser_client(studio, studio.server.get_port()):
        client = next(iter(studio.server.get_clients().values()))
        studio.submit(Intent(Kind.NEW_SESSION, client=client))
        tick_until(studio, lambda: len(studio.state.store) == 0)
        assert studio.state.session_prompt is None


def test_a_session_that_mixes_scenes_is_refused_in_one_line(studio, tmp_path):
    from learner.formats.session import save_session

    rng = np.random.default_rng(1)
    funnel = funnel_demo(rng, azimuth=0.0).with_name("f0")
    valley = replace(valley_demo(rng, side=1, style="direct", name="v0"), meta={"scene": "valley"})
    funnel = replace(funnel, meta={"scene": "funnel"})
    folder = studio.sessions_dir / "mixed"
    save_session(folder, {"name": "valley", "friction": 0.25}, [valley, funnel])
    from app.studio.session_list import refresh_session_list
    refresh_session_list(studio)
    n = len(studio.state.notifications)
    studio.submit(Intent(Kind.LOAD, SessionChoice("mixed")))
    body = notified(studio, n)
    assert "mixes scenes: f0 was recorded on funnel, the session is valley's" in body, body
    assert "\n" not in body and studio.world.name == "funnel" and len(studio.state.store) == 0
