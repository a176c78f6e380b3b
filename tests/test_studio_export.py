"""The Learn tab's export block: pick a controller, download the learned spec as its zip.

These drive the studio's loop without a browser (viser fires callbacks when ``.value`` is set
from Python). In the real page, every target is downloaded, unpacked and read back, and one is
verified with ``comply replay``, by the new user's journey (``tests/test_studio_teach_browser.py``).
"""

from __future__ import annotations

import io
import json
import time
import zipfile

import numpy as np
import pytest

from app.studio.intents import ControllerChoice, Intent, Kind
from learner.synthetic import funnel_demo

TIMEOUT_MS = 120_000  # generous: the CPU is shared and WebGL is software-rendered


def settle(studio, until, timeout_s: float = 20.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not until():
        if time.monotonic() > deadline:
            raise TimeoutError("the studio did not get there")
        studio.tick(1 / 60)
        time.sleep(0.01)


def add_funnel_demos(studio, n: int = 4) -> None:
    rng = np.random.default_rng(1)
    for i in range(n):
        studio.state.store.add(funnel_demo(rng, azimuth=2 * np.pi * i / n).with_name(f"syn{i}"))


@pytest.fixture
def studio(tmp_path):
    from app.studio import Studio

    s = Studio(port=0, sessions_dir=tmp_path / "sessions", examples_dir=None, start_loop=False)
    yield s
    s.stop()


def test_export_before_learning_is_one_notification_and_changes_nothing(studio):
    studio.submit(Intent(Kind.EXPORT_CONTROLLER, ControllerChoice("crisp")))
    studio.tick(1 / 60)
    assert studio.state.notifications[-1] == ("Not done",
                                              "nothing to export: learn a spec first (Learn)")
    assert studio.state.last_controller_export is None


def test_the_click_carries_the_controller_picked_then(studio):
    add_funnel_demos(studio)
    studio.gui.learn.learn.value = True  # a click
    settle(studio, lambda: studio.state.spec is not None)
    studio.gui.export.target.value = "fzi"
    studio.gui.export.download.value = True  # a click: the payload holds "fzi"
    studio.gui.export.target.value = "ur"  # changed before the loop handles it
    settle(studio, lambda: studio.state.last_controller_export is not None)
    names = zipfile.ZipFile(io.BytesIO(studio.state.last_controller_export)).namelist()
    assert sorted(names) == ["comply-fzi/cartesian_compliance_controller.yaml",
                             "comply-fzi/comply_stiffness_frame.urdf.xacro",
                             "comply-fzi/export.json"]
    settle(studio, lambda: "comply-fzi.zip" in studio.gui.export.status.content)
    m = json.loads(zipfile.ZipFile(io.BytesIO(studio.state.last_controller_export))
                   .read("comply-fzi/export.json"))
    np.testing.assert_array_equal(np.array(m["stiffness_6x6"])[:3, :3], studio.state.spec.stiffness)
