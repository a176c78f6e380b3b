"""Demonstration files: CSV and NPZ (see docs/formats.md for the full description).

CSV: a header line naming the columns, then one row per sample. Required columns ``t,x,y,z,fx,fy,fz``
(any order, case-insensitive), optional ``contact`` (0/1 or true/false). Further numeric columns are
kept as channels: a column ``name`` is an (N,) channel, columns ``name.0, name.1, ...`` form an
(N, k) channel. Lines starting with ``#`` and blank lines are skipped. Units s, m, N; world frame;
``f`` is the force the tool exerts on the environment as the wrist sensor reads it.

NPZ: arrays ``t`` (N,), ``x`` (N, 3), ``f`` (N, 3), optional ``contact`` (N,); any other numeric
array whose first dimension is N is a channel; ``__name__`` and ``__meta__`` (a JSON string) are
optional. Object arrays are refused: Comply never unpickles a user's file.

Every problem raises :class:`FileFormatError` whose message names the file and the row or field.
"""

from __future__ import annotations

import csv
import io
import json
import zipfile
from pathlib import Path

import numpy as np

from .demonstration import CORE_FIELDS, Demonstration
from .errors import DemonstrationError, FileFormatError

REQUIRED_COLUMNS = ("t", "x", "y", "z", "fx", "fy", "fz")
DEMO_SUFFIXES = (".csv", ".npz")
_TRUE = {"1", "1.0", "true", "yes"}
_FALSE = {"0", "0.0", "false", "no"}


def _read_bytes(path: Path) -> bytes:
    if not path.exists():
        raise FileFormatError(f"{path}: no such file")
    if path.is_dir():
        raise FileFormatError(f"{path}: is a folder, expected a .csv or .npz file")
    try:
        return path.read_bytes()
    except OSError as exc:
        raise FileFormatError(f"{path}: cannot read ({exc.strerror})") from None


def _wrap(path: Path, exc: DemonstrationError, row_of=None) -> FileFormatError:
    """Prefix a validation error with the file name, and the row and line for a sample index."""
    if exc.index is not None and row_of is not None:
        return FileFormatError(f"{path}: row {exc.index + 1} (line {row_of(exc.index)}): {exc}")
    return FileFormatError(f"{path}: {exc}")


# ----------------------------------------------------------------------------------------- CSV


