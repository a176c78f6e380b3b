"""Issue 19's measurements of the learner: the axis count out of sample, the stiffness rule in
replays, and whether the warnings fall where reproductions fail.

    python -m app.bench.axis_count                        # everything (simulates once, cached)
    python -m app.bench.axis_count --only statistics      # the axis count only (no replays)
    python -m app.bench.axis_count --only drift           # the teacher's indirect drift
    python -m app.bench.axis_count --only stiffness       # replays: K as printed / perpendicular
    python -m app.bench.axis_count --only warnings        # replays of every taught batch

**Demonstrations** (:func:`demo_sets`): the human-like teacher (RMS aim error 6°), the teacher
picking every start, on the four setups of the bench, simulated once and kept under ``--cache``
(:mod:`app.bench.cache`; nothing is kept unless ``--cache DIR`` is given). Four seed groups:
``train`` (seed 19019, 1, setup) chooses the statistic and, with ``bench``, its threshold;
``test`` (19019, 2, setup) is never seen by either; ``bench`` is the bench's own full-run set
(2016, 1, setup: the figures issue 19 quotes); ``check`` (19019, 3, setup) is held out from the design of the warnings. The learner sees the robot
views only (force segmentation, :func:`app.bench.demos.learn_batch`); the setup's known axis count
(valley direct 1, the rest 2), the goal and the contact flag only score.

**Batchings**: ``taught`` (batches of 4 in the order taught) and ``sides`` (the paper's: two
demonstrations from each side of the valley in every batch; on a funnel there are no sides and it
is the taught order).

**Statistics** (:data:`CANDIDATES`, each larger for one axis than for two): Eq. 7's θ as printed,
and ratios λ1 / λ2 of second moments computed in the plane perpendicular to the learned d
(P = I - d dᵀ): of P v_c uncentred, of the unit vectors of P v_c, of P v_c centred, and of
P v̄ (v̄ = v_f + v_c, the whole motion across d). Each threshold is chosen on the train and bench
valley batches (direct against indirect, taught order: 55 each) by
:func:`learner.calibration.choose_threshold`, the rule ``comply calibrate`` uses, and judged on
the test batches of all four setups in both batchings (held-out accuracy, Wilson 95 %).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from app.fanout import Engine, ReplayTask, make_engine, run_replay_task
from learner.calibration import choose_threshold
from learner.intervals import wilson_interval
from learner.combine import theta as eq7_theta
from learner.formats.files import atomic_write
from learner.perpendicular import perpendicular
from learner.spec import DEFAULT_THETA_THRESHOLD
from learner.stiffness import plane_basis

from .config import SETUPS
from .cache import Request, cached_sets
from .demos import DemoSet, learn_batch

SEEDS = {"train": (19019, 1), "test": (19019, 2), "bench": (2016, 1), "check": (19019, 3)}
COUNTS = {"train": 160, "test": 160, "bench": 60, "check": 160}
NOISE_DEG = 6.0  # the bench's RMS aim error of the human-like teacher
EXPECTED = {"valley-direct": 1, "valley-indirect": 2, "funnel": 2, "funnel-tilted": 2}
BATCHINGS = ("taught", "sides")
BATCH = 4
ONE_AXIS, TWO_AXES = "valley-direct", "valley-indirect"


def _sets(requests: list[tuple], engine: Engine, cache: Path | None, teacher: str,
          desc: str) -> list[DemoSet]:
    """``(setup, n, noise_deg, seed)`` requests through the bench's one demonstration cache."""
    return cached_sets([Request(s, n, seed, None, noise, teacher)
                        for s, n, noise, seed in requests], engine, cache, desc)


def demo_sets(group: str, engine: Engine, cache: Path | None = None,
              n: int | None = None) -> dict[str, DemoSet]:
    """``{setup: DemoSet}`` of one seed group (module docstring), simulated once, then cached."""
    base = SEEDS[group]
    n = COUNTS[group] if n is None else n
    sets = _sets([(s, n, NOISE_DEG, (*base, k)) for k, s in enumerate(SETUPS)], engine, cache,
                 "human", f"{group} demonstrations")
    return {s.setup.name: s for s in sets}


