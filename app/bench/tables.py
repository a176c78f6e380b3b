"""The bench's tables as data: each ``*_rows`` function turns one section of the results into a
title, headers, rows and a note. The console (rich) and ``report.md`` draw the very same rows
(:mod:`app.bench.report`), so they cannot disagree. The paper's values sit in their own, labelled
columns. Intervals are 95 %: ``[low, high]`` after a mean is a bootstrap over the batches, after a
rate a Wilson interval (:mod:`app.bench.stats`).
"""

from __future__ import annotations

import math
import os
import platform

import numpy as np

from .config import PAPER
from .friction import scene_entries

Table = tuple[str, list[str], list[list[str]], str]  # title, headers, rows, note
ESTIMATOR_LABELS = (("robust", "robust"), ("uncentred", "uncentred"), ("paper", "Eq. 6"))


def _f(v, fmt: str = ".1f", none: str = "–") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return none
    return format(v, fmt)


def _pct(v) -> str:
    return "–" if v is None else f"{100 * v:.0f}%"


def _ms(d: dict | None) -> str:
    if not d or d.get("mean") is None:
        return "–"
    return f"{d['mean']:.1f} ± {d['std']:.1f}"


def _ci(ci, fmt: str = ".1f") -> str:
    return "" if not ci else f" [{ci[0]:{fmt}}, {ci[1]:{fmt}}]"


def _mci(d: dict | None) -> str:
    """mean [low, high] (no std)."""
    if not d or d.get("mean") is None:
        return "–"
    return f"{d['mean']:.1f}{_ci(d.get('ci95'))}"


def _msci(d: dict | None) -> str:
    """mean ± std [low, high]."""
    if not d or d.get("mean") is None:
        return "–"
    return _ms(d) + _ci(d.get("ci95"))


def _pci(p, ci) -> str:
    """a share as % with its interval in %."""
    if p is None:
        return "–"
    return f"{100 * p:.0f}%" + ("" if not ci else f" [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]")


def _rate(s: dict | None) -> str:
    """k/n (p%) [low, high] of a reproduction summary."""
    if not s or not s.get("n"):
        return "–"
    return f"{s['success']}/{s['n']} " + f"({_pci(s['success_rate'], s.get('ci95'))})"


def _paper_error(setup: str) -> str:
    p = PAPER["direction_error"].get(setup)
    return f"{p['mean']} ± {p['std']}" if p else "not published"


def demonstrations_rows(res: dict) -> Table:
    rows = []
    for setup, d in res["demonstrations"].items():
        lo = d.get("learner") or {}
        modes = {k: v for k, v in (d.get("failure_modes") or {}).items() if k != "None"}
        rows.append([setup, str(d["n"]), f"{d['flagged_failed']}"
                     + (f" ({', '.join(f'{k} {v}' for k, v in sorted(modes.items()))})"
                        if modes else ""),
                     str(d["reached_goal"]), _f(d.get("mean_duration_s")),
                     f"{lo.get('batches', '–')} / {lo.get('refused', '–')}",
                     f"{lo.get('left_out', '–')}: {lo.get('failed_left_out', '–')} of "
                     f"{lo.get('failed', '–')} failed, "
                     f"{lo.get('ok_left_out', '–')} of the others"])
    note = ("Demonstrations by the bench's teacher in the order taught. *failed*: the teacher's "
            "own flag (a failure mode, or the tool ended away from the goal), reported only: a "
            "robot has no such flag, so the learner got every demonstration and left out those "
            "it found unusable itself (no in-contact phase or no sliding found from the force; "
            "`learn(..., skip_unusable=True)`), counted over the batches of 4 in the order "
            "taught. *refused*: batches with nothing usable left.")
    return ("Demonstrations and what the learner left out",
            ["setup", "demos", "failed (teacher's flag)", "reached the goal", "mean length [s]",
             "batches / refused", "left out by the learner"], rows, note)


def contact_rows(res: dict) -> Table:
    rows = []
    for scene, q in res["contact"].items():
        rows.append([scene, ", ".join(q.get("setups", [])), str(q["n_demos"]),
                     f"{_f(q['dropout_fraction'], '.3f')} ({q['n_dropout']}/{q['n_in_contact']})",
                     _f(q["peak_impact_force"]), _f(q["peak_impact_max"]),
                     _f(q["impact_over_push"], ".2f")])
    note = ("Over the bench's own demonstrations (app.bench.contact), by the simulator's contact "
            "flag, which is diagnosis only. *dropout*: in-contact samples whose measured |f| is "
            "below 0.5 N (a tool that touches but reads nothing: bounces); the teacher's release, "
            "its push ramped down before the lift, adds a few honest ones. *peak impact*: the "
            "largest |f| within 0.3 s of the touch, median (and max) over the demonstrations; "
            "*peak/push*: its median ratio to the teacher's push. Issue 11 asked for dropout "
            "at most 5 % and impacts near the push (6-14 N).")
    return ("Contact", ["scene", "setups", "demos", "dropout fraction", "peak impact, median [N]",
                        "peak impact, max [N]", "peak / push"], rows, note)


