"""The Sessions tab: save and load folders in ``sessions/`` (the shipped examples listed first),
Export zip (a download) and Import zip (an upload).

Everything is read completely before the studio's state is touched, so a bad folder or upload
gives one notification and changes nothing. The zip itself is :mod:`app.files.session_zip`.

Intents: SAVE, SESSION_PICKED, LOAD, EXPORT, IMPORT.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import viser

from app.files.session_zip import export_zip, import_zip
from learner.errors import ComplyError

from ..demo_store import working_store
from ..intents import Intent, Kind, SessionChoice, SessionName, Upload
from ..state import Panel
from ..widgets import assign
from ..world_link import scene_names
from . import learn, replay, world

if TYPE_CHECKING:
    from ..studio import Studio

NO_SESSION = "(none)"
EXAMPLE_PREFIX = "example: "


@dataclass
class SessionsPanel:
    name: viser.GuiTextHandle
    save: viser.GuiButtonHandle
    saved: viser.GuiDropdownHandle
    load: viser.GuiButtonHandle
    export: viser.GuiButtonHandle
    upload: viser.GuiUploadButtonHandle
    info: viser.GuiMarkdownHandle


def build(gui: viser.GuiApi) -> SessionsPanel:
    name = gui.add_text("Session name", initial_value="my-session")
    save = gui.add_button("Save session", icon=viser.Icon.DEVICE_FLOPPY)
    saved = gui.add_dropdown("Saved / example sessions", options=(NO_SESSION,),
                             initial_value=NO_SESSION)
    load = gui.add_button("Load session", icon=viser.Icon.FOLDER_OPEN)
    export = gui.add_button("Export zip", icon=viser.Icon.DOWNLOAD,
                            hint="Session + learned spec + a Rerun .rrd of demos and replays.")
    upload = gui.add_upload_button("Import zip", icon=viser.Icon.UPLOAD, mime_type=".zip")
    info = gui.add_markdown("")
    return SessionsPanel(name, save, saved, load, export, upload, info)


def wire(panel: SessionsPanel, submit: Callable[[Intent], None]) -> None:
    panel.save.on_click(lambda e: submit(Intent(Kind.SAVE, SessionName(panel.name.value),
                                                e.client)))
    panel.load.on_click(lambda e: submit(Intent(Kind.LOAD, SessionChoice(panel.saved.value),
                                                e.client)))
    panel.export.on_click(lambda e: submit(Intent(Kind.EXPORT, SessionName(panel.name.value),
                                                  e.client)))
    panel.upload.on_upload(lambda e: submit(Intent(Kind.IMPORT, Upload(
        panel.upload.value.name, panel.upload.value.content), e.client)))
    panel.saved.on_update(lambda e: submit(Intent(Kind.SESSION_PICKED,
                                                  SessionChoice(panel.saved.value))))


def show(studio: Studio) -> None:
    panel, s = studio.gui.sessions, studio.state
    names = tuple(s.session_labels) or (NO_SESSION,)
    value = s.selected_session if s.selected_session in names else names[0]
    assign(panel.saved, "value", value)
    assign(panel.saved, "options", names)
    assign(panel.info, "content", s.sessions_message)


# ---- the work (loop thread) -----------------------------------------------------------------
def _is_session(path: Path) -> bool:
    return (path / "session.json").is_file()


def listed_sessions(sessions_dir: Path, examples_dir: Path | None) -> dict[str, Path]:
    """Label -> folder: the shipped examples first (one click from opening the studio), then
    the user's sessions (autosaved working sessions last)."""
    mine: dict[str, Path] = {}
    if sessions_dir.is_dir():
        for p in sorted(sessions_dir.iterdir()):
            if p.is_dir() and _is_session(p):
                mine[p.name] = p
    examples: dict[str, Path] = {}
    if examples_dir is not None and examples_dir.is_dir() \
            and examples_dir.resolve() != sessions_dir.resolve():
        for p in sorted(examples_dir.iterdir()):
            if p.is_dir() and _is_session(p):
                examples[EXAMPLE_PREFIX + p.name] = p
    out = {**examples, **mine}

    def looks_example(label: str) -> bool:
        return label.startswith(EXAMPLE_PREFIX) or not out[label].name.startswith("studio-")
    return {label: out[label] for label in sorted(out, key=lambda n: (not looks_example(n), n))}


def refresh_session_list(studio: Studio, select: str | None = None) -> None:
    """Read the list of sessions from disk; ``select`` a label (else keep the current pick)."""
    s = studio.state
    s.session_labels = listed_sessions(studio.sessions_dir, studio.examples_dir)
    if select is not None:
        s.selected_session = select
    if s.selected_session not in s.session_labels:
        s.selected_session = next(iter(s.session_labels), None)
    s.dirty.add(Panel.SESSIONS)


