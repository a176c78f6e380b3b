"""The demonstration being recorded, written as it is recorded: an append-only journal, so that a
studio killed mid-recording (kill -9, a crash, a power cut of the process) loses at most the last
:data:`FLUSH_EVERY_S` of it.

A journal is one hidden file in the sessions folder, ``.recording-XXXXXXXX.journal``:

- one line of JSON (at most :data:`MAX_HEADER_BYTES`): ``format`` ``"comply-recording-journal"``,
  ``format_version`` 1, the demonstration's ``name`` and ``meta`` (what Stop would save), the
  ``scene``, the working ``session`` folder it belongs to (its name, or null when the session
  had none yet), ``columns`` (each ``[key, width]``: the recorder's :data:`scenes.sim.RECORDED`
  in order, ``contact`` as 0 or 1) and ``started`` (ISO 8601);
- then the samples, rows of ``sum(widths)`` little-endian float64 values, appended by
  :meth:`Journal.append` and flushed to the operating system every :data:`FLUSH_EVERY_S` (the
  studio's loop calls it), so what a killed process wrote is in the file. A row cut by the kill
  is left out when it is read. (Flushed, not ``fsync``-ed: a killed studio loses nothing it
  wrote, a machine that loses power may lose the last seconds the disk had not written.)

While the studio records, it holds the journal's ``flock``, so another studio started on the same
sessions folder sees it is in use; at Stop the demonstration is saved into its session and the
journal removed. A journal left behind (unlocked) is a recording cut off: :func:`left_behind`
finds them when the studio starts and :func:`read_journal` reads one back as a
:class:`learner.Demonstration` (:func:`scenes.sim.recorded_demonstration`, the rule of Stop),
which the studio offers to keep or discard (:mod:`app.studio.recovery`).
"""

from __future__ import annotations

import errno
import json
import os
import secrets
import time
from pathlib import Path

import numpy as np

from learner import Demonstration
from learner.errors import FileFormatError, WriteError
from learner.formats.limits import DEFAULT_LIMITS, Limits, refuse

try:
    import fcntl
except ImportError:  # not POSIX: a journal is judged left behind by its age alone
    fcntl = None  # type: ignore[assignment]

FORMAT = "comply-recording-journal"
FORMAT_VERSION = 1
PREFIX, SUFFIX = ".recording-", ".journal"
FLUSH_EVERY_S = 0.25  # [s] of wall time between writes of the new samples (at most 1 s lost)
MAX_HEADER_BYTES = 64 * 1024
ROW_DTYPE = np.dtype("<f8")
#: [s] without flock, a journal untouched this long is taken as left behind (a studio at work
#: writes it every FLUSH_EVERY_S)
UNLOCKED_AGE_S = 60.0


def _lock(fd: int, wait: bool) -> bool:
    """Take ``fd``'s flock; False when another process holds it and not ``wait``."""
    if fcntl is None:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
    except OSError as exc:
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            return False
        raise
    return True