def table1_rows(res: dict) -> Table:
    rows = []
    for setup, row in res["direction_error"].items():
        r = row["robust"]
        rows.append([setup, f"{r['n']}/{r.get('batches', r['n'])}"]
                    + [_msci(row.get(est)) for est, _l in ESTIMATOR_LABELS]
                    + [_paper_error(setup), f"{r['expected_axes']}",
                       _pci(r["axes_correct"], r.get("axes_correct_ci95")),
                       _ms(row.get("compliance"))])
    thr = res["theta_threshold_used"]
    note = ("Direction error [deg] of d over batches of 4 in the order taught (mean ± sample std "
            "[bootstrap 95 % interval of the mean]), against straight down (valley, upward funnel) "
            "or the funnel's axis (tilted), learned from force and position only. `robust`: mean "
            "direction of v_f; `uncentred`: top eigenvector of the uncentred second moment; "
            "`Eq. 6`: top eigenvector of the centred Σ_f, as printed. *batches*: learned / "
            "taught (the rest refused). Axis count judged with θ threshold "
            f"{_f(thr['value'], '.2f')} ({thr['why']}; in sample for the valley; held out: the "
            "Fig. 5 section). "
            "Compliant axes off: one axis against the direction across the valley, two axes: the "
            "plane's normal against the learned d, over the batches with the right count. Paper: "
            "human teacher on a KUKA LWR4+, 7 batches per setup.")
    return ("Table I: direction error",
            ["setup", "batches", "robust [deg]", "uncentred [deg]", "Eq. 6 as printed [deg]",
             "paper [deg]", "expected axes", "axis count right (robust)",
             "compliant axes off [deg]"], rows, note)


def batchings_rows(res: dict) -> Table:
    bt = res["batchings"]
    setups = list(next(iter(bt.values())))
    rows = []
    for setup in setups:
        for b, by in bt.items():
            r = by[setup]
            rows.append([setup if b == next(iter(bt)) else "", b,
                         f"{r['robust']['n']}/{r['robust']['batches']}"]
                        + [_mci(r[est]) for est, _l in ESTIMATOR_LABELS]
                        + [_pci(r["robust"]["axes_correct"], r["robust"]["axes_correct_ci95"]),
                           _paper_error(setup) if b == "balanced" else ""])
    note = ("The same demonstrations, batched three ways: *taught*: consecutive batches of 4 in "
            "the order taught (every other figure); *balanced*: dealt over the start's group "
            "(valley: side × direction along the valley; funnel: quadrant of the opening), the "
            "paper's protocol, which the operator must plan; *one-sided*: every batch from one "
            "valley side or one funnel quadrant. Mean [bootstrap 95 %] of the direction error "
            "[deg]; axis count right with the Table I threshold [Wilson 95 %].")
    return ("What batching does", ["setup", "batching", "batches"]
            + [f"{lab} [deg]" for _e, lab in ESTIMATOR_LABELS]
            + ["axis count right (robust)", "paper (balanced)"], rows, note)


def segmentation_rows(res: dict) -> Table:
    sg = res["segmentation_comparison"]
    rows = []
    for setup, r in sg["setups"].items():
        ph = r["phases"]
        rows.append([setup, _mci(r["force"]), _mci(r["flag"]),
                     f"{_pct(r['force']['axes_correct'])} / {_pct(r['flag']['axes_correct'])}",
                     f"{_f((ph['start_ms'] or {}).get('median'), '.0f')} / "
                     f"{_f((ph['start_ms'] or {}).get('p90'), '.0f')}",
                     f"{_f((ph['end_ms'] or {}).get('median'), '.0f')} / "
                     f"{_f((ph['end_ms'] or {}).get('p90'), '.0f')}",
                     f"{ph['force_only']} / {ph['flag_only']} / {ph['neither']}"])
    th = sg.get("theta", {})

    def sep(t):
        if not t:
            return "–"
        return (f"{_f(t['min_direct'], '.1f', 'inf')} / {_f(t['max_indirect'], '.1f', 'inf')} "
                f"({'separable' if t['separable'] else 'OVERLAP'}), threshold "
                f"{_f(t['threshold'], '.1f', 'inf')}")
    rows.append(["θ, valley: min direct / max indirect", sep(th.get("force")),
                 sep(th.get("flag")), "", "", "", ""])
    note = ("The same batches (order taught, robust) learned twice: from force and position only "
            "(the bench's figures) and with the simulator's contact flag as the in-contact phase "
            "(a real robot has none). Direction error mean [bootstrap 95 %] [deg]; axis count "
            "right with each view's own in-sample threshold (Fig. 5 rule). Phase start and end: "
            "|force − flag| per demonstration, median / 90th percentile [ms]; last column: "
            "demonstrations with a phase by force only / by the flag only / by neither.")
    return ("Force segmentation against the contact flag",
            ["setup", "force: error [deg]", "flag: error [deg]", "axes right force / flag",
             "phase start Δ [ms]", "phase end Δ [ms]", "phase only force / flag / neither"],
            rows, note)


