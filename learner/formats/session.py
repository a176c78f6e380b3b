"""A session folder: its scene, its demonstrations with every channel, its learned specs, metadata.

Layout (see docs/formats.md)::

    SESSION/
      session.json        format, version, units, frames, scene, the list of demonstrations
      demos/NNN-name.npz  one demonstration each (learner.formats.io NPZ format, every channel)
      specs/NAME.json     learned specs (learner.formats.spec_json)

``session.json`` lists each demonstration as ``{"file": "demos/...npz", "name": ..., "kept":
true}``; a discarded demonstration stays on disk with ``"kept": false``. Every write is atomic
(:func:`learner.formats.files.atomic_write`), so a crash never leaves a half-written session.

Reading checks the index's types (one line naming ``session.json`` and the field) and reads every
demonstration within one :class:`~learner.formats.limits.Budget`; :func:`load_session_zip` reads a
zipped session through the one safe unzip (:mod:`learner.formats.archive`), the NPZ files inside
charging the zip's budget, and names the zip, never its temporary folder.
"""

from __future__ import annotations

import json
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from .. import __version__
from .archive import extract
from ..demonstration import Demonstration
from ..errors import FileFormatError
from .files import atomic_write, ensure_folder, read_json
from .io import DEMO_SUFFIXES, load_demonstration, write_npz
from .chain_json import load_any_spec
from .limits import DEFAULT_LIMITS, Budget, Limits, refuse
from .spec_json import LearnedSpec, save_spec
from .validation import json_text

SESSION_FORMAT = "comply-session"
SESSION_FORMAT_VERSION = 1
SESSION_FILE = "session.json"
UNITS = {"t": "s", "x": "m", "f": "N", "spring_force": "N", "anchor": "m", "q": "rad",
         "torque": "N m", "torque_tip": "N m"}
FRAMES = {
    "world": "right-handed, z up, metres; every vector of a demonstration is in this frame",
    "f": "force the tool exerts on the environment as the wrist sensor reads it, tool weight "
         "removed (pushing down into a funnel is f_z < 0)",
    "quaternions": "w, x, y, z",
    "quat_tool": "the tool's orientation R_world_tool (tool frame: z from the sensor to the tip)",
    "torque": "the wrist sensor's torque on the tool about the sensor site, world axes, not tared",
    "torque_tip": "torque the tool exerts on the environment about the tool tip, world axes, "
                  "tool weight removed",
}


@dataclass
class Session:
    """A loaded session. ``kept[i]`` says whether ``demonstrations[i]`` is used for learning."""

    scene: dict[str, Any] = field(default_factory=dict)
    demonstrations: list[Demonstration] = field(default_factory=list)
    kept: list[bool] = field(default_factory=list)
    specs: dict[str, LearnedSpec] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    path: Path | None = None

    @property
    def kept_demonstrations(self) -> list[Demonstration]:
        return [d for d, k in zip(self.demonstrations, self.kept) if k]


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", name).strip("-.")[:60] or "demo"


def _write_json(path: Path, data: dict) -> None:
    atomic_write(path, (json.dumps(data, indent=2) + "\n").encode())


def _header(scene: dict, meta: dict | None) -> dict[str, Any]:
    return {"format": SESSION_FORMAT, "format_version": SESSION_FORMAT_VERSION,
            "comply_version": __version__, "units": UNITS, "frames": FRAMES,
            "scene": dict(scene), "meta": dict(meta or {}), "demonstrations": [], "specs": {}}


