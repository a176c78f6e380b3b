"""The Learn tab's export block: pick a robot controller and download the learned spec in its form,
a zip of the controller's own files and ``export.json`` (``comply export``, docs/export.md).

Unzipped, the folder is what ``comply replay DIR --scene ... --start ...`` verifies. A multi-phase
spec downloads as a sequence (one folder per phase and the top ``export.json``, :mod:`app.export.
chain`), as ``comply export`` writes it.

Intent: EXPORT_CONTROLLER (:class:`ControllerChoice`: the controller picked at the click).
"""

from __future__ import annotations

from dataclasses import dataclass

import viser

from app.export import TARGETS
from learner.errors import ComplyError

from ..intents import ControllerChoice, Intent, Kind
from ..port import StudioPort, Wiring
from ..state import Panel, StudioState
from ..widgets import assign

#: the export block sits in the Learn tab, under the learn's own widgets
NAME, TITLE, ICON, PANEL = "export", "Learn", viser.Icon.BRAIN, Panel.EXPORT

DEFAULT_TARGET = "crisp"
NO_EXPORT_TEXT = "Learn first, then download the spec as a controller's files."


@dataclass
class ExportPanel:
    target: viser.GuiDropdownHandle
    download: viser.GuiButtonHandle
    status: viser.GuiMarkdownHandle


def build(gui: viser.GuiApi, state: StudioState) -> ExportPanel:
    with gui.add_folder("Export to a robot", expand_by_default=True):
        target = gui.add_dropdown(
            "Controller", options=tuple(TARGETS), initial_value=DEFAULT_TARGET,
            hint="crisp: six task.k_* parameters; franka-ros2, fzi, sunrise: six values in a frame; "
                 "libfranka: 6x6 C++; ur: force mode (compliant axes only). docs/export.md")
        download = gui.add_button("Download controller zip", icon=viser.Icon.DOWNLOAD)
        status = gui.add_markdown(NO_EXPORT_TEXT)
    return ExportPanel(target, download, status)


def wire(panel: ExportPanel, wiring: Wiring) -> None:
    panel.download.on_click(lambda e: wiring.submit(Intent(
        Kind.EXPORT_CONTROLLER, ControllerChoice(str(panel.target.value)), e.client)))


def show(panel: ExportPanel, studio: StudioPort) -> None:
    assign(panel.status, "content", studio.state.export_message or NO_EXPORT_TEXT)


def draw(panel: ExportPanel, studio: StudioPort, frame: int) -> None:
    """Nothing of the export block moves between redraws."""


def on_export_controller(studio: StudioPort, intent: Intent) -> None:
    """Build the export of the current spec for the picked controller and send it as a zip."""
    from app.export import target
    from app.export.chain import chain_export_files
    from app.export.folder import export_files, zip_bytes
    from app.export.plan import build_plan

    s = studio.state
    if s.spec is None:
        raise ComplyError("nothing to export: learn a spec first (Learn)")
    t = target(intent.payload.target)
    label = f"the studio's spec ({len(s.spec.demonstrations)} demonstrations)"
    if getattr(s.spec, "phases", None) is not None:  # a sequence: one export per phase
        files, plans = chain_export_files(s.spec, t, label)
    else:
        plans = [build_plan(s.spec, t, label)]
        files = export_files(plans[0])
    folder = f"comply-{t.name}"
    data = zip_bytes(files, folder)
    s.last_controller_export = data
    client = intent.client
    for c in [client] if client is not None else studio.clients():
        c.send_file_download(f"{folder}.zip", data, save_immediately=True)
    n_clamped = sum(len(p.clamped) for p in plans)
    clamped = f", {n_clamped} values clamped" if n_clamped else ""
    s.export_message = (f"Exported `{folder}.zip` ({t.title}{clamped}): "
                        f"{', '.join(f'`{f}`' for f in sorted(files))}. Check it: "
                        f"`comply replay {folder} --scene ... --start ...`")
    s.dirty.add(Panel.EXPORT)


HANDLERS = {Kind.EXPORT_CONTROLLER: on_export_controller}
