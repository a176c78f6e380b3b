"""The bench's 6-D section (issues 14, 24): ``blade-in-slot`` taught tilted by the human-like
teacher, learned with ``dof=6``, the learned wrist and uniform ones replayed from the same tilted
starts (``results.json`` ``six_d``, :func:`app.bench.six_d.measure.measure`).
``python -m app.bench.six_d`` draws the same two tables and the seeds' table.
"""

from __future__ import annotations

import math
from typing import TypedDict

from learner.spec6 import DEFAULT_ROTATIONAL_THETA_THRESHOLD

from .. import cells
from ..context import Context
from ..section import Row, Section, Table
from .measure import measure


class SixDPart(TypedDict):
    #: header (scene, seed, n_demos, teacher "human", ...), "discarded", "learn": learn_part,
    #: "controllers": {learned_6d|3d_stiff_wrist|soft_wrist|soft_wrist_0_5|soft_wrist_0_1:
    #: replay summary}, and the went-in rates "learned", "stiff_wrist", "soft_wrist_2",
    #: "soft_wrist_0_5", "soft_wrist_0_1" ({success_rate, success, n, ci95, label})
    six_d: dict


def run(ctx: Context) -> SixDPart | None:
    cfg = ctx.cfg
    if cfg.six_d_demos <= 0 or cfg.six_d_starts <= 0:
        return None
    sx = ctx.step("six_d", lambda: measure(cfg.six_d_demos, cfg.six_d_starts, cfg.six_d_seed,
                                           ctx.engine))
    return {"six_d": sx} if sx else None


def _theta_cell(values) -> str:
    return ", ".join(cells.num(v, ".1f", "inf") for v in sorted(
        math.inf if v is None else v for v in values))


def _axes_word(n: int) -> str:
    return "the axis" if n == 1 else "the plane"


def learn_rows(res) -> Table:
    sd = res["six_d"]
    lp = sd["learn"]
    b, a = lp["batches"], lp["all"]
    n_rot = lp.get("expected_rotational_compliant_axes", 2)
    right = b.get("rotational_axes_right", b["rotational_two_axes"])
    err = b.get("rotational_axis_error_deg", b["rotational_plane_error_deg"])
    rows = [[f"batches of {lp['batch_size']} ({b['n']})",
             cells.mean_sd_ci(b["direction_error_deg"]),
             "2 in " + cells.rate(b["translational_two_axes"]),
             cells.mean_sd_ci(b["plane_error_deg"]),
             f"{n_rot} in " + cells.rate(right), cells.mean_sd_ci(err),
             _theta_cell(b["theta_r"]), f"none in {b['no_rotational_direction']}/{b['n']}"],
            [f"all {a['n_demos']}", cells.num(a["d"]), str(a["n"]), cells.num(a["plane"]),
             str(a["n_rot"]), cells.num(a.get("rot_error", a["plane_rot"])),
             _theta_cell([a["theta_rot"]]),
             "none" if a["d_rot"] else "one (wrong: the task has none)"]]
    left = sd.get("discarded")
    kept = ("" if left is None else
            f" The learner's ends check named {len(left)} that ended short of the others "
            f"({', '.join(left) or 'none'}); left out, as its warning says, before learning.")
    note = (f"Scene {sd['scene']}: {sd['n_demos']} demonstrations by the "
            f"{sd.get('teacher_detail', sd['teacher'])}, starts tilted up to "
            f"{sd['teacher_tilt_max_deg']:g}° (seed {sd['seed']}; {sd['reached_bottom']} "
            f"reached the bottom).{kept} Learned with `dof=6` from force, torque, position "
            "and orientation (force segmentation). Truth: d = -z, two translational compliant "
            f"axes in the horizontal plane, {n_rot} rotational compliant "
            f"{'axis' if n_rot == 1 else 'axes'}, no rotational direction. Errors mean ± std "
            "[bootstrap 95 %] over the batches (the rotational error: of "
            f"{_axes_word(n_rot)}, batches with {n_rot}), axis counts k/n [Wilson 95 %]; θ_r "
            f"the rotational θ of each batch (one rotational axis above the threshold "
            f"{DEFAULT_ROTATIONAL_THETA_THRESHOLD:g}).")
    return Table(f"6-D, {sd['scene']}: what the learner found (issues 14, 24)",
                 ["set", "error of d [deg]", "translational axes", "plane error [deg]",
                  "rotational axes", "rotational axis or plane error [deg]", "θ_r",
                  "rotational direction"], rows, note)