# ---- the statistics ---------------------------------------------------------------------------
def _ratio(values: np.ndarray) -> float:
    l1, l2 = float(values[0]), float(values[1])
    if l1 <= 0:
        return float("nan")
    return float("inf") if l2 <= 1e-12 * l1 else l1 / l2


def _plane_ratio(vectors: np.ndarray, d: np.ndarray, unit: bool = False,
                 centred: bool = False) -> float:
    """λ1 / λ2 of the second moment of the ``vectors`` (N, 3) projected on the plane ⊥ d."""
    p = np.asarray(vectors, dtype=float) @ plane_basis(d)  # (N, 2) plane coordinates
    if unit:
        n = np.linalg.norm(p, axis=1, keepdims=True)
        p = p[n[:, 0] > 0] / n[n[:, 0] > 0]
    if p.shape[0] == 0:
        return float("nan")
    if centred and p.shape[0] >= 3:
        p = p - p.mean(axis=0)
    m = p.T @ p / p.shape[0]
    return _ratio(np.sort(np.linalg.eigvalsh(m))[::-1])


CANDIDATES = {
    "theta (Eq. 7)": lambda r: r["theta"],
    "P v_c uncentred (θ⊥)": lambda r: perpendicular(r["v_c"], r["d"]).ratio,
    "P v_c unit vectors": lambda r: _plane_ratio(r["v_c"], r["d"], unit=True),
    "P v_c centred": lambda r: _plane_ratio(r["v_c"], r["d"], centred=True),
    "P v̄ uncentred": lambda r: _plane_ratio(r["v_c"] + r["v_f"], r["d"]),
    "P v̄ unit vectors": lambda r: _plane_ratio(r["v_c"] + r["v_f"], r["d"], unit=True),
}


def sides_batches(demo_set: DemoSet, batching: str) -> list:
    """The batches of 4 of a batching of the module docstring."""
    return demo_set.batches(BATCH, "taught" if batching == "taught" else "sides")


def batch_records(demo_set: DemoSet, batching: str) -> list[dict]:
    """Per batch the learner accepted: its d, v_f, v_c, N, whether it saw compliance, θ, the
    spec itself and the batch."""
    out = []
    for batch in sides_batches(demo_set, batching):
        spec, _why = learn_batch(batch, "robust", DEFAULT_THETA_THRESHOLD)
        if spec is None:
            continue
        out.append({"d": spec.direction, "v_f": spec.v_f, "v_c": spec.v_c,
                    "n": spec.n_demonstrations, "compliant": spec.n_compliant_axes > 0,
                    "theta": eq7_theta(np.sort(np.asarray(spec.eigenvalues_compliant))[::-1])
                    if spec.n_demonstrations > 1 else float("inf"),
                    "spec": spec, "batch": batch})
    return out


def decide(value: float, threshold: float, rec: dict) -> int:
    """The count: 0 without compliant motion, 1 for one demonstration or above the threshold."""
    if not rec["compliant"]:
        return 0
    if rec["n"] == 1 or not np.isfinite(value) or value > threshold:
        return 1
    return 2


def rate(k: int, n: int) -> dict:
    return {"right": k, "n": n, "accuracy": k / n if n else None, "ci95": wilson_interval(k, n)}


