"""Reproduction: run a learned spec from starts over the fixture, against two baselines (Eq. 8, 12).

Each scene's spec is learned from the first batch of 4 of its set, in the order taught, that the
learner accepts (valley: valley-direct), as a robot would (force segmentation,
:func:`app.bench.demos.learn_batch`). The starts are a ``grid × grid`` square over the scene's
start plane (:class:`scenes.registry.StartRegion`), at the middle of the start heights, reaching
1.5 times the region's half-size in each direction, plus ``outside_starts`` starts just beyond the
opening's edge (:mod:`app.bench.reproduction_starts`). Each start is classed by where its line
along the fixture's axis meets the entry plane:

- ``inside``: inside the valid region, where the paper says the tool reaches the bottom; the
  success rates in ``results.json`` (and ``baselines``) are over these;
- ``margin``: over the opening but outside the valid region (near the rim, inside it);
- ``outside``: beyond the opening's edge by at most ``OUTSIDE_BAND_M`` (8 mm; the funnel's rim at
  60 mm from its axis, the valley plates' top edges at ±70 mm across it): the opening is missed,
  but only just: the tool's 8 mm ball lands on the rim itself, a few millimetres from the way in,
  so a controller that slid the tool inward over the rim would succeed. Over the valley only
  across it (the band along the valley's open ends is not a rim);
- ``far``: further out (over the fixture's outer side, the floor slab or the table), where no
  controller along d can succeed; drawn on the map, counted apart, and run with the learned
  impedance only (a success there would mean a d far off the task, or a bug).

Four controllers run from every start, all along the same x*(t) with the same stopping rule:
the learned impedance (K = R V Rᵀ, k = 500 N/m), the **isotropic** baseline (K = 500 N/m · I:
the learned d and the same stiffness scale, compliant in no chosen direction,
:class:`app.fanout.IsotropicSpec`), the **stiff** baseline (K = 3000 N/m · I) and the **ddT**
baseline (K = k d dᵀ from the same d: stiff along d only, no compliant axis learned, issue 19:
where it does as well as the learned spec, the axis count was not tested).
Success: the final tip within the scene's tolerance of the goal (:mod:`scenes.replay`); rates
carry a Wilson 95 % interval over the starts (the spec is one; its own spread is not in it).
"""
from __future__ import annotations

from pathlib import Path
from typing import TypedDict

import numpy as np

from app.fanout import Engine, ReplayTask, run_replay_task
from learner.errors import LearningError
from learner.evaluation import direction_error_deg
from learner.intervals import wilson_interval
from scenes.registry import scene_info

from . import cells
from .config import PAPER, REPRODUCTION_SCENES
from .context import Context
from .demos import DemoSet, learn_batch
from .plotting import pyplot, save
from .reproduction_starts import CLASSES, OUTSIDE_BAND_M, edge, grid_starts, outside_starts
from .section import Figure, Row, Section, Table
from .stats import Rate

CONTROLLERS = ("impedance", "isotropic", "stiff", "ddT")


class Outcome(TypedDict):
    """The replays of one controller from one class of starts (:func:`_summary`)."""

    n: int
    ran: int
    success: int
    success_rate: float | None
    ci95: tuple[float, float] | None  # Wilson
    final_error_mm: dict[str, float] | None  # median, mean, max
    peak_contact_force_n: dict[str, float] | None  # median, max
    not_run: list[str]  # the first few reasons


class ControllerOutcome(Outcome, total=False):
    """The inside starts' outcome, with the other classes' beside."""

    margin: Outcome
    outside: Outcome
    far: Outcome


class SceneReproduction(TypedDict):
    spec: dict  # setup, batch_index, demonstrations, learned_from, warnings, direction, ...
    impedance: ControllerOutcome
    isotropic: ControllerOutcome
    stiff: ControllerOutcome
    ddT: ControllerOutcome
    starts: list[dict]  # every replay: index, class, uv, controller, start, ran, success, ...


