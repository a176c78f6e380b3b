"""The studio answers only its own page (issue 10): WebSocket Origin, the per-run secret beyond
loopback, no framing by other sites, uploads capped before viser buffers them. Through the real
server (a WebSocket client speaking viser's protocol) and the real ``comply serve``; the page in
Chromium is ``tests/test_studio_browser.py``."""

from __future__ import annotations

import inspect
import io
import subprocess
import sys
import time
import urllib.error
import urllib.request
import uuid
from pathlib import Path

import pytest
import viser
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from app.studio import guard
from studio_client import VISER_PROTOCOL, notified as _notified, part as _part
from studio_client import start_upload as _start, viser_client, wait as _wait

ROOT = Path(__file__).resolve().parents[1]


def ws_status(port: int, origin: str | None, path: str = "", host: str = "127.0.0.1") -> int:
    """101 when the handshake is accepted, else the HTTP status of the refusal."""
    headers = {} if origin is None else {"Origin": origin}
    try:
        with connect(f"ws://{host}:{port}{path}", additional_headers=headers,
                     subprotocols=[VISER_PROTOCOL], open_timeout=10):
            return 101
    except InvalidStatus as exc:
        return exc.response.status_code


def http_get(url: str) -> tuple[int, dict]:
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            r.read()
            return r.status, dict(r.headers)
    except urllib.error.HTTPError as exc:
        return exc.code, dict(exc.headers)


@pytest.fixture(scope="module")
def loopback(tmp_path_factory):
    from app.studio import Studio

    s = Studio(port=0, sessions_dir=tmp_path_factory.mktemp("s"), examples_dir=None,
               start_loop=False)
    s.refusals.write = lambda line: None  # kept in s.refusals.lines
    yield s
    s.stop()


@pytest.fixture(scope="module")
def everywhere(tmp_path_factory):
    """A studio listening on every interface (beyond loopback): the secret is required."""
    from app.studio import Studio

    s = Studio(host="0.0.0.0", port=0, sessions_dir=tmp_path_factory.mktemp("s"),
               examples_dir=None, start_loop=False)
    s.refusals.write = lambda line: None
    yield s
    s.stop()


# ---- viser's internals, as the guard relies on them ------------------------------------------
def test_viser_is_the_version_the_guard_was_checked_against():
    from packaging.specifiers import SpecifierSet

    assert viser.__version__ in SpecifierSet(guard.TESTED_VISER), viser.__version__
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert f'"viser{guard.TESTED_VISER}"' in pyproject


def test_viser_still_starts_its_server_the_way_the_guard_wraps():
    from viser.infra import _infra

    src = inspect.getsource(_infra)
    assert "websockets.asyncio.server.serve(" in src and "process_request=" in src
    app_tsx = Path(viser.__file__).parent / "client" / "src" / "App.tsx"
    if app_tsx.exists():  # the page keeps the path of its URL for the WebSocket
        text = app_tsx.read_text()
        assert 'server.split("?")[0]' in text and "window.location.href" in text


def test_the_guard_refuses_to_serve_when_viser_bypasses_it():
    class NotViser:
        stopped = False

        def stop(self):
            NotViser.stopped = True

    with pytest.raises(RuntimeError, match="refusing to serve"):
        guard.guarded_server(guard.Access.for_host("127.0.0.1"), NotViser)
    assert NotViser.stopped


def test_the_upload_cap_refuses_to_serve_when_viser_moved_its_handlers():
    from app.studio.upload_cap import cap_uploads

    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        cap_uploads(s, 1000, lambda *a: None)  # installs: viser 1.1's handlers are there
        with pytest.raises(RuntimeError, match="refusing to serve"):
            cap_uploads(s, 1000, lambda *a: None)  # viser's own are gone now
    finally:
        s.stop()


# ---- loopback: only the page's own origin ----------------------------------------------------
def test_a_foreign_origin_is_refused_at_the_handshake_and_logged_in_one_line(loopback):
    port = loopback.server.get_port()
    n = len(loopback.refusals.lines)
    assert ws_status(port, "http://evil.example.com") == 403
    assert ws_status(port, f"http://evil.example.com:{port}") == 403
    lines = loopback.refusals.lines[n:]
    assert len(lines) == 2 and all("'http://evil.example.com" in ln for ln in lines), lines
    assert all("\n" not in ln for ln in lines)


