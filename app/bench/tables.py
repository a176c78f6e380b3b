"""The bench's tables as data: each ``*_rows`` function turns one section of the results into a
title, headers, rows and a note. The console (rich) and ``report.md`` draw the very same rows
(:mod:`app.bench.report`), so they cannot disagree. The paper's values sit in their own, labelled
columns.
"""

from __future__ import annotations

import math
import os
import platform

import numpy as np

from .config import PAPER

Table = tuple[str, list[str], list[list[str]], str]  # title, headers, rows, note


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


def table1_rows(res: dict) -> Table:
    rows = []
    for setup, row in res["direction_error"].items():
        p = PAPER["direction_error"].get(setup)
        rows.append([setup, str(row["robust"]["n"]), _ms(row["robust"]), _ms(row["paper"]),
                     f"{p['mean']} ± {p['std']}" if p else "not published",
                     f"{row['robust']['expected_axes']}",
                     _pct(row["robust"]["axes_correct"]),
                     _ms(row.get("compliance"))])
    note = ("Direction error [deg] of d over batches of 4 (mean ± sample std), against straight "
            "down (valley, upward funnel) or the funnel's axis (tilted). `robust`: mean direction "
            "of v_f; `Eq. 6`: top eigenvector of the centred Σ_f, as printed. Axis count judged "
            f"with θ threshold {_f(res['theta_threshold_used']['value'], '.2f')} "
            f"({res['theta_threshold_used']['why']}; for the two valley sets this is in-sample, "
            "the noise section judges it on fresh demonstrations). Compliant axes off: one axis "
            "against the direction across the valley, two axes: the plane's normal against the "
            "learned d (the paper: the plane perpendicular to the learned direction), over the "
            "batches with the right count. Paper: human teacher on a KUKA LWR4+.")
    return ("Table I: direction error", ["setup", "batches", "ours, robust [deg]",
                                         "ours, Eq. 6 [deg]", "paper [deg]", "expected axes",
                                         "axis count right (robust)",
                                         "compliant axes off [deg]"], rows, note)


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
            ["threshold (midpoint)", col(t, "threshold"), col(s, "threshold"), str(p["threshold"])],
            ["separable", sep(t), sep(s), "yes"],
            ["batches direct / indirect", f"{len(t['direct'])} / {len(t['indirect'])}",
             f"{len(s['direct'])} / {len(s['indirect'])}" if s else "–", "7 / 7"]]
    note = (f"θ = λc,1/λc,2 (Eq. 7) over batches of {t['batch_size']}. `ours`: each batch holds "
            "both valley sides × both directions along the valley of the start (which sets the "
            "indirect drift); `sides only`: fresh demonstrations batched as the paper prints it, "
            "2 per side, the drift direction left to chance. Figure (ours): "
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
               f"no ({_f(th['min_direct'], '.1f', 'inf')} ≤ {_f(th['max_indirect'], '.1f', 'inf')})")
        rows.append([n] + [_ms(row["setups"][s]["robust"]) for s in setups]
                    + [_pct(row["setups"][s]["robust"]["axes_correct"]) for s in setups] + [sep])
    note = ("Robust estimator; axis count judged with the threshold chosen at batch size 4; the "
            "last column is θ's own calibration at that size (largest indirect < smallest "
            f"direct). Paper: {PAPER['batch_size']}.")
    return ("Batch size", headers, rows, note)


def reproduction_rows(res: dict) -> Table:
    rows = []
    for scene, r in res["reproduction"].items():
        sp = r["spec"]
        for ctrl in ("impedance", "stiff"):
            s = r[ctrl]
            o, m = s["outside"], s["margin"]
            rows.append([scene if ctrl == "impedance" else "",
                         f"{ctrl}" + (f" ({sp['n_compliant_axes']} compliant "
                                      f"{'axis' if sp['n_compliant_axes'] == 1 else 'axes'})"
                                      if ctrl == "impedance" else " (3000 N/m)"),
                         f"{s['success']}/{s['n']} ({_pct(s['success_rate'])})",
                         _f((s["final_error_mm"] or {}).get("median")),
                         _f((s["peak_contact_force_n"] or {}).get("median")),
                         _f((s["peak_contact_force_n"] or {}).get("max")),
                         f"{o['success']}/{o['n']}", f"{m['success']}/{m['n']}"])
    specs = "; ".join(
        f"{scene}: d {r['spec']['direction_error_deg']:.1f}° off, θ "
        f"{_f(r['spec']['theta'], '.1f', 'inf')}, v_des {1e3 * r['spec']['speed']:.0f} mm/s"
        for scene, r in res["reproduction"].items() if "direction_error_deg" in r["spec"])
    note = (f"Specs (first batch of 4): {specs}. "
            "Success = final tip within 6 mm of the goal. Rates over the starts inside the valid "
            "region; outside (beyond 1.5 × the region) and margin starts beside. Final error and "
            "peak contact force over the inside starts. Paper: "
            f"\"{PAPER['reproduction']}\". Map: `{res['figures'].get('reproduction', '')}`.")
    return ("Reproduction: learned impedance against the stiff baseline",
            ["scene", "controller", "inside: success", "final error, median [mm]",
             "peak force, median [N]", "peak force, max [N]", "outside: success",
             "margin: success"], rows, note)


