"""The Learn tab's work in the studio loop: learn from the kept demonstrations, draw the result.

Demonstrations without a detected in-contact phase are skipped (the notification names them);
θ over batches of 4 (:func:`learner.calibration.thetas`) fills the histogram when there are enough.
"""

from __future__ import annotations

import numpy as np

from learner.errors import ComplyError

from .gui_learn import theta_histogram_png, theta_markdown


def do_learn(studio, intent) -> None:
    learn_now(studio, intent.client, announce=True)


def do_relearn(studio, intent) -> None:
    if studio.spec is not None:
        learn_now(studio, intent.client, announce=False)


def learn_now(studio, client, announce: bool) -> None:
    from learner import learn
    from learner.calibration import thetas

    s = studio.store
    kept = [d for d, k, m in zip(s.demos, s.kept, s.masks) if k and m.any()]
    skipped = [d.name for d, k, m in zip(s.demos, s.kept, s.masks) if k and not m.any()]
    if not kept:
        raise ComplyError("no kept demonstration with an in-contact phase: record one that "
                          "pushes into the fixture (or load a session)" if skipped else
                          "no kept demonstrations: record (or load) some first")
    g = studio.gui.learn
    threshold = float(g.threshold.value)
    spec = learn(kept, estimator=g.estimator.value, theta_threshold=threshold)
    studio.spec = spec
    batch = []
    if len(kept) >= 4:
        try:
            batch = thetas(kept, 4)
        except ComplyError:
            batch = []
    g.theta.content = theta_markdown(spec, threshold)
    g.histogram.image = theta_histogram_png(batch, threshold, spec.theta)
    draw_spec(studio)
    if announce:
        extra = f" (skipped, no contact: {', '.join(skipped)})" if skipped else ""
        studio.notify("Learned", f"θ = {spec.theta:.2f} → {spec.n_compliant_axes} compliant "
                      f"axes from {len(kept)} demonstrations{extra}", client=client)


def draw_spec(studio) -> None:
    spec = studio.spec
    if spec is None:
        studio.learn_view.hide()
        studio.demo_trails.hide()
        return
    kept = [(d, m) for d, m, k in zip(studio.store.demos, studio.store.masks, studio.store.kept)
            if k and m.any()]
    starts = np.array([d.x[np.argmax(m)] if m.any() else d.x[0] for d, m in kept])
    g = studio.gui.learn
    studio.learn_view.show(spec, studio.world.goal(), starts, g.show_demo_arrows.value,
                           g.show_ellipsoids.value)
    studio.demo_trails.set_many([d.x for d, _ in kept], [m for _, m in kept])


