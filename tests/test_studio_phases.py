"""A multi-phase task in the studio, without a browser (issue 21): on ``trough-notch`` the kept
demonstrations are cut into phases after Stop (trail colours, the timeline), Learn learns the
chain and lists its phases, Replay says the phase it is in and ends in, the export block
downloads the sequence. One studio, four scripted demonstrations, one replay."""

from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest

from app.studio import phase_marks
from learner import LearnedChain
from scenes.teacher import scripted_batch
from studio_loop import drive

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def studio(tmp_path_factory):
    from app.studio import Studio

    s = Studio(port=0, sessions_dir=tmp_path_factory.mktemp("sessions"), examples_dir=None,
               start_loop=False)
    s.gui.world.scene.value = "trough-notch"
    drive(s, lambda: s.world.name == "trough-notch")
    for d in scripted_batch(s.world.world, 4, seed=3):
        s.state.store.add(d)
    yield s
    s.stop()


def test_a_multi_phase_scene_learns_its_phases_by_default(studio):
    assert studio.state.learn_settings.phases == "auto"
    studio.tick(1 / 60)
    assert studio.gui.learn.phases.value == "auto"


def test_the_recordings_show_their_phases_colours_and_timeline(studio):
    phase_marks.start(studio)  # what Stop does
    drive(studio, lambda: studio.state.phase_job is None and studio.state.phase_labels,
          timeout_s=120)
    labels = studio.state.phase_labels
    assert set(labels) == {d.name for d in studio.state.store.demos}
    assert all(set(np.unique(v)) >= {0, 1} for v in labels.values())
    studio.state.selected_demo = studio.state.store.demos[0].name
    studio.state.dirty.add(phase_marks.Panel.TEACH)
    studio.tick(1 / 60)
    assert "phase 1:" in studio.gui.teach.phases.content
    assert "phase 2:" in studio.gui.teach.phases.content
    assert studio.gui.teach.timeline.visible
    img = phase_marks.timeline_image(studio.state.store.demos[0].t, next(iter(labels.values())))
    colours = {tuple(c) for c in img[0]}
    assert {phase_marks.phase_color(0), phase_marks.phase_color(1)} <= colours


def test_learn_lists_the_phases_and_replay_follows_the_chain(studio):
    studio.gui.learn.learn.value = True
    drive(studio, lambda: isinstance(studio.state.spec, LearnedChain), timeout_s=120)
    text = studio.gui.learn.theta.content
    assert "**2 phases**" in text and "**Phase 1**" in text and "**Phase 2**" in text
    studio.gui.replay.replay.value = True
    drive(studio, lambda: studio.state.replay is not None)
    seen = set()
    for _ in range(2000):
        studio.tick(0.05)
        studio.draw()
        r = studio.state.replay
        if r is None:
            break
        seen.add(r.run.phase)
        if "phase" in studio.gui.replay.outcome.content:
            assert "of 2**" in studio.gui.replay.outcome.content
    assert seen == {0, 1}  # the live run moved on from phase 1 to phase 2
    outcome = studio.state.outcomes[-1]
    assert outcome.success and "ended in phase 2 of 2" in outcome.message


def test_the_export_block_downloads_the_sequence(studio):
    studio.gui.export.download.value = True
    drive(studio, lambda: studio.state.last_controller_export is not None)
    names = zipfile.ZipFile(io.BytesIO(studio.state.last_controller_export)).namelist()
    assert "comply-crisp/export.json" in names
    assert any(n.startswith("comply-crisp/phase-2/") for n in names)
