"""Does a large upload stall the studio? ``python tools/upload_stall.py [--mb 50] [--checkout DIR]``

Builds a session zip that is large but allowed (long 1 kHz demonstrations with sensor noise,
about ``--mb`` MB, under the upload limit), starts a studio with its own loop thread on a free
loopback port, lets it run, then submits the upload as Import zip does and waits until the
demonstrations are in. A sampler thread reads the loop's simulated time and frame count every
5 ms. Printed, for a window of the same length before the upload and for the import itself:
the physics' real-time factor, the frames drawn per second, and the longest time the simulated
time stood still (the longest stall); and the peak resident memory before and after. The
import ends with its one notification ("Imported").

``--websocket`` sends the upload the way viser's page does (a WebSocket client of the studio's
own origin: ``FileTransferStartUpload``, then 512 KiB ``FileTransferPart`` messages), so viser's
buffering is measured too; without it the bytes are submitted as the upload button's callback
submits them. ``--refused-mb M`` (with ``--websocket``) first announces an upload of M MB over the
limit and sends all its parts, which the studio drops.

``--checkout DIR`` runs the studio of another checkout (e.g. ``/work/main`` before the import
moved off the loop thread), so the two can be compared in one sitting on one machine.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import sys
import tempfile
import threading
import time
from pathlib import Path


def big_session_zip(target_mb: float, seed: int = 0) -> bytes:
    """A studio export of 4 long demonstrations (1 kHz, every channel of a studio recording,
    force noise of 0.05 N), about ``target_mb`` MB."""
    import numpy as np

    from app.files.session_zip import export_zip
    from learner import Demonstration
    from learner.synthetic import funnel_demo

    rng = np.random.default_rng(seed)
    n = max(1000, int(target_mb * 1e6 / 4 / (32 * 8) * 1.25))  # samples per demonstration
    demos = []
    for i in range(4):
        d = funnel_demo(rng, azimuth=i * np.pi / 2, name=f"long{i}")
        s = np.linspace(0.0, 1.0, n)
        u = np.linspace(0.0, 1.0, d.n_samples)
        x = np.stack([np.interp(s, u, d.x[:, k]) for k in range(3)], 1)
        f = np.stack([np.interp(s, u, d.f[:, k]) for k in range(3)], 1)
        f = f + rng.normal(0, 0.05, f.shape)
        t = np.arange(n) * 1e-3
        channels = {"spring_force": f * 1.02, "anchor": x + rng.normal(0, 1e-4, x.shape),
                    "q": rng.normal(0, 1e-3, (n, 7)), "quat_tool": np.tile([0, 1.0, 0, 0], (n, 1)),
                    "torque": rng.normal(0, 0.1, (n, 7))}
        contact = np.interp(s, u, d.channels["contact_truth"].astype(float)) > 0.5
        demos.append(Demonstration(t, x, f, contact, channels, d.name))
    return export_zip({"name": "funnel"}, demos)


def peak_rss_mb() -> float:
    """This process's peak resident memory so far [MB] (VmHWM)."""
    try:
        with open("/proc/self/status") as fh:
            return next(int(ln.split()[1]) for ln in fh if ln.startswith("VmHWM:")) / 1024
    except (OSError, StopIteration):
        return float("nan")


class Sampler(threading.Thread):
    """(wall [s], simulated [s], frames) every 5 ms from the studio's state (read only)."""

    def __init__(self, studio):
        super().__init__(daemon=True)
        self.studio, self.rows, self.stop = studio, [], threading.Event()

    def run(self) -> None:
        while not self.stop.is_set():
            s = self.studio.state
            self.rows.append((time.perf_counter(), s.sim_time_total_s, s.frames_drawn))
            time.sleep(0.005)

    def window(self, t0: float, t1: float) -> dict:
        rows = [r for r in self.rows if t0 <= r[0] <= t1]
        if len(rows) < 2:
            return {"seconds": t1 - t0, "rtf": float("nan"), "fps": float("nan"),
                    "stall_s": t1 - t0}
        wall = rows[-1][0] - rows[0][0]
        stall, since = 0.0, rows[0][0]
        for (w0, s0, _), (w1, s1, _) in zip(rows, rows[1:]):
            if s1 > s0:
                since = w1
            stall = max(stall, w1 - since)
        return {"seconds": wall, "rtf": (rows[-1][1] - rows[0][1]) / wall,
                "fps": (rows[-1][2] - rows[0][2]) / wall, "stall_s": stall}


@contextlib.contextmanager
def studio_tab(port: int):
    """A WebSocket of the studio's own origin on ``port`` that viser counts as a tab (it reports
    a camera, as the page does first); yields ``send(**message)``, one viser message."""
    import msgspec
    import viser
    from websockets.sync.client import connect

    with connect(f"ws://127.0.0.1:{port}", additional_headers={"Origin":
                                                              f"http://127.0.0.1:{port}"},
                 subprotocols=[f"viser-v{viser.__version__}"], max_size=None) as ws:
        def send(**m):
            ws.send(msgspec.msgpack.encode(m))
        send(type="ViewerCameraMessage", wxyz=(1.0, 0, 0, 0), position=(1.0, 1, 1), fov=1.0,
             near=0.01, far=100.0, image_height=480, image_width=640, look_at=(0.0, 0, 0),
             up_direction=(0.0, 0, 1))
        time.sleep(1.0)  # counted as a tab
        yield send