def noise_rows(res: dict) -> Table:
    th = res["noise"].get("theta", {})
    nz = res["noise"]["setups"]
    levels = list(next(iter(nz.values())))
    headers = ["setup"] + [f"{lv}° robust" for lv in levels] + [f"{lv}° Eq. 6" for lv in levels] \
        + ["paper"]
    rows = []
    for s, r in nz.items():
        p = PAPER["direction_error"].get(s)
        rows.append([s] + [_ms(r[lv]["robust"]) for lv in levels]
                    + [_ms(r[lv]["paper"]) for lv in levels]
                    + [f"{p['mean']} ± {p['std']}" if p else "–"])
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
    note = ("Direction error [deg], batches of 4, against the scripted teacher's force-direction "
            "noise (tilt |N(0, σ)| plus a ±σ/3 wander); the paper's column is the human teacher.")
    return ("Teacher noise", headers, rows + rows_acc, note)


def seeds_rows(res: dict) -> Table:
    sd = res["seeds"]
    first = next(iter(sd.values()))
    setups = list(first["direction_error"])
    headers = ["seed"] + [f"{s} robust [deg]" for s in setups] + \
        ["θ min direct / max indirect"]
    rows = []
    main = {"direction_error": res.get("direction_error", {}), "theta": res.get("theta")}
    for seed, r in [(str(res["config"]["seed"]) + " (main)", main)] + list(sd.items()):
        th = r.get("theta")
        rows.append([seed] + [_ms(r["direction_error"].get(s, {}).get("robust")) for s in setups]
                    + ["–" if not th else f"{_f(th['min_direct'], '.1f', 'inf')} / "
                       f"{_f(th['max_indirect'], '.2f', 'inf')}"
                       + ("" if th["separable"] else " OVERLAP")])
    note = ("Table I (robust) and Fig. 5 with fresh demonstrations from other seeds, same protocol "
            "and counts: how much a 7-batch statistic moves from one set of 30 to the next.")
    return ("Repeatability over seeds", headers, rows, note)


def friction_rows(res: dict) -> Table:
    fr = res["friction"]
    mus = [p["mu"] for p in next(iter(fr.values()))["points"]]
    headers = ["scene", "", "α", "tan(α)"] + [f"μ={m:g}" for m in mus]
    rows = []
    for scene, r in fr.items():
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
            rows.append(["", f"  agreement with the outcome, start by start", "", ""]
                        + [_pct(p.get(f"agreement_{key}")) for p in r["points"]])
    note = ("Learned impedance from valid starts; the spec is learned at the default μ and "
            "replayed at each μ. `*`: Eq. 13 with the nominal α predicts sticking (μ ≥ tan α). "
            "The next rows predict each start from α_i, the angle to the normal of the wall below it "
            "of the push of a blocked tool, K d (Eq. 8: x* runs ahead along d), or of the learned "
            "d itself (both a few degrees off straight down), and say how often that prediction "
            "matched the outcome. Figure: "
            f"`{res['figures'].get('friction', '')}`.")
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
    note = f"Measured by {sp.get('source', '?')}; machine: {platform.processor() or platform.machine()}, " \
           f"{os.cpu_count()} cores (shared with other work while measured)."
    return ("Speed", ["", "value", "unit"], rows, note)


