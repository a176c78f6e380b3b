"""The Sessions tab: New session, save and load folders in ``sessions/`` (the shipped examples
listed first), Export zip (a download) and Import zip (an upload).

A session belongs to one scene (:mod:`app.studio.session_start`): New session, like changing
the scene, starts an empty one (asking first, in a dialog, when the current one has
demonstrations not saved under a name); a loaded session brings its own scene, and one whose
demonstrations were recorded on different scenes is refused (:mod:`app.studio.session_reader`).

Load session and Import zip are read, checked and learned off the loop thread
(:mod:`app.studio.session_reader`); the result comes back as an intent, so a bad folder or upload
gives one notification and changes nothing, and a large one never stalls the physics. An upload
larger than ``max_upload_bytes`` is refused before viser buffers it (:mod:`app.studio.upload_cap`).
The zip itself is :mod:`app.files.session_zip`.

Saving never silently overwrites (:mod:`app.files.session_folder`): a session name that exists
opens a dialog in the tab that asked (Overwrite / Save as NAME-2 / Cancel); the shipped examples
are read-only (no Overwrite; loading one copies it into a working folder); a save asked from
Python (no tab to ask) goes to the free name NAME-2 and says so. A name is one folder name:
:func:`checked_name` refuses an empty name, more than :data:`MAX_NAME_CHARS` characters, a path
('/', '\\', '..'), a leading '.', control characters or NUL.

Intents: NEW_SESSION, SESSION_ANSWER, SAVE, SAVE_ANSWER, SESSION_PICKED, LOAD, EXPORT, IMPORT,
UPLOAD_REFUSED, SESSION_READ, READ_FAILED.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import viser

from app.files.session_folder import SessionExists, save_session_folder
from app.files.session_zip import export_zip, import_zip
from learner.errors import ComplyError
from learner.formats.limits import refuse, size_text

from .. import downloads, session_reader, session_start
from ..demo_store import DemoStore
from ..dialog import Dialog, open_modal
from ..intents import (Intent, Kind, ReadFailed, SaveAnswer, SessionAnswer, SessionChoice,
                       SessionName, SessionRead, Upload, UploadRefused)
from ..port import StudioPort, Wiring
from ..session_list import is_example, is_session, refresh_session_list
from ..state import Panel, SavePrompt, SessionPrompt, StudioState
from ..widgets import assign
from ..world_link import scene_names

NAME, TITLE, ICON, PANEL = "sessions", "Sessions", viser.Icon.FOLDER, Panel.SESSIONS
NO_SESSION = "(none)"
MAX_NAME_CHARS = 64


@dataclass
class SessionsPanel:
    new: viser.GuiButtonHandle
    name: viser.GuiTextHandle
    save: viser.GuiButtonHandle
    saved: viser.GuiDropdownHandle
    load: viser.GuiButtonHandle
    export: viser.GuiButtonHandle
    upload: viser.GuiUploadButtonHandle
    info: viser.GuiMarkdownHandle
    save_dialog: Dialog = field(default_factory=Dialog)  # "NAME exists" (state.save_prompt)
    session_dialog: Dialog = field(default_factory=Dialog)  # "new session?" (.session_prompt)


def build(gui: viser.GuiApi, state: StudioState) -> SessionsPanel:
    new = gui.add_button("New session", icon=viser.Icon.FILE_PLUS, color="gray",
                         hint="An empty session on this scene (changing the scene starts one "
                              "too). The current one stays on disk, in the list below.")
    name = gui.add_text("Session name", initial_value="my-session")
    save = gui.add_button("Save session", icon=viser.Icon.DEVICE_FLOPPY)
    saved = gui.add_dropdown("Saved / example sessions", options=(NO_SESSION,),
                             initial_value=NO_SESSION)
    load = gui.add_button("Load session", icon=viser.Icon.FOLDER_OPEN)
    export = gui.add_button("Export zip", icon=viser.Icon.DOWNLOAD,
                            hint="Session + learned spec + a Rerun .rrd of demos and replays.")
    upload = gui.add_upload_button("Import zip", icon=viser.Icon.UPLOAD, mime_type=".zip")
    info = gui.add_markdown("")
    return SessionsPanel(new, name, save, saved, load, export, upload, info)


def wire(panel: SessionsPanel, wiring: Wiring) -> None:
    submit = wiring.submit
    panel.new.on_click(lambda e: submit(Intent(Kind.NEW_SESSION, client=e.client)))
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


def show(panel: SessionsPanel, studio: StudioPort) -> None:
    """The list and its pick, the message, and the "NAME exists" dialog as the state asks
    (the panel remembers which prompt its open dialog shows: that is what it drew)."""
    s = studio.state
    names = tuple(s.session_labels) or (NO_SESSION,)
    value = s.selected_session if s.selected_session in names else names[0]
    assign(panel.saved, "value", value)
    assign(panel.saved, "options", names)
    assign(panel.info, "content", s.sessions_message)
    panel.save_dialog.follow(s.save_prompt, lambda p: _save_dialog(studio, p))
    panel.session_dialog.follow(s.session_prompt, lambda p: _session_dialog(studio, p))


def draw(panel: SessionsPanel, studio: StudioPort, frame: int) -> None:
    """Nothing of the Sessions tab moves between redraws."""


def _save_dialog(studio: StudioPort, prompt: SavePrompt):
    """The modal asking what to do with a name that exists, in the tab that asked."""
    submit = studio.submit

    def answer(choice: str):
        return lambda e: submit(Intent(Kind.SAVE_ANSWER,
                                       SaveAnswer(prompt.name, choice, prompt.new_name), e.client))
    buttons = ([("Overwrite", "red", answer("overwrite"))] if prompt.can_overwrite else []) + [
        (f"Save as {prompt.new_name}", "green", answer("new")), ("Cancel", None, answer("cancel"))]
    return open_modal(prompt.client, f"“{prompt.name}” exists",
                      f"`{prompt.name}` {prompt.why}."
                      + (" Overwrite it?" if prompt.can_overwrite else ""), buttons)


def _session_dialog(studio: StudioPort, prompt: SessionPrompt):
    """The modal asking whether to start a new session (on another scene, or New session)."""
    submit = studio.submit

    def answer(choice: str):
        return lambda e: submit(Intent(Kind.SESSION_ANSWER, SessionAnswer(prompt.scene, choice),
                                       e.client))
    start = (f"New session on {prompt.scene}" if prompt.scene != studio.world.name
             else "New session")
    return open_modal(prompt.client, "Start a new session?", prompt.question,
                      [(start, "green", answer("new")), ("Cancel", None, answer("cancel"))])


# ---- the work (loop thread) -----------------------------------------------------------------
def checked_name(name: str) -> str:
    """The folder name for the session name typed, or ComplyError in one line saying what a name
    may hold (spaces become '-')."""
    expected = (f"expected up to {MAX_NAME_CHARS} letters, digits, '-', '_' or '.', not "
                "starting with '.'")
    text = str(name).strip()
    if not text:
        raise ComplyError(f"session name: empty, {expected}")
    if len(text) > MAX_NAME_CHARS:
        raise ComplyError(f"session name: {len(text)} characters, {expected}")
    if "/" in text or "\\" in text:
        raise ComplyError(f"session name {text[:40]!r}: a name, not a path ('/' or '\\'), "
                          f"{expected}")
    if "\x00" in text or not text.isprintable():
        raise ComplyError(f"session name {text[:40]!r}: control characters, {expected}")
    slug = re.sub(r"\s+", "-", text)
    if not re.fullmatch(r"[\w.-]+", slug) or slug.startswith("."):
        raise ComplyError(f"session name {text[:40]!r}: {expected}")
    return slug


def folder_for(studio: StudioPort, name: str) -> Path:
    return studio.sessions_dir / checked_name(name)


def free_name(studio: StudioPort, name: str) -> str:
    """``name-2``, ``name-3``, ...: the first that is neither a folder nor an example."""
    stem = name[:MAX_NAME_CHARS - 4]
    for i in range(2, 10_000):
        candidate = f"{stem}-{i}"
        folder = studio.sessions_dir / candidate
        if not folder.exists() and not is_example(studio, folder):
            return candidate
    raise ComplyError(f"session name {name!r}: no free name like {stem}-2 left")


def begin_read(studio: StudioPort, read, source: str, verb: str, list_label: str | None,
               client) -> None:
    """Start reading a session off the loop (:mod:`app.studio.session_reader`)."""
    s = studio.state
    if s.reading is not None and s.reading.alive():
        raise ComplyError(f"{source}: not read, `{s.reading.source}` is still being read; "
                          "try again when it is done")
    s.reading = session_reader.start(studio.submit, read, source, verb, list_label,
                                     s.learn_settings, studio.sessions_dir,
                                     studio.world.scene_dict(), client)
    s.sessions_message = f"Reading `{source}`…"
    s.dirty.add(Panel.SESSIONS)


def save_as(studio: StudioPort, name: str, client, overwrite: bool = False, note: str = "") -> None:
    """Save the demonstrations (and the spec) as the session ``name`` (checked)."""
    s = studio.state
    if not s.store.demos:
        raise ComplyError("nothing to save: record or load demonstrations first")
    folder = studio.sessions_dir / name
    if is_example(studio, folder):
        raise ComplyError(f"{name}: a shipped example is read-only; save under another name")
    specs = {"studio": s.spec} if s.spec is not None else None
    save_session_folder(folder, studio.world.scene_dict(), s.store.demos, specs=specs,
                        kept=s.store.kept, meta={"saved_by": "comply studio"},
                        overwrite=overwrite)
    s.store.mark_saved()
    refresh_session_list(studio, select=folder.name)
    s.sessions_message = f"Saved {len(s.store.demos)} demonstrations to `{folder}`.{note}"
    studio.notify("Saved", f"{folder}{note}", client=client)


# ---- handlers (run in the loop thread) ------------------------------------------------------
def on_save(studio: StudioPort, intent: Intent) -> None:
    """Save under the typed name; a name that exists asks first (see the module docstring)."""
    s = studio.state
    if not s.store.demos:
        raise ComplyError("nothing to save: record or load demonstrations first")
    name = checked_name(intent.payload.name)
    folder = studio.sessions_dir / name
    example = is_example(studio, folder)
    if not example and not folder.exists():
        try:
            save_as(studio, name, intent.client)
            return
        except SessionExists:  # another studio took the name meanwhile: ask as below
            pass
    new_name = free_name(studio, name)
    if intent.client is None:  # no tab to ask (a script): never overwrite
        why = "is a shipped example" if example else "exists"
        save_as(studio, new_name, None, note=f" (`{name}` {why}: saved as `{new_name}`)")
        return
    why = ("is a shipped example and is read-only" if example else "is already saved"
           if is_session(folder) else "is taken by something that is not a session")
    s.save_prompt = SavePrompt(intent.client, name, new_name,
                               can_overwrite=not example and is_session(folder), why=why)
    s.sessions_message = f"`{name}` exists: overwrite it, save as `{new_name}`, or cancel."
    s.dirty.add(Panel.SESSIONS)


def on_save_answer(studio: StudioPort, intent: Intent) -> None:
    s = studio.state
    a: SaveAnswer = intent.payload
    prompt, s.save_prompt = s.save_prompt, None
    s.dirty.add(Panel.SESSIONS)
    if prompt is None or prompt.name != a.name:  # an old dialog: only the latest counts
        return
    if a.choice == "cancel":
        s.sessions_message = f"Not saved (`{a.name}` is unchanged)."
    elif a.choice == "overwrite" and prompt.can_overwrite:
        save_as(studio, a.name, intent.client, overwrite=True, note=" (overwritten)")
    elif a.choice == "new":
        new_name = a.new_name if not (studio.sessions_dir / a.new_name).exists() \
            else free_name(studio, a.name)
        save_as(studio, new_name, intent.client)
    else:
        raise ComplyError(f"{a.name}: cannot {a.choice} it")


def on_load(studio: StudioPort, intent: Intent) -> None:
    from learner.formats.session import load_session

    label = intent.payload.label
    folder = studio.state.session_labels.get(label)
    if folder is None:
        raise ComplyError("no session selected")
    begin_read(studio, lambda: load_session(folder), str(folder), "Loaded", label, intent.client)


def on_session_picked(studio: StudioPort, intent: Intent) -> None:
    """The list's pick is kept, so that a refresh of the list does not lose it."""
    if intent.payload.label in studio.state.session_labels:
        studio.state.selected_session = intent.payload.label