def theta_rows(res: dict) -> Table:
    t, p = res["theta"], PAPER["theta"]
    s = res.get("theta_sides_only")

    def col(t, key):
        return _f(t[key], ".2f", "inf") if t else "–"

    def sep(t):
        return "–" if not t else ("yes" if t["separable"] else "NO (the sets overlap)")

    rows = [["smallest direct θ", col(t, "min_direct"), col(s, "min_direct"),
             str(p["min_direct"])],
            ["largest indirect θ", col(t, "max_indirect"), col(s, "max_indirect"),
             str(p["max_indirect"])],
            ["threshold", col(t, "threshold"), col(s, "threshold"), str(p["threshold"])],
            ["separable", sep(t), sep(s), "yes"],
            ["batches direct / indirect", f"{len(t['direct'])} / {len(t['indirect'])}",
             f"{len(s['direct'])} / {len(s['indirect'])}" if s else "–", "7 / 7"]]
    if "heldout_accuracy" in t:
        rows.append(["axis count right, in sample (all setups)",
                     _pci(t["insample_accuracy"], t["insample_ci95"]), "", "right on all setups"])
        rows.append([f"axis count right, held out ({t['folds']}-fold)",
                     _pci(t["heldout_accuracy"], t["heldout_ci95"]), "", "not reported"])
        per = t.get("per_setup", {})
        rows.append(["  per setup, held out / in sample",
                     "; ".join(f"{k} {_pct(v['heldout'])} / {_pct(v['insample'])}"
                               for k, v in per.items()), "", ""])
        rows.append(["  the folds' thresholds",
                     ", ".join(_f(v, ".1f") for v in t["thresholds"]), "", ""])
    note = (f"θ = λc,1/λc,2 (Eq. 7) over batches of {t['batch_size']} in the order taught, "
            "learned from force and position only. Threshold: the paper's midpoint when the sets "
            "separate, else the threshold that counts the most valley batches right "
            "(app.bench.theta). "
            "`sides only`: the same demonstrations balanced over the valley's sides only, as the "
            "paper prints its protocol. *In sample*: every batch judged with the threshold chosen "
            "on all valley batches; *held out*: batches of all four setups dealt into folds "
            "(stratified by setup), each fold judged with the threshold chosen on the other folds' "
            "valley batches [Wilson 95 %]. Funnel batches never train. Figure: "
            f"`{res['figures'].get('theta', 'fig5_theta.png')}`.")
    return ("Fig. 5: θ, valley direct against indirect",
            ["", "ours", "ours, sides only", "paper"], rows, note)


def batch_size_rows(res: dict) -> Table:
    bs = res["batch_size"]
    setups = list(next(iter(bs.values()))["setups"])
    headers = ["batch size"] + [f"{s} err [deg]" for s in setups] + \
        [f"{s} axes right" for s in setups] + ["θ separable"]
    rows = []
    for n, row in bs.items():
        th = row.get("theta", {})
        sep = ("–" if "separable" not in th else
               f"{'yes' if th['separable'] else 'no'} ({_f(th['max_indirect'], '.1f', 'inf')} < "
               f"{_f(th['min_direct'], '.1f', 'inf')})" if th['separable'] else
               f"no ({_f(th['min_direct'], '.1f', 'inf')} ≤ "
               f"{_f(th['max_indirect'], '.1f', 'inf')})")
        rows.append([n] + [_mci(row["setups"][s]["robust"]) for s in setups]
                    + [_pct(row["setups"][s]["robust"]["axes_correct"]) for s in setups] + [sep])
    note = ("Robust estimator, batches in the order taught, mean [bootstrap 95 %]; axis count "
            "judged with the threshold chosen at batch size 4; the last column is θ's own "
            "calibration at that size (largest indirect < smallest direct). Paper: "
            f"{PAPER['batch_size']}.")
    return ("Batch size", headers, rows, note)


