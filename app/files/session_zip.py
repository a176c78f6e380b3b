"""One zip download of a studio session, and its import by upload.

The zip holds, at its root, a session folder as :func:`learner.formats.session.save_session` writes
it (so the unpacked zip is what ``comply learn`` reads), plus:

- ``spec.json``       the current learned spec (:func:`learner.formats.spec_json.save_spec`),
  when there is one;
- ``recording.rrd``   a Rerun recording of the demonstrations and replays
  (:mod:`app.files.rerun_recording`).

Imported files are data, never code: only the session's own readers touch them (CSV/NPZ that are
never unpickled, JSON). The zip is unpacked by the one safe unzip, :mod:`learner.formats.archive`,
within :mod:`learner.formats.limits` (the NPZ files inside count against the same budget); it is
refused, with one line naming the upload, when it is not a zip, is too large, has unsafe members, or
does not hold a readable session. Nothing in the studio changes until the whole upload has been
read.
"""

from __future__ import annotations

import io
import tempfile
import zipfile
from pathlib import Path

from learner.errors import FileFormatError
from learner.formats.limits import Budget

from . import rerun_recording
from .unzip import unpack_zip

SPEC_NAME = "spec.json"
RRD_NAME = "recording.rrd"


def export_zip(scene: dict, demos, kept=None, spec=None, replays=(), meta=None, contacts=None,
               origin=(0.0, 0.0, 0.0)) -> bytes:
    """The zip's bytes: session files at the root, ``spec.json`` and ``recording.rrd`` beside."""
    from learner.formats.session import save_session
    from learner.formats.spec_json import save_spec

    with tempfile.TemporaryDirectory(prefix="comply-export-") as tmp:
        root = Path(tmp) / "session"
        save_session(root, dict(scene), list(demos),
                     specs={"studio": spec} if spec is not None else None,
                     meta=dict(meta or {}), kept=kept)
        if spec is not None:
            save_spec(spec, root / SPEC_NAME)
        rerun_recording.write_rrd(root / RRD_NAME, list(demos), contacts=contacts,
                                  replays=replays, spec=spec, origin=origin)
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for path in sorted(root.rglob("*")):
                if path.is_file():
                    zf.write(path, path.relative_to(root).as_posix())
        return buf.getvalue()


def import_zip(data: bytes, label: str = "upload"):
    """Read an exported zip into ``(session, spec or None)`` without touching any studio state."""
    from learner.formats.chain_json import load_any_spec as load_spec
    from learner.formats.session import load_session

    budget = Budget(label)  # the zip and every NPZ in it share one
    with tempfile.TemporaryDirectory(prefix="comply-import-") as tmp:
        root = unpack_zip(data, Path(tmp), label, budget)
        inner = root.relative_to(tmp).as_posix()
        shown = f"{label}:" if inner == "." else f"{label}:{inner}/"  # never the temporary path
        try:
            session = load_session(root, budget=budget, label=shown.rstrip("/"))
            spec = load_spec(root / SPEC_NAME, label=shown + SPEC_NAME) \
                if (root / SPEC_NAME).exists() else None
        except OSError as exc:  # the unpacked files cannot be read (a reader's bug is not this)
            raise FileFormatError(f"{label}: cannot read the unpacked session "
                                  f"({exc.strerror or exc})") from None
    return session, spec
