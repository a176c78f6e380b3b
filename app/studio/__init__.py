"""The browser studio: teach by dragging the simulated arm, learn, replay, save (viser + MuJoCo).

:class:`Studio` (:mod:`app.studio.studio`) owns the server, the loop and the state; how a click
becomes physics and a picture is in ``docs/architecture.md``. The map of this package:

| module | what |
|---|---|
| ``studio.py`` | :class:`Studio`: the server, the loop, ``TABS``, the handler table, the world's changes |
| ``port.py`` | what a tab may ask of the studio (``StudioPort``, ``Wiring``) and what a tab is (``Tab``) |
| ``state.py`` | :class:`StudioState`: every field the loop decides |
| ``intents.py`` | :class:`Intent`, :class:`Kind` and the frozen payloads |
| ``tabs/`` | one module per part of the panel (world, teach, learn, learn_export, replay, sessions): panel, wiring, view, handlers |
| ``hand.py`` | the hand's handles in the scene (the gizmo, the tool): callbacks that submit |
| ``hand_moves.py`` | what the hand's intents do: the anchor, guiding and nudges, the grip, following the tool |
| ``guiding.py`` | the guiding modes: where the hand may move |
| ``recording.py`` | a demonstration recorded on the live world, saved at Stop, judged, re-run |
| ``verdict.py`` | a demonstration judged at Stop (the learner's judge and the goal) |
| ``learning.py`` | the studio's learn (``learned``, ``default_dof``) and the learn worker off the loop |
| ``theta_plot.py`` | the θ histogram image (Fig. 5) |
| ``replays.py`` | a replay's end on the live world, a batch's outcomes, the start gizmo reset |
| ``replay_batch.py`` | replays from random starts in a worker thread |
| ``world_link.py`` | the handle on :mod:`scenes`' simulator: teach, record, replay; contact by force |
| ``camera.py`` | each tab's default view |
| ``demo_store.py`` | the demonstrations of the working session |
| ``session_list.py`` | the sessions on disk the Sessions tab lists (examples first) |
| ``session_reader.py`` | Load session and Import zip, read and learned in a worker thread |
| ``guard.py`` | only the studio's own page may connect (Origin, the secret beyond loopback) |
| ``upload_cap.py`` | uploads over the cap refused before viser buffers them; counts what viser buffers |
| ``value_check.py`` | every widget value a tab sends checked against the widget before viser keeps it |
| ``draw/`` | MuJoCo geoms, overlays, the learned spec in the 3-D scene |
| ``widgets.py`` | writing widgets only when their value changes |
"""

from .studio import EXAMPLES_DIR, Studio

__all__ = ["EXAMPLES_DIR", "Studio"]
