"""A cap on uploads that counts exactly what viser buffers, checked before viser keeps a byte.

How viser 1.1 buffers an upload (``viser/_gui_api.py``, ``_handle_file_transfer_start`` and
``_handle_file_transfer_part``): the page announces it (``FileTransferStartUpload``: a transfer
id, the upload button, a name, its size and its number of parts, one per 512 KiB), then sends the
parts (``FileTransferPart``). viser opens a record only for an announcement naming an upload
button it has (a second announcement of the same id replaces the record and its parts), keeps a
part only when its index is in ``0 .. part_count - 1`` and not yet held (out-of-range and
duplicate parts are dropped), joins the parts when every index is held, and drops a tab's records
when it disconnects. Nothing in viser caps the size (one WebSocket message is capped at 50 MiB).

:class:`UploadCap` sits in front of those two handlers, on viser's event loop thread, and mirrors
that bookkeeping part by part, so that its count is what viser holds, per transfer and in total:

- at the announcement: texts over their limits (the transfer id, the button's id, the name, the
  type; :data:`MAX_ID_CHARS`, :data:`MAX_NAME_CHARS`), a size over ``max_bytes``, a part count
  that is not the page's (``ceil(size / 512 KiB)``), or uploads in flight that would together
  pass ``max_bytes`` (their announced sizes): refused; viser never sees it, its parts are
  dropped as they arrive, and the page's progress notification is closed;
- at each part: one viser would drop (an unknown transfer, an index out of range or held
  already) is dropped here too, before viser; a part that is not bytes, is larger than the page's
  512 KiB, or would take what the transfer holds past what it announced drops the transfer with
  what viser had buffered of it;
- a transfer stops counting only when viser lets go of it: its last part is in (viser joins it),
  the tab disconnects, or it is dropped.

So what viser holds of each transfer is at most what it announced, and the announced sizes in
flight are at most ``max_bytes`` together: at most ``max_bytes`` of upload parts are held at
any time, plus one WebSocket message being decoded and the joined copy of a complete upload.
``on_refused(client_id, filename, size_bytes, reason)`` is called for each refusal (the studio
turns it into an intent and one notification). The default cap is
:attr:`learner.formats.limits.Limits.max_upload_bytes` (docs/security.md, Every limit).

viser 1.1 has no hook for this; the two handlers are looked up where viser 1.1.1 registers them
and :func:`cap_uploads` raises RuntimeError if they are not there (``tests/test_studio_guard.py``).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Callable

from viser import _messages

from learner.formats.limits import size_text

PART_BYTES = 512 * 1024  # the page's part size (viser's client/src/components/UploadButton.tsx)
MAX_ID_CHARS = 64  # a transfer's or a button's id (the page sends 36-character UUIDs)
MAX_NAME_CHARS = 255  # an upload's file name and type (one file name of a file system)
MAX_REMEMBERED = 1000  # refused transfers whose late parts are dropped quietly
Refused = Callable[[int, str, int, str], None]


@dataclass
class _Transfer:
    """One upload viser buffers: what it announced and the parts viser holds (index -> bytes)."""

    client_id: int
    filename: str
    declared_bytes: int
    part_count: int
    held: dict[int, int] = field(default_factory=dict)
    held_bytes: int = 0


def _short_text(value, limit: int) -> bool:
    return isinstance(value, str) and len(value) <= limit


def _int(value) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) else None


def announcement_problem(message, max_bytes: int, in_flight: int) -> str | None:
    """Why the announcement ``message`` (a ``FileTransferStartUpload``) is refused, or None."""
    size, parts = _int(message.size_bytes), _int(message.part_count)
    if not (_short_text(message.filename, MAX_NAME_CHARS)
            and _short_text(message.mime_type, MAX_NAME_CHARS)):
        return f"its name or type is not a text of at most {MAX_NAME_CHARS} characters"
    if size is None or parts is None or size < 0:
        return "its announced size and parts are not whole numbers of at least 0"
    if size > max_bytes:
        return (f"{size_text(size)}, over the upload limit max_upload_bytes = "
                f"{size_text(max_bytes)}")
    if parts != -(-size // PART_BYTES):
        return "its announced size and parts do not agree"
    if in_flight + size > max_bytes:
        return (f"another upload is under way ({size_text(in_flight)} of the "
                f"{size_text(max_bytes)} allowed at once); try again when it is done")
    return None


class UploadCap:
    """The check in front of viser's upload handlers (see the module docstring)."""

    def __init__(self, server, max_bytes: int, on_refused: Refused):
        self.server = server
        self.max_bytes = int(max_bytes)
        self.on_refused = on_refused
        self.refused: list[tuple[str, int, str]] = []  # (filename, size, reason): a log
        self._lock = threading.Lock()
        self._open: dict[str, _Transfer] = {}
        self._dropped: dict[str, None] = {}  # refused transfers, oldest first
        gui, ws = server.gui, server._websock_server
        self._start, self._part = gui._handle_file_transfer_start, gui._handle_file_transfer_part
        try:
            ws.unregister_handler(_messages.FileTransferStartUpload, self._start)
            ws.unregister_handler(_messages.FileTransferPart, self._part)
        except (AssertionError, ValueError, KeyError, AttributeError):
            raise RuntimeError("viser's upload handlers are not where viser 1.1.1 registers "
                               "them: the studio cannot cap upload sizes; refusing to serve"
                               ) from None
        ws.register_handler(_messages.FileTransferStartUpload, self.handle_start)
        ws.register_handler(_messages.FileTransferPart, self.handle_part)
        server.on_client_disconnect(lambda client: self.forget_client(client.client_id))

    @property
    def bytes_in_flight(self) -> int:
        """The announced sizes of the uploads viser is buffering."""
        with self._lock:
            return sum(t.declared_bytes for t in self._open.values())

    @property
    def bytes_held(self) -> int:
        """The bytes of the parts viser holds (as this cap counts them)."""
        with self._lock:
            return sum(t.held_bytes for t in self._open.values())

    def handle_start(self, client_id: int, message) -> None:
        uuid = message.transfer_uuid
        if not _short_text(uuid, MAX_ID_CHARS):  # not remembered (it could be 50 MiB long)
            self._refuse(client_id, message, 0, f"its transfer id is not a text of at most "
                         f"{MAX_ID_CHARS} characters", ack=False)
            return
        if not (_short_text(message.source_component_uuid, MAX_ID_CHARS) and
                message.source_component_uuid in self.server.gui._gui_input_handle_from_uuid):
            return  # no such button: viser opens no record either
        with self._lock:
            in_flight = sum(t.declared_bytes for u, t in self._open.items() if u != uuid)
            reason = announcement_problem(message, self.max_bytes, in_flight)
            self._open.pop(uuid, None)  # viser replaces a record announced again
            if reason is None:
                self._open[uuid] = _Transfer(client_id, message.filename, message.size_bytes,
                                             message.part_count)
                self._dropped.pop(uuid, None)
            else:
                self._drop(uuid)
        if reason is not None:
            self.server.gui._current_file_upload_states.pop(uuid, None)
            size = _int(message.size_bytes)
            self._refuse(client_id, message, size if size is not None else 0, reason)
            return
        self._start(client_id, message)
        if message.part_count == 0:  # viser joined it at once
            self._close(uuid)

    def handle_part(self, client_id: int, message) -> None:
        uuid, index, content = message.transfer_uuid, _int(message.part_index), message.content
        with self._lock:
            t = self._open.get(uuid) if _short_text(uuid, MAX_ID_CHARS) else None
            if t is None or index is None or index in t.held or not 0 <= index < t.part_count:
                return  # what viser would drop (or a refused transfer's late part)
            size = len(content) if isinstance(content, bytes) else -1
            if size < 0 or size > PART_BYTES or t.held_bytes + size > t.declared_bytes:
                self._drop(uuid)
                del self._open[uuid]
                over = t
            else:
                t.held[index] = size
                t.held_bytes += size
                over = None
            done = over is None and len(t.held) == t.part_count
        if over is not None:
            self.server.gui._current_file_upload_states.pop(uuid, None)  # its buffered parts
            why = ("a part is not bytes" if size < 0 else
                   f"a part of {size_text(size)}, over the page's {size_text(PART_BYTES)}"
                   if size > PART_BYTES else
                   f"its parts hold more than the {size_text(over.declared_bytes)} announced")
            self._refuse(client_id, message, over.held_bytes + max(size, 0), why, over.filename)
            return
        self._part(client_id, message)
        if done:  # viser joined it and let go
            self._close(uuid)

    def forget_client(self, client_id: int) -> None:
        """A tab closed: its transfers in flight no longer count (viser drops their parts)."""
        with self._lock:
            for uuid in [u for u, t in self._open.items() if t.client_id == client_id]:
                del self._open[uuid]

    def _drop(self, uuid: str) -> None:
        """Remember a refused transfer, to drop its parts quietly (the oldest forgotten)."""
        self._dropped.pop(uuid, None)
        if len(self._dropped) >= MAX_REMEMBERED:
            self._dropped.pop(next(iter(self._dropped)))
        self._dropped[uuid] = None

    def _close(self, uuid: str) -> None:
        with self._lock:
            self._open.pop(uuid, None)

    def _refuse(self, client_id: int, message, size: int, reason: str,
                filename: str | None = None, ack: bool = True) -> None:
        filename = filename if filename is not None else message.filename
        filename = filename[:80] if isinstance(filename, str) else "upload"
        self.refused.append((filename, size, reason))
        del self.refused[:-MAX_REMEMBERED]
        client = self.server.get_clients().get(client_id)
        ack = ack and _short_text(message.source_component_uuid, MAX_ID_CHARS)
        if client is not None and ack:  # close the page's "Uploading..." and free its button
            conn = client._websock_connection
            conn.queue_message(_messages.FileTransferPartAck(
                source_component_uuid=message.source_component_uuid,
                transfer_uuid=message.transfer_uuid, transferred_bytes=max(size, 0),
                total_bytes=max(size, 0)))
            conn.queue_message(_messages.RemoveNotificationMessage(
                uuid=f"upload-{message.transfer_uuid}"))
        self.on_refused(client_id, filename, size, reason)


def cap_uploads(server, max_bytes: int, on_refused: Refused) -> UploadCap:
    """Install the cap on ``server`` (a ``viser.ViserServer``); see the module docstring."""
    return UploadCap(server, max_bytes, on_refused)
