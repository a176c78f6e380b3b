"""The bench's PNG figures (matplotlib, headless Agg). Each function takes a section's result
dict and a path; the paper's values, where it published some, are drawn beside ours and labelled.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from app.files.figure import save_png

from .config import PAPER

COLORS = {"valley-direct": "tab:blue", "valley-indirect": "tab:red", "funnel": "tab:green",
          "funnel-tilted": "tab:purple", "valley": "tab:blue"}


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path) -> Path:
    path = Path(path)
    fig.tight_layout()
    try:
        save_png(fig, path)  # through the one atomic writer
    finally:
        _plt().close(fig)
    return path


def theta_histogram(theta: dict, path, sides_only: dict | None = None) -> Path:
    """Fig. 5: θ per batch, direct against indirect, our threshold and the paper's; with
    ``sides_only``, the batches of the paper's printed protocol as outlines."""
    plt = _plt()

    def arr(t, key):
        return np.array([np.inf if v is None else v for v in t[key]], dtype=float)

    one, two = arr(theta, "direct"), arr(theta, "indirect")
    extra = [arr(sides_only, "direct"), arr(sides_only, "indirect")] if sides_only else []
    finite = np.concatenate([a[np.isfinite(a)] for a in [one, two, *extra]] + [[20.0]])
    top = float(finite.max()) * 1.2
    clip = lambda a: np.where(np.isfinite(a), a, top)  # noqa: E731
    bins = np.logspace(0, np.log10(max(top, 2.0)) + 0.05, 30)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    ax.hist(clip(one), bins=bins, color="tab:blue", alpha=0.75, label="valley direct (1 axis)")
    ax.hist(clip(two), bins=bins, color="tab:red", alpha=0.75, label="valley indirect (2 axes)")
    if extra:
        ax.hist(clip(extra[0]), bins=bins, histtype="step", color="navy", lw=1.5,
                label="direct, batched by side only")
        ax.hist(clip(extra[1]), bins=bins, histtype="step", color="darkred", lw=1.5, ls="--",
                label="indirect, batched by side only")
    if theta.get("threshold") is not None:
        ax.axvline(theta["threshold"], color="k", ls="--",
                   label=f"our threshold {theta['threshold']:.2f}")
    p = PAPER["theta"]
    ax.axvline(p["threshold"], color="0.5", ls=":", label=f"paper's threshold {p['threshold']}")
    ax.axvspan(p["max_indirect"], p["min_direct"], color="0.85", alpha=0.5, zorder=0,
               label=f"paper's gap {p['max_indirect']}..{p['min_direct']}")
    ax.set_xscale("log")
    ax.set_xlabel("θ = λc,1 / λc,2 (Eq. 7)")
    ax.set_ylabel("batches")
    title = f"Fig. 5 in simulation: θ over batches of {theta['batch_size']}"
    if theta.get("heldout_accuracy") is not None:
        title += (f"\naxis count right: {100 * theta['insample_accuracy']:.0f}% in sample, "
                  f"{100 * theta['heldout_accuracy']:.0f}% held out ({theta['folds']}-fold)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, path)


def table1_bars(table: dict, path) -> Path:
    """Table I: mean per setup with its bootstrap 95 % interval, every estimator, the paper's
    values (mean ± std) beside."""
    plt = _plt()
    setups = list(table)
    x = np.arange(len(setups))
    fig, ax = plt.subplots(figsize=(9, 4), dpi=110)
    series = [("robust", "ours, robust", "tab:blue"), ("uncentred", "ours, uncentred", "tab:cyan"),
              ("paper", "ours, Eq. 6 as printed", "tab:orange")]
    w = 0.2
    for k, (est, label, color) in enumerate(series):
        rows = [table[s].get(est) or {} for s in setups]
        m = np.array([r.get("mean") or 0.0 for r in rows])
        ci = [r.get("ci95") or [r.get("mean") or 0.0] * 2 for r in rows]
        err = np.array([[mi - c[0] for mi, c in zip(m, ci)], [c[1] - mi for mi, c in zip(m, ci)]])
        ax.bar(x + (k - 1.5) * w, m, w, yerr=np.clip(err, 0, None), color=color, label=label,
               capsize=3)
    pm = [PAPER["direction_error"].get(s, {}).get("mean", np.nan) for s in setups]
    pe = [PAPER["direction_error"].get(s, {}).get("std", np.nan) for s in setups]
    ax.bar(x + 1.5 * w, pm, w, yerr=pe, color="0.6", label="paper (human, LWR4+; ± std)",
           capsize=3)
    ax.set_xticks(x, setups)
    ax.set_ylabel("direction error [deg]")
    ax.set_title("Table I: error of the learned direction, batches of 4 (ours: 95 % interval)")
    ax.set_ylim(0, ax.get_ylim()[1] * 1.2)
    ax.legend(fontsize=8, loc="upper center", ncol=4)
    return _save(fig, path)


def batch_size_plot(sweep: dict, path) -> Path:
    plt = _plt()
    sizes = [int(n) for n in sweep]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), dpi=110)
    setups = list(next(iter(sweep.values()))["setups"])
    for s in setups:
        m = [sweep[str(n)]["setups"][s]["robust"]["mean"] for n in sizes]
        acc = [sweep[str(n)]["setups"][s]["robust"]["axes_correct"] for n in sizes]
        a1.plot(sizes, [np.nan if v is None else v for v in m], "o-", color=COLORS.get(s),
                label=s)
        a2.plot(sizes, [np.nan if v is None else 100 * v for v in acc], "o-",
                color=COLORS.get(s), label=s)
    a1.set_xlabel("batch size")
    a1.set_ylabel("direction error, robust [deg]")
    a1.set_xticks(sizes)
    a2.set_xlabel("batch size")
    a2.set_ylabel("axis count right [%]")
    a2.set_xticks(sizes)
    a2.set_ylim(-5, 105)
    a1.legend(fontsize=8)
    a1.set_title("direction error against batch size")
    a2.set_title("number of compliant axes (Eq. 7) right")
    return _save(fig, path)