def reproduction_rows(res: dict) -> Table:
    rows = []
    label = {"impedance": None, "isotropic": " (500 N/m · I)", "stiff": " (3000 N/m · I)"}
    for scene, r in res["reproduction"].items():
        sp = r["spec"]
        for ctrl in ("impedance", "isotropic", "stiff"):
            if ctrl not in r:
                continue
            s = r[ctrl]
            name = (f"learned ({sp['n_compliant_axes']} compliant "
                    f"{'axis' if sp['n_compliant_axes'] == 1 else 'axes'})"
                    if ctrl == "impedance" else ctrl + label[ctrl])
            rows.append([scene if ctrl == "impedance" else "", name, _rate(s),
                         _f((s["final_error_mm"] or {}).get("median")),
                         _f((s["peak_contact_force_n"] or {}).get("median")),
                         _f((s["peak_contact_force_n"] or {}).get("max")),
                         _rate(s.get("margin")), _rate(s.get("outside")),
                         "–" if not s.get("far") else f"{s['far']['success']}/{s['far']['n']}"])
    specs = "; ".join(
        f"{scene}: batch {r['spec'].get('batch_index', 0) + 1}, learned from "
        f"{len(r['spec'].get('learned_from', r['spec']['demonstrations']))} of 4, d "
        f"{r['spec']['direction_error_deg']:.1f}° off, θ {_f(r['spec']['theta'], '.1f', 'inf')}, "
        f"v_des {1e3 * r['spec']['speed']:.0f} mm/s"
        + (f", {len(r['spec']['warnings'])} warning(s)" if r["spec"].get("warnings") else "")
        for scene, r in res["reproduction"].items() if "direction_error_deg" in r["spec"])
    note = (f"Specs (the first batch of 4 in the order taught that the learner accepts): {specs}. "
            "All three controllers follow the same x*(t) along the learned d with the same "
            "stopping rule; *isotropic*: K = 500 N/m in every direction (the learned stiffness "
            "scale, no compliant axis chosen). Success = final tip within 6 mm of the goal, "
            "k/n (rate [Wilson 95 %]). *inside*: starts in the valid region (the rates of "
            "results.json); *margin*: over the opening outside the valid region; *outside*: "
            "the opening missed by 0-8 mm (the tool lands on the rim itself); *far*: further out. "
            "Final error and peak contact force over the inside starts. Paper: "
            f"\"{PAPER['reproduction']}\". Map: `{res['figures'].get('reproduction', '')}`.")
    return ("Reproduction: learned impedance against an isotropic and a stiff baseline",
            ["scene", "controller", "inside: success", "final error, median [mm]",
             "peak force, median [N]", "peak force, max [N]", "margin: success",
             "outside (0-8 mm beyond the rim): success", "far: success"], rows, note)


def spec_spread_rows(res: dict) -> Table:
    rows = []
    for scene, r in res["reproduction_by_batch"].items():
        per = "; ".join(
            f"#{sp['batch_index'] + 1}: {sp['direction_error_deg']:.0f}°, "
            f"{sp['n_compliant_axes']} ax, {sp['success']['impedance']}/"
            f"{sp['success']['isotropic']}/"
            f"{sp['success']['stiff']} of {sp['n']}" for sp in r["specs"])
        rows.append([scene, str(len(r["specs"]))]
                    + [_rate(r[c]) for c in ("impedance", "isotropic", "stiff")] + [per])
    note = ("The specs of the first taught batches the learner accepts, each replayed by the three "
            "controllers from the same seeded inside starts: how much the reproduction depends on "
            "which batch taught it. Per batch: its d's error, its axis count, and the starts "
            "reached by learned / isotropic / stiff. The Wilson interval counts spec × start "
            "pairs as independent, which they are not quite: a lower bound of the uncertainty.")
    return ("Reproduction, batch by batch", ["scene", "specs", "learned", "isotropic", "stiff",
                                             "per batch"], rows, note)


def warnings_rows(res: dict) -> Table:
    wn = res["warnings"]
    rows = []

    def kinds(r):
        return ", ".join(f"{k} {v}" for k, v in sorted(r["kinds"].items(), key=lambda kv: -kv[1]))

    def line(label, r, extra=""):
        return [label, f"{r['batches']}" + (f" ({r['refused']} refused)" if r["refused"] else ""),
                f"{r['said_so']}", kinds(r) or "–",
                f"{r['wrong_warned']} of {r['wrong']}", f"{r['right_warned']} of {r['right']}",
                extra]
    for setup, r in wn.items():
        if setup == "aim_goal":
            continue
        rows.append(line(setup, r))
    for setup, pair in wn.get("aim_goal", {}).items():
        for aim, label in (("aim_goal", "aiming at the goal"),
                           ("aim_goal_strict", "aiming at the goal, strict"),
                           ("aim_direction", "control")):
            r = pair.get(aim)
            if r:
                err = r.get("errors") or []
                rows.append(line(f"{setup}, scripted, {label}", r,
                                 f"error {np.mean(err):.0f}° (max {np.max(err):.0f}°), "
                                 f"{r['pointing_away']} pointing away" if err else ""))
    note = ("The learner's own warnings (`LearnedSpec.warnings`, from positions and forces only) "
            "over the batches of 4 in the order taught, robust estimator. *refused or warned*: "
            "batches the learner refused (nothing usable left) or that got at least one warning "
            "other than a demonstration left out; kinds: batches per kind. "
            "Scored afterwards against the truth: *wrong* = more than 15° off, *right* = less "
            "than 10°. The last rows: the scripted teacher pushing straight at the goal instead "
            "of along the task direction (no compliance shows), learned as the bench learns and "
            "*strict* (`comply learn`'s default: no demonstration left out, every one learned "
            "from with a warning), and the same teacher with the same seeds pushing along the "
            "task direction.")
    return ("Sanity checks: the learner's warnings",
            ["set", "batches", "refused or warned", "kinds (batches)", "wrong specs warned",
             "right specs warned", ""], rows, note)