class Journal:
    """The journal of one recording under way (module docstring); the loop thread's."""

    def __init__(self, path: Path, fh, columns: list[tuple[str, int]]):
        self.path, self._fh, self.columns = path, fh, columns
        self.written = 0  # samples in the file
        self.broken = False  # a write failed: nothing more is written (the file stays)
        self.last_flush_s = time.monotonic()

    @classmethod
    def create(cls, folder: Path, name: str, meta: dict, scene: dict, session: str | None,
               columns: list[tuple[str, int]]) -> "Journal":
        """A new journal in ``folder`` with its header; WriteError when it cannot be written."""
        header = {"format": FORMAT, "format_version": FORMAT_VERSION, "name": name,
                  "meta": meta, "scene": scene, "session": session,
                  "columns": [[k, int(w)] for k, w in columns],
                  "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        line = (json.dumps(header, default=str) + "\n").encode()
        path = Path(folder) / f"{PREFIX}{secrets.token_hex(4)}{SUFFIX}"
        try:
            Path(folder).mkdir(parents=True, exist_ok=True)
            fh = open(path, "xb")
        except OSError as exc:
            raise WriteError(f"{path}: cannot write the recording's journal "
                             f"({exc.strerror or exc})") from None
        try:
            _lock(fh.fileno(), wait=True)
            fh.write(line)
            fh.flush()
        except OSError as exc:
            fh.close()
            path.unlink(missing_ok=True)
            raise WriteError(f"{path}: cannot write the recording's journal "
                             f"({exc.strerror or exc})") from None
        return cls(path, fh, list(columns))

    def append(self, samples: dict[str, np.ndarray]) -> None:
        """Write the new samples (each key of :attr:`columns`, the same number of rows) and
        flush them; an OSError (a full disk) propagates."""
        n = len(samples[self.columns[0][0]])
        if n == 0:
            return
        rows = np.concatenate([np.asarray(samples[k], dtype=float).reshape(n, w)
                               for k, w in self.columns], axis=1)
        self._fh.write(rows.astype(ROW_DTYPE).tobytes())
        self._fh.flush()
        self.written += n
        self.last_flush_s = time.monotonic()

    def close(self, remove: bool) -> None:
        """Close (and, once its demonstration is saved, remove) the journal."""
        try:
            self._fh.close()
        finally:
            if remove:
                self.path.unlink(missing_ok=True)


def left_behind(folder: Path) -> list[tuple[Path, int]]:
    """The journals in ``folder`` that no studio holds, oldest first, each with an open
    descriptor holding its lock now (so that two studios never offer the same one); the caller
    closes it."""
    found = []
    try:
        paths = sorted(Path(folder).glob(f"{PREFIX}*{SUFFIX}"), key=lambda p: p.stat().st_mtime)
    except OSError:
        return []
    for path in paths:
        try:
            if path.is_symlink() or not path.is_file():
                continue
            fd = os.open(path, os.O_RDONLY | getattr(os, "O_CLOEXEC", 0))
        except OSError:
            continue
        try:
            free = _lock(fd, wait=False) if fcntl is not None else \
                time.time() - path.stat().st_mtime > UNLOCKED_AGE_S
        except OSError:
            free = False
        if free:
            found.append((path, fd))
        else:
            os.close(fd)
    return found


def _header(raw: bytes, label: str) -> dict:
    end = raw.find(b"\n", 0, MAX_HEADER_BYTES)
    if end < 0:
        raise FileFormatError(f"{label}: no header line within {MAX_HEADER_BYTES} bytes")
    try:
        header = json.loads(raw[:end].decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError):
        raise FileFormatError(f"{label}: its header is not JSON") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise FileFormatError(f"{label}: not a {FORMAT}")
    if header.get("format_version") != FORMAT_VERSION:
        raise FileFormatError(f"{label}: format_version {header.get('format_version')!r}, "
                              f"this Comply reads {FORMAT_VERSION}")
    cols = header.get("columns")
    if not (isinstance(cols, list) and cols and all(
            isinstance(c, list) and len(c) == 2 and isinstance(c[0], str) and
            isinstance(c[1], int) and not isinstance(c[1], bool) and 1 <= c[1] <= 64
            for c in cols)):
        raise FileFormatError(f"{label}: columns: expected [[name, width], ...]")
    for key in ("meta", "scene"):
        if not isinstance(header.get(key), dict):
            raise FileFormatError(f"{label}: {key}: expected an object")
    if not isinstance(header.get("name"), str) or not (
            header.get("session") is None or isinstance(header["session"], str)):
        raise FileFormatError(f"{label}: name or session: expected strings")
    header["_data_offset"] = end + 1
    return header


def read_journal(path: Path, limits: Limits = DEFAULT_LIMITS
                 ) -> tuple[dict, Demonstration | None]:
    """The header and the demonstration of a journal (a row cut at the end left out, samples
    from a non-finite one on left out; None when fewer than 2 samples are in); FileFormatError
    (or a LimitError) in one line naming it when it cannot be read."""
    from scenes.sim import RECORDED, recorded_demonstration

    label = str(path)
    try:
        size = path.stat().st_size
        if size > limits.max_file_bytes:
            raise refuse(label, f"the journal is {size:,} bytes", "max_file_bytes", limits)
        raw = path.read_bytes()
    except OSError as exc:
        raise FileFormatError(f"{label}: cannot read ({exc.strerror or exc})") from None
    header = _header(raw, label)
    width = sum(w for _, w in header["columns"])
    data = raw[header["_data_offset"]:]
    n = len(data) // (width * ROW_DTYPE.itemsize)
    if n > limits.max_samples:
        raise refuse(label, f"{n:,} samples", "max_samples", limits, is_size=False)
    rows = np.frombuffer(data, dtype=ROW_DTYPE, count=n * width).reshape(n, width)
    arrays, at = {}, 0
    for key, w in header["columns"]:
        block = rows[:, at:at + w].astype(float)
        at += w
        arrays[key] = block[:, 0] if key == "t" else block[:, 0] > 0.5 if key == "contact" \
            else block
    missing = [k for k in RECORDED if k not in arrays]
    if missing:
        raise FileFormatError(f"{label}: columns: {', '.join(missing)} missing")
    if n < 2:
        return header, None
    return header, recorded_demonstration(arrays, header["name"], header["meta"])
