"""The studio answers only its own page: who may open its WebSocket, and headers that forbid
framing it.

Why this module exists: viser's WebSocket server accepts any ``Origin``, so any web page the
user visits (or any script that reaches the port) could drive the studio, upload files and
replace its demonstrations. viser 1.1 has no hook for a check. Its server
(``viser/infra/_infra.py``) is ``websockets.asyncio.server.serve(ws_handler, host, port, ...,
process_request=viser_http_server)``, started in a background thread while
``ViserServer.__init__`` waits for it. :func:`guarded_server` builds a ``ViserServer`` with that
``serve`` wrapped, under a lock, and restores it as soon as the construction returns (so it
applies to this server only: to each ``serve`` call viser makes while it starts, one per port it
tries); the wrapper wraps the ``process_request`` it is given, so that

- a WebSocket handshake (``Upgrade: websocket``) whose ``Origin`` is not this studio's page, or
  that has none (a script), or (beyond loopback) whose path lacks this run's secret, is refused
  with HTTP 403 and one line on stderr naming the origin;
- a plain HTTP request is served by viser's own function; beyond loopback the page is served
  only under the secret path (``/s/SECRET/``, the rest of the path is viser's). A path longer
  than :data:`MAX_PATH_CHARS` is answered 414 before anything looks at it, and a path the file
  system cannot even look up (a name over 255 bytes: viser's ``is_file`` raises) 404, not 500;
- every response, errors included (websockets' own 400, 500 and 503 too), carries
  ``X-Frame-Options: DENY`` and ``Content-Security-Policy: frame-ancestors 'none'`` (a
  ``process_response`` of the same ``serve``). A request line over websockets' 8,192 bytes gets
  no response at all: the connection is closed.

This studio's page is ``http://HOST:PORT`` for HOST one of the loopback names
(``127.0.0.1``, ``localhost``, ``[::1]``) when the server listens on loopback, plus the host the
user named with ``--host`` (for a wildcard such as ``0.0.0.0``: this machine's host names and
addresses), and PORT the port the connection arrived on.

Where the secret goes: viser's page builds its WebSocket URL from ``window.location`` with the
query string cut off but the path kept (``getDefaultServerFromUrl`` in viser's
``client/src/App.tsx``), so the secret is a path prefix: the page at ``http://HOST:PORT/s/SECRET/``
opens ``ws://HOST:PORT/s/SECRET``. No cookie, so nothing is shared between studios on one host.

If viser ever stops starting its server this way, :func:`guarded_server` raises instead of
serving unguarded (and ``tests/test_studio_guard.py`` fails); pyproject.toml pins viser to the
tested range :data:`TESTED_VISER`.
"""

from __future__ import annotations

import hmac
import http
import inspect
import secrets
import socket
import sys
import threading
import time
from dataclasses import dataclass
from typing import Callable, TypeVar
from urllib.parse import urlsplit

import websockets.asyncio.server
from websockets.http11 import Request, Response

TESTED_VISER = ">=1.1.1,<1.2"  # the versions whose internals this module was checked against
LOOPBACK_HOSTS = frozenset({"127.0.0.1", "localhost", "::1"})
WILDCARD_HOSTS = frozenset({"0.0.0.0", "::", ""})
SECRET_PREFIX = "/s/"  # the page is /s/SECRET/, the WebSocket /s/SECRET
FRAME_HEADERS = (("X-Frame-Options", "DENY"),
                 ("Content-Security-Policy", "frame-ancestors 'none'"))
LOG_EVERY_S = 60.0  # the same refusal (origin, reason) is logged at most once per minute
MAX_PATH_CHARS = 2048  # a request's path (viser's page asks for /s/SECRET/assets/NAME.js)

T = TypeVar("T")
_install_lock = threading.Lock()


def is_loopback(host: str) -> bool:
    """True for a host that only this machine can reach (``127.0.0.1``, ``localhost``, ``::1``)."""
    return host.strip("[]").lower() in LOOPBACK_HOSTS