def noise_rows(res: dict) -> Table:
    th = res["noise"].get("theta", {})
    nz = res["noise"]["setups"]
    levels = list(next(iter(nz.values())))
    headers = ["setup"] + [f"{lv}° robust" for lv in levels] + [f"{lv}° Eq. 6" for lv in levels] \
        + ["paper"]
    rows = []
    for s, r in nz.items():
        rows.append([s] + [_mci(r[lv]["robust"]) for lv in levels]
                    + [_mci(r[lv]["paper"]) for lv in levels] + [_paper_error(s)])
    rows_acc = []
    for s, r in nz.items():
        rows_acc.append([f"{s}: axes right"] + [_pct(r[lv]["robust"]["axes_correct"])
                                                for lv in levels] + [""] * len(levels) + [""])
    if th:
        def sep(lv):
            t = th.get(lv)
            if not t:
                return "–"
            return (f"{'yes' if t['separable'] else 'NO'}: {_f(t['max_indirect'], '.0f', 'inf')}"
                    f" vs {_f(t['min_direct'], '.0f', 'inf')}")
        rows_acc.append(["θ separable (max indirect vs min direct)"] + [sep(lv) for lv in levels]
                        + [""] * len(levels) + ["yes: 5.4 vs 11.4"])
    eq = res["noise"].get("equivalent_noise_deg", {})
    if eq:
        def fmt(s):
            if s not in PAPER["direction_error"]:
                return "no paper value"
            return "beyond the sweep" if eq.get(s) is None else f"{eq[s]:.1f}°"
        rows_acc.append(["noise at which robust reaches the paper's mean"]
                        + [", ".join(f"{s}: {fmt(s)}" for s in nz)] + [""] * (2 * len(levels) - 1)
                        + [""])
    who = res.get("teacher", "scripted")
    what = ("RMS of the human-like teacher's aim error" if who == "human" else
            "the scripted teacher's force-direction noise (tilt |N(0, σ)| plus a ±σ/3 wander)")
    note = (f"Direction error [deg], mean [bootstrap 95 %], batches of 4 in the order taught, "
            f"against {what}; the paper's column is its human teacher.")
    return ("Teacher noise", headers, rows + rows_acc, note)


def seeds_rows(res: dict) -> Table:
    sd = res["seeds"]
    first = next(iter(sd.values()))
    setups = list(first["direction_error"])
    headers = ["seed", "demos per setup"] + [f"{s} robust [deg]" for s in setups] + \
        ["θ min direct / max indirect"]
    rows = []
    main = {"direction_error": res.get("direction_error", {}), "theta": res.get("theta")}
    cfg = res["config"]
    for seed, r, n in ([(str(cfg["seed"]) + " (main)", main, cfg["n_demos"])]
                       + [(k, v, cfg.get("seed_demos", cfg["n_demos"])) for k, v in sd.items()]):
        th = r.get("theta")
        rows.append([seed, str(n)]
                    + [_mci(r["direction_error"].get(s, {}).get("robust")) for s in setups]
                    + ["–" if not th else f"{_f(th['min_direct'], '.1f', 'inf')} / "
                       f"{_f(th['max_indirect'], '.2f', 'inf')}"
                       + ("" if th["separable"] else " OVERLAP")])
    note = ("Table I (robust, mean [bootstrap 95 %]) and Fig. 5 with fresh demonstrations from "
            "other seeds, same protocol: how much a statistic moves from one set to the next.")
    return ("Repeatability over seeds", headers, rows, note)


