"""Writing and reading the targets' text files: numbers that round-trip exactly, YAML through
PyYAML (a base dependency), and a capped read of a file the user hands back.

Numbers are written as Python's shortest repr of the float (17 significant digits at most), so a
value read back is the value written, bit for bit. YAML is read with ``yaml.safe_load`` only:
imported files are data, never code. Without PyYAML, a YAML target says in one line how to get it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from learner.errors import ComplyError, FileFormatError
from learner.formats.files import open_regular, read_capped
from learner.formats.limits import DEFAULT_LIMITS

INSTALL_HINT = "pip install pyyaml (a dependency of comply: pip install -e . brings it)"


def num(value: float) -> str:
    """A float as text that reads back exactly (``-0.0`` as ``0.0``)."""
    value = float(value)
    if not math.isfinite(value):
        raise ComplyError(f"cannot write {value} into a controller file: expected a finite number")
    return repr(value + 0.0) if value != 0 else "0.0"


def nums(values, sep: str = ", ") -> str:
    return sep.join(num(v) for v in values)


def _yaml():
    try:
        import yaml
    except ImportError:
        raise ComplyError(f"this target writes YAML, which needs PyYAML: {INSTALL_HINT}") from None
    return yaml


def yaml_text(data: Any, header: str = "") -> bytes:
    """``data`` as block-style YAML (lists of numbers inline), after ``header`` comment lines."""
    yaml = _yaml()

    class Dumper(yaml.SafeDumper):
        pass

    def flow_scalars(dumper, value):
        inline = all(not isinstance(v, (list, dict)) for v in value)
        return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=inline)

    Dumper.add_representer(list, flow_scalars)
    body = yaml.dump(data, Dumper=Dumper, sort_keys=False, default_flow_style=False, width=100,
                     allow_unicode=True)
    lines = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
    return (lines + body).encode()


def read_text(folder: Path, name: str, label: str) -> str:
    """The UTF-8 text of ``folder/name`` (a regular file within the JSON size limit)."""
    path = Path(folder) / name
    where = f"{label}/{name}"
    limit = DEFAULT_LIMITS.max_json_bytes
    with open_regular(path, limit, "a controller file written by comply export",
                      "max_json_bytes", where) as fh:
        raw = read_capped(fh, limit, where, "max_json_bytes")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise FileFormatError(f"{where}: not UTF-8 text") from None


def read_yaml(folder: Path, name: str, label: str) -> Any:
    yaml = _yaml()
    where = f"{label}/{name}"
    try:
        return yaml.safe_load(read_text(folder, name, label))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" (line {mark.line + 1})" if mark is not None else ""
        raise FileFormatError(f"{where}: not valid YAML{at}") from None


def get(data: Any, path: str, where: str) -> Any:
    """``data[a][b]...`` for ``path`` = ``"a.b..."``, or one line naming the missing key."""
    node = data
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            raise FileFormatError(f"{where}: {path}: missing")
        node = node[part]
    return node


def number(data: Any, path: str, where: str) -> float:
    value = get(data, path, where)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(float(value)):
        raise FileFormatError(f"{where}: {path}: expected a finite number, got {value!r}")
    return float(value)


def numbers(value: Any, n: int, what: str, where: str) -> list[float]:
    if not isinstance(value, list) or len(value) != n or any(
            isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v))
            for v in value):
        raise FileFormatError(f"{where}: {what}: expected a list of {n} finite numbers")
    return [float(v) for v in value]
