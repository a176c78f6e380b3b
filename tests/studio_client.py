"""A scripted tab of the studio for tests: a WebSocket client of the studio's own origin that
speaks viser's protocol (msgpack messages), enough to count as a tab and to upload a file the
way viser's page does (``FileTransferStartUpload``, then ``FileTransferPart`` messages)."""

from __future__ import annotations

import time
import uuid

import msgspec
import viser
from websockets.sync.client import connect

VISER_PROTOCOL = f"viser-v{viser.__version__}"


def send(ws, **message) -> None:
    """One viser message (``type`` and its fields), as the page encodes it."""
    ws.send(msgspec.msgpack.encode(message))


def viser_client(studio, port: int):
    """A WebSocket client of the studio's own origin that viser counts as a tab: it reports a
    camera, as the page does first."""
    ws = connect(f"ws://127.0.0.1:{port}",
                 additional_headers={"Origin": f"http://127.0.0.1:{port}"}, subprotocols=[VISER_PROTOCOL], max_size=None)
    before = set(studio.server.get_clients())  # (one closing meanwhile may still be listed)
    send(ws, type="ViewerCameraMessage", wxyz=(1.0, 0.0, 0.0, 0.0), position=(1.0, 1.0, 1.0),
         fov=1.0, near=0.01, far=100.0, image_height=480, image_width=640,
         look_at=(0.0, 0.0, 0.0), up_direction=(0.0, 0.0, 1.0))
    wait(lambda: bool(set(studio.server.get_clients()) - before))
    return ws


def start_upload(ws, button_uuid: str, size: int, parts: int, name: str = "big.zip") -> str:
    transfer = str(uuid.uuid4())
    send(ws, type="FileTransferStartUpload", source_component_uuid=button_uuid,
         transfer_uuid=transfer, filename=name, mime_type="application/zip", part_count=parts,
         size_bytes=size)
    return transfer


def part(ws, button_uuid: str, transfer: str, index: int, content: bytes) -> None:
    send(ws, type="FileTransferPart", source_component_uuid=button_uuid, transfer_uuid=transfer,
         part_index=index, content=content)


def wait(predicate, timeout_s: float = 20.0) -> None:
    """Poll ``predicate()`` until it is true (an AssertionError after ``timeout_s``)."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def notified(studio, n: int, timeout_s: float = 30.0) -> str:
    """Tick the studio (no loop thread) until it has more than ``n`` notifications; the last
    one's body."""
    deadline = time.monotonic() + timeout_s
    while len(studio.state.notifications) <= n:
        assert time.monotonic() < deadline, "no notification"
        studio.tick(1 / 60, draw=False)
        time.sleep(0.01)
    return studio.state.notifications[-1][1]


def received(ws, seconds: float) -> tuple[list[dict], int]:
    """What the studio sends this tab within ``seconds``: its messages (viser's frames are
    zstd-compressed msgpack, ``{"messages": [...]}``) and the bytes of the frames."""
    import zstandard

    messages, nbytes = [], 0
    deadline = time.monotonic() + seconds
    while (left := deadline - time.monotonic()) > 0:
        try:
            frame = ws.recv(timeout=left)
        except TimeoutError:
            break
        nbytes += len(frame)
        inner = int.from_bytes(frame[:8], "little")
        size = int.from_bytes(frame[8:16], "little")
        body = zstandard.ZstdDecompressor().decompress(frame[16:16 + size],
                                                       max_output_size=inner)
        messages += msgspec.msgpack.decode(body)["messages"]
    return messages, nbytes
