"""Run every section of the bench in order and hand the results to :mod:`app.bench.report`.

A section that cannot run (for example a part of :mod:`scenes` that is missing) is recorded under
``missing`` with the reason, and the sections that do not depend on it still run: the report says
what was not measured rather than inventing it.
"""

from __future__ import annotations

import time
import traceback
from pathlib import Path

from learner.errors import ComplyError

from . import parallel, plots, report, six_d
from .batch_size import batch_size_sweep
from .config import PAPER, REPRODUCTION_SCENES, SETUP_BY_NAME, SETUPS, BenchConfig
from .contact import contact_table
from .demos import generate, left_out
from .friction import friction_sweep
from .noise import noise_sweep
from .reproduction import baselines, reproduction, spec_spread
from .sanity import aim_goal_sets, warnings_by_setup
from .seeds import seed_sweep
from .segmentation import compare as compare_segmentation
from .speed import learning_time, replay_rate, step_rates
from .table1 import batchings, expected, table1
from .theta import batch_records, calibration, chosen_threshold, kfold, theta_result

SECTION_TABLE1 = 1


def _count(values) -> dict:
    out: dict = {}
    for v in values:
        key = str(v)
        out[key] = out.get(key, 0) + 1
    return out


class _Sections:
    """Runs sections, timing each and catching what makes one impossible."""

    def __init__(self, results: dict, console):
        self.results = results
        self.console = console

    def run(self, key: str, fn):
        t0 = time.perf_counter()
        try:
            value = fn()
        except (ComplyError, OSError) as exc:  # what makes a section impossible; a bug raises
            reason = f"{type(exc).__name__}: {exc}"
            self.results["missing"].append({"section": key, "reason": reason,
                                            "trace": traceback.format_exc(limit=3)})
            self.console.print(f"[red]{key}: not measured ({reason})[/red]")
            value = None
        self.results["timings_s"][key] = round(time.perf_counter() - t0, 2)
        return value


