"""Can forged upload messages make viser hold more than the upload cap?
``python3 tools/forged_uploads.py [--transfers 6] [--mb 40] [--checkout DIR]``

Starts a studio (the code of ``--checkout DIR``, default this checkout) with its loop on a free
loopback port. A child process (so that this process holds only what the studio holds) opens a
WebSocket of the studio's own origin and, for each of ``--transfers`` uploads, does what the
auditor of issue 23 did: announces an upload of ``--mb`` MiB in two parts, sends two parts with
out-of-range indices (viser drops them; the cap of commit d4515ea counted them and closed its
record of the transfer) and then the transfer's real first part, ``--mb`` MiB, and never the
second; it keeps the socket open until told to stop. ``--page-parts``: the same in the page's
512 KiB parts (``ceil(size / 512 KiB)`` of them): two out-of-range parts, then every real part
but the last two, so that the cap of d4515ea counted all of them. Printed: what viser holds of uploads
(the bytes of the parts in ``_current_file_upload_states``), the studio's resident memory before
and after, and the notifications the studio gave. The cap is 64 MiB (``max_upload_bytes``).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

MIB = 1024 * 1024


def rss_mb() -> float:
    """This process's resident memory now [MB] (VmRSS)."""
    with open("/proc/self/status") as fh:
        return next(int(ln.split()[1]) for ln in fh if ln.startswith("VmRSS:")) / 1024


def held_bytes(studio) -> int:
    """The bytes of upload parts viser holds now."""
    states = dict(studio.server.gui._current_file_upload_states)
    return sum(len(p) for s in states.values() for p in dict(s["parts"]).values())


def send_forged(port: int, button: str, transfers: int, mib: float, page_parts: bool) -> None:
    """The child process: the forged transfers (module docstring), then wait for stdin."""
    import uuid

    from upload_stall import studio_tab  # (tools/, beside this file)

    with studio_tab(port) as send:
        size = int(mib * MIB)
        chunk = 512 * 1024 if page_parts else size
        n_parts = -(-size // chunk)
        for _ in range(transfers):
            t = str(uuid.uuid4())
            send(type="FileTransferStartUpload", source_component_uuid=button, transfer_uuid=t,
                 filename="forged.zip", mime_type="application/zip",
                 part_count=n_parts if page_parts else 2, size_bytes=size)
            for index in (100_000, 100_001):  # out of range: viser drops them
                send(type="FileTransferPart", source_component_uuid=button, transfer_uuid=t,
                     part_index=index, content=b"x")
            for index in range(max(n_parts - 2, 1)):
                send(type="FileTransferPart", source_component_uuid=button, transfer_uuid=t,
                     part_index=index, content=b"\0" * chunk)
        print("sent", flush=True)
        sys.stdin.readline()  # the socket stays open (a closed tab's parts are dropped)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--transfers", type=int, default=6)
    p.add_argument("--mb", type=float, default=40.0, help="size of each announced upload [MiB]")
    p.add_argument("--page-parts", action="store_true", help="the page's 512 KiB parts")
    p.add_argument("--checkout", default=str(Path(__file__).resolve().parents[1]))
    p.add_argument("--send", nargs=2, metavar=("PORT", "BUTTON"), help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.send:
        send_forged(int(args.send[0]), args.send[1], args.transfers, args.mb, args.page_parts)
        return 0
    sys.path.insert(0, str(Path(args.checkout).resolve()))
    import app
    from app.studio import Studio

    print(f"studio of {Path(app.__file__).resolve().parents[1]}")
    with tempfile.TemporaryDirectory() as tmp:
        studio = Studio(port=0, sessions_dir=Path(tmp), examples_dir=None)
        try:
            time.sleep(3.0)
            rss0, n = rss_mb(), len(studio.state.notifications)
            child = subprocess.Popen(
                [sys.executable, __file__, "--send", str(studio.server.get_port()),
                 studio.gui.sessions.upload._impl.uuid, "--transfers", str(args.transfers),
                 "--mb", str(args.mb)] + ["--page-parts"] * args.page_parts, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                text=True)
            assert child.stdout.readline().strip() == "sent"
            time.sleep(3.0)  # the last parts decoded and handled
            held, rss1 = held_bytes(studio), rss_mb()
            notes = studio.state.notifications[n:]
            child.communicate("\n", timeout=60)
        finally:
            studio.stop()
    shape = "512 KiB parts" if args.page_parts else "2 parts"
    print(f"{args.transfers} forged transfers of {args.mb:.0f} MiB in {shape}: viser holds "
          f"{held / MIB:.0f} MiB of upload parts (cap 64 MiB); studio resident memory "
          f"{rss0:.0f} -> {rss1:.0f} MB; {len(notes)} notifications"
          + (f", e.g. {notes[0][1]!r}" if notes else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
