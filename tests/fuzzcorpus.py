"""The generated malformed inputs of the fuzz tests: CSV, NPZ, session folders and zips.

Every input is made from a valid one (which learns) by one seeded mutation that is malformed by
construction: truncations, bit flips, odd encodings, wrong JSON types, huge declared shapes,
unsafe or nested archives, wrong units. ``tests/test_learner_fuzz.py`` feeds them to
``comply learn``, ``tests/test_studio_fuzz.py`` to the studio's Import zip.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import struct
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np

from learner import Demonstration, learn
from learner.formats.io import write_csv, write_npz
from learner.formats.session import save_session
from learner.synthetic import funnel_demo, valley_demo
from zipcraft import Member, npy_header, npz_bomb, raw_zip, set_flags

SEED = 2016
WRONG = [None, True, False, 1.7, -1, 0, 10**30, "x", "", [], {}, [1], {"a": 1}]


def _demos(rng, n=3):
    demos = []
    for i in range(n):
        d = valley_demo(rng, side=1 if i % 2 else -1, name=f"v{i}")
        demos.append(Demonstration(d.t, d.x, d.f, d.channels["contact_truth"].astype(bool),
                                   {"spring_force": d.f * 1.5}, d.name, {"scene": "valley"}))
    return demos


class Cases:
    """Named generated inputs: ``add(name, maker)``; ``maker(folder) -> Path``."""

    def __init__(self, base: Path):
        self.base = base
        self.items: list[tuple[str, Callable[[Path], Path]]] = []

    def add(self, name: str, maker: Callable[[Path], Path]) -> None:
        self.items.append((name, maker))


def _write(folder: Path, name: str, data: bytes | str) -> Path:
    p = folder / name
    p.write_bytes(data.encode() if isinstance(data, str) else data)
    return p


def _zip_folder(src: Path, prefix: str = "session/") -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for p in sorted(src.rglob("*")):
            if p.is_file():
                zf.write(p, prefix + p.relative_to(src).as_posix())
    return buf.getvalue()


def _flip_high_bit(data: bytes, rng) -> bytes:
    """``data`` (ASCII text) with the high bit of one byte set: never valid UTF-8."""
    raw = bytearray(data)
    raw[int(rng.integers(0, len(raw)))] |= 0x80
    return bytes(raw)


def _member_spans(data: bytes) -> list[tuple[str, int, int]]:
    """(name, start, stop) of each member's stored bytes in a zip."""
    spans = []
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        for info in zf.infolist():
            off = info.header_offset
            n, e = struct.unpack("<HH", data[off + 26:off + 30])
            start = off + 30 + n + e
            spans.append((info.filename, start, start + info.compress_size))
    return spans


# ----------------------------------------------------------------------------------- generators


