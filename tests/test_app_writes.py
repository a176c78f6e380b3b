"""Every file the studio, the command line and the bench write goes through the one atomic
writer (``learner.files.atomic_write``: a unique temporary name, fsync, rename): no module of
``app/`` writes a file any other way (issue 10)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Ways of writing a file, and the one place each is allowed (where it writes into memory or a
#: temporary folder and then calls atomic_write; the studio's recording journal is appended to
#: as a demonstration is recorded, by design, and its reader leaves out a row a kill cut: issue 23).
WRITES = {r"\.write_text\(": (), r"\.write_bytes\(": (),
          r"\bopen\([^)]*['\"][wax]b?\+?['\"]": ("app/studio/journal.py",),
          r"os\.open\([^)]*O_(WRONLY|RDWR|CREAT)": (),
          r"\.savefig\(": ("app/files/figure.py",),
          r"\bshutil\.(copy|copyfile|copy2|move)\(": (),
          r"\brec\.save\(": ("app/files/rerun_recording.py",)}


def test_the_patterns_catch_what_they_are_for():
    samples = ['(out / "r.json").write_text(text)', "p.write_bytes(b)", 'open(path, "w")',
               "open(target, 'wb')", "os.open(p, os.O_WRONLY | os.O_CREAT)", "fig.savefig(p)",
               "shutil.copyfile(a, b)", "rec.save(str(path))"]
    for sample in samples:
        assert any(re.search(p, sample) for p in WRITES), sample
    assert not any(re.search(p, 'open(path, "rb")') for p in WRITES)


def test_no_module_of_app_writes_a_file_around_the_atomic_writer():
    found = []
    for path in sorted((ROOT / "app").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        for n, line in enumerate(path.read_text().splitlines(), 1):
            code = line.split("#")[0]
            for pattern, allowed in WRITES.items():
                if re.search(pattern, code) and rel not in allowed:
                    if rel == "app/cli/__init__.py" and "os.devnull" in code:
                        continue  # stdout to /dev/null when the reader of a pipe left
                    found.append(f"{rel}:{n}: {line.strip()}")
    assert not found, "\n".join(found)


def test_the_png_writer_refuses_a_bad_path_in_one_line(tmp_path):
    import pytest

    from app.files.figure import save_png
    from learner.errors import WriteError

    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    with pytest.raises(WriteError, match="missing"):
        save_png(Figure(), tmp_path / "missing" / "x.png")
    save_png(Figure(), tmp_path / "x.png")
    assert (tmp_path / "x.png").read_bytes()[:4] == b"\x89PNG"
    assert [p.name for p in tmp_path.iterdir()] == ["x.png"]  # no temporary file left