def machine_names() -> frozenset[str]:
    """This machine's host names and addresses, lowercased (what another machine would type)."""
    names: set[str] = set()
    try:
        names.update({socket.gethostname(), socket.getfqdn()})
        for info in socket.getaddrinfo(socket.gethostname(), None):
            names.add(str(info[4][0]))
    except OSError:
        pass
    try:  # the address of the default route (a UDP connect sends nothing)
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.connect(("192.0.2.1", 9))
            names.add(s.getsockname()[0])
    except OSError:
        pass
    return frozenset(n.lower() for n in names if n)


@dataclass(frozen=True)
class Access:
    """Who may open the studio's WebSocket: an ``Origin`` whose host is in ``hosts`` and whose
    port is the port the connection arrived on, and (``secret`` not None) a path under
    ``/s/SECRET``."""

    hosts: frozenset[str]
    secret: str | None

    @classmethod
    def for_host(cls, host: str, secret: str | None = None) -> "Access":
        """The access for a studio listening on ``host``: its own page only; beyond loopback a
        per-run secret (``secret``, default a new random one) is required."""
        bare = host.strip("[]").lower()
        if is_loopback(bare):
            return cls(LOOPBACK_HOSTS, None)
        hosts = set(LOOPBACK_HOSTS) if bare in WILDCARD_HOSTS else set()
        hosts |= machine_names() if bare in WILDCARD_HOSTS else {bare}
        return cls(frozenset(hosts), secret or secrets.token_urlsafe(18))

    def origin_ok(self, origin: str | None, port: int) -> bool:
        """Is ``origin`` (an ``Origin`` header) this studio's page on ``port``?"""
        if not origin:
            return False
        try:
            parts = urlsplit(origin)
            origin_port = parts.port or 80
        except ValueError:
            return False
        return (parts.scheme == "http" and (parts.hostname or "") in self.hosts
                and origin_port == port and parts.path in ("", "/") and not parts.query)

    def strip_secret(self, path: str) -> str | None:
        """``path`` without the secret prefix (``/s/SECRET/x`` -> ``/x``); None when the secret
        is required and ``path`` does not carry it. Without a secret: ``path`` itself."""
        if self.secret is None:
            return path
        if not path.startswith(SECRET_PREFIX):
            return None
        given, _, tail = path[len(SECRET_PREFIX):].partition("/")
        given, query, rest = given.partition("?")
        if not hmac.compare_digest(given.encode(), self.secret.encode()):
            return None
        return "/" + (tail if not query else f"{query}{rest}")

    def page_url(self, host: str, port: int) -> str:
        """The URL to open: ``http://host:port`` (``/s/SECRET/`` beyond loopback)."""
        shown = f"[{host}]" if ":" in host else host
        return f"http://{shown}:{port}" + ("" if self.secret is None else
                                          f"{SECRET_PREFIX}{self.secret}/")


class RefusalLog:
    """One line on stderr per refusal, the same (origin, reason) at most every LOG_EVERY_S."""

    def __init__(self, write: Callable[[str], None] | None = None):
        self.write = write or (lambda line: print(line, file=sys.stderr, flush=True))
        self.lines: list[str] = []  # every refusal, logged or not (tests)
        self._last: dict[tuple[str, str], float] = {}

    def __call__(self, origin: str | None, reason: str) -> None:
        shown = "none" if origin is None else repr(origin[:200])
        line = f"comply studio: refused a WebSocket connection from origin {shown}: {reason}"
        self.lines.append(line)
        key, now = (shown, reason), time.monotonic()
        if now - self._last.get(key, -LOG_EVERY_S) >= LOG_EVERY_S:
            if len(self._last) > 1000:
                self._last.clear()
            self._last[key] = now
            self.write(line)