def csv_cases(cases: Cases, rng, good_csv: str) -> None:
    lines = good_csv.splitlines(keepends=True)
    header = lines[0].rstrip("\n").split(",")
    ncol = len(header)
    body = lines[1:]
    for k in range(12):  # cut inside a row, before its last comma: too few values
        r = int(rng.integers(len(body) // 2, len(body)))
        row = body[r]
        cut = int(rng.integers(1, row.rindex(",")))
        cases.add(f"csv-truncated-{k}", lambda f, r=r, cut=cut: _write(
            f, "cut.csv", lines[0] + "".join(body[:r]) + body[r][:cut]))
    for k in range(12):  # a high bit set: never UTF-8 among ASCII
        data = _flip_high_bit(good_csv.encode(), rng)
        cases.add(f"csv-bitflip-{k}", lambda f, data=data: _write(f, "flip.csv", data))
    for k, bad in enumerate(["@", "true", "nan", "inf", "-inf", "1e400", "", "0x1p3", "1,5",
                             "--1", "1..2", "\x00", "'1'", "1 2", "∞", "五",
                             # issue 23: what float() reads beyond plain decimals, and finite
                             # numbers too large to compute with
                             "0.5_5", "1_000", "١", "５", "\x0b1", "\u00a01", "1e308",
                             "-1e101"]):
        r, c = int(rng.integers(1, len(body))), int(rng.integers(0, ncol))
        if header[c] == "contact":  # "true" would be a valid contact
            c = 0
        cells = body[r].rstrip("\n").split(",")
        cells[c] = bad
        text = lines[0] + "".join(body[:r]) + ",".join(cells) + "\n" + "".join(body[r + 1:])
        cases.add(f"csv-cell-{k}", lambda f, text=text: _write(f, "cell.csv", text))
    for k, enc in enumerate(["utf-16", "utf-32", "utf-16-be"]):
        cases.add(f"csv-encoding-{enc}", lambda f, enc=enc: _write(f, "enc.csv",
                                                                    good_csv.encode(enc)))
    cases.add("csv-latin1-header", lambda f: _write(f, "l1.csv", ("# café\n" + good_csv)
                                                    .encode("latin-1")))
    structural = {
        "missing-column": good_csv.replace("fz", "fq", 1),
        "duplicate-column": good_csv.replace("fy", "fx", 1),
        "header-only": lines[0],
        "blank": "\n\n# nothing\n\n",
        "empty": "",
        "extra-value": lines[0] + body[0].rstrip("\n") + ",7\n" + "".join(body[1:]),
        "time-backwards": lines[0] + "".join(body[:5]) + body[3] + "".join(body[6:]),
        "contact-maybe": good_csv.replace(",1,", ",maybe,", 1),
        "unbalanced-quote": lines[0] + '"' + "".join(body),
        "long-line": lines[0] + "0," * 40_000 + "\n",
        "too-many-columns": ",".join(header + [f"c{i}" for i in range(300)]) + "\n",
        "no-contact-phase": "t,x,y,z,fx,fy,fz\n" + "".join(
            f"{i * 0.01},{0.4 + 0.001 * i},0,0.1,0,0,-0.1\n" for i in range(80)),
        "one-sample": lines[0] + body[0],
        "binary": "\x89PNG\r\n\x1a\n\x00\x00IHDR",
    }
    for name, text in structural.items():
        cases.add(f"csv-{name}", lambda f, text=text: _write(f, "s.csv", text))
    arr = np.genfromtxt(io.StringIO(good_csv), delimiter=",", names=True)
    for name, scale in (("mm", {"x": 1000}), ("ms", {"t": 1000}), ("um", {"x": 1e6}),
                        ("us", {"t": 1e6})):
        cols = {h: arr[h] * scale.get(h if h == "t" else "x" if h in "xyz" else "", 1)
                for h in arr.dtype.names}
        text = ",".join(arr.dtype.names) + "\n" + "\n".join(
            ",".join(repr(float(cols[h][i])) for h in arr.dtype.names)
            for i in range(len(arr))) + "\n"
        cases.add(f"csv-units-{name}", lambda f, text=text: _write(f, "u.csv", text))
    fz = header.index("fz")
    huge_f = lines[0] + "".join(  # issue 23: the auditor's forces of 1e308 in `learn`
        ",".join("1e308" if c == fz and i % 3 == 0 else v
                 for c, v in enumerate(row.rstrip("\n").split(","))) + "\n"
        for i, row in enumerate(body))
    cases.add("csv-forces-1e308", lambda f: _write(f, "hf.csv", huge_f))
    cases.add("csv-fifo", lambda f: (os.mkfifo(f / "p.csv"), f / "p.csv")[1])
    cases.add("csv-dev-zero", lambda f: ((f / "z.csv").symlink_to("/dev/zero"), f / "z.csv")[1])
    cases.add("csv-folder", lambda f: ((f / "d.csv").mkdir(), f / "d.csv")[1])
    cases.add("csv-dangling-link", lambda f: ((f / "g.csv").symlink_to(f / "nowhere"),
                                              f / "g.csv")[1])


def npz_cases(cases: Cases, rng, good_npz: bytes, good_stored: bytes, arrays: dict) -> None:
    for k in range(12):
        cut = int(rng.integers(0, len(good_npz) - 1))
        cases.add(f"npz-truncated-{k}", lambda f, cut=cut: _write(f, "t.npz", good_npz[:cut]))
    for k, src in enumerate([good_npz] * 8 + [good_stored] * 8):
        spans = [s for s in _member_spans(src) if s[2] > s[1]]
        name, start, stop = spans[int(rng.integers(0, len(spans)))]
        raw = bytearray(src)
        i = int(rng.integers(start, stop))
        raw[i] ^= 1 << int(rng.integers(0, 8))
        cases.add(f"npz-bitflip-{k}", lambda f, raw=bytes(raw): _write(f, "b.npz", raw))

    def with_member(name: str, data: bytes, drop: tuple[str, ...] = ()) -> bytes:
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w") as zf:
            for key, arr in arrays.items():
                if f"{key}.npy" != name and key not in drop:
                    with zf.open(f"{key}.npy", "w") as fp:
                        np.lib.format.write_array(fp, arr, allow_pickle=False)
            zf.writestr(name, data)
        return buf.getvalue()

    shapes = [(10**k, 3) for k in range(7, 16, 2)] + [(3, 10**12), (206, 10**12), (60, 10**9),
                                                      (60, 3, 10**8), (2**62, 2**62)]
    for shape in shapes:
        cases.add(f"npz-shape-{'x'.join(map(str, shape))}", lambda f, shape=shape: _write(
            f, "s.npz", with_member("x.npy", npy_header(shape))))
    dtypes = ["<U10", "|O", "<c16", "V24", "|S8", "<M8[s]", "<m8[s]"]
    for descr in dtypes:
        head = npy_header((60, 3), descr.replace("|O", "<f8"))
        if descr == "|O":
            head = head.replace(b"'<f8'", b"'|O' ")
        n_item = np.dtype(descr).itemsize
        cases.add(f"npz-dtype-{descr}", lambda f, head=head, n=n_item: _write(
            f, "d.npz", with_member("x.npy", head + bytes(60 * 3 * n))))
    cases.add("npz-structured", lambda f: _write(f, "st.npz", with_member("x.npy", npy_header(
        (60,), [("a", "<f8"), ("b", "<f8"), ("c", "<f8")]) + bytes(60 * 24))))
    cases.add("npz-dtype-junk", lambda f: _write(f, "j.npz", with_member("x.npy", npy_header(
        (60, 3)).replace(b"<f8", b"<q9"))))
    cases.add("npz-negative-shape", lambda f: _write(f, "n.npz", with_member(
        "x.npy", npy_header((60, 3)).replace(b"(60, 3)", b"(-60, 3)"))))
    cases.add("npz-version-3", lambda f: _write(f, "v.npz", with_member(
        "x.npy", b"\x93NUMPY\x03\x00" + npy_header((60, 3))[8:])))
    cases.add("npz-nested-npz-as-member", lambda f: _write(f, "nn.npz", with_member(
        "x.npy", good_npz)))
    cases.add("npz-text-member", lambda f: _write(f, "tx.npz", with_member("notes.txt", b"hi")))
    cases.add("npz-folder-member", lambda f: _write(f, "fm.npz", with_member("sub/", b"")))
    for key in ("t", "x", "f"):
        cases.add(f"npz-missing-{key}", lambda f, key=key: _write(
            f, "m.npz", with_member("__name__.npy", _npy(np.array("n")), drop=(key,))))
    cases.add("npz-short-x", lambda f: _write(f, "sx.npz", with_member(
        "x.npy", _npy(arrays["x"][:-3]))))
    cases.add("npz-scalar-t", lambda f: _write(f, "st.npz", with_member("t.npy",
                                                                       _npy(np.array(1.0)))))
    cases.add("npz-nan-f", lambda f: _write(f, "nf.npz", with_member(
        "f.npy", _npy(np.where(np.arange(arrays["f"].size).reshape(-1, 3) == 40, np.nan,
                               arrays["f"])))))
    cases.add("npz-meta-list", lambda f: _write(f, "ml.npz", with_member(
        "__meta__.npy", _npy(np.array("[1, 2]")))))
    cases.add("npz-meta-deep", lambda f: _write(f, "md.npz", with_member(
        "__meta__.npy", _npy(np.array("[" * 50_000 + "]" * 50_000)))))
    cases.add("npz-encrypted", lambda f: _write(f, "e.npz", set_flags(good_stored, 0x1)))
    cases.add("npz-method-99", lambda f: _write(f, "c.npz", set_flags(good_stored, 0, 99)))
    cases.add("npz-method-bzip2-lie", lambda f: _write(f, "bz.npz", set_flags(good_npz, 0, 12)))
    cases.add("npz-bomb", lambda f: _write(f, "bomb.npz", npz_bomb(2_000_000_000)))
    cases.add("npz-bomb-forged", lambda f: _write(f, "bf.npz", npz_bomb(2_000_000_000, False)))
    cases.add("npz-many-members", lambda f: _write(f, "mm.npz", raw_zip(
        [Member(f"a{i}.npy", b"") for i in range(300)])))
    cases.add("npz-csv-inside", lambda f: _write(f, "c.npz", "t,x,y,z,fx,fy,fz\n0,0,0,0,0,0,0\n"))
    cases.add("npz-random", lambda f: _write(f, "r.npz", b"PK\x03\x04" + rng.bytes(2000)))
    cases.add("npz-empty", lambda f: _write(f, "e.npz", b""))
    cases.add("npz-forces-1e306", lambda f: _write(f, "hf.npz", with_member(
        "f.npy", _npy(arrays["f"] * 1e306))))  # finite, but |f|² overflows
    cases.add("npz-fifo", lambda f: (os.mkfifo(f / "p.npz"), f / "p.npz")[1])
    cases.add("npz-dev-null", lambda f: ((f / "n.npz").symlink_to("/dev/null"), f / "n.npz")[1])
    cases.add("npz-mm", lambda f: _write(f, "mm.npz", with_member("x.npy",
                                                                  _npy(arrays["x"] * 1000))))
    cases.add("npz-ms", lambda f: _write(f, "ms.npz", with_member("t.npy",
                                                                  _npy(arrays["t"] * 1000))))


def _npy(arr: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, arr, allow_pickle=False)
    return buf.getvalue()


_SESSION_FIELDS = {
    "format": [v for v in WRONG if v != "comply-session"] + ["comply-spec"],
    "format_version": [None, True, 1.7, "1", [], {}, 0, -1, 2, 10**30],
    "demonstrations": [None, True, 1, "x", {}, [], [1], ["demos/000-v0.npz"], [None]],
    "specs": [None, True, 1, "x", [], [1], {"a": 1}, {"a": None}, {"a": "../../x.json"}],
    "scene": [None, True, 1, "x", [], [1]],
    "meta": [None, True, 1, "x", [], [1]],
}
_ENTRY_FIELDS = {
    "file": [None, True, 1, 1.5, [], {}, "", "../x.npz", "/etc/passwd", "demos/missing.npz",
             "demos/\x00.npz", "demos", "session.json", "x" * 5000],
    "kept": [None, "yes", "false", 1, 0, [], {}],
    "name": [1, True, [], {}, 1.5],
}


def session_cases(cases: Cases, rng, good: Path, spec_json: dict) -> None:
    index = json.loads((good / "session.json").read_text())

    def mutated(mutate) -> Callable[[Path], Path]:
        def make(f: Path) -> Path:
            folder = f / "sess"
            shutil.copytree(good, folder)
            data = json.loads(json.dumps(index))
            out = mutate(data, folder)
            if out is not None:
                (folder / "session.json").write_bytes(out)
            else:
                (folder / "session.json").write_text(json.dumps(data))
            return folder
        return make

    def pick(pool):
        return [pool[i] for i in rng.choice(len(pool), size=min(4, len(pool)), replace=False)]

    for key, pool in _SESSION_FIELDS.items():
        for v in pick(pool):
            cases.add(f"session-{key}={json.dumps(v)[:20]}",
                      mutated(lambda d, fo, key=key, v=v: d.__setitem__(key, v)))
    for key, pool in _ENTRY_FIELDS.items():
        for v in pick(pool):
            j = int(rng.integers(0, len(index["demonstrations"])))
            cases.add(f"session-demo{j}.{key}={json.dumps(v)[:20]}",
                      mutated(lambda d, fo, key=key, v=v, j=j:
                              d["demonstrations"][j].__setitem__(key, v)))
    text = (good / "session.json").read_bytes()
    for k in range(6):
        cut = int(rng.integers(0, len(text) - 3))
        cases.add(f"session-truncated-{k}", mutated(lambda d, fo, cut=cut: text[:cut]))
    for k in range(4):
        cases.add(f"session-bitflip-{k}",
                  mutated(lambda d, fo, b=_flip_high_bit(text, rng): b))
    cases.add("session-utf16", mutated(lambda d, fo: json.dumps(d).encode("utf-16")))
    cases.add("session-deep", mutated(lambda d, fo: b"[" * 100_000 + b"]" * 100_000))
    cases.add("session-huge-number", mutated(lambda d, fo: json.dumps(d).replace(
        '"format_version": 1', '"format_version": 1e999').encode()))
    cases.add("session-not-object", mutated(lambda d, fo: b"[1, 2, 3]"))
    # issue 23: an integer over Python's 4,300 digits, a file listed 10,000 or 500 times (48 s
    # and 576 MB before they were refused), a JSON of millions of empty lists
    cases.add("session-int-5000-digits", mutated(lambda d, fo: json.dumps(d).replace(
        '"format_version": 1', '"format_version": 1' + "0" * 5000).encode()))
    for n in (10_000, 500):
        cases.add(f"session-one-file-{n}-times", mutated(
            lambda d, fo, n=n: d.__setitem__("demonstrations", [d["demonstrations"][0]] * n)))
    cases.add("session-10001-entries", mutated(lambda d, fo: d.__setitem__(
        "demonstrations", [{"file": f"demos/{i}.npz"} for i in range(10_001)])))
    cases.add("session-json-empty-lists-15MB", mutated(lambda d, fo: json.dumps(d).encode()[:-1]
                                                       + b', "x": [' + b"[]," * 5_000_000
                                                       + b"[]]}"))

    def demo_file(content: bytes | None = None, how: str = "") -> Callable:
        def mutate(d, fo):
            p = fo / d["demonstrations"][0]["file"]
            p.unlink()
            if how == "dir":
                p.mkdir()
            elif how == "fifo":
                os.mkfifo(p)
            elif how == "zero":
                p.symlink_to("/dev/zero")
            elif how == "outside":
                p.symlink_to(good.parent / "outside.npz")
            else:
                p.write_bytes(content or b"")
        return mutate

    good_npz = (good / index["demonstrations"][0]["file"]).read_bytes()
    for name, mut in {"garbage": demo_file(b"garbage"), "empty": demo_file(b""),
                      "truncated": demo_file(good_npz[: len(good_npz) // 2]),
                      "dir": demo_file(how="dir"), "fifo": demo_file(how="fifo"),
                      "dev-zero": demo_file(how="zero"), "outside": demo_file(how="outside"),
                      "bomb": demo_file(npz_bomb(2_000_000_000, False))}.items():
        cases.add(f"session-demo-{name}", mutated(mut))

    def spec_mut(change: dict) -> Callable:
        def mutate(d, fo):
            data = dict(spec_json, **change)
            (fo / "specs" / "learned.json").write_text(json.dumps(data))
        return mutate

    for name, change in {"segmentation-list": {"segmentation": [1]}, "k-nan": {"k": float("nan")},
                         "speed-true": {"speed": True}, "axes-1.7": {"n_compliant_axes": 1.7},
                         "K-asym": {"stiffness": [[1, 2, 3], [0, 1, 0], [0, 0, 1]]},
                         "k-1e300": {"k": 1e300}, "speed-36": {"speed": 36.0}}.items():
        cases.add(f"session-spec-{name}", mutated(spec_mut(change)))
    spec_text = json.dumps(spec_json).encode()

    def spec_bytes(data: bytes) -> Callable:
        return lambda d, fo: ((fo / "specs" / "learned.json").write_bytes(data), None)[1]

    cases.add("session-spec-int-5000-digits", mutated(spec_bytes(spec_text.replace(
        b'"format_version": 1', b'"format_version": 1' + b"0" * 5000))))
    cases.add("session-spec-empty-lists-15MB", mutated(spec_bytes(
        spec_text[:-1] + b', "x": [' + b"[]," * 5_000_000 + b"[]]}")))
    cases.add("session-plain-folder-garbage", lambda f: (
        (f / "plain").mkdir(), _write(f / "plain", "a.csv", "nonsense"), f / "plain")[2])
    cases.add("session-empty-folder", lambda f: ((f / "e").mkdir(), f / "e")[1])


def zip_cases(cases: Cases, rng, good_zip: bytes, good_folder: Path) -> None:
    for k in range(8):
        cut = int(rng.integers(0, len(good_zip) - 1))
        cases.add(f"zip-truncated-{k}", lambda f, cut=cut: _write(f, "t.zip", good_zip[:cut]))
    spans = [s for s in _member_spans(good_zip) if s[2] > s[1]]
    for k in range(8):
        name, start, stop = spans[int(rng.integers(0, len(spans)))]
        raw = bytearray(good_zip)
        i = int(rng.integers(start, stop))
        raw[i] ^= 1 << int(rng.integers(0, 8))
        cases.add(f"zip-bitflip-{k}", lambda f, raw=bytes(raw): _write(f, "b.zip", raw))
    inner = good_zip
    for depth in (1, 2, 3):
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w") as zf:
            zf.writestr(f"inner{depth}.zip", inner)
        inner = buf.getvalue()
        cases.add(f"zip-nested-{depth}", lambda f, data=inner: _write(f, "n.zip", data))
    bomb_zip = raw_zip([Member("session/session.json",
                               (good_folder / "session.json").read_bytes()),
                        Member("session/demos/000-v0.npz", npz_bomb(2_000_000_000, False))])
    cases.add("zip-with-npz-bomb", lambda f: _write(f, "bz.zip", bomb_zip))
    cases.add("zip-npz-bomb-deflated-twice", lambda f: _write(f, "b2.zip", _deflated(bomb_zip)))
    for k, name in enumerate(["/abs/session.json", "../session.json", "a/../../x", "..\\x",
                              "C:\\x", "a/\x00b"]):
        cases.add(f"zip-unsafe-{k}", lambda f, name=name: _write(f, "u.zip", raw_zip(
            [Member("session/session.json", b"{}"), Member(name, b"x")])))
    cases.add("zip-symlink", lambda f: _write(f, "l.zip", raw_zip(
        [Member("session/session.json", b"/etc/passwd", mode=0o120777)])))
    cases.add("zip-encrypted", lambda f: _write(f, "e.zip", set_flags(good_zip, 0x1)))
    cases.add("zip-method-99", lambda f: _write(f, "c.zip", set_flags(good_zip, 0, 99)))
    cases.add("zip-many-members", lambda f: _write(f, "m.zip", raw_zip(
        [Member(f"f{i}", b"") for i in range(5001)])))
    cases.add("zip-forged-size", lambda f: _write(f, "fs.zip", raw_zip(
        [Member("session/session.json", _deflate(b" " * 10_000_000), 8, crc=0, file_size=10)])))
    cases.add("zip-empty-archive", lambda f: _write(f, "ea.zip", raw_zip([])))
    cases.add("zip-session-json-folder", lambda f: _write(f, "sf.zip", raw_zip(
        [Member("session/session.json/", b"", mode=0o040755)])))
    cases.add("zip-bad-index", lambda f: _write(f, "bi.zip", raw_zip(
        [Member("session.json", json.dumps({"format": "comply-session", "format_version": "one"})
                .encode())])))
    cases.add("zip-csv-inside", lambda f: _write(f, "c.zip", "t,x,y,z,fx,fy,fz\n"))
    cases.add("zip-empty-file", lambda f: _write(f, "e.zip", b""))
    cases.add("zip-random", lambda f: _write(f, "r.zip", rng.bytes(3000)))
    cases.add("zip-fifo", lambda f: (os.mkfifo(f / "p.zip"), f / "p.zip")[1])


def _deflate(data: bytes) -> bytes:
    import zlib

    co = zlib.compressobj(9, zlib.DEFLATED, -15)
    return co.compress(data) + co.flush()


def _deflated(data: bytes) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("export.zip", data)
    return buf.getvalue()


def make_corpus(base: Path) -> list[tuple[str, Callable[[Path], Path]]]:
    """Write the valid inputs into ``base`` (``good.csv``, ``good.npz``, ``good-session/``,
    ``good.zip``, which all learn) and return the generated malformed cases, each
    ``(name, maker)`` with ``maker(folder) -> Path`` writing one input into an empty folder."""
    rng = np.random.default_rng(SEED)
    demos = _demos(rng) + [funnel_demo(rng, name="f")]
    write_csv(demos[0], base / "good.csv")
    write_npz(demos[0], base / "good.npz")
    stored = io.BytesIO()
    np.savez(stored, t=demos[0].t, x=demos[0].x, f=demos[0].f)
    save_session(base / "good-session", {"name": "valley"}, demos,
                 specs={"learned": learn(demos)})
    (base / "outside.npz").write_bytes((base / "good.npz").read_bytes())
    good_zip = _zip_folder(base / "good-session")
    (base / "good.zip").write_bytes(good_zip)
    arrays = {"t": demos[0].t, "x": demos[0].x, "f": demos[0].f}
    cases = Cases(base)
    csv_cases(cases, rng, (base / "good.csv").read_text())
    npz_cases(cases, rng, (base / "good.npz").read_bytes(), stored.getvalue(), arrays)
    session_cases(cases, rng, base / "good-session",
                  json.loads((base / "good-session" / "specs" / "learned.json").read_text()))
    zip_cases(cases, rng, good_zip, base / "good-session")
    return cases.items


# ------------------------------------------------------------- a sweep's results.json (--resume)

def _set_run(i: int, key: str, value) -> Callable[[dict], dict]:
    def mutate(doc: dict) -> dict:
        doc["runs"][i][key] = value
        return doc
    return mutate


def _set(key: str, value) -> Callable[[dict], dict]:
    return lambda doc: {**doc, key: value}


def results_corruptions() -> list[tuple[str, Callable[[dict], dict | bytes]]]:
    """Corruptions of a complete sweep's ``results.json`` of at least 4 runs (issue 23, item 5:
    the auditor's 34, of which 11 ended in a traceback and 6 resumed keeping the bad values),
    each ``(name, mutate)`` with ``mutate(doc)`` the corrupted document, or its bytes."""
    far, near = 0.5, 0.0
    cases = [(f"run-{k}={json.dumps(v)[:16]}", _set_run(i, k, v)) for i, k, v in [
        (0, "success", "yes"), (1, "success", 1), (2, "success", None),
        (0, "goal_distance", "far"), (1, "goal_distance", float("nan")),
        (2, "goal_distance", float("inf")), (3, "goal_distance", -1.0),
        (0, "goal_distance", 1e308), (1, "max_contact_force", [1, 2]),
        (2, "max_contact_force", -5.0), (3, "max_contact_force", float("nan")),
        (0, "duration", 0.0), (1, "duration", "3"), (2, "duration", 1e308),
        (3, "final_position", "x"), (0, "final_position", [1, 2]),
        (1, "final_position", [1, 2, float("nan")]), (2, "final_position", [1e300, 0, 0]),
        (3, "settled", "no"), (0, "ran", "true"), (1, "error", 5), (2, "ran", None)]]
    cases += [
        ("run-success-true-far-from-the-goal", lambda d: (
            d["runs"][0].update(success=True, goal_distance=far), d)[1]),
        ("run-success-false-at-the-goal", lambda d: (
            d["runs"][1].update(success=False, goal_distance=near), d)[1]),
        ("run-not-run-but-success", lambda d: (
            d["runs"][2].update(ran=False, success=True), d)[1]),
        ("run-not-run-without-error", lambda d: (
            d["runs"][3].update(ran=False, success=False, error=None), d)[1]),
        ("run-listed-twice", lambda d: {**d, "runs": d["runs"] + [d["runs"][1]]}),
        ("run-entry-a-number", lambda d: {**d, "runs": d["runs"][:1] + [5] + d["runs"][2:]}),
        ("run-index-a-string", _set_run(2, "index", "2")),
        ("run-index-out-of-range", _set_run(3, "index", 10**6)),
        ("run-index-true", _set_run(1, "index", True)),
        ("run-only-an-index", lambda d: {**d, "runs": d["runs"][:3] + [{"index": 3}]}),
        ("sessions-entry-a-number", _set("sessions", [5])),
        ("sessions-wall-s-a-string", lambda d: {**d, "sessions": [
            dict(d["sessions"][0], wall_s="x")]}),
        ("sessions-runs-negative", lambda d: {**d, "sessions": [
            dict(d["sessions"][0], runs=-1)]}),
        # refused as a whole, in one line:
        ("runs-a-number", _set("runs", 5)), ("runs-an-object", _set("runs", {"a": 1})),
        ("plan-a-list", _set("plan", [1])), ("plan-missing", lambda d: {
            k: v for k, v in d.items() if k != "plan"}),
        ("format-version-a-string", _set("format_version", "1")),
        ("format-other", _set("format", "x")), ("sessions-a-string", _set("sessions", "x")),
        ("plan-seed-nan", lambda d: {**d, "plan": dict(d["plan"], seed=float("nan"))}),
        ("run-start-moved", lambda d: (d["runs"][0]["start"].__setitem__(0, 9.0), d)[1]),
        ("run-class-changed", _set_run(1, "class", "x")),
        ("not-an-object", lambda d: json.dumps([d]).encode()),
        ("truncated", lambda d: json.dumps(d).encode()[:-40]),
        ("not-utf-8", lambda d: b"\xff" + json.dumps(d).encode()),
        ("int-5000-digits", lambda d: json.dumps(d).replace(
            '"n_done": ', '"n_done": 1' + "0" * 5000 + ', "x": ', 1).encode()),
        ("empty-lists-15MB", lambda d: json.dumps(d).encode()[:-1] + b', "x": ['
         + b"[]," * 5_000_000 + b"[]]}"),
    ]
    return cases


# ------------------------------------------------------------- what a forged studio tab sends
# Issue 23: a tab of the studio is a WebSocket client; a forged one sends what no page would.
# ``tests/test_studio_guard.py`` plays the upload scenarios through the real viser handlers and
# ``tests/test_studio_fuzz.py`` sends the widget values to every widget of every tab.

PART = 512 * 1024  # the page's upload part (viser's UploadButton.tsx)
HUGE_TEXT_CHARS = 40_000_000  # the auditor's 40 MB session name


def _start(t: str, size, parts=..., **fields) -> tuple:
    """An announcement of ``size`` bytes in ``parts`` (default: the page's count)."""
    return ("start", t, {"size_bytes": size,
                         "part_count": -(-size // PART) if parts is ... else parts, **fields})


def _part(t: str, index, nbytes: int = PART, **fields) -> tuple:
    return ("part", t, {"part_index": index, "content": b"\0" * nbytes, **fields})


def forged_upload_scenarios(cap_bytes: int) -> dict[str, list[tuple]]:
    """Named sequences of upload messages for a cap of ``cap_bytes`` (a multiple of 4 parts):
    each step ``("start", transfer, fields)`` or ``("part", transfer, fields)``, the fields of
    ``FileTransferStartUpload`` / ``FileTransferPart`` that differ from a page's."""
    n = cap_bytes // PART  # parts the cap holds
    big = (n - 1) * PART  # one upload nearly at the cap
    s: dict[str, list[tuple]] = {}
    # the auditor's: out-of-range parts first (viser drops them), then the real ones
    s["out-of-range-then-real"] = [step for i in range(6) for step in (
        _start(f"t{i}", big), _part(f"t{i}", n + 5, 1), _part(f"t{i}", -1, 1),
        *[_part(f"t{i}", k) for k in range(n - 2)])]
    s["auditor-two-parts"] = [step for i in range(6) for step in (
        _start(f"t{i}", 2 * PART, 2), _part(f"t{i}", 1000, 1), _part(f"t{i}", 1001, 1),
        _part(f"t{i}", 0, 2 * PART))]
    s["duplicate-parts"] = [_start("a", 2 * PART)] + [_part("a", 0)] * 6 + [
        _part("a", 0, 10), _start("b", big), _part("a", 1)]
    s["parts-of-unknown-transfers"] = [_part(f"nobody{i}", i % 3) for i in range(8)] + [
        _start("a", big), _part("b", 0), _part("a", 0)]
    s["unknown-button"] = [_start("a", big, source_component_uuid="no-such-button"),
                           _part("a", 0), _part("a", 1), _start("b", big), _part("b", 0)]
    s["interleaved"] = [_start("a", 2 * PART), _start("b", 2 * PART), _part("a", 0),
                        _part("b", 0), _start("c", (n - 3) * PART), _part("c", 0),
                        _start("d", PART), _part("a", 1), _start("d", PART), _part("d", 0),
                        _part("b", 1), _part("c", 1)]
    s["announced-again"] = [_start("a", big), _part("a", 0), _part("a", 1), _start("a", PART),
                            _part("a", 1), _part("a", 0), _start("b", big)]
    s["over-its-announcement"] = [_start("a", PART + 10), _part("a", 0), _part("a", 1, 11),
                                  _start("b", PART + 10), _part("b", 1, 10), _part("b", 0, 11)]
    s["part-larger-than-the-pages"] = [_start("a", 2 * PART), _part("a", 0, 2 * PART),
                                       _part("a", 1)]
    s["counts-that-do-not-agree"] = [_start("a", PART, 1000), _part("a", 999, 1),
                                     _start("b", 2 * PART, 1), _start("c", 0, 3),
                                     _start("d", cap_bytes + 1), _start("e", -5, 0)]
    s["wrong-types"] = [_start("a", 2 * PART), _part("a", "0"), _part("a", True),
                        _part("a", 1.0), _part("a", None), _part("a", [0]),
                        ("part", "a", {"part_index": 0, "content": "text"}),
                        _start("b", "1048576", 2), _start("c", 1.5e6, 3), _start("d", None, None)]
    s["long-texts"] = [_start("x" * 10_000, PART), _part("x" * 10_000, 0),
                       _start("a", PART, filename="n" * 10_000), _part("a", 0),
                       _start("b", PART, mime_type="m" * 10_000),
                       _start("c", PART, source_component_uuid="u" * 10_000)]
    s["zero-bytes"] = [_start("a", 0, 0), _part("a", 0, 0), _start("b", big), _part("b", 0)]
    return s


def forged_widget_values(kind: str, low: float | None = None, high: float | None = None,
                         step: float | None = None) -> list:
    """Values a forged tab sends for a widget of ``kind`` (slider, number, dropdown,
    button_group, checkbox, text, button, vector2) that the page never would: out of range
    (``low``, ``high``; a vector's per component), off the step, wrong types, NaN and
    infinities, huge numbers and strings."""
    wrong_types = [None, "1", [], {}, [1, 2], {"a": 1}, b"\x00"]
    if kind in ("slider", "number"):
        values = [float("nan"), float("inf"), float("-inf"), 1e308, -1e308, 10**9, 2**64 - 1,
                  -2**63, True, False] + wrong_types
        if low is not None:
            values += [low - 1, low - 1e-3]
        if high is not None:
            values += [high + 1, high * 10 + 1]
        if kind == "slider" and step and low is not None:
            values += [low + step / 2]
        return values
    if kind in ("dropdown", "button_group"):
        return ["not an option", "", "x" * 10_000, 1, True, 1.5] + wrong_types[:1] + \
            wrong_types[2:]
    if kind == "checkbox":
        return ["false", "true", 0, 1, 2.5, float("nan")] + wrong_types
    if kind == "text":
        return [1, True, 1.5, float("nan")] + wrong_types[:1] + wrong_types[2:] + \
            ["x" * 10_000]
    if kind == "button":
        return [False, "true", 1, None, {}, "x" * 10_000]
    if kind == "vector2":  # (low, high): each component's range
        lo, hi = (low or (None, None)), (high or (None, None))
        good = [0.0 if a is None else float(a) for a in lo]
        values = [[float("nan"), good[1]], [good[0], float("inf")], [1e308, -1e308], good[:1],
                  good + [0.0], "1, 2", None, {"a": 1}, [True, False], ["1", "2"]]
        if lo[0] is not None:
            values.append([lo[0] - 1, good[1]])
        if hi[1] is not None:
            values.append([good[0], hi[1] + 1])
        return values
    raise ValueError(f"forged_widget_values: unknown kind {kind!r}")


def forged_http_paths() -> list[str]:
    """Paths a forged client asks the studio's web server for (issue 23, item 9: an 8,000
    character URL answered 500 without the anti-framing headers)."""
    return ["/" + "a" * 8000, "/" + "a/" * 4000, "/" + "a" * 300, "/" + "a" * 2048,
            "/assets/" + "b" * 256 + ".js", "/%00", "/..%2f..%2fetc/passwd", "/%2e%2e/",
            "/index.html?" + "q" * 7000, "/\\..\\x", "/s/" + "s" * 3000 + "/", "/%ff%fe",
            "/" + "%C3%A9" * 1000, "//" * 100]