def headline_rows(res: dict) -> Table:
    """The few figures worth quoting, each beside the paper's."""
    P = PAPER
    rows = []
    de = res.get("direction_error", {})
    for s, row in de.items():
        p = P["direction_error"].get(s)
        rows.append([f"Table I, {s}: error of d [deg]",
                     f"{_ms(row['robust'])} (robust), {_ms(row['paper'])} (Eq. 6)",
                     f"{p['mean']} ± {p['std']}" if p else "not published"])
    if "seeds" in res and de:
        spans = []
        for s in de:
            ms = [de[s]["robust"]["mean"]] + [r["direction_error"][s]["robust"]["mean"]
                                              for r in res["seeds"].values()]
            ms = [m for m in ms if m is not None]
            if ms:
                spans.append(f"{s} {min(ms):.1f}..{max(ms):.1f}")
        rows.append([f"Table I robust means over {1 + len(res['seeds'])} seeds (min..max) [deg]",
                     ", ".join(spans), ""])
    if "theta" in res:
        t = res["theta"]
        rows.append(["Fig. 5: smallest direct / largest indirect θ / threshold",
                     f"{_f(t['min_direct'], '.1f', 'inf')} / {_f(t['max_indirect'], '.2f', 'inf')}"
                     f" / {_f(t['threshold'], '.1f', 'inf')}"
                     + ("" if t["separable"] else " (OVERLAP)"),
                     f"{P['theta']['min_direct']} / {P['theta']['max_indirect']} / "
                     f"{P['theta']['threshold']}"])
    if "theta_sides_only" in res:
        t = res["theta_sides_only"]
        rows.append(["Fig. 5, batched by side only (the paper's printed protocol)",
                     f"{_f(t['min_direct'], '.1f', 'inf')} / {_f(t['max_indirect'], '.1f', 'inf')}"
                     + (" (separable)" if t["separable"] else " (OVERLAP)"), ""])
    if de:
        acc = [row["robust"]["axes_correct"] for row in de.values()]
        rows.append(["axis count right, batches of 4 (all setups)",
                     _pct(sum(a for a in acc if a is not None) / max(len(acc), 1)),
                     "right on all setups"])
    if "batch_size" in res:
        bs = res["batch_size"]
        for s in ("valley-indirect", "funnel"):
            if all(s in v["setups"] for v in bs.values()):
                rows.append([f"batch size {' → '.join(bs)}: {s} error [deg]",
                             " → ".join(_f(v["setups"][s]["robust"]["mean"]) for v in bs.values()),
                             P["batch_size"] if s == "valley-indirect" else ""])
    for scene, r in res.get("reproduction", {}).items():
        i, st = r["impedance"], r["stiff"]
        rows.append([f"reproduction, {scene}: inside starts reaching the goal",
                     f"impedance {i['success']}/{i['n']}, stiff {st['success']}/{st['n']}; "
                     f"outside: {i['outside']['success']}/{i['outside']['n']} and "
                     f"{st['outside']['success']}/{st['outside']['n']}",
                     "every start through the opening reached the bottom"
                     if scene.startswith("funnel") else ""])
    for scene, r in res.get("friction", {}).items():
        full = [p["mu"] for p in r["points"] if p["success"] == p["n"]]
        agree = [p.get("agreement_push") for p in r["points"]]
        agree = [a for a in agree if a is not None]
        rows.append([f"friction, {scene}: every start succeeds up to μ",
                     (f"{max(full):g}" if full else "none")
                     + (f"; Eq. 13 with K d agrees start by start in "
                        f"{_pct(float(np.mean(agree)))}" if agree else ""),
                     f"Eq. 13: μ < tan({r['alpha_deg']:g}°) = {r['mu_predicted']:.2f}"])
    eq = res.get("noise", {}).get("equivalent_noise_deg", {})
    for s, v in eq.items():
        if s in P["direction_error"]:
            rows.append([f"teacher noise at which {s} reaches the paper's error",
                         "beyond the sweep" if v is None else f"{v:.1f}°",
                         f"error {P['direction_error'][s]['mean']}° with a human teacher"])
    sp = res.get("speed", {})
    if sp:
        rows.append(["simulation + controller / raw mj_step [steps/s]",
                     f"{_f(sp.get('sim_steps_per_s'), ',.0f')} / "
                     f"{_f(sp.get('raw_mj_step_per_s'), ',.0f')}", ""])
        rows.append(["replays per second on all workers / learning per 1,000 demos",
                     f"{_f(sp.get('replays_per_s'), '.1f')} / "
                     f"{_f(sp.get('learn_s_per_1000_demos'), '.3f')} s", ""])
    return ("Headline figures", ["claim", "ours (simulation, scripted teacher)",
                                 "paper (human teacher, LWR4+)"], rows,
            "Details in the sections below.")


SECTIONS = (("theta", theta_rows), ("direction_error", table1_rows),
            ("batch_size", batch_size_rows), ("reproduction", reproduction_rows),
            ("seeds", seeds_rows), ("noise", noise_rows), ("friction", friction_rows),
            ("speed", speed_rows))