def _wrap_process_request(access: Access, inner, log: RefusalLog):
    """``process_request`` for ``serve``: refuse foreign handshakes, serve viser's page with the
    framing headers (and under the secret path)."""

    def refuse(connection, status: int, text: str) -> Response:
        return connection.respond(status, text + "\n")

    def check(connection, request: Request):
        if len(request.path) > MAX_PATH_CHARS:
            return refuse(connection, http.HTTPStatus.REQUEST_URI_TOO_LONG,
                          f"Comply studio: a path of at most {MAX_PATH_CHARS} characters")
        port = connection.local_address[1]
        path = access.strip_secret(request.path)
        if request.headers.get("Upgrade", "").lower() == "websocket":
            origins = request.headers.get_all("Origin")
            origin = origins[0] if len(origins) == 1 else None
            if not access.origin_ok(origin, port):
                log(origin, "not this studio's page" if origins else "no Origin header")
                return refuse(connection, http.HTTPStatus.FORBIDDEN,
                              "Comply studio: only its own page may connect")
            if path is None:
                log(origin, "without this run's secret")
                return refuse(connection, http.HTTPStatus.FORBIDDEN,
                              "Comply studio: open the URL the studio printed")
            return None
        if path is None:
            return refuse(connection, http.HTTPStatus.FORBIDDEN,
                          "Comply studio: open the URL the studio printed (it holds this "
                          "run's secret)")
        return Request(path, request.headers) if path != request.path else request

    def not_found(connection) -> Response:
        return refuse(connection, http.HTTPStatus.NOT_FOUND, "NOT FOUND")

    if inspect.iscoroutinefunction(inner):
        async def process_request(connection, request):
            checked = check(connection, request)
            if checked is None or isinstance(checked, Response):
                return checked
            try:
                return await inner(connection, checked)
            except OSError:  # the file system cannot look the path up: no such file
                return not_found(connection)
    else:
        def process_request(connection, request):
            checked = check(connection, request)
            if checked is None or isinstance(checked, Response) or inner is None:
                return checked if isinstance(checked, Response) else None
            try:
                return inner(connection, checked)
            except OSError:
                return not_found(connection)
    return process_request


def _wrap_process_response(inner):
    """``process_response`` for ``serve``: the framing headers on every response (after
    ``inner``, the one viser gave, if any)."""

    async def process_response(connection, request, response):
        if inner is not None:
            given = inner(connection, request, response)
            if inspect.isawaitable(given):
                given = await given
            response = given if given is not None else response
        for key, value in FRAME_HEADERS:
            response.headers[key] = value
        return response
    return process_response


def guarded_server(access: Access, make: Callable[[], T], log: RefusalLog | None = None) -> T:
    """``make()`` (which builds a ``ViserServer``) with its WebSocket server guarded by
    ``access``; raises RuntimeError if viser did not start its server through the wrapped
    ``websockets.asyncio.server.serve`` (its internals changed: never serve unguarded)."""
    log = log or RefusalLog()
    with _install_lock:
        original = websockets.asyncio.server.serve
        used = []

        def serve(handler, *args, process_request=None, process_response=None, **kwargs):
            used.append(process_request)
            return original(handler, *args,
                            process_request=_wrap_process_request(access, process_request, log),
                            process_response=_wrap_process_response(process_response),
                            **kwargs)

        websockets.asyncio.server.serve = serve
        try:
            server = make()
        finally:
            websockets.asyncio.server.serve = original
    if not used:
        stop = getattr(server, "stop", None)
        if stop is not None:
            stop()
        raise RuntimeError("viser did not start its server through websockets.asyncio.server."
                           "serve: the studio's Origin check cannot be installed (viser "
                           f"{_viser_version()}, tested {TESTED_VISER}); refusing to serve")
    return server


def _viser_version() -> str:
    try:
        import viser
        return str(viser.__version__)
    except Exception:  # pragma: no cover
        return "unknown"
