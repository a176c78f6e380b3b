"""The Sessions tab: save/load in ``sessions/``, the shipped examples, zip export and import."""

from __future__ import annotations

from dataclasses import dataclass

import viser


@dataclass
class SessionsGui:
    name: viser.GuiTextHandle
    save: viser.GuiButtonHandle
    saved: viser.GuiDropdownHandle
    load: viser.GuiButtonHandle
    export: viser.GuiButtonHandle
    upload: viser.GuiUploadButtonHandle
    info: viser.GuiMarkdownHandle


NO_SESSION = "(none)"


def build_sessions_gui(gui: viser.GuiApi, session_names: tuple[str, ...]) -> SessionsGui:
    name = gui.add_text("Session name", initial_value="my-session")
    save = gui.add_button("Save session", icon=viser.Icon.DEVICE_FLOPPY)
    options = session_names or (NO_SESSION,)
    saved = gui.add_dropdown("Saved / example sessions", options=options,
                             initial_value=options[0])
    load = gui.add_button("Load session", icon=viser.Icon.FOLDER_OPEN)
    export = gui.add_button("Export zip", icon=viser.Icon.DOWNLOAD,
                            hint="Session + learned spec + a Rerun .rrd of demos and replays.")
    upload = gui.add_upload_button("Import zip", icon=viser.Icon.UPLOAD, mime_type=".zip")
    info = gui.add_markdown("")
    return SessionsGui(name, save, saved, load, export, upload, info)