def test_a_script_without_an_origin_is_refused(loopback):
    assert ws_status(loopback.server.get_port(), None) == 403
    assert "origin none" in loopback.refusals.lines[-1]


@pytest.mark.parametrize("origin", ["http://127.0.0.1:{port}", "http://localhost:{port}",
                                    "http://LOCALHOST:{port}"])
def test_the_studios_own_page_origin_is_accepted(loopback, origin):
    port = loopback.server.get_port()
    assert ws_status(port, origin.format(port=port)) == 101


@pytest.mark.parametrize("origin", ["http://127.0.0.1:{other}", "https://127.0.0.1:{port}",
                                    "null", "http://127.0.0.1.evil.com:{port}",
                                    "http://127.0.0.1:{port}/x", "file://", "http://[::1"])
def test_other_local_pages_and_malformed_origins_are_refused(loopback, origin):
    port = loopback.server.get_port()
    assert ws_status(port, origin.format(port=port, other=port + 1)) == 403


def test_the_page_forbids_framing_by_other_sites(loopback):
    status, headers = http_get(loopback.url)
    assert status == 200
    assert headers["X-Frame-Options"] == "DENY"
    assert headers["Content-Security-Policy"] == "frame-ancestors 'none'"
    assert loopback.access.secret is None and "/s/" not in loopback.url


# ---- beyond loopback: the secret in the URL --------------------------------------------------
def test_beyond_loopback_a_connection_needs_the_runs_secret(everywhere):
    port = everywhere.server.get_port()
    secret = everywhere.access.secret
    assert secret and len(secret) >= 20 and everywhere.url.endswith(f"/s/{secret}/")
    own = f"http://127.0.0.1:{port}"  # reached through loopback: the Origin is the page's own
    assert ws_status(port, own) == 403  # ... but the server is beyond loopback: no secret, no
    assert "without this run's secret" in everywhere.refusals.lines[-1]
    assert secret not in everywhere.refusals.lines[-1]
    assert ws_status(port, own, f"/s/{secret[:-1]}") == 403
    assert ws_status(port, own, f"/s/{secret}x") == 403
    assert ws_status(port, own, f"/s/{secret}") == 101
    assert ws_status(port, "http://evil.example.com", f"/s/{secret}") == 403


def test_beyond_loopback_the_page_is_served_only_under_the_secret(everywhere):
    port = everywhere.server.get_port()
    assert http_get(f"http://127.0.0.1:{port}/")[0] == 403
    assert http_get(f"http://127.0.0.1:{port}/index.html")[0] == 403
    status, headers = http_get(everywhere.url)
    assert status == 200 and headers["X-Frame-Options"] == "DENY"


def test_a_second_studio_has_another_secret(everywhere):
    assert guard.Access.for_host("0.0.0.0").secret != everywhere.access.secret
    assert guard.Access.for_host("127.0.0.1").secret is None
    assert guard.Access.for_host("localhost").secret is None
    assert guard.Access.for_host("::1").secret is None


def test_comply_serve_beyond_loopback_prints_the_secret_url_and_refuses_others(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--host", "0.0.0.0",
                             "--port", "0", "--sessions", str(tmp_path)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line, deadline = "", time.monotonic() + 90
        while "Comply studio: http://" not in line and time.monotonic() < deadline:
            line = proc.stdout.readline()
        url = line[line.index("http://"):].split()[0]
        assert url.startswith("http://127.0.0.1:") and "/s/" in url and url.endswith("/")
        port = int(url.split(":")[2].split("/")[0])
        assert http_get(url)[0] == 200
        assert http_get(f"http://127.0.0.1:{port}/")[0] == 403
        secret = url.split("/s/")[1].rstrip("/")
        assert ws_status(port, "http://evil.example.com", f"/s/{secret}") == 403
        assert ws_status(port, f"http://127.0.0.1:{port}", f"/s/{secret}") == 101
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=30)
    refused = [ln for ln in err.splitlines() if "refused a WebSocket" in ln]
    assert len(refused) == 1 and "'http://evil.example.com'" in refused[0], err