def send_upload(port: int, button: str, path: str, name: str, announce: int = 0) -> None:
    """Upload the file ``path`` to the studio's Import zip over its WebSocket, as viser's page
    does (``announce``: the size announced, 0: the file's). Run in a child process
    (``--send``), so that the studio's process holds only what the studio holds."""
    import uuid

    data = Path(path).read_bytes()
    chunk = 512 * 1024
    with studio_tab(port) as send:
        transfer = str(uuid.uuid4())
        parts = range(0, len(data), chunk)
        send(type="FileTransferStartUpload", source_component_uuid=button,
             transfer_uuid=transfer, filename=name, mime_type="application/zip",
             part_count=len(parts), size_bytes=announce or len(data))
        for i, start in enumerate(parts):
            send(type="FileTransferPart", source_component_uuid=button, transfer_uuid=transfer,
                 part_index=i, content=data[start:start + chunk])
        time.sleep(2.0)  # let the server take the last parts before the socket closes


def sender(studio, path: Path, name: str) -> "subprocess.Popen":
    """A child process running :func:`send_upload` against ``studio``."""
    import subprocess

    return subprocess.Popen([sys.executable, __file__, "--send", str(studio.server.get_port()),
                             studio.gui.sessions.upload._impl.uuid, str(path), name],
                            env={**__import__("os").environ,
                                 "PYTHONPATH": str(Path(__file__).resolve().parents[1])})


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mb", type=float, default=50.0, help="size of the upload [MB]")
    p.add_argument("--websocket", action="store_true",
                   help="send the upload over the studio's WebSocket, as the page does")
    p.add_argument("--refused-mb", type=float, default=0.0,
                   help="with --websocket: first an upload of this size over the limit")
    p.add_argument("--checkout", default=str(Path(__file__).resolve().parents[1]),
                   help="the checkout whose studio to run (default: this one)")
    p.add_argument("--send", nargs=4, metavar=("PORT", "BUTTON", "FILE", "NAME"),
                   help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.send:
        port, button, path, name = args.send
        send_upload(int(port), button, path, name)
        return 0
    sys.path.insert(0, str(Path(args.checkout).resolve()))
    from app.studio import Studio
    from app.studio.intents import Intent, Kind, Upload
    import app

    data = big_session_zip(args.mb)
    print(f"studio of {Path(app.__file__).resolve().parents[1]}; upload {len(data) / 1e6:.1f} MB")
    with tempfile.TemporaryDirectory() as tmp:
        studio = Studio(port=0, sessions_dir=Path(tmp), examples_dir=None)
        sampler = Sampler(studio)
        sampler.start()
        try:
            time.sleep(3.0)  # warm up
            if args.refused_mb:
                rss_r, n = peak_rss_mb(), len(studio.state.notifications)
                huge = Path(tmp) / "huge.zip"
                with open(huge, "wb") as fh:  # (the tool's own scratch file)
                    fh.truncate(int(args.refused_mb * 1e6))
                t0 = time.perf_counter()
                sender(studio, huge, "huge.zip").wait(timeout=600)
                note = studio.state.notifications[n][1] if len(studio.state.notifications) > n \
                    else "no notification"
                print(f"refused upload of {args.refused_mb:.0f} MB, all its parts sent in "
                      f"{time.perf_counter() - t0:.1f} s: {note}; peak memory of the studio "
                      f"{rss_r:.0f} -> {peak_rss_mb():.0f} MB")
            n = len(studio.state.notifications)
            rss0 = peak_rss_mb()
            t_sent = time.perf_counter()
            if args.websocket:
                (Path(tmp) / "big.zip").write_bytes(data)  # (the tool's own scratch file)
                sender(studio, Path(tmp) / "big.zip", "big.zip")
            else:
                studio.submit(Intent(Kind.IMPORT, Upload("big.zip", data)))
            deadline = t_sent + 600
            while len(studio.state.notifications) == n:  # its one notification: all done
                if time.perf_counter() > deadline:
                    print("the import did not finish in 600 s", file=sys.stderr)
                    return 1
                time.sleep(0.005)
            t_done = time.perf_counter()
            rss1 = peak_rss_mb()
            title, body = studio.state.notifications[n]
            if title != "Imported":
                print(f"refused: {body}", file=sys.stderr)
                return 1
            time.sleep(0.5)
        finally:
            sampler.stop.set()
            studio.stop()
    took = t_done - t_sent
    before = sampler.window(t_sent - min(took, 2.9), t_sent)
    during = sampler.window(t_sent, t_done)
    print(f"import took {took:.2f} s ({len(studio.state.store.demos)} demonstrations, "
          f"{sum(d.n_samples for d in studio.state.store.demos):,} samples); peak memory "
          f"{rss0:.0f} -> {rss1:.0f} MB")
    for label, w in (("before the upload", before), ("during the import", during)):
        print(f"{label:>18}: real-time factor {w['rtf']:.2f}, {w['fps']:.0f} frames/s, "
              f"longest stall {1000 * w['stall_s']:.0f} ms (over {w['seconds']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