def friction_rows(res: dict) -> Table:
    fr = res["friction"]
    scenes = scene_entries(fr)
    mus = [p["mu"] for p in next(iter(scenes.values()))["points"]]
    headers = ["scene", "", "α", "tan(α)"] + [f"μ={m:g}" for m in mus]
    rows = []
    for scene, r in scenes.items():
        rows.append([scene, "measured: reached the goal", f"{r['alpha_deg']:g}°",
                     f"{r['mu_predicted']:.2f}"]
                    + [f"{p['success']}/{p['n']}" + ("" if p["predicted_slides"] else "*")
                       for p in r["points"]])
        for key, label in (("push", "push K d"), ("learned_d", "learned d")):
            a = r.get(f"alpha_{key}_deg") or [r["alpha_deg"]]
            rows.append(["", f"Eq. 13 with the {label}: predicted",
                         f"{min(a):.0f}..{max(a):.0f}°",
                         f"{np.tan(np.deg2rad(min(a))):.2f}..{np.tan(np.deg2rad(max(a))):.2f}"]
                        + [_pct(p.get(f"predicted_rate_{key}")) for p in r["points"]])
            rows.append(["", "  agreement with the outcome, start by start", "", ""]
                        + [_pct(p.get(f"agreement_{key}")) for p in r["points"]])
    note = ("Learned impedance from valid starts; the spec is learned at the default μ = 0.25 and "
            "replayed at each μ. `*`: Eq. 13 with the nominal α predicts sticking (μ ≥ tan α). "
            "The next rows predict each start from α_i, the angle to the normal of the wall below "
            "it of the push of a blocked tool, K d (Eq. 8: x* runs ahead along d), or of the "
            "learned d itself, and say how often that prediction matched the outcome. Over every "
            "scene, μ and start, Eq. 13 with K d agrees in "
            f"{_pci(fr.get('eq13_agreement'), fr.get('eq13_ci95'))} of "
            f"{fr.get('replays', '?')} replays. Figure: `{res['figures'].get('friction', '')}`.")
    return ("Friction (Eq. 13)", headers, rows, note)


def speed_rows(res: dict) -> Table:
    sp = res["speed"]
    rows = [["simulation + controller", _f(sp.get("sim_steps_per_s"), ",.0f"), "steps/s"],
            ["raw mj_step (same model, same run)", _f(sp.get("raw_mj_step_per_s"), ",.0f"),
             "steps/s"],
            ["slowdown: raw / (simulation + controller)", _f(sp.get("slowdown"), ".2f")
             + (f" ({sp['ratio_min']:.2f}..{sp['ratio_max']:.2f})" if "ratio_min" in sp else ""),
             "×"],
            ["real-time factor (1 kHz physics)", _f(sp.get("realtime_factor"), ".1f"), "×"]]
    if "replays" in sp:
        r = sp["replays"]
        rows.append([f"replays on {r['workers']} workers", _f(r["replays_per_s"], ".2f"),
                     "replays/s"])
        rows.append(["simulated time per wall second", _f(r["simulated_s_per_wall_s"], ".1f"),
                     "s/s"])
    if "learning" in sp:
        rows.append(["learning (batches of 4)", _f(sp["learn_s_per_1000_demos"], ".3f"),
                     "s per 1,000 demonstrations"])
    load = res.get("meta", {}).get("load_average")
    note = (f"Measured by {sp.get('source', '?')}; machine: "
            f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
            + (f", load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} at the end"
               if load else "") + " (shared with other work while measured).")
    return ("Speed", ["", "value", "unit"], rows, note)


def _thetas(values) -> str:
    return ", ".join(_f(v, ".1f", "inf") for v in sorted(
        math.inf if v is None else v for v in values))


def six_d_learn_rows(res: dict) -> Table:
    sd = res["six_d"]
    lp = sd["learn"]
    b, a = lp["batches"], lp["all"]
    rows = [[f"batches of {lp['batch_size']} ({b['n']})", _msci(b["direction_error_deg"]),
             "2 in " + _rate(b["translational_two_axes"]),
             _msci(b["plane_error_deg"]),
             "2 in " + _rate(b["rotational_two_axes"]), _msci(b["rotational_plane_error_deg"]),
             _thetas(b["theta_r"]), f"none in {b['no_rotational_direction']}/{b['n']}"],
            [f"all {a['n_demos']}", _f(a["d"]), str(a["n"]), _f(a["plane"]), str(a["n_rot"]),
             _f(a["plane_rot"]), _thetas([a["theta_rot"]]),
             "none" if a["d_rot"] else "one (wrong: the task has none)"]]
    note = (f"Scene {sd['scene']}: {sd['n_demos']} demonstrations by the {sd['teacher']}, "
            f"starts tilted up to {sd['teacher_tilt_max_deg']:g}° (seed {sd['seed']}; "
            f"{sd['reached_bottom']} reached the bottom), learned with `dof=6` from force, "
            "torque, position and orientation (force segmentation). Truth: d = -z, translational "
            "and rotational compliant axes both the horizontal plane, no rotational direction. "
            "Errors mean ± std [bootstrap 95 %] over the batches, axis counts k/n [Wilson 95 %]; "
            "θ_r the rotational θ of each batch (two rotational axes below the threshold 8.4).")
    return ("6-D, peg-in-hole: what the learner found (issue 14)",
            ["set", "error of d [deg]", "translational axes", "plane error [deg]",
             "rotational axes", "rotational plane error [deg]", "θ_r",
             "rotational direction"], rows, note)