def reproduction_map(repro: dict, path) -> Path:
    """Outcome of every start, in the start plane's (u, v) [mm], per scene and controller."""
    from scenes.registry import scene_info

    from .reproduction import CONTROLLERS, OUTSIDE_BAND_M, edge
    plt = _plt()
    scenes = list(repro)
    fig, axes = plt.subplots(len(CONTROLLERS), len(scenes), figsize=(4.2 * len(scenes), 12),
                             dpi=100, squeeze=False)
    for j, scene in enumerate(scenes):
        info = scene_info(scene)
        region = info.start_region
        a, b = (1e3 * v for v in edge(info))
        band = 1e3 * OUTSIDE_BAND_M
        for i, ctrl in enumerate(CONTROLLERS):
            ax = axes[i][j]
            if ctrl not in repro[scene]:
                ax.set_visible(False)
                continue
            for st in repro[scene]["starts"]:
                if st["controller"] != ctrl:
                    continue
                u, v = 1e3 * np.array(st["uv"])
                if not st["ran"]:
                    ax.plot(u, v, "x", color="0.5", ms=7)
                else:
                    ax.plot(u, v, "o", color="tab:green" if st["success"] else "tab:red",
                            ms=8 if st["class"] != "outside" else 6,
                            mec="k" if st["class"] == "inside" else "none")
            hu = 1e3 * region.half_u
            hv = 1e3 * (region.half_v if region.shape == "box" else region.half_u)
            if region.shape == "disk":
                ax.add_patch(plt.Circle((0, 0), hu, fill=False, ls="-", color="k"))
                for r in (a, a + band):
                    ax.add_patch(plt.Circle((0, 0), r, fill=False, ls="--", color="0.4"))
            else:
                ax.add_patch(plt.Rectangle((-hu, -hv), 2 * hu, 2 * hv, fill=False, ls="-",
                                           color="k"))
                for x0 in (a, a + band):
                    for sgn in (1, -1):
                        ax.plot([sgn * x0] * 2, [-b, b], "--", color="0.4", lw=1)
            sm = repro[scene][ctrl]
            rate = sm["success_rate"]
            ax.set_title(f"{scene}, {ctrl}: inside {sm['success']}/{sm['n']}"
                         + ("" if rate is None else f" ({100 * rate:.0f}%)"), fontsize=9)
            ax.set_aspect("equal")
            ax.set_xlabel("u [mm]")
            ax.set_ylabel("v [mm]")
    fig.suptitle("Reproduction outcomes over the starts (green: reached the goal, red: not, "
                 "x: could not start; solid: valid region; dashed: the opening's edge and 8 mm "
                 "beyond it)", fontsize=9)
    return _save(fig, path)


def noise_plot(noise: dict, path, teacher: str = "human") -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    for s, rows in noise["setups"].items():
        lv = [float(k) for k in rows]
        for est, ls, name in (("robust", "o-", "robust"), ("paper", "s--", "Eq. 6 as printed")):
            m = [rows[k][est]["mean"] for k in rows]
            ax.plot(lv, [np.nan if v is None else v for v in m], ls, color=COLORS.get(s),
                    label=f"{s} ({name})", alpha=1.0 if est == "robust" else 0.6)
        p = PAPER["direction_error"].get(s)
        if p:
            ax.axhline(p["mean"], color=COLORS.get(s), ls=":", lw=1)
    ax.set_xlabel("human-like teacher's RMS aim error [deg]" if teacher == "human" else
                  "scripted teacher's force-direction noise [deg]")
    ax.set_ylabel("direction error, batches of 4 [deg]")
    ax.set_title("Teacher noise (dotted: the paper's Table I means, human teacher)")
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, path)


def friction_plot(fric: dict, path) -> Path:
    from .friction import scene_entries
    plt = _plt()
    fric = scene_entries(fric)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    for scene, r in fric.items():
        mu = [p["mu"] for p in r["points"]]
        rate = [np.nan if p["success_rate"] is None else 100 * p["success_rate"]
                for p in r["points"]]
        lo = [100 * (p.get("ci95") or [0, 0])[0] for p in r["points"]]
        hi = [100 * (p.get("ci95") or [0, 0])[1] for p in r["points"]]
        ax.fill_between(mu, lo, hi, color=COLORS.get(scene), alpha=0.15, lw=0)
        ax.plot(mu, rate, "o-", color=COLORS.get(scene),
                label=f"{scene}, measured (α = {r['alpha_deg']:g}°; band: Wilson 95 %)")
        pred = [p.get("predicted_rate_push") for p in r["points"]]
        if all(v is not None for v in pred):
            ax.plot(mu, [100 * v for v in pred], "s:", color=COLORS.get(scene), ms=4,
                    label=f"{scene}, Eq. 13 start by start with the push K d")
    for scene, r in fric.items():
        ax.axvline(r["mu_predicted"], color="k", ls="--", lw=1)
    first = next(iter(fric.values()))
    ax.text(first["mu_predicted"] + 0.01, 50, "Eq. 13: tan(α) = μ", rotation=90, va="center",
            fontsize=8)
    ax.set_xlabel("friction coefficient μ (tool and fixture)")
    ax.set_ylabel("reproductions reaching the goal [%]")
    ax.set_ylim(-5, 105)
    ax.set_title("Friction: success against μ; Eq. 13 predicts sliding only for μ < tan(α)")
    ax.legend(fontsize=8)
    return _save(fig, path)
