"""A session folder: its scene, its demonstrations with every channel, its learned specs, metadata.

Layout (see docs/formats.md)::

    SESSION/
      session.json        format, version, units, frames, scene, the list of demonstrations
      demos/NNN-name.npz  one demonstration each (learner.io NPZ format, every channel)
      specs/NAME.json     learned specs (learner.spec JSON format)

``session.json`` lists each demonstration as ``{"file": "demos/...npz", "name": ..., "kept": true}``;
a discarded demonstration stays on disk with ``"kept": false``. Every write goes through a
temporary file and a rename, so a crash never leaves a half-written session.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from . import __version__
from .demonstration import Demonstration
from .errors import FileFormatError
from .io import DEMO_SUFFIXES, load_demonstration, write_npz
from .spec import LearnedSpec, load_spec, save_spec

SESSION_FORMAT = "comply-session"
SESSION_FORMAT_VERSION = 1
SESSION_FILE = "session.json"
UNITS = {"t": "s", "x": "m", "f": "N", "spring_force": "N", "anchor": "m", "q": "rad",
         "torque": "N m"}
FRAMES = {
    "world": "right-handed, z up, metres; every vector of a demonstration is in this frame",
    "f": "force the tool exerts on the environment as the wrist sensor reads it, tool weight "
         "removed (pushing down into a funnel is f_z < 0)",
    "quaternions": "w, x, y, z",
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
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    tmp.replace(path)


def _header(scene: dict, meta: dict | None) -> dict[str, Any]:
    return {"format": SESSION_FORMAT, "format_version": SESSION_FORMAT_VERSION,
            "comply_version": __version__, "units": UNITS, "frames": FRAMES,
            "scene": dict(scene), "meta": dict(meta or {}), "demonstrations": [], "specs": {}}


def save_session(folder: str | Path, scene: dict[str, Any],
                 demonstrations: Sequence[Demonstration],
                 specs: dict[str, LearnedSpec] | None = None, meta: dict[str, Any] | None = None,
                 kept: Sequence[bool] | None = None) -> Path:
    """Write a whole session to ``folder`` (created if needed; its old index is replaced)."""
    folder = Path(folder)
    (folder / "demos").mkdir(parents=True, exist_ok=True)
    index = _header(scene, meta)
    kept = [True] * len(demonstrations) if kept is None else list(kept)
    for i, (demo, keep) in enumerate(zip(demonstrations, kept)):
        rel = f"demos/{i:03d}-{_slug(demo.name or f'demo{i}')}.npz"
        write_npz(demo, folder / rel)
        index["demonstrations"].append({"file": rel, "name": demo.name, "kept": bool(keep)})
    if specs:
        (folder / "specs").mkdir(exist_ok=True)
        for name, spec in specs.items():
            rel = f"specs/{_slug(name)}.json"
            save_spec(spec, folder / rel)
            index["specs"][name] = rel
    _write_json(folder / SESSION_FILE, index)
    return folder


def _read_index(folder: Path) -> dict[str, Any]:
    path = folder / SESSION_FILE
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise FileFormatError(f"{folder}: not a session folder (no {SESSION_FILE})") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FileFormatError(f"{path}: unreadable session index ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != SESSION_FORMAT:
        raise FileFormatError(f"{path}: format: expected {SESSION_FORMAT!r}")
    if int(data.get("format_version", 0)) > SESSION_FORMAT_VERSION:
        raise FileFormatError(f"{path}: format_version {data['format_version']} is newer than "
                              f"this Comply reads ({SESSION_FORMAT_VERSION}); upgrade Comply")
    if not isinstance(data.get("demonstrations", []), list):
        raise FileFormatError(f"{path}: demonstrations: expected a list")
    return data


def _inside(folder: Path, rel: str, what: str) -> Path:
    """``folder / rel``, refusing paths that leave the session folder."""
    path = (folder / rel).resolve()
    if folder.resolve() not in path.parents:
        raise FileFormatError(f"{folder / SESSION_FILE}: {what} {rel!r} points outside the session")
    return path


def append_demonstration(folder: str | Path, demo: Demonstration, kept: bool = True,
                         scene: dict[str, Any] | None = None) -> Path:
    """Save one demonstration into a session the moment it ends (the session is created if new).

    The demonstration file is written first, then the index; both atomically. Returns its path.
    """
    folder = Path(folder)
    (folder / "demos").mkdir(parents=True, exist_ok=True)
    if (folder / SESSION_FILE).exists():
        index = _read_index(folder)
        if scene is not None and not index.get("scene"):
            index["scene"] = dict(scene)
    else:
        index = _header(scene or {}, None)
    used = {e.get("file") for e in index["demonstrations"]}
    i = len(index["demonstrations"])
    while True:
        rel = f"demos/{i:03d}-{_slug(demo.name or f'demo{i}')}.npz"
        if rel not in used and not (folder / rel).exists():
            break
        i += 1
    write_npz(demo, folder / rel)
    index["demonstrations"].append({"file": rel, "name": demo.name, "kept": bool(kept)})
    _write_json(folder / SESSION_FILE, index)
    return folder / rel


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
    (folder / "specs").mkdir(exist_ok=True)
    rel = f"specs/{_slug(name)}.json"
    save_spec(spec, folder / rel)
    index.setdefault("specs", {})[name] = rel
    _write_json(folder / SESSION_FILE, index)
    return folder / rel


def load_session(folder: str | Path) -> Session:
    """Read a session folder. A folder without ``session.json`` but with .csv/.npz files is read
    as a plain list of demonstrations (all kept)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileFormatError(f"{folder}: no such folder")
    if not (folder / SESSION_FILE).exists():
        files = sorted(p for p in folder.iterdir() if p.suffix.lower() in DEMO_SUFFIXES)
        if not files:
            raise FileFormatError(f"{folder}: not a session folder (no {SESSION_FILE}) and no "
                                  ".csv or .npz demonstrations in it")
        demos = [load_demonstration(p) for p in files]
        return Session({}, demos, [True] * len(demos), {}, {}, folder)
    index = _read_index(folder)
    demos, kept = [], []
    for j, entry in enumerate(index.get("demonstrations", [])):
        if not isinstance(entry, dict) or "file" not in entry:
            raise FileFormatError(f"{folder / SESSION_FILE}: demonstrations[{j}]: expected "
                                  "an object with a 'file'")
        demo = load_demonstration(_inside(folder, entry["file"], "file"))
        if entry.get("name") and not demo.name:
            demo = demo.with_name(entry["name"])
        demos.append(demo)
        kept.append(bool(entry.get("kept", True)))
    specs = {name: load_spec(_inside(folder, rel, "spec"))
             for name, rel in dict(index.get("specs", {})).items()}
    return Session(dict(index.get("scene", {})), demos, kept, specs, dict(index.get("meta", {})),
                   folder)