def replay_rows(res) -> Table:
    sd = res["six_d"]
    rows = []
    for key, c in sd["controllers"].items():
        tl = c.get("tilt_left_deg")
        rows.append([c["label"], cells.rate(c["went_in"]),
                     f"{c['distance_mm']['min']:.1f}-{c['distance_mm']['max']:.1f}",
                     f"{c['peak_force_n']['mean']:.1f} (max {c['peak_force_n']['max']:.1f})",
                     f"{c['peak_torque_nm']['mean']:.2f} (max {c['peak_torque_nm']['max']:.2f})",
                     "–" if not tl else f"{tl['mean']:.1f} ± {tl['std']:.1f}",
                     f"{c['simulated_s']:.0f} / {c['wall_s']:.0f}"])
    lo, hi = sd["replay_tilt_deg"]
    n_from = sd.get("n_kept", sd["n_demos"])
    about = ("about the slot's length (either way)" if sd["scene"] == "blade-in-slot"
             else "about random horizontal axes")
    note = (f"The 3-D and 6-D specs learned from {n_from} demonstrations, replayed from "
            f"{sd['n_starts']} starts over the opening tilted {lo:g}-{hi:g}° {about}, the same "
            "starts for every controller. *went in*: the tool's tip within 3 mm of the floor's "
            "centre, k/n (rate [Wilson 95 %]); peak contact force and peak torque about the tip "
            "(tared wrist sensor) mean (max) over the starts; tilt left at the end mean ± std. "
            "*3-D spec, stiff wrist*: the 3-D spec's orientation hold (60 N·m/rad) at the "
            "start's tilt; *uniformly soft wrist*: the 3-D spec's translation with the same "
            "rotational stiffness about every axis. Wall time on a shared machine.")
    return Table(f"6-D, {sd['scene']}: tilted starts, the learned wrist and uniform ones "
                 "(issues 14, 24)",
                 ["controller", "went in", "tip to goal at the end [mm]",
                  "peak contact force [N]", "peak torque about the tip [N·m]", "tilt left [deg]",
                  "simulated / wall [s]"], rows, note)


def seeds_rows(runs: dict) -> Table:
    """The measurement for several seeds (``python -m app.bench.six_d --only seeds``): ``runs``
    maps each seed to its ``six_d`` part."""
    from .measure import SUMMARY_KEYS

    rows = []
    for seed, sd in runs.items():
        a = sd["learn"]["all"]
        rows.append([str(seed), f"{sd['reached_bottom']}/{sd['n_demos']}",
                     str(len(sd["discarded"])), str(a["n"]), str(a["n_rot"]),
                     cells.num(a["d"])] + [cells.rate(sd[k]) for k in SUMMARY_KEYS])
    some = next(iter(runs.values()))
    note = (f"{some['scene']}, {some['n_demos']} demonstrations by the human-like teacher per "
            f"seed, {some['n_starts']} tilted replay starts (seed + 1); the columns as in the "
            "two tables above, for the spec learned from the demonstrations kept.")
    return Table(f"6-D, {some['scene']}: over seeds", ["seed", "reached the bottom",
                 "left out", "translational axes", "rotational axes", "error of d [deg]"]
                 + [sd_label for sd_label in SUMMARY_KEYS], rows, note)


def _replay_table(res) -> Table | None:
    return replay_rows(res) if "controllers" in res["six_d"] else None


def headline(res) -> list[Row]:
    sd = res.get("six_d")
    if not sd or "controllers" not in sd:
        return []
    c, b = sd["controllers"], sd["learn"]["batches"]
    keys = ("learned_6d", "soft_wrist_0_5", "soft_wrist_0_1", "3d_stiff_wrist")
    right = b.get("rotational_axes_right", b["rotational_two_axes"])
    err = b.get("rotational_axis_error_deg", b["rotational_plane_error_deg"])
    return [[f"6-D {sd['scene']}, {sd['teacher']} teacher, {sd['n_starts']} starts tilted "
             f"{sd['replay_tilt_deg'][0]:g}-{sd['replay_tilt_deg'][1]:g}°, went in: "
             "learned 6-D / uniformly soft 0.5 / 0.1 N·m/rad / 3-D stiff wrist",
             " / ".join(cells.rate(c[k]["went_in"]) for k in keys if k in c),
             "not in the paper (rotation is its future work)"],
            ["6-D learn, batches of 4: error of d / rotational axis error [deg]; "
             "rotational axes right",
             f"{cells.mean_ci(b['direction_error_deg'])} / {cells.mean_ci(err)}; "
             f"{right['success']}/{b['n']}", ""]]


SECTION = Section("six_d", run, (learn_rows, _replay_table), headline)