def learn_scene_spec(demo_set: DemoSet, batch_size: int, theta_threshold: float):
    """The spec of the first taught batch the learner accepts, the batch and its index."""
    reasons = []
    for i, batch in enumerate(demo_set.batches(batch_size)):
        spec, why = learn_batch(batch, "robust", theta_threshold)
        if spec is not None:
            return spec, batch, i
        reasons.append(why)
    raise LearningError(f"{demo_set.setup.name}: no batch to learn from ({'; '.join(reasons)})")


def _summary(results: list[dict]) -> Outcome:
    ran = [r for r in results if r["ran"]]
    ok = [r for r in ran if r["success"]]
    err = [r["goal_distance"] for r in ran]
    force = [r["max_contact_force"] for r in ran]
    return {
        "n": len(results), "ran": len(ran), "success": len(ok),
        "success_rate": (len(ok) / len(results)) if results else None,
        "ci95": wilson_interval(len(ok), len(results)),
        "final_error_mm": ({"median": 1e3 * float(np.median(err)),
                            "mean": 1e3 * float(np.mean(err)),
                            "max": 1e3 * float(np.max(err))} if err else None),
        "peak_contact_force_n": ({"median": float(np.median(force)),
                                  "max": float(np.max(force))} if force else None),
        "not_run": [r["error"] for r in results if not r["ran"]][:5],
    }


def baselines(repro: dict) -> dict:
    """``{scene: {impedance|isotropic|stiff|ddT: {success_rate, ci95, success, n}}}``: the inside
    starts' rates of the reproduction section, the controllers side by side."""
    return {scene: {ctrl: {k: r[ctrl][k] for k in ("success_rate", "ci95", "success", "n")}
                    for ctrl in CONTROLLERS} for scene, r in repro.items()}


def reproduction(sets: dict[str, DemoSet], grid: int, batch_size: int, theta_threshold: float,
                 engine: Engine, keep_trajectories: bool = False,
                 scenes=tuple(REPRODUCTION_SCENES), n_outside: int = 0
                 ) -> tuple[dict[str, SceneReproduction], dict[str, tuple]]:
    """``{scene: {spec, impedance|isotropic|stiff|ddT: {...}, starts: [...]}}``
    (rates over the inside starts, with the margin, outside and far starts beside) and the
    learned ``{scene: (spec, batch, batch index)}``."""
    learned, tasks = {}, []
    for scene in scenes:
        setup_name = REPRODUCTION_SCENES[scene]
        if setup_name not in sets:
            continue
        spec, batch, index = learn_scene_spec(sets[setup_name], batch_size, theta_threshold)
        learned[scene] = (spec, batch, index)
        starts = grid_starts(scene, grid) + outside_starts(scene, n_outside)
        for i, (p, cls, uv) in enumerate(starts):
            for ctrl in CONTROLLERS if cls != "far" else CONTROLLERS[:1]:
                tasks.append(ReplayTask(scene, spec, tuple(p),
                                        None if ctrl == "impedance" else ctrl,
                                        keep_trajectory=keep_trajectories,
                                        tag=(scene, i, cls, uv, ctrl)))
    results = engine.map(run_replay_task, tasks, "reproduction")
    return {scene: _entry(scene, spec, batch, index, [r for r in results if r["tag"][0] == scene])
            for scene, (spec, batch, index) in learned.items()}, learned


def _entry(scene: str, spec, batch, index: int, mine: list[dict]) -> SceneReproduction:
    entry: dict = {"spec": {"setup": REPRODUCTION_SCENES[scene], "batch_index": index,
                            "demonstrations": [d.name for d in batch],
                            "learned_from": list(spec.demonstrations),
                            "warnings": list(spec.warnings),
                            "direction": spec.direction.tolist(),
                            "direction_error_deg": direction_error_deg(
                                spec.direction, scene_info(scene).expected_direction),
                            "n_compliant_axes": int(spec.n_compliant_axes),
                            "theta": float(spec.theta) if np.isfinite(spec.theta) else None,
                            "axis_ratio": (float(spec.axis_ratio)
                                           if np.isfinite(spec.axis_ratio) else None),
                            "axis_count": spec.axis_count,
                            "stiffness_rule": spec.stiffness_rule,
                            "speed": float(spec.speed)}}
    for ctrl in CONTROLLERS:
        rs = [r for r in mine if r["tag"][4] == ctrl]
        by = {c: [r for r in rs if r["tag"][2] == c] for c in CLASSES}
        entry[ctrl] = {**_summary(by["inside"]), **{c: _summary(by[c]) for c in CLASSES[1:]}}
    entry["starts"] = [{"index": r["tag"][1], "class": r["tag"][2], "uv": r["tag"][3],
                        "controller": r["tag"][4], "start": r["start"], "ran": r["ran"],
                        "success": r["success"], "goal_distance": r.get("goal_distance"),
                        "max_contact_force": r.get("max_contact_force"),
                        "duration": r.get("duration"), "error": r.get("error"),
                        **({"trajectory": r["trajectory"]} if "trajectory" in r else {})}
                       for r in mine]
    return entry


