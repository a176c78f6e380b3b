"""An export folder on disk (``comply export --out DIR``) or in a zip (the studio's download).

The folder is written whole or not at all: every file goes through the one atomic writer
(:func:`learner.files.atomic_write`) into a new temporary folder beside DIR first. A new DIR is
that folder, renamed. Into an existing DIR (``--force``) the files are moved one by one, and only
what a previous export wrote is replaced or removed: the files its ``export.json`` lists, and that
``export.json``; anything else in DIR is the user's and stays (a file of the user's with the name
of a file to write is refused in one line, before anything is written). A failure on the way puts
back what was moved and removes the temporary folders, leaving DIR as it was.

Folders are created with the user's umask (``os.mkdir``), not the 0700 of a temporary folder.
"""

from __future__ import annotations

import io
import json
import os
import secrets
import shutil
import time
import zipfile
from pathlib import Path, PurePosixPath

from learner.errors import ComplyError, WriteError
from learner.formats.files import atomic_write, ensure_folder

from .plan import EXPORT_FORMAT, MANIFEST, ExportPlan, manifest

_MAX_MANIFEST_BYTES = 1 << 20  # a previous export.json larger than this is not one of ours
_ZIP_FILE_MODE = 0o644  # rw-r--r--: the zip's files unpack like a fresh file under umask 022


def export_files(plan: ExportPlan) -> dict[str, bytes]:
    """Every file of the export: the target's own and ``export.json``."""
    written = plan.target.write(plan)
    if MANIFEST in written.files:
        raise RuntimeError(f"target {plan.target.name} writes {MANIFEST} itself")
    files = dict(written.files)
    files[MANIFEST] = (json.dumps(manifest(plan, written), indent=2, ensure_ascii=False)
                       + "\n").encode()
    return files


def check_out(out: Path, force: bool) -> None:
    """Refuse an ``--out`` that is a file, or a folder that is not empty (unless ``force``)."""
    if out.exists() and not out.is_dir():
        raise ComplyError(f"--out {out}: is a file, expected a folder to write the export into")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise ComplyError(f"--out {out}: exists and is not empty (add --force to replace it)")


def previous_export(out: Path) -> set[str]:
    """The files a previous export wrote into ``out``: those its ``export.json`` lists (plain
    names inside the folder) and ``export.json`` itself; empty when ``out`` holds no readable
    comply export manifest."""
    path = out / MANIFEST
    try:
        if path.is_symlink() or not path.is_file() or path.stat().st_size > _MAX_MANIFEST_BYTES:
            return set()
        data = json.loads(path.read_bytes())
    except (OSError, ValueError):
        return set()
    if not isinstance(data, dict) or data.get("format") != EXPORT_FORMAT or \
            not isinstance(data.get("files"), list):
        return set()
    names = {f for f in data["files"] if isinstance(f, str) and _plain_name(f)}
    return names | {MANIFEST}


def _plain_name(f: str) -> bool:
    """A file of an export: a plain name, or one folder and a plain name (a sequence's
    ``phase-1/...``), nothing that leaves the folder."""
    parts = PurePosixPath(f).parts
    return (0 < len(parts) <= 2 and "\\" not in f and not f.startswith("/")
            and all(p not in (".", "..") for p in parts))


def _new_folder(parent: Path, prefix: str, suffix: str) -> Path:
    """A new, empty folder in ``parent`` with a name no one else uses, created with the user's
    umask (``tempfile.mkdtemp`` would make it 0700, and a renamed folder keeps that)."""
    for _ in range(100):
        path = parent / f"{prefix}{secrets.token_hex(4)}{suffix}"
        try:
            os.mkdir(path, 0o777)
            return path
        except FileExistsError:
            continue
    raise FileExistsError(f"{parent}: no free temporary name")


def write_folder(files: dict[str, bytes], out: str | Path, force: bool = False) -> Path:
    """Write ``files`` (name -> bytes) as the folder ``out``, atomically (module docstring)."""
    out = Path(out)
    check_out(out, force)
    previous = previous_export(out) if out.is_dir() else set()
    if out.is_dir():
        theirs = sorted(n for n in files if n not in previous and os.path.lexists(out / n))
        if theirs:
            raise ComplyError(f"--out {out}: {theirs[0]} is there and was not written by a "
                              f"previous export (not in its {MANIFEST}): move it away first")
    parent = ensure_folder(out.parent if str(out.parent) else Path("."))
    try:
        tmp = _new_folder(parent, f".{out.name}.", ".export-tmp")
    except OSError as exc:
        raise WriteError(f"--out {out}: cannot write in {parent} ({exc.strerror or exc})") \
            from None
    try:
        for name, data in files.items():
            (tmp / name).parent.mkdir(exist_ok=True)  # a sequence's phase folders
            atomic_write(tmp / name, data)
        if out.is_dir():
            _move_in(tmp, out, list(files), previous, parent)
        else:
            os.rename(tmp, out)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):
            raise WriteError(f"--out {out}: cannot write ({exc.strerror or exc})") from None
        raise
    shutil.rmtree(tmp, ignore_errors=True)  # empty once its files are in out
    return out


def _move_in(tmp: Path, out: Path, names: list[str], previous: set[str], parent: Path) -> None:
    """Replace the previous export's files in ``out`` by ``tmp``'s ``names``, leaving every other
    entry of ``out`` alone; on a failure, put everything back as it was."""
    old = _new_folder(parent, f".{out.name}.", ".old")
    aside: list[str] = []  # previous export files moved into old
    moved: list[str] = []  # new files moved into out
    try:
        for name in sorted(previous):
            if os.path.lexists(out / name):
                (old / name).parent.mkdir(exist_ok=True)
                os.rename(out / name, old / name)
                aside.append(name)
        for name in names:
            (out / name).parent.mkdir(exist_ok=True)
            os.rename(tmp / name, out / name)
            moved.append(name)
    except BaseException:
        for name in moved:
            os.rename(out / name, tmp / name)
        for name in aside:
            os.rename(old / name, out / name)
        shutil.rmtree(old, ignore_errors=True)
        raise
    shutil.rmtree(old, ignore_errors=True)


def zip_bytes(files: dict[str, bytes], folder: str) -> bytes:
    """``files`` in a zip, inside one folder ``folder/`` (unzipped: an export folder), each file
    rw-r--r-- (``writestr`` would store 0600)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(files):
            info = zipfile.ZipInfo(f"{folder}/{name}", date_time=time.localtime()[:6])
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = _ZIP_FILE_MODE << 16
            zf.writestr(info, files[name])
    return buf.getvalue()
