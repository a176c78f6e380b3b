"""Saving a whole session folder under a name: the new folder or the old one, never a mix, and
never over an existing one unless asked; and what a killed save or load left, cleaned up.

:func:`save_session_folder` writes the session (:func:`learner.formats.session.save_session`, every
file through the one atomic writer) through :func:`learner.formats.files.write_folder`: into a
hidden folder beside the target (``.NAME.XXXXXXXX.partial``, locked while it is written), which is
then renamed to ``NAME``. The rename fails when ``NAME`` exists, so two studios saving under one
name cannot mix their files: the second gets :class:`SessionExists`. With ``overwrite=True`` the
old folder is first renamed aside (``.NAME.XXXXXXXX.replaced``) and removed once the new one is in
place; a crash in between leaves both, never neither. Folders get the user's umask.

:func:`clean_sessions_folder` (the studio calls it when it starts) removes what a killed writer
left in the sessions folder: :func:`learner.formats.files.clean_leftovers` (unlocked ``.partial``
folders, ``.replaced`` ones put back when their target is missing), the same for the names this
module used before issue 23 (``.NAME.XXXXXXXX.saving``, ``.NAME.XXXXXXXX.old``: a kill -9 during
Save left a 28 MB one forever), and working folders a killed Load claimed but never filled
(empty ``studio-…`` folders).
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Sequence

from learner.errors import WriteError
from learner.formats.files import (LEFTOVER_GRACE_S, PARTIAL_SUFFIX, REPLACED_SUFFIX,
                                   clean_leftovers, write_folder)

#: the names of the writer before issue 23 (tempfile.mkdtemp's), and what they are now
LEGACY_SUFFIXES = {".saving": PARTIAL_SUFFIX, ".old": REPLACED_SUFFIX}


class SessionExists(WriteError):
    """The target folder exists and ``overwrite`` was not asked for."""


def save_session_folder(folder: str | Path, scene: dict, demos: Sequence, specs=None,
                        meta=None, kept=None, overwrite: bool = False) -> Path:
    """Write a session to ``folder`` as a whole (see the module docstring); returns ``folder``.

    :class:`SessionExists` when ``folder`` exists and not ``overwrite``; :class:`WriteError`
    in one line naming ``folder`` when it cannot be written.
    """
    from learner.formats.session import save_session

    folder = Path(folder)
    if folder.exists() and not overwrite:
        raise SessionExists(f"{folder}: exists; not overwritten")
    if overwrite and folder.exists() and not folder.is_dir():
        raise WriteError(f"{folder}: is a file, expected a session folder to replace")
    try:
        return write_folder(folder, lambda tmp: save_session(tmp, scene, list(demos),
                                                             specs=specs, meta=meta, kept=kept),
                            replace=overwrite)
    except WriteError:
        if not overwrite and os.path.lexists(folder):  # another studio took the name meanwhile
            raise SessionExists(f"{folder}: exists; not overwritten") from None
        raise


def clean_sessions_folder(sessions_dir: str | Path, working_prefix: str = "studio-",
                          grace_s: float = LEFTOVER_GRACE_S) -> list[str]:
    """Remove what killed saves and loads left in ``sessions_dir`` (module docstring); returns
    one line per folder removed or put back. Best effort: a problem leaves the folder."""
    folder = Path(sessions_dir)
    if not folder.is_dir():
        return []
    old = time.time() - grace_s
    done = []
    try:
        entries = list(folder.iterdir())
    except OSError:
        return []
    for path in entries:
        try:
            legacy = next((s for s in LEGACY_SUFFIXES if path.name.endswith(s)), None)
            if path.name.startswith(".") and legacy and path.is_dir() and \
                    not path.is_symlink() and path.stat().st_mtime < old:
                path.rename(path.with_name(path.name[:-len(legacy)] + LEGACY_SUFFIXES[legacy]))
            elif path.name.startswith(working_prefix) and path.is_dir() and \
                    not path.is_symlink() and path.stat().st_mtime < old and \
                    not any(path.iterdir()):
                path.rmdir()
                done.append(f"{path.name}: removed (an empty working folder)")
        except OSError:
            continue
    return done + clean_leftovers(folder, grace_s)