def save_session(folder: str | Path, scene: dict[str, Any],
                 demonstrations: Sequence[Demonstration],
                 specs: dict[str, LearnedSpec] | None = None, meta: dict[str, Any] | None = None,
                 kept: Sequence[bool] | None = None) -> Path:
    """Write a whole session to ``folder`` (created if needed; its old index is replaced);
    :class:`~learner.errors.LimitError` before anything is written for more demonstrations than
    a session is read with (``max_demonstrations``)."""
    folder = Path(folder)
    _check_count(folder, len(demonstrations))
    ensure_folder(folder / "demos")
    index = _header(scene, meta)
    kept = [True] * len(demonstrations) if kept is None else list(kept)
    for i, (demo, keep) in enumerate(zip(demonstrations, kept)):
        rel = f"demos/{i:03d}-{_slug(demo.name or f'demo{i}')}.npz"
        write_npz(demo, folder / rel)
        index["demonstrations"].append({"file": rel, "name": demo.name, "kept": bool(keep)})
    if specs:
        ensure_folder(folder / "specs")
        for name, spec in specs.items():
            rel = f"specs/{_slug(name)}.json"
            save_spec(spec, folder / rel)
            index["specs"][name] = rel
    _write_json(folder / SESSION_FILE, index)
    return folder


def _read_index(folder: Path, label: str | None = None,
                limits: Limits = DEFAULT_LIMITS) -> dict[str, Any]:
    """``session.json``, its types checked; every problem names it and the field."""
    path = folder / SESSION_FILE
    shown = str(path) if label is None else _child(label, SESSION_FILE)
    if not path.exists() and not path.is_symlink():
        raise FileFormatError(f"{label or folder}: not a session folder (no {SESSION_FILE})")
    data = read_json(path, "a session index (session.json)", shown, limits)
    if not isinstance(data, dict) or data.get("format") != SESSION_FORMAT:
        raise FileFormatError(f"{shown}: format: expected {SESSION_FORMAT!r}")
    version = data.get("format_version", SESSION_FORMAT_VERSION)
    if isinstance(version, bool) or not isinstance(version, int) or version < 1:
        raise FileFormatError(f"{shown}: format_version: expected an integer >= 1 (this Comply "
                              f"writes {SESSION_FORMAT_VERSION}), got {json_text(version)}")
    if version > SESSION_FORMAT_VERSION:
        raise FileFormatError(f"{shown}: format_version {version} is newer than "
                              f"this Comply reads ({SESSION_FORMAT_VERSION}); upgrade Comply")
    for key in ("scene", "meta", "specs"):
        if key in data and not isinstance(data[key], dict):
            raise FileFormatError(f"{shown}: {key}: expected an object, got "
                                  f"{json_text(data[key])}")
    for name, rel in data.get("specs", {}).items():
        if not isinstance(rel, str) or not rel or "\x00" in rel:
            raise FileFormatError(f"{shown}: specs.{name}: expected a file name (a string), got "
                                  f"{json_text(rel)}")
    entries = data.get("demonstrations", [])
    if not isinstance(entries, list):
        raise FileFormatError(f"{shown}: demonstrations: expected a list, got "
                              f"{json_text(entries)}")
    if len(entries) > limits.max_demonstrations:
        raise refuse(shown, f"{len(entries):,} demonstrations", "max_demonstrations", limits,
                     is_size=False)
    for j, entry in enumerate(entries):
        where = f"{shown}: demonstrations[{j}]"
        if not isinstance(entry, dict) or "file" not in entry:
            raise FileFormatError(f"{where}: expected an object with a 'file'")
        rel = entry["file"]
        if not isinstance(rel, str) or not rel or "\x00" in rel:
            raise FileFormatError(f"{where}.file: expected a file name (a string), got "
                                  f"{json_text(rel)}")
        if entry.get("name") is not None and not isinstance(entry["name"], str):
            raise FileFormatError(f"{where}.name: expected a string, got "
                                  f"{json_text(entry['name'])}")
        if "kept" in entry and not isinstance(entry["kept"], bool):
            raise FileFormatError(f"{where}.kept: expected true or false, got "
                                  f"{json_text(entry['kept'])}")
    return data


def _child(label: str, rel: str) -> str:
    """How messages name ``rel`` inside the folder called ``label`` (``export.zip:`` for a zip)."""
    return f"{label}{rel}" if label.endswith(":") else f"{label}/{rel}"