def heldout(engine: Engine, n_demos: int, noise_deg: float = NOISE_DEG, teacher: str = "human",
            cache: Path | None = None) -> dict:
    """The default learner's axis count (θ⊥ at its shipped threshold) on batches no choice saw:
    the ``test`` seed group, ``n_demos`` per setup, in the order taught and with the paper's
    batching (two per valley side). The bench's ``theta.heldout_*`` keys: ``{heldout_accuracy,
    heldout_ci95, heldout_wilson_low, heldout_batches}`` (taught order, all setups pooled), and
    ``heldout_by_batching: {batching: {right, n, accuracy, ci95, per_setup: {setup: {right,
    n}}}}``, with the statistic, threshold and seeds. ``cache`` None: simulated afresh."""
    from learner.perpendicular import DEFAULT_AXIS_THRESHOLD
    requests = [(s, n_demos, noise_deg, (*SEEDS["test"], k)) for k, s in enumerate(SETUPS)]
    sets = _sets(requests, engine, cache, teacher, "held-out demonstrations")
    by: dict = {}
    for batching in BATCHINGS:
        per = {}
        for demo_set in sets:
            name = demo_set.setup.name
            specs = [learn_batch(b, "robust", DEFAULT_THETA_THRESHOLD)[0]
                     for b in sides_batches(demo_set, batching)]
            right = [sp.n_compliant_axes == EXPECTED[name] for sp in specs if sp is not None]
            per[name] = {"right": int(sum(right)), "n": len(right)}
        k, n = sum(v["right"] for v in per.values()), sum(v["n"] for v in per.values())
        by[batching] = {**rate(k, n), "per_setup": per}
    taught = by["taught"]
    return {"heldout_accuracy": taught["accuracy"], "heldout_ci95": taught["ci95"],
            "heldout_wilson_low": None if taught["ci95"] is None else taught["ci95"][0],
            "heldout_batches": taught["n"], "heldout_by_batching": by,
            "heldout_statistic": "theta_perp", "heldout_threshold": DEFAULT_AXIS_THRESHOLD,
            "heldout_seeds": list(SEEDS["test"])}


def statistics(train: dict[str, DemoSet], test: dict[str, DemoSet] | None,
               extra: dict[str, DemoSet] | None = None) -> dict:
    """Per candidate: the threshold from the train valley batches (taught order; with the
    ``extra`` sets' valley batches too, the bench's), the train accuracy (all setups, both
    batchings: how the statistic was chosen) and the held-out test accuracy per setup and
    batching, and pooled per batching."""
    rec = {g: {b: {name: batch_records(s, b) for name, s in sets.items()} for b in BATCHINGS}
           for g, sets in (("train", train), ("test", test)) if sets}
    calib = {name: rec["train"]["taught"][name] + (batch_records(extra[name], "taught")
                                                   if extra else [])
             for name in (ONE_AXIS, TWO_AXES)}
    out: dict = {}
    for cand, fn in CANDIDATES.items():
        one = [fn(r) for r in calib[ONE_AXIS]]
        two = [fn(r) for r in calib[TWO_AXES]]
        cal = choose_threshold(one, two)
        entry: dict = {"threshold": cal.threshold, "separable": cal.separable,
                       "train_min_one_axis": cal.min_one_axis,
                       "train_max_two_axes": cal.max_two_axes}
        for g in rec:
            for b in BATCHINGS:
                total = right = 0
                for name, recs in rec[g][b].items():
                    k = sum(decide(fn(r), cal.threshold, r) == EXPECTED[name] for r in recs)
                    entry.setdefault(g, {}).setdefault(b, {})[name] = rate(k, len(recs))
                    total, right = total + len(recs), right + k
                entry[g][b]["all"] = rate(right, total)
        out[cand] = entry
    return out


# ---- the teacher's indirect drift -------------------------------------------------------------
def drift_angles(demo_set: DemoSet) -> dict:
    """How far each demonstration's in-contact motion drifts from a direct slide (straight across
    the valley) [deg]: the angle of its in-contact displacement (the recording's contact flag,
    diagnosis only) in the valley's plane from the across direction, and the same for v̄ of the
    learner's moving samples (robot view, force segmentation)."""
    from learner.single import demo_features
    from scenes.registry import scene_info

    from .demos import FORCE_SEGMENTATION
    region = scene_info(demo_set.setup.scene).start_region
    disp, mean_v = [], []
    for rec, seen in zip(demo_set.recorded, demo_set.demos):
        c = np.flatnonzero(np.asarray(rec.contact, dtype=bool)) if rec.contact is not None else []
        if len(c) >= 2:
            dx = rec.x[c[-1]] - rec.x[c[0]]
            disp.append(float(np.degrees(np.arctan2(abs(dx @ region.v_dir),
                                                    abs(dx @ region.u_dir)))))
        try:
            v = demo_features(seen, FORCE_SEGMENTATION).v_mean
        except Exception:  # noqa: BLE001 - no contact: nothing to measure
            continue
        mean_v.append(float(np.degrees(np.arctan2(abs(v @ region.v_dir), abs(v @ region.u_dir)))))
    return {"displacement_deg": disp, "mean_velocity_deg": mean_v}