def write_rerun(folder, repro: dict, learned: dict) -> list[str]:
    """Two Rerun recordings per scene, ``replays-<scene>.rrd`` (learned impedance) and
    ``replays-<scene>-stiff.rrd`` (the stiff baseline): the batch the spec was learned from, the
    spec, and every reproduction's trail (green: reached the goal, red: not)."""
    from app.files.rerun_recording import write_rrd
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for scene, r in repro.items():
        spec, batch, _index = learned[scene]
        for ctrl, suffix in (("impedance", ""), ("stiff", "-stiff")):
            replays = [(st["trajectory"], st["success"]) for st in r["starts"]
                       if st.get("trajectory") is not None and st["controller"] == ctrl]
            path = write_rrd(folder / f"replays-{scene}{suffix}.rrd", list(batch),
                             replays=replays, spec=spec, origin=scene_info(scene).goal)
            paths.append(str(path))
    return paths


# ---- the section ---------------------------------------------------------------------------
class ReproductionPart(TypedDict):
    reproduction: dict[str, SceneReproduction]
    baselines: dict[str, dict[str, Rate]]  # the inside starts' rates, controllers side by side


def run(ctx: Context) -> ReproductionPart | None:
    cfg = ctx.cfg
    if not ctx.sets:
        return None
    made = ctx.step("reproduction", lambda: reproduction(
        ctx.sets, cfg.grid, cfg.batch_size, ctx.threshold[0], ctx.engine,
        keep_trajectories=cfg.rerun is not None, scenes=cfg.reproduction_scenes,
        n_outside=cfg.outside_starts))
    if not made or not made[0]:
        return None
    rep, learned = made
    ctx.specs = {scene: spec for scene, (spec, _b, _i) in learned.items()}
    if cfg.rerun:
        ctx.step("rerun", lambda: write_rerun(cfg.rerun, rep, learned))
    return {"reproduction": rep, "baselines": baselines(rep)}


LABELS = {"impedance": None, "isotropic": " (500 N/m · I)", "stiff": " (3000 N/m · I)",
          "ddT": " (k d dᵀ)"}


def _controller_row(scene: str, ctrl: str, r: dict) -> Row:
    sp, s = r["spec"], r[ctrl]
    name = (f"learned ({sp['n_compliant_axes']} compliant "
            f"{'axis' if sp['n_compliant_axes'] == 1 else 'axes'})"
            if ctrl == "impedance" else ctrl + LABELS[ctrl])
    return [scene if ctrl == "impedance" else "", name, cells.rate(s),
            cells.num((s["final_error_mm"] or {}).get("median")),
            cells.num((s["peak_contact_force_n"] or {}).get("median")),
            cells.num((s["peak_contact_force_n"] or {}).get("max")),
            cells.rate(s.get("margin")), cells.rate(s.get("outside")),
            "–" if not s.get("far") else f"{s['far']['success']}/{s['far']['n']}"]