def _inside(folder: Path, rel: str, what: str, index_label: str | None = None) -> Path:
    """``folder / rel``, refusing paths that leave the session folder."""
    shown = index_label or str(folder / SESSION_FILE)
    try:
        path = (folder / rel).resolve()
        root = folder.resolve()
    except (OSError, ValueError, RuntimeError) as exc:
        raise FileFormatError(f"{shown}: {what} {rel!r}: not a usable path ({exc})") from None
    if root not in path.parents:
        raise FileFormatError(f"{shown}: {what} {rel!r} points outside the session")
    return path


def _check_count(folder: Path, n: int, limits: Limits = DEFAULT_LIMITS) -> None:
    """No session is written with more demonstrations than one is read with."""
    if n > limits.max_demonstrations:
        raise refuse(str(folder), f"a session of {n:,} demonstrations", "max_demonstrations",
                     limits, is_size=False)


def _entry_paths(folder: Path, entries: list[dict], index_label: str | None) -> list[Path]:
    """Every demonstration's file, checked before any is read: inside the session, and no file
    listed twice (by any name: the paths are resolved)."""
    seen: dict[Path, int] = {}
    paths = []
    for j, entry in enumerate(entries):
        path = _inside(folder, entry["file"], "file", index_label)
        if path in seen:
            shown = index_label or str(folder / SESSION_FILE)
            raise FileFormatError(f"{shown}: demonstrations[{j}].file {entry['file']!r} is the "
                                  f"file of demonstrations[{seen[path]}] again; each "
                                  "demonstration is listed once")
        seen[path] = j
        paths.append(path)
    return paths


def append_demonstration(folder: str | Path, demo: Demonstration, kept: bool = True,
                         scene: dict[str, Any] | None = None) -> Path:
    """Save one demonstration into a session the moment it ends (the session is created if new).

    The demonstration file is written first, then the index; both atomically. Returns its path.
    """
    return add_demonstrations(folder, [demo], [kept], scene)[0]


def add_demonstrations(folder: str | Path, demos: Sequence[Demonstration],
                       kept: Sequence[bool] | None = None, scene: dict[str, Any] | None = None,
                       meta: dict[str, Any] | None = None) -> list[Path]:
    """Add demonstrations to a session (created if new): each file under a name no entry and no
    file uses, then the index once; every write atomic. ``meta`` is merged into the index's
    ``meta``. Refused before anything is written past ``max_demonstrations``. Returns the new
    files' paths."""
    folder = Path(folder)
    if (folder / SESSION_FILE).exists():
        index = _read_index(folder)
        if scene is not None and not index.get("scene"):
            index["scene"] = dict(scene)
    else:
        index = _header(scene or {}, None)
    _check_count(folder, len(index["demonstrations"]) + len(demos))
    ensure_folder(folder / "demos")
    index.setdefault("meta", {}).update(meta or {})
    used = {e.get("file") for e in index["demonstrations"]}
    paths = []
    for demo, keep in zip(demos, [True] * len(demos) if kept is None else kept):
        i = len(index["demonstrations"])
        while True:
            rel = f"demos/{i:03d}-{_slug(demo.name or f'demo{i}')}.npz"
            if rel not in used and not (folder / rel).exists():
                break
            i += 1
        write_npz(demo, folder / rel)
        used.add(rel)
        index["demonstrations"].append({"file": rel, "name": demo.name, "kept": bool(keep)})
        paths.append(folder / rel)
    _write_json(folder / SESSION_FILE, index)
    return paths


def set_kept(folder: str | Path, index_in_session: int, kept: bool) -> None:
    """Mark demonstration ``index_in_session`` as kept or discarded (the file stays)."""
    folder = Path(folder)
    index = _read_index(folder)
    index["demonstrations"][index_in_session]["kept"] = bool(kept)
    _write_json(folder / SESSION_FILE, index)


def add_spec(folder: str | Path, name: str, spec: LearnedSpec) -> Path:
    """Store a learned spec in the session under ``name``."""
    folder = Path(folder)
    index = _read_index(folder)
    ensure_folder(folder / "specs")
    rel = f"specs/{_slug(name)}.json"
    save_spec(spec, folder / rel)
    index.setdefault("specs", {})[name] = rel
    _write_json(folder / SESSION_FILE, index)
    return folder / rel