# ---- uploads: capped before viser buffers them -----------------------------------------------
def test_an_upload_over_the_limit_is_refused_before_its_bytes_are_buffered(loopback):
    from learner.formats.limits import DEFAULT_LIMITS

    studio, port = loopback, loopback.server.get_port()
    button = studio.gui.sessions.upload._impl.uuid
    limit = DEFAULT_LIMITS.max_upload_bytes
    states = studio.server.gui._current_file_upload_states
    before = list(studio.state.store.demos)
    with viser_client(studio, port) as ws:
        n = len(studio.state.notifications)
        transfer = _start(ws, button, limit + 1, (limit + 1) // (512 * 1024) + 1)
        body = _notified(studio, n)
        assert "big.zip" in body and "max_upload_bytes = 64 MiB" in body, body
        for i in range(3):  # its parts arrive anyway, and are dropped
            _part(ws, button, transfer, i, b"\0" * 512 * 1024)
        time.sleep(0.3)
        assert transfer not in states and studio.upload_cap.bytes_in_flight == 0
        # a transfer whose parts hold more than it announced is dropped at the part over
        n = len(studio.state.notifications)
        lying = _start(ws, button, 1000, 1, name="liar.zip")
        _wait(lambda: lying in states)
        _part(ws, button, lying, 0, b"\0" * 1900)
        body = _notified(studio, n)
        assert "liar.zip" in body and "more than the 1000 bytes announced" in body, body
        assert lying not in states and studio.upload_cap.bytes_in_flight == 0
    assert studio.state.store.demos == before


def test_an_upload_within_the_limit_arrives_and_is_imported(loopback):
    from app.files.session_zip import export_zip
    from learner.synthetic import funnel_demo
    import numpy as np

    studio, port = loopback, loopback.server.get_port()
    button = studio.gui.sessions.upload._impl.uuid
    rng = np.random.default_rng(0)
    data = export_zip({"name": "funnel"}, [funnel_demo(rng, azimuth=a).with_name(f"u{i}")
                                           for i, a in enumerate(np.linspace(0, 6, 4))])
    chunk = 512 * 1024
    parts = [data[i:i + chunk] for i in range(0, len(data), chunk)]
    with viser_client(studio, port) as ws:
        n = len(studio.state.notifications)
        transfer = _start(ws, button, len(data), len(parts), name="good.zip")
        for i, p in enumerate(parts):
            _part(ws, button, transfer, i, p)
        body = _notified(studio, n)
    assert body.startswith("good.zip: 4 demonstrations"), body
    assert [d.name for d in studio.state.store.demos] == ["u0", "u1", "u2", "u3"]
    assert studio.upload_cap.bytes_in_flight == 0


def _held_by_viser(server) -> dict[str, int]:
    """The bytes of the parts viser holds, per transfer."""
    return {u: sum(len(p) for p in dict(st["parts"]).values())
            for u, st in dict(server.gui._current_file_upload_states).items()}


def test_the_upload_cap_counts_exactly_what_viser_buffers_for_every_forged_sequence():
    """Issue 23, item 2: the forged sequences of the corpus (out-of-range and duplicate parts,
    parts of unknown transfers, interleaved transfers, ...) through viser's own handlers behind
    the cap: after every message the cap's transfers are viser's, its count of bytes is what
    viser holds, no transfer holds more than it announced, and the announced total is within
    the cap."""
    from viser import _messages

    from app.studio.upload_cap import cap_uploads
    from fuzzcorpus import forged_upload_scenarios

    cap_bytes = 8 * 512 * 1024
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        button = server.gui.add_upload_button("Import zip")._impl.uuid
        refused: list[tuple] = []
        cap = cap_uploads(server, cap_bytes, lambda *a: refused.append(a))
        states = server.gui._current_file_upload_states
        for name, steps in forged_upload_scenarios(cap_bytes).items():
            for i, (what, t, fields) in enumerate(steps):
                tid = t if len(t) > 100 else f"{name}-{t}"
                if what == "start":
                    cap.handle_start(7, _messages.FileTransferStartUpload(**{
                        "source_component_uuid": button, "transfer_uuid": tid,
                        "filename": "f.zip", "mime_type": "application/zip", **fields}))
                else:
                    cap.handle_part(7, _messages.FileTransferPart(**{
                        "source_component_uuid": button, "transfer_uuid": tid, **fields}))
                where = f"{name}, step {i} ({what} {t[:20]})"
                held = _held_by_viser(server)
                assert set(cap._open) == set(states), where
                assert cap.bytes_held == sum(held.values()), where
                assert all(held[u] <= states[u]["total_bytes"] for u in held), where
                assert sum(st["total_bytes"] for st in states.values()) <= cap_bytes, where
            cap.forget_client(7)
            server.gui._drop_uploads_from_client(7)
        reasons = {r for _, _, _, r in refused}
        assert any("another upload is under way" in r for r in reasons), reasons
        assert any("do not agree" in r for r in reasons) and any("over the page's" in r
                                                                  for r in reasons), reasons
        assert all(len(r) < 200 and len(f) <= 80 for _, f, _, r in refused), refused
    finally:
        server.stop()


def test_the_auditors_forged_uploads_through_the_studios_websocket_hold_at_most_the_cap(
        loopback):
    """Issue 23, item 2, as the auditor sent it (six transfers; out-of-range parts first, then
    the real ones but the last two): before, viser held 234 MiB of 40 MiB transfers against the
    64 MiB cap (tools/forged_uploads.py --page-parts); now a transfer is refused once the ones
    in flight would pass the cap, and what viser holds is what the cap counts."""
    from learner.formats.limits import DEFAULT_LIMITS

    studio, port = loopback, loopback.server.get_port()
    button = studio.gui.sessions.upload._impl.uuid
    chunk, size = 512 * 1024, 12 * 1024 * 1024
    n = len(studio.state.notifications)
    with viser_client(studio, port) as ws:
        for i in range(6):
            t = _start(ws, button, size, size // chunk, name=f"forged{i}.zip")
            _part(ws, button, t, 10_000, b"x")
            _part(ws, button, t, 10_001, b"x")
            for k in range(size // chunk - 2):
                _part(ws, button, t, k, b"\0" * chunk)
        body = _notified(studio, n)
        assert body.startswith("forged5.zip") and "another upload is under way" in body, body
        _wait(lambda: sum(_held_by_viser(studio.server).values()) == 5 * (size - 2 * chunk))
        held = sum(_held_by_viser(studio.server).values())
        assert held <= DEFAULT_LIMITS.max_upload_bytes and held == studio.upload_cap.bytes_held
    _wait(lambda: not studio.server.gui._current_file_upload_states)  # the tab closed
    _wait(lambda: studio.upload_cap.bytes_in_flight == 0)


def test_every_response_carries_the_framing_headers_and_a_long_url_is_refused_not_a_500(
        loopback, everywhere):
    """Issue 23, item 9: an 8,000-character URL answered 500 without the anti-framing headers
    (viser's ``is_file`` raised on a name too long). Every path of the corpus, on loopback and
    beyond: 200, 403, 404 or 414, never 500, and every response carries the headers; so does
    websockets' own 400 for a broken WebSocket handshake."""
    import socket

    from fuzzcorpus import forged_http_paths

    for studio in (loopback, everywhere):
        port = studio.server.get_port()
        for path in forged_http_paths():
            status, headers = http_get(f"http://127.0.0.1:{port}{path}")
            assert status in (200, 403, 404, 414), (path[:40], status)
            assert headers.get("X-Frame-Options") == "DENY", (path[:40], status)
            assert headers.get("Content-Security-Policy") == "frame-ancestors 'none'"
        assert http_get(f"http://127.0.0.1:{port}/" + "a" * 8000)[0] == 414
    port = loopback.server.get_port()
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                     f"Connection: Upgrade\r\nOrigin: http://127.0.0.1:{port}\r\n\r\n".encode())
        reply = sock.recv(65536).decode("latin-1")
    assert reply.startswith("HTTP/1.1 400") and "X-Frame-Options: DENY" in reply, reply[:300]


def test_the_value_check_refuses_to_serve_when_viser_moved_its_handler():
    from app.studio.value_check import check_widget_values

    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        check_widget_values(s, lambda *a: None)  # installs: viser 1.1's handler is there
        with pytest.raises(RuntimeError, match="refusing to serve"):
            check_widget_values(s, lambda *a: None)
    finally:
        s.stop()