def rows(res) -> Table:
    out = [_controller_row(scene, ctrl, r) for scene, r in res["reproduction"].items()
           for ctrl in CONTROLLERS if ctrl in r]
    specs = "; ".join(
        f"{scene}: batch {r['spec'].get('batch_index', 0) + 1}, learned from "
        f"{len(r['spec'].get('learned_from', r['spec']['demonstrations']))} of 4, d "
        f"{r['spec']['direction_error_deg']:.1f}° off, "
        f"θ {cells.num(r['spec']['theta'], '.1f', 'inf')}, "
        f"v_des {1e3 * r['spec']['speed']:.0f} mm/s"
        + (f", {len(r['spec']['warnings'])} warning(s)" if r["spec"].get("warnings") else "")
        for scene, r in res["reproduction"].items() if "direction_error_deg" in r["spec"])
    note = (f"Specs (the first batch of 4 in the order taught that the learner accepts): {specs}. "
            "All four controllers follow the same x*(t) along the learned d with the same "
            "stopping rule; *isotropic*: K = 500 N/m in every direction (the learned stiffness "
            "scale, no compliant axis chosen); *ddT*: K = k d dᵀ, stiff along d only (issue 19: "
            "as good as the learned spec where the axis count does not matter). Success = final "
            "tip within 6 mm of the goal, "
            "k/n (rate [Wilson 95 %]). *inside*: starts in the valid region (the rates of "
            "results.json); *margin*: over the opening outside the valid region; *outside*: "
            "the opening missed by 0-8 mm (the tool lands on the rim itself); *far*: further out. "
            "Final error and peak contact force over the inside starts. Paper: "
            f"\"{PAPER['reproduction']}\". Map: `{res['figures'].get('reproduction', '')}`.")
    return Table("Reproduction: learned impedance against isotropic, stiff and k d dᵀ baselines",
                 ["scene", "controller", "inside: success", "final error, median [mm]",
                  "peak force, median [N]", "peak force, max [N]", "margin: success",
                  "outside (0-8 mm beyond the rim): success", "far: success"], out, note)


def headline(res) -> list[Row]:
    out = []
    for scene, r in res.get("baselines", {}).items():
        o = res["reproduction"][scene]
        out.append([f"reproduction, {scene}, inside: learned / isotropic / stiff / ddT",
                    " / ".join(cells.rate(r[c]) for c in CONTROLLERS),
                    "every start through the opening reached the bottom"
                    if scene.startswith("funnel") else ""])
        out.append([f"reproduction, {scene}, 0-8 mm beyond the rim: learned / isotropic / stiff "
                    "/ ddT",
                    " / ".join(cells.rate(o[c].get("outside")) for c in CONTROLLERS), ""])
    return out


def draw(res, path) -> None:
    """Outcome of every start, in the start plane's (u, v) [mm], per scene and controller."""
    repro = res["reproduction"]
    plt = pyplot()
    scenes = list(repro)
    fig, axes = plt.subplots(len(CONTROLLERS), len(scenes),
                             figsize=(4.2 * len(scenes), 4 * len(CONTROLLERS)), dpi=100,
                             squeeze=False)
    for j, scene in enumerate(scenes):
        for i, ctrl in enumerate(CONTROLLERS):
            if ctrl not in repro[scene]:
                axes[i][j].set_visible(False)
                continue
            _map_panel(axes[i][j], plt, scene, ctrl, repro[scene])
    fig.suptitle("Reproduction outcomes over the starts (green: reached the goal, red: not, "
                 "x: could not start; solid: valid region; dashed: the opening's edge and 8 mm "
                 "beyond it)", fontsize=9)
    save(fig, path)


def _map_panel(ax, plt, scene: str, ctrl: str, entry: dict) -> None:
    info = scene_info(scene)
    region = info.start_region
    a, b = (1e3 * v for v in edge(info))
    band = 1e3 * OUTSIDE_BAND_M
    for st in entry["starts"]:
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
        ax.add_patch(plt.Rectangle((-hu, -hv), 2 * hu, 2 * hv, fill=False, ls="-", color="k"))
        for x0 in (a, a + band):
            for sgn in (1, -1):
                ax.plot([sgn * x0] * 2, [-b, b], "--", color="0.4", lw=1)
    sm = entry[ctrl]
    rate = sm["success_rate"]
    ax.set_title(f"{scene}, {ctrl}: inside {sm['success']}/{sm['n']}"
                 + ("" if rate is None else f" ({100 * rate:.0f}%)"), fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("u [mm]")
    ax.set_ylabel("v [mm]")


SECTION = Section("reproduction", run, (rows,), headline,
                  Figure("reproduction", "reproduction_map.png", draw))
