"""Turning command-line PATH arguments into demonstrations: files, session folders, zip exports."""

from __future__ import annotations

import tempfile
import zipfile
from pathlib import Path, PurePosixPath
from typing import Sequence

from learner import Demonstration
from learner.errors import FileFormatError
from learner.io import load_demonstration
from learner.session import SESSION_FILE, load_session

MAX_ZIP_BYTES = 512 * 1024 * 1024


def extract_zip(path: Path, dest: Path) -> Path:
    """Unpack an exported studio zip safely into ``dest``; returns the session folder inside it."""
    try:
        with zipfile.ZipFile(path) as zf:
            total = 0
            for info in zf.infolist():
                name = PurePosixPath(info.filename)
                if name.is_absolute() or ".." in name.parts:
                    raise FileFormatError(f"{path}: member {info.filename!r} leaves the archive")
                total += info.file_size
                if total > MAX_ZIP_BYTES:
                    raise FileFormatError(f"{path}: unpacks to more than 512 MiB; refused")
            zf.extractall(dest)
    except zipfile.BadZipFile:
        raise FileFormatError(f"{path}: not a zip archive") from None
    found = sorted(p.parent for p in dest.rglob(SESSION_FILE))
    if not found:
        raise FileFormatError(f"{path}: the zip holds no session ({SESSION_FILE} not found)")
    return found[0]


def load_demonstrations(paths: Sequence[str | Path]) -> list[Demonstration]:
    """Demonstrations from .csv/.npz files, session folders (kept ones) and exported .zip files."""
    demos: list[Demonstration] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            demos.extend(load_session(path).kept_demonstrations)
        elif path.suffix.lower() == ".zip":
            if not path.exists():
                raise FileFormatError(f"{path}: no such file")
            with tempfile.TemporaryDirectory() as tmp:
                demos.extend(load_session(extract_zip(path, Path(tmp))).kept_demonstrations)
        else:
            demos.append(load_demonstration(path))
    if not demos:
        raise FileFormatError(f"{', '.join(map(str, paths))}: no demonstrations found")
    return demos
