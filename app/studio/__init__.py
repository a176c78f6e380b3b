"""The browser studio: teach by dragging the simulated arm, learn, replay, save (viser + MuJoCo).

:class:`Studio` (:mod:`app.studio.studio`) owns the server, the loop and the state; how a click
becomes physics and a picture is in ``docs/architecture.md``. The map of this package:

| module | what |
|---|---|
| ``studio.py`` | :class:`Studio`: the server, the loop, the handler table |
| ``state.py`` | :class:`StudioState`: every field the loop owns |
| ``intents.py`` | :class:`Intent`, :class:`Kind` and the frozen payloads |
| ``tabs/`` | one module per tab (world, teach, learn, replay, sessions): panel, wiring, view, handlers |
| ``hand.py`` | the hand gizmo (and dragging the tool), guiding and nudges: their handlers |
| ``guiding.py`` | the guiding modes: where the hand may move |
| ``verdict.py`` | a demonstration judged at Stop (the learner's judge and the goal) |
| ``world_link.py`` | the handle on :mod:`scenes`' simulator: teach, record, replay |
| ``demo_store.py`` | the demonstrations of the working session |
| ``replay_batch.py`` | replays from random starts in a worker thread |
| ``session_reader.py`` | Load session and Import zip, read and learned in a worker thread |
| ``guard.py`` | only the studio's own page may connect (Origin, the secret beyond loopback) |
| ``upload_cap.py`` | uploads over the cap refused before viser buffers them |
| ``draw/`` | MuJoCo geoms, overlays, the learned spec in the 3-D scene |
| ``widgets.py`` | writing widgets only when their value changes |
"""

from .studio import EXAMPLES_DIR, Studio

__all__ = ["EXAMPLES_DIR", "Studio"]