def drift_summary(values: list[float]) -> dict:
    v = np.asarray(values, dtype=float)
    return {"n": int(v.size), "below_15": int((v < 15).sum()), "below_20": int((v < 20).sum()),
            "median": float(np.median(v)) if v.size else None,
            "p10": float(np.percentile(v, 10)) if v.size else None}


# ---- replays: the stiffness rules, and the specs the warnings should catch ----------------------
GRID = 5  # inside starts: a GRID x GRID grid over the valid region...
GRID_EXTENT = 0.7  # ...reaching this share of its half-sizes (all inside, the disk's corners too)
SCENE_OF = {"valley-direct": "valley", "valley-indirect": "valley", "funnel": "funnel",
            "funnel-tilted": "funnel-tilted"}
#: The learners compared in the replays: (stiffness rule, axis count, θ threshold).
VARIANTS = {"as printed (Eq. 7 at 8.4, Eq. 9-11)": ("paper", "theta"),
            "perpendicular K, Eq. 7 at 8.4": ("perpendicular", "theta"),
            "Eq. 9-11, θ⊥ count": ("paper", "perpendicular"),
            "default (perpendicular K, θ⊥ count)": ("perpendicular", "perpendicular")}
DEFAULT_VARIANT = "default (perpendicular K, θ⊥ count)"


def inside_grid(scene: str, n: int = GRID) -> list[np.ndarray]:
    """``n × n`` starts (3,) [m] over the valid region at the middle of the start heights."""
    from scenes.registry import scene_info
    region = scene_info(scene).start_region
    h = float(np.mean(region.height))
    hv = region.half_v if region.shape == "box" else region.half_u
    out = []
    for a in np.linspace(-GRID_EXTENT, GRID_EXTENT, n):
        for b in np.linspace(-GRID_EXTENT, GRID_EXTENT, n):
            p = region.center + a * region.half_u * region.u_dir + b * hv * region.v_dir \
                + h * region.axis
            if region.contains(p):
                out.append(p)
    return out


def learn_variant(batch, variant: str):
    """The spec of ``batch`` by one of :data:`VARIANTS` (force segmentation, unusable left out),
    or None where the learner refuses the batch."""
    from learner import learn
    from learner.errors import ComplyError

    from .demos import FORCE_SEGMENTATION
    rule, count = VARIANTS[variant]
    try:
        return learn(batch, segmentation=FORCE_SEGMENTATION, skip_unusable=True,
                     stiffness=rule, axis_count=count, theta_threshold=DEFAULT_THETA_THRESHOLD)
    except ComplyError:
        return None


def _spec_key(scene: str, spec) -> str:
    """The controller a spec makes (scene, K, d, v_des), as a short hash."""
    import hashlib
    text = json.dumps([scene, np.round(np.asarray(spec.stiffness), 6).tolist(),
                       np.round(spec.direction, 9).tolist(), round(float(spec.speed), 9)])
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def replay_all(items: list[tuple[str, object]], engine: Engine, cache: Path | None = None,
               starts: int = GRID, desc: str = "replays") -> list[list[bool]]:
    """Per (scene, spec) item, the outcome (success) from each inside start. Specs that make the
    same controller (same K, d, v_des) are replayed once, and outcomes already in
    ``cache``/replays-<grid>.json are read from there (a replay is deterministic)."""
    store = None if cache is None else Path(cache) / f"replays-{starts}.json"
    known: dict = json.loads(store.read_text()) if store is not None and store.exists() else {}
    tasks, queued = [], set()
    for scene, spec in items:
        key = _spec_key(scene, spec)
        if key in known or key in queued:
            continue
        queued.add(key)
        for j, p in enumerate(inside_grid(scene, starts)):
            tasks.append(ReplayTask(scene, spec, tuple(p), None, tag=(key, j)))
    results = engine.map(run_replay_task, tasks, desc)
    fresh: dict = {}
    for r in sorted(results, key=lambda r: r["tag"]):
        fresh.setdefault(r["tag"][0], []).append(bool(r["success"]))
    known.update(fresh)
    if store is not None and fresh:
        store.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(store, json.dumps(known).encode())
    return [known[_spec_key(scene, spec)] for scene, spec in items]