def on_export(studio: StudioPort, intent: Intent) -> None:
    """The session as a zip: its folder, spec.json and a Rerun recording (a download)."""
    s = studio.state

    def make() -> downloads.Made:
        if not s.store.demos:
            raise ComplyError("nothing to export: record or load demonstrations first")
        name = folder_for(studio, intent.payload.name).name + ".zip"  # a name, checked
        data = export_zip(studio.world.scene_dict(), s.store.demos, kept=s.store.kept,
                          spec=s.spec, replays=[(o.trajectory_m, o.success) for o in s.outcomes],
                          meta={"exported_by": "comply studio"}, contacts=s.store.masks,
                          origin=studio.world.goal())
        return name, data, (f"Exported `{name}` ({len(data) // 1024} kB: {len(s.store.demos)} "
                            f"demonstrations on {studio.world.name}"
                            + (", the spec" if s.spec is not None else "") + ").")

    def status(line: str) -> None:
        s.sessions_message = line
        s.dirty.add(Panel.SESSIONS)
    s.last_export = downloads.offer(studio, intent.client, "the session zip", make, status)


def on_import(studio: StudioPort, intent: Intent) -> None:
    p: Upload = intent.payload
    name = p.filename or "upload"
    if len(p.data) > studio.limits.max_upload_bytes:  # what upload_cap refuses before the
        raise refuse(name, f"the upload is {size_text(len(p.data))}",  # bytes arrive, for a
                     "max_upload_bytes", studio.limits)  # script too
    data = p.data
    begin_read(studio, lambda: import_zip(data, label=name)[0], name, "Imported", None,
               intent.client)


