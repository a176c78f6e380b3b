"""The Learn tab's export block: download the learned spec as JSON (what ``comply learn``
writes), or pick a robot controller and download the spec in its form, a zip of the controller's
own files and ``export.json`` (``comply export``, docs/export.md).

Unzipped, the folder is what ``comply replay DIR --scene ... --start ...`` verifies; the spec
JSON is what ``comply replay SPEC``, ``comply export SPEC`` and ``comply check`` read. A
multi-phase spec downloads as a sequence (one folder per phase and the top ``export.json``,
:mod:`app.export.chain`), as ``comply export`` writes it, and its JSON as ``comply learn
--phases`` writes it.

The block's line always tells the state of the current spec: "learn first" without one, what
can be downloaded once there is one, then the result of the latest download of *this* spec
(a new spec, a new session, a loaded one clear it: :meth:`app.studio.state.StudioState.
adopt_spec`). A download that fails says so there and in one notification
(:mod:`app.studio.downloads`).

Intents: EXPORT_SPEC, EXPORT_CONTROLLER (:class:`ControllerChoice`: the controller picked at the
click).
"""

from __future__ import annotations

from dataclasses import dataclass

import viser

from app.export import TARGETS
from learner.errors import ComplyError

from .. import downloads
from ..intents import ControllerChoice, Intent, Kind
from ..port import StudioPort, Wiring
from ..state import Panel, StudioState
from ..widgets import assign

#: the export block sits in the Learn tab, under the learn's own widgets
NAME, TITLE, ICON, PANEL = "export", "Learn", viser.Icon.BRAIN, Panel.EXPORT

DEFAULT_TARGET = "crisp"
NO_EXPORT_TEXT = "Learn first, then download the spec as JSON or as a controller's files."


@dataclass
class ExportPanel:
    spec_json: viser.GuiButtonHandle
    target: viser.GuiDropdownHandle
    download: viser.GuiButtonHandle
    status: viser.GuiMarkdownHandle


def build(gui: viser.GuiApi, state: StudioState) -> ExportPanel:
    with gui.add_folder("Export to a robot", expand_by_default=True):
        spec_json = gui.add_button("Download spec (JSON)", icon=viser.Icon.FILE_DOWNLOAD,
                                   hint="The learned spec as comply learn writes it: d, K, the "
                                        "compliant axes, θ, the warnings (docs/formats.md).")
        target = gui.add_dropdown(
            "Controller", options=tuple(TARGETS), initial_value=DEFAULT_TARGET,
            hint="crisp: six task.k_* parameters; franka-ros2, fzi, sunrise: six values in a frame; "
                 "libfranka: 6x6 C++; ur: force mode (compliant axes only). docs/export.md")
        download = gui.add_button("Download controller zip", icon=viser.Icon.DOWNLOAD)
        status = gui.add_markdown(NO_EXPORT_TEXT)
    return ExportPanel(spec_json, target, download, status)


def wire(panel: ExportPanel, wiring: Wiring) -> None:
    panel.spec_json.on_click(lambda e: wiring.submit(Intent(Kind.EXPORT_SPEC, client=e.client)))
    panel.download.on_click(lambda e: wiring.submit(Intent(
        Kind.EXPORT_CONTROLLER, ControllerChoice(str(panel.target.value)), e.client)))


def status_text(studio: StudioPort) -> str:
    """The block's line: learn first; ready (what the spec is); or the latest download of it."""
    s = studio.state
    if s.spec is None:
        return NO_EXPORT_TEXT
    if s.export_message:
        return s.export_message
    return (f"Ready: the spec learned from {len(s.spec.demonstrations)} demonstrations on "
            f"{studio.world.name}. Download it as JSON, or pick a controller and download its "
            "files.")


def show(panel: ExportPanel, studio: StudioPort) -> None:
    assign(panel.status, "content", status_text(studio))


def draw(panel: ExportPanel, studio: StudioPort, frame: int) -> None:
    """Nothing of the export block moves between redraws."""


def _status(studio: StudioPort):
    def set_line(line: str) -> None:
        studio.state.export_message = line
        studio.state.dirty.add(Panel.EXPORT)
    return set_line


def _spec_or_refuse(studio: StudioPort):
    if studio.state.spec is None:
        raise ComplyError("nothing to export: learn a spec first (Learn)")
    return studio.state.spec


def on_export_spec(studio: StudioPort, intent: Intent) -> None:
    """Send the current spec as JSON, byte for byte what ``comply learn --out`` writes."""
    def make() -> downloads.Made:
        spec = _spec_or_refuse(studio)
        name = f"{studio.world.name}-spec.json"
        data = (spec.to_json() + "\n").encode()
        return name, data, (f"Downloaded `{name}` ({len(data) // 1024 + 1} kB, "
                            f"{len(spec.demonstrations)} demonstrations). Check it: "
                            f"`comply replay {name} --scene {studio.world.name} --start ...`")
    studio.state.last_spec_export = downloads.offer(studio, intent.client, "the spec (JSON)",
                                                    make, _status(studio))


def on_export_controller(studio: StudioPort, intent: Intent) -> None:
    """Build the export of the current spec for the picked controller and send it as a zip."""
    from app.export import target
    from app.export.chain import chain_export_files
    from app.export.folder import export_files, zip_bytes
    from app.export.plan import build_plan

    def make() -> downloads.Made:
        spec = _spec_or_refuse(studio)
        t = target(intent.payload.target)
        label = f"the studio's spec ({len(spec.demonstrations)} demonstrations)"
        if getattr(spec, "phases", None) is not None:  # a sequence: one export per phase
            files, plans = chain_export_files(spec, t, label)
        else:
            plans = [build_plan(spec, t, label)]
            files = export_files(plans[0])
        folder = f"comply-{t.name}"
        n_clamped = sum(len(p.clamped) for p in plans)
        clamped = f", {n_clamped} values clamped" if n_clamped else ""
        return (f"{folder}.zip", zip_bytes(files, folder),
                f"Downloaded `{folder}.zip` ({t.title}{clamped}): "
                f"{', '.join(f'`{f}`' for f in sorted(files))}. Check it: "
                f"`comply replay {folder} --scene {studio.world.name} --start ...`")
    studio.state.last_controller_export = downloads.offer(
        studio, intent.client, f"the {intent.payload.target} controller zip", make,
        _status(studio))


HANDLERS = {Kind.EXPORT_SPEC: on_export_spec, Kind.EXPORT_CONTROLLER: on_export_controller}