def stiffness_check(sets: dict[str, DemoSet], engine: Engine, cache: Path | None = None,
                    n_specs: int = 5) -> dict:
    """The first ``n_specs`` taught batches of every setup, each learned by every variant and
    replayed from the inside grid: ``{variant: {setup: [successes per spec], "all": [k, n]},
    "angles": {variant: [(angle of d from K's stiff subspace, success rate)]}}``."""
    from learner.stiffness import stiff_subspace_angle_deg
    items, where = [], []
    for name, s in sets.items():
        batches = [b for b in s.batches(BATCH) if learn_variant(b, DEFAULT_VARIANT) is not None]
        for i, batch in enumerate(batches[:n_specs]):
            for variant in VARIANTS:
                spec = learn_variant(batch, variant)
                items.append((SCENE_OF[name], spec))
                where.append((variant, name, i, spec))
    outcomes = replay_all(items, engine, cache, desc="replays, stiffness rules")
    out: dict = {v: {"all": [0, 0]} for v in VARIANTS}
    out["angles"] = {v: [] for v in VARIANTS}
    for (variant, name, _i, spec), ok in zip(where, outcomes):
        out[variant].setdefault(name, []).append(f"{sum(ok)}/{len(ok)}")
        out[variant]["all"][0] += sum(ok)
        out[variant]["all"][1] += len(ok)
        out["angles"][variant].append(
            [stiff_subspace_angle_deg(spec.stiffness, spec.direction), sum(ok) / len(ok)])
    return out


FAILING = 0.9  # a spec that reaches the goal from fewer inside starts than this share fails


def warnings_check(groups: dict[str, dict[str, DemoSet]], engine: Engine,
                   cache: Path | None = None) -> dict:
    """Every taught batch of every setup, learned by the default learner and replayed from the
    inside grid, then scored: ``{records: [{group, setup, batch, success, n, warnings: [kinds]}],
    refused, failing, failing_warned, clean, clean_warned, kinds: {kind: [failing, clean]}}``.
    "Warned" leaves out the sentences that only name a demonstration the learner skipped, as
    the bench's sanity section does."""
    from .sanity import warning_kind
    specs, items = [], []
    refused = 0
    for group, sets in groups.items():
        for name, s in sets.items():
            for i, batch in enumerate(s.batches(BATCH)):
                spec = learn_variant(batch, DEFAULT_VARIANT)
                if spec is None:
                    refused += 1
                    continue
                specs.append((group, name, i, spec))
                items.append((SCENE_OF[name], spec))
    outcomes = replay_all(items, engine, cache, desc="replays, every taught batch")
    out: dict = {"records": [], "refused": refused, "failing": 0, "failing_warned": 0,
                 "clean": 0, "clean_warned": 0, "kinds": {}, "notes": {}}
    for (group, name, i, spec), ok in zip(specs, outcomes):
        kinds = sorted({warning_kind(w) for w in spec.warnings} - {"left out (skip_unusable)"})
        failing = sum(ok) < FAILING * len(ok)
        key = "failing" if failing else "clean"
        out[key] += 1
        out[key + "_warned"] += bool(kinds)
        for k in kinds:
            out["kinds"].setdefault(k, [0, 0])[0 if failing else 1] += 1
        for k in sorted({warning_kind(n) for n in spec.notes}):
            out["notes"].setdefault(k, [0, 0])[0 if failing else 1] += 1
        out["records"].append({"group": group, "setup": name, "batch": i, "success": sum(ok),
                               "n": len(ok), "warnings": kinds})
    return out