def read_csv(path: str | Path) -> Demonstration:
    """Read a demonstration CSV file (see the module docstring)."""
    path = Path(path)
    raw = _read_bytes(path)
    if b"\x00" in raw[:65536]:
        raise FileFormatError(f"{path}: binary content, expected a text CSV with header "
                              f"{','.join(REQUIRED_COLUMNS)}")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise FileFormatError(f"{path}: not UTF-8 text, expected a CSV with header "
                              f"{','.join(REQUIRED_COLUMNS)}") from None
    lines = [(i + 1, line) for i, line in enumerate(text.splitlines())
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise FileFormatError(f"{path}: empty file, expected a header "
                              f"{','.join(REQUIRED_COLUMNS)} and data rows")
    rows = list(csv.reader(io.StringIO("\n".join(line for _, line in lines))))
    header = [h.strip().lower() for h in rows[0]]
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise FileFormatError(f"{path}: missing column{'s' if len(missing) > 1 else ''} "
                              f"{', '.join(missing)} (header has: {', '.join(rows[0])})")
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise FileFormatError(f"{path}: duplicate column {', '.join(dup)}")
    data_rows = rows[1:]
    line_no = [ln for ln, _ in lines[1:]]
    if not data_rows:
        raise FileFormatError(f"{path}: header but no data rows")
    ncol = len(header)
    values = np.empty((len(data_rows), ncol))
    contact_col = header.index("contact") if "contact" in header else None
    for r, row in enumerate(data_rows):
        if len(row) != ncol:
            raise FileFormatError(f"{path}: row {r + 1} (line {line_no[r]}): expected {ncol} "
                                  f"values, got {len(row)}")
        for c, cell in enumerate(row):
            cell = cell.strip()
            if c == contact_col:
                low = cell.lower()
                if low in _TRUE:
                    values[r, c] = 1.0
                    continue
                if low in _FALSE:
                    values[r, c] = 0.0
                    continue
                raise FileFormatError(f"{path}: row {r + 1} (line {line_no[r]}), column contact: "
                                      f"expected 0/1 or true/false, got {cell!r}")
            try:
                v = float(cell)
            except ValueError:
                raise FileFormatError(f"{path}: row {r + 1} (line {line_no[r]}), column "
                                      f"{header[c]}: expected a number, got {cell!r}") from None
            if not np.isfinite(v):
                raise FileFormatError(f"{path}: row {r + 1} (line {line_no[r]}), column "
                                      f"{header[c]}: non-finite value {cell!r}")
            values[r, c] = v
    col = {h: values[:, i] for i, h in enumerate(header)}
    channels = _group_channels({h: v for h, v in col.items()
                                if h not in REQUIRED_COLUMNS and h != "contact"})
    try:
        return Demonstration(
            t=col["t"], x=np.column_stack([col["x"], col["y"], col["z"]]),
            f=np.column_stack([col["fx"], col["fy"], col["fz"]]),
            contact=None if contact_col is None else col["contact"].astype(bool),
            channels=channels, name=path.stem, meta={"source": str(path)})
    except DemonstrationError as exc:
        raise _wrap(path, exc, lambda i: line_no[i]) from None


def _group_channels(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``name`` -> (N,), ``name.0..name.k-1`` -> (N, k)."""
    groups: dict[str, dict[int, np.ndarray]] = {}
    out: dict[str, np.ndarray] = {}
    for key, value in columns.items():
        base, _, idx = key.rpartition(".")
        if base and idx.isdigit():
            groups.setdefault(base, {})[int(idx)] = value
        else:
            out[key] = value
    for base, parts in groups.items():
        out[base] = np.column_stack([parts[i] for i in sorted(parts)])
    return out


def write_csv(demo: Demonstration, path: str | Path) -> None:
    """Write ``demo`` as CSV with every channel (see the module docstring)."""
    header = list(REQUIRED_COLUMNS)
    cols = [demo.t, *demo.x.T, *demo.f.T]
    if demo.contact is not None:
        header.append("contact")
        cols.append(demo.contact.astype(int))
    for key, arr in demo.channels.items():
        arr2 = arr.reshape(arr.shape[0], -1)
        if arr.ndim == 1:
            header.append(key)
        else:
            header.extend(f"{key}.{i}" for i in range(arr2.shape[1]))
        cols.extend(arr2.T)
    table = np.column_stack(cols)
    buf = io.StringIO()
    buf.write(",".join(header) + "\n")
    for row in table:
        buf.write(",".join(repr(float(v)) if h != "contact" else str(int(v))
                           for h, v in zip(header, row)) + "\n")
    _atomic_write(Path(path), buf.getvalue().encode())


# ----------------------------------------------------------------------------------------- NPZ


def read_npz(path: str | Path) -> Demonstration:
    """Read a demonstration ``.npz`` (see the module docstring). Never unpickles."""
    path = Path(path)
    raw = _read_bytes(path)
    if not raw:
        raise FileFormatError(f"{path}: empty file, expected an .npz archive with arrays t, x, f")
    if not raw.startswith(b"PK\x03\x04"):
        raise FileFormatError(f"{path}: not an .npz archive (expected a zip of .npy arrays)")
    try:
        archive = np.load(io.BytesIO(raw), allow_pickle=False)
        arrays: dict[str, np.ndarray] = {}
        for key in archive.files:
            try:
                arrays[key] = archive[key]
            except ValueError:
                raise FileFormatError(f"{path}: array {key!r} holds Python objects; refused "
                                      "(Comply never unpickles a file)") from None
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        raise FileFormatError(f"{path}: unreadable .npz archive ({exc})") from None
    missing = [k for k in ("t", "x", "f") if k not in arrays]
    if missing:
        raise FileFormatError(f"{path}: missing array{'s' if len(missing) > 1 else ''} "
                              f"{', '.join(missing)} (has: {', '.join(sorted(arrays)) or 'none'})")
    name = str(arrays.pop("__name__", path.stem))
    meta_raw = arrays.pop("__meta__", None)
    meta: dict = {}
    if meta_raw is not None:
        try:
            meta = json.loads(str(meta_raw))
            if not isinstance(meta, dict):
                raise ValueError
        except ValueError:
            raise FileFormatError(f"{path}: __meta__: expected a JSON object string") from None
    for key, arr in arrays.items():
        if arr.dtype.kind not in "biuf":
            raise FileFormatError(f"{path}: array {key!r}: expected numbers, got dtype {arr.dtype}")
    n = arrays["t"].shape[0] if arrays["t"].ndim == 1 else None
    for key, arr in arrays.items():
        if n is not None and (arr.ndim == 0 or arr.shape[0] != n):
            raise FileFormatError(f"{path}: array {key!r} has {arr.shape[0] if arr.ndim else 0} "
                                  f"samples, expected {n} like t (arrays of different lengths)")
    channels = {k: v for k, v in arrays.items() if k not in CORE_FIELDS}
    try:
        return Demonstration(arrays["t"], arrays["x"], arrays["f"], arrays.get("contact"),
                             channels, name, {**meta, "source": str(path)})
    except DemonstrationError as exc:
        msg = str(exc)
        raise FileFormatError(f"{path}: {msg}") from None


def write_npz(demo: Demonstration, path: str | Path) -> None:
    """Write ``demo`` as ``.npz`` with every channel, its name and meta (exact round trip)."""
    arrays = {"t": demo.t, "x": demo.x, "f": demo.f, **dict(demo.channels)}
    if demo.contact is not None:
        arrays["contact"] = demo.contact
    arrays["__name__"] = np.array(demo.name)
    arrays["__meta__"] = np.array(json.dumps(dict(demo.meta)))
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    _atomic_write(Path(path), buf.getvalue())


# ------------------------------------------------------------------------------------ dispatch


def load_demonstration(path: str | Path) -> Demonstration:
    """Read a ``.csv`` or ``.npz`` demonstration file."""
    path = Path(path)
    suffix = path.suffix.lower()
    if not path.exists():
        raise FileFormatError(f"{path}: no such file")
    if suffix == ".csv":
        return read_csv(path)
    if suffix == ".npz":
        return read_npz(path)
    raise FileFormatError(f"{path}: unknown file type {suffix or '(none)'!r}, expected .csv or .npz")


def save_demonstration(demo: Demonstration, path: str | Path) -> None:
    """Write ``demo`` to a ``.csv`` or ``.npz`` file, chosen by the suffix."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        write_csv(demo, path)
    elif suffix == ".npz":
        write_npz(demo, path)
    else:
        raise FileFormatError(f"{path}: unknown file type {suffix!r}, expected .csv or .npz")


def _atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file, so a crash never leaves half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    tmp.replace(path)