def load_session(folder: str | Path, limits: Limits = DEFAULT_LIMITS,
                 budget: Budget | None = None, label: str | None = None) -> Session:
    """Read a session folder. A folder without ``session.json`` but with .csv/.npz files is read
    as a plain list of demonstrations (all kept).

    All its demonstrations are read within one ``budget`` (default: a new one,
    ``limits.max_unpacked_bytes``); ``label`` names the folder in messages (default: its path).
    """
    folder = Path(folder)
    shown = str(folder) if label is None else label
    budget = Budget(shown, limits) if budget is None else budget
    if not folder.is_dir():
        raise FileFormatError(f"{shown}: no such folder")
    if not (folder / SESSION_FILE).exists() and not (folder / SESSION_FILE).is_symlink():
        files = sorted(p for p in folder.iterdir() if p.suffix.lower() in DEMO_SUFFIXES)
        if len(files) > limits.max_demonstrations:
            raise refuse(shown, f"{len(files):,} .csv and .npz files", "max_demonstrations",
                         limits, is_size=False)
        if not files:
            raise FileFormatError(f"{shown}: not a session folder (no {SESSION_FILE}) and no "
                                  ".csv or .npz demonstrations in it")
        demos = [load_demonstration(p, limits, budget,
                                    None if label is None else _child(label, p.name))
                 for p in files]
        return Session({}, demos, [True] * len(demos), {}, {}, folder)
    index_label = None if label is None else _child(label, SESSION_FILE)
    index = _read_index(folder, label, limits)
    demos, kept = [], []
    entries = index.get("demonstrations", [])
    for entry, path in zip(entries, _entry_paths(folder, entries, index_label)):
        rel = entry["file"]
        demo = load_demonstration(path, limits, budget,
                                  None if label is None else _child(label, rel))
        if entry.get("name") and not demo.name:
            demo = demo.with_name(entry["name"])
        demos.append(demo)
        kept.append(entry.get("kept", True))
    specs = {name: load_any_spec(_inside(folder, rel, "spec", index_label), limits=limits,
                                 label=None if label is None else _child(label, rel))
             for name, rel in index.get("specs", {}).items()}
    return Session(dict(index.get("scene", {})), demos, kept, specs, dict(index.get("meta", {})),
                   folder)


def find_session(folder: str | Path) -> Path | None:
    """The session folder inside an unpacked zip: ``folder`` itself or the first folder below it
    (in sorted order) holding a ``session.json``; None when there is none."""
    folder = Path(folder)
    if (folder / SESSION_FILE).is_file():
        return folder
    found = sorted(p.parent for p in folder.rglob(SESSION_FILE))
    return found[0] if found else None


def load_session_zip(source: str | Path | bytes, label: str | None = None,
                     limits: Limits = DEFAULT_LIMITS) -> Session:
    """Read a zipped session (a studio export): unpacked by the one safe unzip into a temporary
    folder, the files and every array of the NPZ files inside charged to one budget.

    Messages name the zip (``label``, default its path) and the member
    (``export.zip:session/demos/000-a.npz: ...``), never the temporary folder.
    ``Session.path`` is None: the folder is gone when this returns.
    """
    if label is None:
        label = "zip" if isinstance(source, (bytes, bytearray, memoryview)) else str(source)
    budget = Budget(label, limits)
    with tempfile.TemporaryDirectory(prefix="comply-zip-") as tmp:
        extract(source, tmp, label, limits, budget)
        root = find_session(tmp)
        if root is None:
            raise FileFormatError(f"{label}: the zip holds no session ({SESSION_FILE} not found)")
        rel = root.relative_to(tmp).as_posix()
        session = load_session(root, limits, budget, f"{label}:" if rel == "." else
                               f"{label}:{rel}")
    session.path = None
    return session