def warnings_markdown(check: dict) -> str:
    f, fw, c, cw = (check[k] for k in ("failing", "failing_warned", "clean", "clean_warned"))
    lines = [f"taught batches learned: {f + c} (refused: {check['refused']}); failing (< "
             f"{100 * FAILING:.0f} % of the inside starts): {f}, of them warned {fw}; clean: {c}, "
             f"of them warned {cw} ({100 * cw / max(c, 1):.1f} %)", "",
             "| warning | failing specs | clean specs |", "|---|---|---|"]
    lines += [f"| {k} | {v[0]} | {v[1]} |" for k, v in sorted(check["kinds"].items())]
    lines += [f"| (note) {k} | {v[0]} | {v[1]} |" for k, v in sorted(check["notes"].items())]
    lines += ["", "failing specs: " + "; ".join(
        f"{r['group']} {r['setup']} #{r['batch']} {r['success']}/{r['n']} "
        f"[{', '.join(r['warnings']) or 'no warning'}]" for r in check["records"]
        if r["success"] < FAILING * r["n"])]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cache", type=Path, default=None, metavar="DIR",
                   help="keep the simulated demonstrations and replays in DIR and reuse them")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--only", choices=("statistics", "drift", "stiffness", "warnings"))
    p.add_argument("--json", type=Path, help="also write the figures as JSON here")
    p.add_argument("--groups", default="bench,test",
                   help="warnings: the seed groups whose taught batches are replayed")
    p.add_argument("--train-only", action="store_true",
                   help="statistics: the train batches only (how the statistic is chosen)")
    args = p.parse_args(argv)
    results: dict = {}
    with make_engine("local", args.workers) as engine:
        if args.only in (None, "drift"):
            sets = demo_sets("train", engine, args.cache)
            results["drift"] = {k: drift_summary(v) for k, v in
                                drift_angles(sets[TWO_AXES]).items()}
            print(json.dumps(results["drift"], indent=1))
        if args.only in (None, "statistics"):
            results["statistics"] = statistics(demo_sets("train", engine, args.cache),
                                               None if args.train_only else
                                               demo_sets("test", engine, args.cache),
                                               demo_sets("bench", engine, args.cache))
            print(statistics_markdown(results["statistics"]))
        if args.only in (None, "stiffness"):
            results["stiffness"] = {g: stiffness_check(demo_sets(g, engine, args.cache),
                                                       engine, args.cache)
                                    for g in ("bench", "test")}
            print(stiffness_markdown(results["stiffness"]))
        if args.only in (None, "warnings"):
            results["warnings"] = warnings_check(
                {g: demo_sets(g, engine, args.cache) for g in args.groups.split(",")},
                engine, args.cache)
            print(warnings_markdown(results["warnings"]))
    if args.json:
        atomic_write(args.json, json.dumps(results, indent=1, default=float).encode())


def _pct(r: dict) -> str:
    lo, hi = r["ci95"] or (0, 0)
    return f"{r['right']}/{r['n']} {100 * r['accuracy']:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"


def stiffness_markdown(check: dict) -> str:
    lines = ["| demonstrations | learner | reached the goal (specs of the first 5 taught batches "
             f"x a {GRID} x {GRID} grid of inside starts) | per setup |", "|---|---|---|---|"]
    for group, res in check.items():
        for variant in VARIANTS:
            k, n = res[variant]["all"]
            lo, hi = wilson_interval(k, n) or (0, 0)
            per = "; ".join(f"{name}: {' '.join(v)}" for name, v in res[variant].items()
                            if name != "all")
            lines.append(f"| {group} | {variant} | {k}/{n} ({100 * k / n:.0f} % [{100 * lo:.0f}, "
                         f"{100 * hi:.0f}]) | {per} |")
    return "\n".join(lines)


def statistics_markdown(stats: dict) -> str:
    lines = ["| statistic | threshold (train) | train, taught / sides | test taught: "
             + " / ".join(EXPECTED) + " / all | test sides: all |", "|---|---|---|---|---|"]
    for cand, e in stats.items():
        if "test" not in e:
            per = " / ".join(_pct(e["train"][b][n]) for b in BATCHINGS for n in EXPECTED)
            lines.append(f"| {cand} | {e['threshold']:.3g}{'' if e['separable'] else ' (overlap)'}"
                         f" | {_pct(e['train']['taught']['all'])} / "
                         f"{_pct(e['train']['sides']['all'])} | train per setup: {per} | |")
            continue
        test = " / ".join(_pct(e["test"]["taught"][n]) for n in [*EXPECTED, "all"])
        lines.append(f"| {cand} | {e['threshold']:.3g}{'' if e['separable'] else ' (overlap)'} "
                     f"| {_pct(e['train']['taught']['all'])} / {_pct(e['train']['sides']['all'])}"
                     f" | {test} | {_pct(e['test']['sides']['all'])} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