def on_upload_refused(studio: StudioPort, intent: Intent) -> None:
    p: UploadRefused = intent.payload
    raise ComplyError(f"{p.filename or 'upload'}: not imported: {p.reason}")


def on_session_read(studio: StudioPort, intent: Intent) -> None:
    """Adopt a session read off the loop: its scene, its demonstrations (already copied into
    the new working folder) and what was learned from them."""
    r: SessionRead = intent.payload
    s = studio.state
    s.reading = None
    scene = r.scene.get("name") if isinstance(r.scene, dict) else None
    if isinstance(scene, str) and scene != studio.world.name and scene in scene_names():
        studio.change_scene(scene, studio.world.params["friction"])
    session_start.forget_session(studio)  # what belonged to the old session goes
    s.store = DemoStore.adopt(r.folder, r.scene, r.demos, r.kept, r.masks)
    s.adopt_spec(r.spec, r.theta_batches)
    s.selected_demo = r.demos[-1].name if r.demos else None
    refresh_session_list(studio, select=r.list_label)
    note = f" ({r.note})" if r.note else ""
    shown = r.list_label or r.source
    s.sessions_message = f"{r.verb} {len(r.demos)} demonstrations from `{r.source}`.{note}"
    studio.notify(r.verb, f"{shown}: {len(r.demos)} demonstrations{note}", client=intent.client)