def run_bench(cfg: BenchConfig, out_dir: str | Path, console=None,
              command: str = "comply bench") -> dict:
    """Run the bench with ``cfg``, write ``out_dir``/report.md, results.json and the PNGs."""
    import sys

    from rich.console import Console
    console = console or (Console() if sys.stdout.isatty() else Console(width=160))
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ComplyError(f"--out {out}: exists and is not a folder; give a folder for the report")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ComplyError(f"--out {out}: cannot create the folder ({exc.strerror})") from None
    results: dict = {"config": cfg.to_dict(), "paper": PAPER, "missing": [], "timings_s": {},
                     "figures": {}, "command": command, "segmentation": "force",
                     "teacher": cfg.teacher, "batching": "taught"}
    sec = _Sections(results, console)
    specs: dict = {}
    bs = cfg.batch_size
    t_start = time.perf_counter()
    try:
        # ---- demonstrations for Table I, Fig. 5, batch size, reproduction ----------------------
        sets_list = sec.run("demonstrations", lambda: generate(
            [(s, cfg.n_demos, cfg.noise_deg, (cfg.seed, SECTION_TABLE1, k))
             for k, s in enumerate(SETUPS)], cfg.workers, "demonstrations", cfg.teacher))
        sets = {s.setup.name: s for s in sets_list or []}
        results["demonstrations"] = {
            name: {"scene": s.setup.scene, "style": s.setup.style, "n": len(s.demos),
                   "failed": list(s.failed), "reached_goal": s.reached_goal,
                   "noise_deg": s.noise_deg, "teacher": s.teacher,
                   "flagged_failed": sum(s.flagged_failed),
                   "failure_modes": _count(d.meta.get("failure") for d in s.recorded),
                   "ended": _count(d.meta.get("ended") for d in s.recorded),
                   "mean_duration_s": (sum(d.duration for d in s.demos) / len(s.demos)
                                       if s.demos else None)}
            for name, s in sets.items()}
        results["protocol"] = (
            f"{cfg.teacher} teacher, {cfg.n_demos} demonstrations per setup from starts the "
            "teacher picks itself; batches of 4 in the order taught; learned from force and "
            "position only (force segmentation), unusable demonstrations left out by the "
            "learner (skip_unusable); balanced and one-sided batches of the same demonstrations "
            "beside (app.bench.demos)")
        if sets:
            ct = sec.run("contact", lambda: contact_table(sets))
            if ct:
                results["contact"] = ct
                report.print_contact(console, results)

        # ---- Fig. 5 first: its threshold is the one the other sections use --------------------
        cal = None
        if "valley-direct" in sets and "valley-indirect" in sets:
            cal = sec.run("theta", lambda: calibration(sets["valley-direct"],
                                                       sets["valley-indirect"], bs))
        threshold, why = chosen_threshold(cal) if cal is not None else (8.4, "the paper's 8.4")
        results["theta_threshold_used"] = {"value": threshold, "why": why}
        if cal is not None:
            cal_s = sec.run("theta_sides_only", lambda: calibration(
                sets["valley-direct"], sets["valley-indirect"], bs, batching="sides"))
            if cal_s is not None:
                results["theta_sides_only"] = theta_result(cal_s)
            results["theta"] = theta_result(cal)
            kf = sec.run("theta_kfold", lambda: kfold(
                {name: batch_records(s, bs) for name, s in sets.items()},
                {name: expected(s.setup)[1] for name, s in sets.items()}, cfg.folds, cfg.seed,
                bs))
            if kf:
                results["theta"].update(kf)
            results["figures"]["theta"] = plots.theta_histogram(
                results["theta"], out / "fig5_theta.png", results.get("theta_sides_only")).name
            report.print_theta(console, results)

        if sets:
            for name, s in sets.items():
                results["demonstrations"][name]["learner"] = left_out(s, bs, threshold)
            t1 = sec.run("table1", lambda: table1(sets, bs, threshold, cfg.seed))
            if t1:
                results["direction_error"] = t1
                results["figures"]["table1"] = plots.table1_bars(t1, out / "table1.png").name
                report.print_table1(console, results)
            bt = sec.run("batchings", lambda: batchings(sets, bs, threshold, cfg.seed))
            if bt:
                results["batchings"] = bt
                report.print_batchings(console, results)
            sg = sec.run("segmentation", lambda: compare_segmentation(sets, bs, cfg.seed))
            if sg:
                results["segmentation_comparison"] = sg
                report.print_segmentation(console, results)
            wn = sec.run("warnings", lambda: warnings_by_setup(sets, bs, threshold))
            if wn:
                results["warnings"] = wn

            bsz = sec.run("batch_size", lambda: batch_size_sweep(sets, cfg.batch_sizes,
                                                                 threshold, cfg.seed))
            if bsz:
                results["batch_size"] = bsz
                results["figures"]["batch_size"] = plots.batch_size_plot(
                    bsz, out / "batch_size.png").name
                report.print_batch_size(console, results)

            rep = sec.run("reproduction", lambda: reproduction(
                sets, cfg.grid, bs, threshold, cfg.workers,
                keep_trajectories=cfg.rerun is not None, scenes=cfg.reproduction_scenes,
                n_outside=cfg.outside_starts))
            if rep:
                specs = {scene: r.pop("spec_object") for scene, r in rep.items()}
                demos_used = {scene: r.pop("demos") for scene, r in rep.items()}
                results["reproduction"] = rep
                results["baselines"] = baselines(rep)
                results["figures"]["reproduction"] = plots.reproduction_map(
                    rep, out / "reproduction_map.png").name
                report.print_reproduction(console, results)
                sp = sec.run("reproduction_by_batch", lambda: spec_spread(
                    sets, bs, threshold, cfg.workers, cfg.reproduction_scenes,
                    cfg.reproduction_specs, cfg.spec_starts, cfg.seed))
                if sp:
                    results["reproduction_by_batch"] = sp
                    report.print_spec_spread(console, results)
                if cfg.rerun:
                    sec.run("rerun", lambda: report.write_rerun(cfg.rerun, rep, specs, demos_used))

        # ---- the wrong teacher: aiming at the goal (sanity checks) ------------------------------
        if cfg.aim_goal_demos > 0:
            ag = sec.run("aim_goal", lambda: aim_goal_sets(
                [SETUP_BY_NAME[REPRODUCTION_SCENES[s]] for s in cfg.aim_goal_scenes],
                cfg.aim_goal_demos, 5.0, bs, threshold, cfg.seed, cfg.workers))
            if ag:
                results.setdefault("warnings", {})["aim_goal"] = ag
        if "warnings" in results:
            report.print_warnings(console, results)

        # ---- repeatability over seeds ------------------------------------------------------------
        if cfg.extra_seeds > 0:
            sd = sec.run("seeds", lambda: seed_sweep(
                [cfg.seed + i for i in range(1, cfg.extra_seeds + 1)], cfg.seed_demos,
                cfg.noise_deg, bs, threshold, cfg.workers, cfg.teacher))
            if sd:
                results["seeds"] = sd
                report.print_seeds(console, results)

        # ---- teacher noise ----------------------------------------------------------------------
        nz = sec.run("noise", lambda: noise_sweep(cfg.noise_levels, cfg.noise_setups,
                                                  cfg.noise_demos, bs, threshold,
                                                  cfg.seed, cfg.workers, cfg.teacher))
        if nz:
            results["noise"] = nz
            results["figures"]["noise"] = plots.noise_plot(nz, out / "noise.png", cfg.teacher).name
            report.print_noise(console, results)

        # ---- friction -----------------------------------------------------------------------
        if sets and results.get("reproduction"):
            fr = sec.run("friction", lambda: friction_sweep(specs, cfg.friction_scenes,
                                                            cfg.frictions, cfg.friction_starts,
                                                            cfg.seed, cfg.workers))
            if fr:
                results["friction"] = fr
                results["figures"]["friction"] = plots.friction_plot(fr, out / "friction.png").name
                report.print_friction(console, results)

        # ---- 6-D: peg-in-hole (issue 14) -------------------------------------------------------
        if cfg.six_d_demos > 0 and cfg.six_d_starts > 0:
            sx = sec.run("six_d", lambda: six_d.measure(cfg.six_d_demos, cfg.six_d_starts,
                                                        cfg.six_d_seed, cfg.workers))
            if sx:
                results["six_d"] = sx
                report.print_six_d(console, results)

        # ---- speed ------------------------------------------------------------------------------
        if specs:
            spec = specs.get("funnel") or next(iter(specs.values()))
            speed: dict = {}
            st = sec.run("speed_steps", lambda: step_rates(spec, "funnel", cfg.speed_steps))
            if st:
                speed.update(st)
            rr_ = sec.run("speed_replays", lambda: replay_rate(spec, "funnel", cfg.speed_replays,
                                                               cfg.workers, cfg.seed))
            if rr_:
                speed["replays"] = rr_
                speed["replays_per_s"] = rr_["replays_per_s"]
            all_demos = [d for s in sets.values() for d in s.demos]
            lt = sec.run("speed_learning", lambda: learning_time(all_demos, cfg.learn_demos))
            if lt:
                speed["learning"] = lt
                speed["learn_s_per_1000_demos"] = lt["s_per_1000_demos"]
            results["speed"] = speed
            report.print_speed(console, results)
    except BaseException:
        parallel.shutdown(terminate=True)
        raise
    parallel.shutdown()
    results["timings_s"]["total"] = round(time.perf_counter() - t_start, 1)
    report.print_headline(console, results)
    report.write(results, out)
    console.print(f"wrote {out / 'report.md'}, {out / 'results.json'} and "
                  f"{len(results['figures'])} figures in {results['timings_s']['total']:.0f} s")
    return results