def six_d_replay_rows(res: dict) -> Table:
    sd = res["six_d"]
    rows = []
    for key, c in sd["controllers"].items():
        tl = c.get("tilt_left_deg")
        rows.append([c["label"], _rate(c["went_in"]),
                     f"{c['distance_mm']['min']:.1f}-{c['distance_mm']['max']:.1f}",
                     f"{c['peak_force_n']['mean']:.1f} (max {c['peak_force_n']['max']:.1f})",
                     f"{c['peak_torque_nm']['mean']:.2f} (max {c['peak_torque_nm']['max']:.2f})",
                     "–" if not tl else f"{tl['mean']:.1f} ± {tl['std']:.1f}",
                     f"{c['simulated_s']:.0f} / {c['wall_s']:.0f}"])
    lo, hi = sd["replay_tilt_deg"]
    note = (f"The 3-D and 6-D specs learned from all {sd['n_demos']} demonstrations, replayed "
            f"from {sd['n_starts']} starts over the hole tilted {lo:g}-{hi:g}° about random "
            "horizontal axes, the same starts for every controller. *went in*: the peg's tip "
            "within 3 mm of the hole's floor centre, k/n (rate [Wilson 95 %]); peak contact "
            "force and peak torque about the tip (tared wrist sensor) mean (max) over the "
            "starts; tilt left at the end mean ± std. *3-D spec, stiff wrist*: the 3-D spec's "
            "orientation hold at the start's tilt; *uniformly soft wrist*: its translation with "
            "2 N·m/rad about every axis. Wall time on a shared machine.")
    return ("6-D, peg-in-hole: tilted starts, three wrists (issue 14)",
            ["controller", "went in", "tip to goal at the end [mm]", "peak contact force [N]",
             "peak torque about the tip [N·m]", "tilt left [deg]", "simulated / wall [s]"],
            rows, note)


