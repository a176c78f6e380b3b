"""The studio's demonstrations: :class:`DemoStore` holds them with their keep/discard flags and
their detected in-contact phases and their verdicts (:mod:`app.studio.verdict`), and saves each
one into the working session folder
(``sessions/studio-YYYYmmdd-HHMMSS-XXXX/``) the moment it is added
(:func:`learner.session.append_demonstration`). Pure numpy + learner.

A working folder is claimed when its first demonstration is saved, by an exclusive ``mkdir`` of a
name with a random suffix (:func:`claim_working_folder`), so two studios started in the same
second, or sharing a sessions folder, never write into one.
"""

from __future__ import annotations

import json
import secrets
import time
from pathlib import Path

import numpy as np

from learner import Demonstration
from learner.errors import ComplyError, WriteError
from learner.formats.files import ensure_folder
from learner.segmentation import contact_mask

from .verdict import DemoVerdict, judge_demo

WORKING_PREFIX = "studio-"  # the working sessions' folder names (autosaves; not examples)


def safe_contact_mask(demo: Demonstration) -> np.ndarray:
    """The detected in-contact phase (N,) bool; all False when segmentation finds none."""
    try:
        return np.asarray(contact_mask(demo), dtype=bool)
    except ComplyError:
        return np.zeros(demo.n_samples, dtype=bool)


class DemoStore:
    """Demonstrations with keep flags; each is saved into ``folder`` as soon as it is added.

    With ``sessions_dir`` and no ``folder``, a new working folder is claimed there
    (:func:`claim_working_folder`) when the first demonstration is saved."""

    def __init__(self, folder: Path | None, scene: dict, sessions_dir: Path | None = None):
        self.folder = Path(folder) if folder is not None else None
        self.sessions_dir = Path(sessions_dir) if sessions_dir is not None else None
        self.scene = dict(scene)
        self.demos: list[Demonstration] = []
        self.kept: list[bool] = []
        self.masks: list[np.ndarray] = []
        self.verdicts: list[DemoVerdict] = []
        self.saved_index: list[int | None] = []  # position in the folder's index
        self.named_count = 0  # how many were there at the last Save session (or load)

    def __len__(self) -> int:
        return len(self.demos)

    @property
    def unsaved(self) -> int:
        """Demonstrations added since the session was last saved under a name (or loaded):
        autosaved in the working folder, but a new session would leave them behind."""
        return max(0, len(self.demos) - self.named_count)

    def mark_saved(self) -> None:
        """The session was saved under a name just now."""
        self.named_count = len(self.demos)

    def next_name(self) -> str:
        used = {d.name for d in self.demos}
        i = len(self.demos) + 1
        while f"demo{i:02d}" in used:
            i += 1
        return f"demo{i:02d}"

    def add(self, demo: Demonstration, kept: bool | None = True, autosave: bool = True) -> int:
        """Append ``demo`` (saved at once); ``kept=None``: kept unless its verdict is no contact
        or no sliding."""
        from learner.formats.session import append_demonstration

        verdict = judge_demo(demo, self.scene)
        kept = verdict.keep_by_default if kept is None else bool(kept)
        self.demos.append(demo)
        self.kept.append(kept)
        self.masks.append(safe_contact_mask(demo))
        self.verdicts.append(verdict)
        idx = None
        if autosave and self._folder_to_write() is not None:
            append_demonstration(self.folder, demo, kept=kept, scene=self.scene)
            idx = len(load_session_index(self.folder)) - 1
        self.saved_index.append(idx)
        return len(self.demos) - 1

    def set_kept(self, i: int, kept: bool) -> None:
        from learner.formats.session import set_kept

        self.kept[i] = bool(kept)
        j = self.saved_index[i]
        if j is not None and self.folder is not None:
            set_kept(self.folder, j, kept)

    def replace_all(self, demos, kept) -> None:
        """Replace the list (a loaded session) and copy it into the working folder at once."""
        from learner.formats.session import save_session

        self.demos, self.kept = list(demos), [bool(k) for k in kept]
        self.masks = [safe_contact_mask(d) for d in self.demos]
        self.verdicts = [judge_demo(d, self.scene) for d in self.demos]
        self.saved_index = [None] * len(self.demos)
        if self.demos and self._folder_to_write() is not None:
            save_session(self.folder, self.scene, self.demos, kept=self.kept,
                         meta={"copied_from": "load"})
            self.saved_index = list(range(len(self.demos)))

    @classmethod
    def adopt(cls, folder: Path, scene: dict, demos, kept, masks) -> "DemoStore":
        """A store over a working folder already written with ``demos`` (in that order, e.g. by
        :mod:`app.studio.session_reader` off the loop thread): nothing is written here."""
        store = cls(folder, scene)
        store.demos, store.kept = list(demos), [bool(k) for k in kept]
        store.masks = [np.asarray(m, dtype=bool) for m in masks]
        store.verdicts = [judge_demo(d, store.scene) for d in store.demos]
        store.saved_index = list(range(len(store.demos)))
        store.named_count = len(store.demos)  # they came from a session on disk
        return store

    def _folder_to_write(self) -> Path | None:
        if self.folder is None and self.sessions_dir is not None:
            self.folder = claim_working_folder(self.sessions_dir)
        return self.folder

    def index_of(self, name: str | None) -> int | None:
        """The position of the demonstration called ``name``, or None."""
        for i, d in enumerate(self.demos):
            if d.name == name:
                return i
        return None

    def kept_demos(self) -> list[Demonstration]:
        return [d for d, k in zip(self.demos, self.kept) if k]

    def rows(self) -> list[tuple[str, bool, float, int]]:
        return [(d.name, k, d.duration, int(m.sum()))
                for d, k, m in zip(self.demos, self.kept, self.masks)]

    def verdict_of(self, name: str | None) -> DemoVerdict | None:
        i = self.index_of(name)
        return None if i is None else self.verdicts[i]


def working_store(sessions_dir: Path, scene: dict) -> DemoStore:
    """A fresh working session in ``sessions_dir`` (its folder claimed on the first
    demonstration)."""
    return DemoStore(None, scene, sessions_dir=sessions_dir)


def claim_working_folder(sessions_dir: Path) -> Path:
    """Create and return a new folder ``sessions_dir/studio-YYYYmmdd-HHMMSS-XXXX`` (XXXX random
    hex), by an exclusive ``mkdir``: a name another studio took is never shared."""
    sessions_dir = ensure_folder(sessions_dir)
    for _ in range(64):
        folder = sessions_dir / (f"{WORKING_PREFIX}{time.strftime('%Y%m%d-%H%M%S')}-"
                                 f"{secrets.token_hex(2)}")
        try:
            folder.mkdir()
            return folder
        except FileExistsError:
            continue
        except OSError as exc:
            raise WriteError(f"{folder}: cannot create the working session folder "
                             f"({exc.strerror or exc})") from None
    raise WriteError(f"{sessions_dir}: cannot find a free name for a working session folder")


def load_session_index(folder: Path) -> list:
    return json.loads((Path(folder) / "session.json").read_text()).get("demonstrations", [])