def on_read_failed(studio: StudioPort, intent: Intent) -> None:
    p: ReadFailed = intent.payload
    s = studio.state
    s.reading = None
    s.sessions_message = f"Not read: {p.message}"
    s.dirty.add(Panel.SESSIONS)
    if p.bug:
        studio.notify("Studio error", p.message, client=intent.client, error=True)
        return
    raise ComplyError(p.message)


def on_new_session(studio: StudioPort, intent: Intent) -> None:
    """An empty session on this scene (asked first when demonstrations are unsaved)."""
    session_start.ask_or_start(studio, studio.world.name, studio.world.params["friction"],
                               intent.client)


def on_session_answer(studio: StudioPort, intent: Intent) -> None:
    a: SessionAnswer = intent.payload
    session_start.answer(studio, a.scene, a.choice)


HANDLERS = {Kind.NEW_SESSION: on_new_session, Kind.SESSION_ANSWER: on_session_answer,
            Kind.SAVE: on_save, Kind.SAVE_ANSWER: on_save_answer,
            Kind.SESSION_PICKED: on_session_picked, Kind.LOAD: on_load, Kind.EXPORT: on_export,
            Kind.IMPORT: on_import, Kind.UPLOAD_REFUSED: on_upload_refused,
            Kind.SESSION_READ: on_session_read, Kind.READ_FAILED: on_read_failed}