def folder_for(studio: Studio, name: str) -> Path:
    slug = re.sub(r"[^A-Za-z0-9_.-]+", "-", name).strip("-.")
    if not slug:
        raise ComplyError("session name: use letters, digits, '-', '_' or '.'")
    return studio.sessions_dir / slug


def replace_demos(studio: Studio, demos, kept, spec=None, scene: dict | None = None) -> None:
    """Swap in a loaded session's demonstrations (after it was read completely), in a new
    working session folder, and learn from them at once."""
    s = studio.state
    s.store = working_store(studio.sessions_dir, studio.world.scene_dict())
    if scene:
        s.store.scene = dict(scene)
    s.store.replace_all(demos, kept)  # and copied into the new working folder
    s.spec = None
    s.selected_demo = s.store.demos[-1].name if s.store.demos else None
    s.teach_message = "Not recording."  # what belonged to the old session goes
    replay.clear(studio)
    s.dirty |= {Panel.TEACH, Panel.LEARN}
    if spec is not None or s.store.kept_demos():
        try:
            learn.learn_now(studio, None, announce=False)
        except ComplyError:
            s.spec = None


def apply_session(studio: Studio, session, spec, source: str) -> None:
    scene = session.scene.get("name") if isinstance(session.scene, dict) else None
    if scene and scene != studio.world.name and scene in scene_names():
        world.change_scene(studio, scene, studio.world.params["friction"])
    replace_demos(studio, session.demonstrations, session.kept, spec,
                  scene=session.scene if isinstance(session.scene, dict) else None)
    studio.state.sessions_message = (f"Loaded {len(session.demonstrations)} demonstrations "
                                     f"from `{source}`.")
    studio.state.dirty.add(Panel.SESSIONS)


# ---- handlers (run in the loop thread) ------------------------------------------------------
def on_save(studio: Studio, intent: Intent) -> None:
    from learner.session import save_session

    s = studio.state
    if not s.store.demos:
        raise ComplyError("nothing to save: record or load demonstrations first")
    folder = folder_for(studio, intent.payload.name)
    specs = {"studio": s.spec} if s.spec is not None else None
    save_session(folder, studio.world.scene_dict(), s.store.demos, specs=specs,
                 kept=s.store.kept, meta={"saved_by": "comply studio"})
    refresh_session_list(studio, select=folder.name)
    s.sessions_message = f"Saved {len(s.store.demos)} demonstrations to `{folder}`."
    studio.notify("Saved", f"{folder}", client=intent.client)


def on_load(studio: Studio, intent: Intent) -> None:
    from learner.session import load_session

    label = intent.payload.label
    folder = studio.state.session_labels.get(label)
    if folder is None:
        raise ComplyError("no session selected")
    session = load_session(folder)  # raises ComplyError on a bad folder: nothing changes
    studio.state.selected_session = label
    apply_session(studio, session, next(iter(session.specs.values()), None), str(folder))
    studio.notify("Loaded", f"{label}: {len(session.demonstrations)} demonstrations",
                  client=intent.client)


def on_session_picked(studio: Studio, intent: Intent) -> None:
    """The list's pick is kept, so that a refresh of the list does not lose it."""
    if intent.payload.label in studio.state.session_labels:
        studio.state.selected_session = intent.payload.label


def on_export(studio: Studio, intent: Intent) -> None:
    s = studio.state
    if not s.store.demos:
        raise ComplyError("nothing to export: record or load demonstrations first")
    data = export_zip(studio.world.scene_dict(), s.store.demos, kept=s.store.kept, spec=s.spec,
                      replays=[(o.trajectory_m, o.success) for o in s.outcomes],
                      meta={"exported_by": "comply studio"}, contacts=s.store.masks,
                      origin=studio.world.goal())
    name = folder_for(studio, intent.payload.name).name + ".zip"
    s.last_export = data
    client = intent.client
    targets = [client] if client is not None else list(studio.server.get_clients().values())
    for c in targets:
        c.send_file_download(name, data, save_immediately=True)
    s.sessions_message = f"Exported `{name}` ({len(data) // 1024} kB)."
    s.dirty.add(Panel.SESSIONS)


def on_import(studio: Studio, intent: Intent) -> None:
    p: Upload = intent.payload
    name = p.filename or "upload"
    session, spec = import_zip(p.data, label=name)  # ComplyError: nothing changes
    if not session.demonstrations:
        raise ComplyError(f"{name}: the session holds no demonstrations")
    apply_session(studio, session, spec, name)
    studio.notify("Imported", f"{name}: {len(session.demonstrations)} demonstrations",
                  client=intent.client)


HANDLERS = {Kind.SAVE: on_save, Kind.SESSION_PICKED: on_session_picked, Kind.LOAD: on_load,
            Kind.EXPORT: on_export, Kind.IMPORT: on_import}