def headline_rows(res: dict) -> Table:
    """The few figures worth quoting, each beside the paper's."""
    P = PAPER
    rows = []
    de = res.get("direction_error", {})
    for s, row in de.items():
        rows.append([f"Table I, {s}: error of d [deg], robust / uncentred / Eq. 6",
                     " / ".join(_mci(row.get(e)) for e, _l in ESTIMATOR_LABELS),
                     _paper_error(s)])
    bt = res.get("batchings")
    if bt:
        for s in ("valley-direct", "valley-indirect", "funnel"):
            if all(s in v for v in bt.values()):
                rows.append([f"{s}, robust: taught / balanced / one-sided batches [deg]",
                             " / ".join(_mci(bt[b][s]["robust"]) for b in bt), ""])
    sg = res.get("segmentation_comparison")
    if sg:
        rows.append(["robust error, force segmentation / contact flag [deg]",
                     "; ".join(f"{s} {_f(r['force']['mean'])} / {_f(r['flag']['mean'])}"
                               for s, r in sg["setups"].items()), ""])
    if "theta" in res:
        t = res["theta"]
        rows.append(["Fig. 5: smallest direct / largest indirect θ / threshold",
                     f"{_f(t['min_direct'], '.1f', 'inf')} / {_f(t['max_indirect'], '.2f', 'inf')}"
                     f" / {_f(t['threshold'], '.1f', 'inf')}"
                     + ("" if t["separable"] else " (OVERLAP)"),
                     f"{P['theta']['min_direct']} / {P['theta']['max_indirect']} / "
                     f"{P['theta']['threshold']}"])
        if "heldout_accuracy" in t:
            rows.append([f"axis count right, all setups: in sample / held out ({t['folds']}-fold)",
                         f"{_pci(t['insample_accuracy'], t['insample_ci95'])} / "
                         f"{_pci(t['heldout_accuracy'], t['heldout_ci95'])}",
                         "right on all setups (in sample)"])
    for scene, r in res.get("baselines", {}).items():
        o = res["reproduction"][scene]
        rows.append([f"reproduction, {scene}, inside: learned / isotropic / stiff",
                     " / ".join(_rate(r[c]) for c in ("impedance", "isotropic", "stiff")),
                     "every start through the opening reached the bottom"
                     if scene.startswith("funnel") else ""])
        rows.append([f"reproduction, {scene}, 0-8 mm beyond the rim: learned / isotropic / stiff",
                     " / ".join(_rate(o[c].get("outside")) for c in ("impedance", "isotropic",
                                                                     "stiff")), ""])
    for scene, r in res.get("reproduction_by_batch", {}).items():
        rows.append([f"reproduction, {scene}, specs of the first {len(r['specs'])} batches × "
                     f"{r['specs'][0]['n'] if r['specs'] else 0} inside starts: learned / "
                     "isotropic / stiff",
                     " / ".join(_rate(r[c]) for c in ("impedance", "isotropic", "stiff")), ""])
    fr = res.get("friction")
    if fr and fr.get("eq13_agreement") is not None:
        rows.append([f"friction μ {min(fr['mu']):g}..{max(fr['mu']):g}: outcomes Eq. 13 (push K d)"
                     " predicts", f"{_pci(fr['eq13_agreement'], fr['eq13_ci95'])} of "
                     f"{fr['replays']} replays", "Eq. 13: slides while tan(α) > μ"])
    for scene, q in res.get("contact", {}).items():
        rows.append([f"contact, {scene}: dropout / peak impact, median [N]",
                     f"{_f(q['dropout_fraction'], '.3f')} / {_f(q['peak_impact_force'])}", ""])
    dm = res.get("demonstrations", {})
    if dm:
        failed = sum(v["flagged_failed"] for v in dm.values())
        n = sum(v["n"] for v in dm.values())
        gone = sum((v.get("learner") or {}).get("left_out", 0) for v in dm.values())
        gone_f = sum((v.get("learner") or {}).get("failed_left_out", 0) for v in dm.values())
        rows.append(["failed demonstrations (teacher's flag) / left out by the learner",
                     f"{failed} of {n} / {gone} ({gone_f} of them failed)", ""])
    ag = res.get("warnings", {}).get("aim_goal", {})
    for s, pair in ag.items():
        g, gs, c = pair.get("aim_goal"), pair.get("aim_goal_strict"), pair.get("aim_direction")
        if g and gs and c:
            rows.append([f"sanity, {s}, teacher aiming at the goal: batches refused or warned "
                         "(wrong), bench / strict / control",
                         f"{g['said_so']}/{g['batches']} ({g['wrong']}) / "
                         f"{gs['said_so']}/{gs['batches']} ({gs['wrong']}) / "
                         f"{c['said_so']}/{c['batches']} ({c['wrong']})", ""])
    eq = res.get("noise", {}).get("equivalent_noise_deg", {})
    for s, v in eq.items():
        if s in P["direction_error"]:
            rows.append([f"teacher aim error at which {s} reaches the paper's error",
                         "beyond the sweep" if v is None else f"{v:.1f}°",
                         f"error {P['direction_error'][s]['mean']}° with a human teacher"])
    sd = res.get("six_d")
    if sd and "controllers" in sd:
        c = sd["controllers"]
        rows.append([f"6-D peg-in-hole, {sd['n_starts']} starts tilted "
                     f"{sd['replay_tilt_deg'][0]:g}-{sd['replay_tilt_deg'][1]:g}°, went in: "
                     "learned 6-D / 3-D stiff wrist / uniformly soft wrist",
                     " / ".join(_rate(c[k]["went_in"]) for k in
                                ("learned_6d", "3d_stiff_wrist", "soft_wrist") if k in c),
                     "not in the paper (rotation is its future work)"])
        b = sd["learn"]["batches"]
        rows.append(["6-D learn, batches of 4: error of d / rotational plane error [deg]; "
                     "2 rotational axes",
                     f"{_mci(b['direction_error_deg'])} / "
                     f"{_mci(b['rotational_plane_error_deg'])}; "
                     f"{b['rotational_two_axes']['success']}/{b['n']}", ""])
    sp = res.get("speed", {})
    if sp:
        rows.append(["simulation + controller / raw mj_step [steps/s]",
                     f"{_f(sp.get('sim_steps_per_s'), ',.0f')} / "
                     f"{_f(sp.get('raw_mj_step_per_s'), ',.0f')}", ""])
        rows.append(["replays per second on all workers / learning per 1,000 demos",
                     f"{_f(sp.get('replays_per_s'), '.1f')} / "
                     f"{_f(sp.get('learn_s_per_1000_demos'), '.3f')} s", ""])
    who = res.get("teacher", "scripted")
    return ("Headline figures", ["claim", f"ours (simulation, {who} teacher, force segmentation)",
                                 "paper (human teacher, LWR4+)"], rows,
            "Means with bootstrap 95 % intervals over batches, rates with Wilson 95 % intervals. "
            "Details in the sections below.")


SECTIONS = (("demonstrations", demonstrations_rows), ("contact", contact_rows),
            ("theta", theta_rows), ("direction_error", table1_rows),
            ("batchings", batchings_rows), ("segmentation_comparison", segmentation_rows),
            ("warnings", warnings_rows), ("batch_size", batch_size_rows),
            ("reproduction", reproduction_rows), ("reproduction_by_batch", spec_spread_rows),
            ("seeds", seeds_rows), ("noise", noise_rows),
            ("friction", friction_rows), ("six_d", six_d_learn_rows),
            ("six_d", six_d_replay_rows), ("speed", speed_rows))
