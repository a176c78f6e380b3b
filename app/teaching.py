"""Recording demonstrations in the studio and keeping the list of them (pure numpy + learner).

:class:`Recorder` samples the world at :data:`RECORD_RATE_HZ` (the LWR's FRI rate in the paper)
into a :class:`learner.Demonstration` with the channels ``anchor`` (N, 3) [m], ``spring_force``
(N, 3) [N] and ``q`` (N, 7) [rad]: the hand's anchor path is kept so a demonstration can be re-run
exactly. :class:`DemoStore` holds the demonstrations with their keep/discard flags and saves each
one to the working session folder the moment it ends (:func:`learner.session.append_demonstration`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learner import Demonstration
from learner.errors import ComplyError
from learner.segmentation import contact_mask, force_contact_mask
from learner.single import backward_velocity

RECORD_RATE_HZ = 100.0


class Recorder:
    """Collects samples (t, x, f, anchor, spring force, q) while recording."""

    def __init__(self, name: str, meta: dict):
        self.name = name
        self.meta = dict(meta)
        self._rows: list[tuple] = []
        self._next_t: float | None = None

    def due(self, t: float) -> bool:
        """True when a sample at time ``t`` [s] would be kept."""
        return self._next_t is None or t >= self._next_t - 1e-9

    def sample(self, t: float, x, f, anchor, spring_force, q) -> None:
        """Keep the sample when at least 1/RECORD_RATE_HZ has passed since the last kept one."""
        if self._next_t is not None and t < self._next_t - 1e-9:
            return
        self._next_t = t + 1.0 / RECORD_RATE_HZ
        self._rows.append((float(t), np.array(x, float), np.array(f, float),
                           np.array(anchor, float), np.array(spring_force, float),
                           np.array(q, float)))

    @property
    def n_samples(self) -> int:
        return len(self._rows)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """t (N,) [s], x (N, 3) [m], f (N, 3) [N], v (N, 3) [m/s] so far (for the live plots)."""
        t = np.array([r[0] for r in self._rows])
        x = self.positions()
        f = np.array([r[2] for r in self._rows]).reshape(-1, 3)
        return t, x, f, sample_velocity(x, t)

    def positions(self) -> np.ndarray:
        return np.array([r[1] for r in self._rows]).reshape(-1, 3)

    def contact_so_far(self) -> np.ndarray:
        """(N,) bool: the in-contact phase detected on the samples so far, by the same rule as
        after Stop (:func:`learner.segmentation.contact_mask`), for the live trail."""
        if not self._rows:
            return np.zeros(0, dtype=bool)
        t = np.array([r[0] for r in self._rows])
        return force_contact_mask(t, np.array([r[2] for r in self._rows]).reshape(-1, 3))

    def finish(self) -> Demonstration | None:
        """The demonstration, or None when fewer than 10 samples (0.1 s) were recorded."""
        if len(self._rows) < 10:
            return None
        t, x, f, a, s, q = (np.array([r[i] for r in self._rows]) for i in range(6))
        return Demonstration(t - t[0], x, f, None,
                             {"anchor": a, "spring_force": s, "q": q}, self.name, self.meta)


def sample_velocity(x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Backward-difference velocity (N, 3) [m/s] (Eq. 1's v(i)) at every sample; v(0) = 0."""
    v = np.zeros_like(np.asarray(x, dtype=float).reshape(-1, 3))
    if len(t) > 1:
        v[1:] = backward_velocity(x, t)
    return v


def demo_velocity(demo: Demonstration) -> np.ndarray:
    """Backward-difference velocity (N, 3) [m/s] (Eq. 1's v(i)); the first sample repeats."""
    v = sample_velocity(demo.x, demo.t)
    v[0] = v[1] if len(v) > 1 else 0.0
    return v


def safe_contact_mask(demo: Demonstration) -> np.ndarray:
    """The detected in-contact phase (N,) bool; all False when segmentation finds none."""
    try:
        return np.asarray(contact_mask(demo), dtype=bool)
    except ComplyError:
        return np.zeros(demo.n_samples, dtype=bool)


class DemoStore:
    """Demonstrations with keep flags; each is saved into ``folder`` as soon as it is added."""

    def __init__(self, folder: Path | None, scene: dict):
        self.folder = Path(folder) if folder is not None else None
        self.scene = dict(scene)
        self.demos: list[Demonstration] = []
        self.kept: list[bool] = []
        self.masks: list[np.ndarray] = []
        self.saved_index: list[int | None] = []  # position in the folder's index

    def __len__(self) -> int:
        return len(self.demos)

    def next_name(self) -> str:
        used = {d.name for d in self.demos}
        i = len(self.demos) + 1
        while f"demo{i:02d}" in used:
            i += 1
        return f"demo{i:02d}"

    def add(self, demo: Demonstration, kept: bool = True, autosave: bool = True) -> int:
        from learner.session import append_demonstration

        self.demos.append(demo)
        self.kept.append(kept)
        self.masks.append(safe_contact_mask(demo))
        idx = None
        if autosave and self.folder is not None:
            append_demonstration(self.folder, demo, kept=kept, scene=self.scene)
            idx = len(load_session_index(self.folder)) - 1
        self.saved_index.append(idx)
        return len(self.demos) - 1

    def set_kept(self, i: int, kept: bool) -> None:
        from learner.session import set_kept

        self.kept[i] = bool(kept)
        j = self.saved_index[i]
        if j is not None and self.folder is not None:
            set_kept(self.folder, j, kept)

    def replace_all(self, demos, kept) -> None:
        """Replace the list (a loaded session) and copy it into the working folder at once."""
        from learner.session import save_session

        self.demos, self.kept = list(demos), [bool(k) for k in kept]
        self.masks = [safe_contact_mask(d) for d in self.demos]
        self.saved_index = [None] * len(self.demos)
        if self.folder is not None and self.demos:
            save_session(self.folder, self.scene, self.demos, kept=self.kept,
                         meta={"copied_from": "load"})
            self.saved_index = list(range(len(self.demos)))

    def kept_demos(self) -> list[Demonstration]:
        return [d for d, k in zip(self.demos, self.kept) if k]

    def rows(self) -> list[tuple[str, bool, float, int]]:
        return [(d.name, k, d.duration, int(m.sum()))
                for d, k, m in zip(self.demos, self.kept, self.masks)]


def load_session_index(folder: Path) -> list:
    import json

    return json.loads((Path(folder) / "session.json").read_text()).get("demonstrations", [])
