"""Sanity checks of a learned spec: when the data say the result is doubtful (spec ``warnings``).

A real robot has no ground truth, so every check here reads only what the learner has: the
in-contact positions and forces, the Eq. 1-3 vectors and the learned d and v_des. Each check
returns plain sentences (empty when nothing is wrong); :func:`batch_checks` runs them all and
sorts them into the spec's ``warnings`` (the spec is doubtful: what issue 19 measured to go with
reproductions that fail) and ``notes`` (true of the data, but the specs it was true of did not
fail: a demonstration that ended short, a one-sided batch whose spec has two compliant axes).
Thresholds are the named constants below; docs/method.md gives the measurements behind them.

- **Too little motion** in contact (:data:`learner.motion.MIN_MOVING_S`, ``MIN_PATH_LENGTH_M``).
- **Speed too small**: the target of Eq. 12 moves at v_des; covering the longest in-contact travel
  along d of the demonstrations must take at most ``MAX_TRAVEL_TIME_S`` (15 s), half the 30 s a
  replay is given by ``comply replay`` and the studio, the other half being left for the
  free-space approach and the lag of the impedance.
- **Ends far apart along d** (a note): every demonstration should end where the motion along d is
  stopped (the bottom). One that ended more than ``END_SHORTFALL_M`` (10 mm) short of another,
  along d, probably stalled on the way, after allowing for d being ``END_TILT_ALLOWANCE_DEG`` off:
  ends spread sideways (along a valley's bottom line) by L would otherwise seem L · sin(error)
  apart along d (the allowance grows to d's standard error, below, when that is larger).
  "d" here and for the travel is the mean direction of the v_f (the robust d),
  whatever the estimator, so that a sideways d of Eq. 6 as printed (warned about below) does
  not also turn sideways spread into shortfalls. A note, not a warning: on the simulated bench
  none of the taught batches it was true of (55 of 380) had a spec that failed (issue 19), the
  other demonstrations carrying d and v_des.
- **No compliant motion seen**: the tool moved along its own force, |v_c| < ``MIN_COMPLIANCE_RATIO``
  · |v̄| (rms over the batch: exactly when the spec has zero compliant axes; or per
  demonstration, named). That is what a teacher who aims at
  the goal instead of pushing along the task direction produces: nothing then shows the
  compliance, and d is the mean of the motions rather than the task direction.
- **d against the force or the motion**: d further from the mean force direction than
  ``MAX_D_FORCE_ANGLE_DEG`` (15°) or twice the standard error of the v_f directions (below),
  whichever is larger (more than 90°: against it); or d · v̄_i <= 0 for every demonstration.
  The robust d is a weighted mean of the f̂_i, within 12° of their mean on every batch of the
  simulated sessions and of synthetic batches with 20° of force noise; Eq. 6 as printed
  (``paper``) strays 18-90° on most of them, which is its error against the truth too.
- **v_f spread**: the v_f directions spread about their mean direction so widely that the
  standard error of that mean exceeds ``MAX_D_UNCERTAINTY_DEG`` (25°: with d stiff and the
  compliant axes perpendicular to it, specs up to 27° off reproduced on the simulated bench, and
  none that failed was more than 21° off; a 45° wall at μ 0.25 lets the push slide the tool while
  it is within 31° of the axis, Eq. 13). In the simulated
  sessions the measured force of a slide is 15-25° from the batch's mean, on the walls' friction
  cone 31° (friction tilts it with the slide, in opposite ways on opposite sides), which
  balanced batches cancel: their d is within a few degrees, and they should not warn. So the
  tilt that leans with each compliant motion is fitted and taken out of the spread, and what an
  unbalanced batch keeps of it is added back (:func:`direction_uncertainty_deg`); for two
  demonstrations, or a batch too one-sided to fit the lean, it is rms angle / sqrt(N).
- **One-sided batch**: every v_c, seen in the plane perpendicular to d, within
  ``ONE_SIDED_MAX_ANGLE_DEG`` (60°) of their mean direction, so the batch saw the task from one
  side only (the paper balances the valley's sides; one-sided batches learned 11-18° errors in
  the simulated bench against 2-5° balanced, issue 11). In 3-D the part of v_c along d, which a
  force on the walls' friction cone adds the same way on both sides, made balanced valley
  batches look one-sided (issue 19). A warning when the spec has one compliant axis (a funnel
  seen from one side looks like a valley: the count rests on that side), a note when it has two
  (K = k d dᵀ is compliant all around; d may lean, which the spread check weighs).
- **One line of approach**: a one-axis spec whose demonstrations all ended within
  ``ONE_LINE_M`` (10 mm) of each other along c2 (the stiff axis perpendicular to d): they came
  along one line, or slid together to one point in contact. On the simulated bench the one-axis
  specs that failed from inside starts were exactly these (tilted funnels seen along one
  diameter or from one quadrant: ends within 0.3-6.7 mm), the valley's ends spread at least
  15 mm along c2 (issue 19). One demonstration is one line.
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np

from .combine import DEFAULT_MIN_COMPLIANCE_RATIO, has_compliant_motion
from .stiffness import plane_basis
from .motion import MIN_MOVING_S, MIN_PATH_LENGTH_M, NO_SLIDING, DemoReport

MAX_TRAVEL_TIME_S = 15.0  # [s] in-contact travel along d at v_des
REPLAY_TIME_LIMIT_S = 30.0  # [s] what a replay is given (scenes.replay), for the message
END_SHORTFALL_M = 0.010  # [m] an end this far short of another along d
END_TILT_ALLOWANCE_DEG = 5.0  # [deg] error of d allowed for when comparing ends along it
MIN_COMPLIANCE_RATIO = DEFAULT_MIN_COMPLIANCE_RATIO  # |v_c| / |v̄| below: moved along its force
MAX_D_FORCE_ANGLE_DEG = 15.0  # [deg] d from the mean force direction (at least)
MAX_D_UNCERTAINTY_DEG = 25.0  # [deg] standard error of d (direction_uncertainty_deg)
ONE_SIDED_MAX_ANGLE_DEG = 60.0  # [deg] every v_c within this of their mean direction
ONE_LINE_M = 0.010  # [m] a one-axis batch's ends this close to each other along c2
MIN_LEAN_LEVERAGE = 0.5  # Σ |ĉ_i - mean ĉ|² below this: too one-sided to fit the force's lean


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def _angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.degrees(np.arccos(np.clip(np.sum(_unit(a) * _unit(b), axis=-1), -1.0, 1.0)))


def _names(labels: Sequence[str], which: np.ndarray) -> str:
    return ", ".join(str(labels[i]) for i in np.flatnonzero(which))


def little_motion(reports: Sequence[DemoReport], labels: Sequence[str]) -> list[str]:
    """A sentence for each demonstration judged "no sliding" but learned from anyway."""
    return [f"{label}: little motion in contact: {r.moving_s:.2f} s and "
            f"{1e3 * r.path_length_m:.1f} mm moving (at least {MIN_MOVING_S:g} s and "
            f"{1e3 * MIN_PATH_LENGTH_M:g} mm expected); its v_f and v_c are mostly noise"
            for r, label in zip(reports, labels) if r.verdict == NO_SLIDING]


def speed_too_small(speed: float, travel_m: float, source: str = "demonstrations") -> list[str]:
    """v_des [m/s] against the longest in-contact travel along d [m]."""
    if travel_m <= 0 or travel_m <= MAX_TRAVEL_TIME_S * speed:
        return []
    how = "given" if source == "given" else "learned"
    return [f"speed: the {how} v_des = {1e3 * speed:.2g} mm/s needs {travel_m / speed:.0f} s to "
            f"cover the demonstrations' {1e3 * travel_m:.0f} mm of travel along d in contact "
            f"(more than {MAX_TRAVEL_TIME_S:g} s; a replay is given {REPLAY_TIME_LIMIT_S:g} s): "
            "set v_des (--v-des) or check that the demonstrations slide"]


def ends_apart(d: np.ndarray, ends: np.ndarray, labels: Sequence[str],
               tilt_deg: float = END_TILT_ALLOWANCE_DEG) -> list[str]:
    """Demonstrations whose end (N, 3) [m] lies short of another's along d by more than
    END_SHORTFALL_M, allowing ``tilt_deg`` of error in d (module docstring)."""
    ends = np.asarray(ends, dtype=float)
    if ends.shape[0] < 2:
        return []
    diff = ends[None, :, :] - ends[:, None, :]  # (i, j): end j - end i
    along = diff @ d
    across = np.linalg.norm(diff - along[..., None] * d, axis=-1)
    shortfall = along - np.tan(np.radians(tilt_deg)) * across  # how far i is short of j
    worst = shortfall.max(axis=1)
    short = worst > END_SHORTFALL_M
    if not short.any():
        return []
    mm = ", ".join(f"{1e3 * worst[i]:.0f}" for i in np.flatnonzero(short))
    return [f"ends: {_names(labels, short)} ended {mm} mm short of another demonstration along d "
            "(did they reach the bottom?); discard them or teach them again"]


def no_compliant_motion(v_mean: np.ndarray, v_c: np.ndarray, labels: Sequence[str],
                        min_ratio: float = MIN_COMPLIANCE_RATIO) -> list[str]:
    """Demonstrations that moved along their own force (|v_c| < ``min_ratio`` · |v̄|): all of
    them in the rms sense of :func:`learner.combine.has_compliant_motion`, or some, named."""
    ratio = np.linalg.norm(v_c, axis=1) / np.maximum(np.linalg.norm(v_mean, axis=1), 1e-300)
    along = ratio < min_ratio
    if not has_compliant_motion(v_mean, v_c, min_ratio):
        return ["no compliant motion seen: in every demonstration the tool moved along its own "
                f"force (|v_c| at most {100 * ratio.max():.0f} % of |v̄|); if the teacher aimed at "
                "the goal instead of pushing along the task direction, d and the stiffness are "
                "wrong: push the way the task goes and let the fixture guide the tool"]
    if along.any():
        return [f"no compliant motion in {_names(labels, along)}: the tool moved along its own "
                "force (aimed at the goal?); its v_f pulls d toward its own path"]
    return []


def direction_against_force(d: np.ndarray, f_hat: np.ndarray,
                            allowance_deg: float = MAX_D_FORCE_ANGLE_DEG) -> list[str]:
    """d against, or more than ``allowance_deg`` from, the mean of the unit forces f̂_i (N, 3)."""
    mean_f = np.mean(f_hat, axis=0)
    if np.linalg.norm(mean_f) < 1e-12:
        return ["d: the demonstrations' forces cancel out; no direction was pushed"]
    angle = float(_angle_deg(d, mean_f))
    if angle > 90.0:
        return [f"d points against the mean force ({angle:.0f}° from it): the tool moved against "
                "the teacher's push (pulled back or lifted while in contact?)"]
    if angle > allowance_deg:
        return [f"d is {angle:.0f}° from the mean force direction (more than "
                f"{allowance_deg:.0f}°): the estimator's d is not where the teacher pushed (Eq. 6 "
                "as printed, estimator 'paper', can point sideways; 'robust' follows the force)"]
    return []


def direction_away_from_motion(d: np.ndarray, v_mean: np.ndarray) -> list[str]:
    """d · v̄_i <= 0 for every demonstration: d leads where none of them went."""
    if (v_mean @ d > 0).any():
        return []
    return ["d points away from every demonstration's motion (d · v̄ <= 0 for all): the spec "
            "would drive the tool where no demonstration went"]


def direction_uncertainty_deg(v_f: np.ndarray, v_c: np.ndarray | None = None
                              ) -> tuple[float, float]:
    """(rms angle of the v_f (N, 3) directions about their mean [deg], the standard error of
    that mean direction [deg]); (0, 0) for one demonstration.

    Without ``v_c`` the standard error is rms / sqrt(N). With the v_c (N, 3) and N >= 3 the
    part of the spread that the compliant motion explains is taken out first: a slide's force
    leans with it (friction, on the wall's cone), so the v_f tilts t_i (from their mean, in the
    plane perpendicular to it) are fitted as t_i = a + τ ĉ_i, ĉ_i the unit compliant motion in
    that plane. The standard error is then that of the residuals (2N - 3 degrees of freedom)
    together with the lean τ |mean ĉ| that an unbalanced batch keeps; a balanced batch whose
    forces lean 31° with each slide has none of it (docs/method.md). A batch whose ĉ hardly
    differ (one-sided: the one-sided check speaks) keeps rms / sqrt(N)."""
    n = v_f.shape[0]
    u = _unit(v_f)
    mean = u.mean(axis=0)
    if n < 2 or np.linalg.norm(mean) < 1e-12:
        return 0.0, 0.0
    rms = float(np.sqrt(np.mean(_angle_deg(u, mean) ** 2)))
    if v_c is None or n < 3:
        return rms, rms / np.sqrt(n)
    E = plane_basis(mean / np.linalg.norm(mean))
    t = np.degrees(u @ E)  # (N, 2) tilts, small-angle
    c = np.asarray(v_c, dtype=float) @ E
    keep = np.linalg.norm(c, axis=1) > 0
    if keep.sum() < 3:
        return rms, rms / np.sqrt(n)
    c_hat = _unit(c[keep])
    tc, cc = t[keep] - t[keep].mean(axis=0), c_hat - c_hat.mean(axis=0)
    spread = float(np.sum(cc ** 2))
    if spread < MIN_LEAN_LEVERAGE:
        return rms, rms / np.sqrt(n)
    tau = float(np.sum(tc * cc)) / spread
    residual = float(np.sum((tc - tau * cc) ** 2))
    se = np.sqrt(2.0 * residual / (2 * keep.sum() - 3)) / np.sqrt(keep.sum())
    lean = abs(tau) * float(np.linalg.norm(c_hat.mean(axis=0)))
    return rms, float(np.hypot(se, lean))


def direction_spread(v_f: np.ndarray, v_c: np.ndarray | None = None) -> list[str]:
    """The standard error of the mean direction of the v_f (N, 3), from their spread about it
    (less what the compliant motions v_c explain, when given: :func:`direction_uncertainty_deg`)."""
    n = v_f.shape[0]
    rms, se = direction_uncertainty_deg(v_f, v_c)
    if se <= MAX_D_UNCERTAINTY_DEG:
        return []
    return [f"d is uncertain: the demonstrations' v_f spread {rms:.0f}° (rms) about their mean, "
            f"about {se:.0f}° of error for {n} demonstrations (at most {MAX_D_UNCERTAINTY_DEG:g}° "
            "wanted): push more consistently, or give more demonstrations"]


def one_sided(v_c: np.ndarray, v_mean: np.ndarray, d: np.ndarray | None = None,
              min_ratio: float = MIN_COMPLIANCE_RATIO) -> list[str]:
    """Every v_c (N, 3), seen in the plane perpendicular to ``d`` (all of v_c when None), within
    ONE_SIDED_MAX_ANGLE_DEG of their mean direction, counting the demonstrations with compliant
    motion only (at least two of them)."""
    ratio = np.linalg.norm(v_c, axis=1) / np.maximum(np.linalg.norm(v_mean, axis=1), 1e-300)
    seen = np.asarray(v_c, dtype=float)
    if d is not None:
        seen = seen - np.outer(seen @ d, d) / float(d @ d)
    c = _unit(seen[ratio >= min_ratio])
    if c.shape[0] < 2:
        return []
    mean = c.mean(axis=0)
    if np.linalg.norm(mean) < 1e-12:
        return []
    worst = float(_angle_deg(c, mean).max())
    if worst > ONE_SIDED_MAX_ANGLE_DEG:
        return []
    return [f"one-sided batch: every v_c lies within {worst:.0f}° of one direction, so the task "
            "was seen from one side only and d may lean away from it; add demonstrations from "
            "the other side(s)"]


def one_line(ends: np.ndarray, n_axes: int, c2: np.ndarray) -> list[str]:
    """A one-axis spec whose demonstrations all ended (``ends`` (N, 3) [m], the last in-contact
    positions) within ONE_LINE_M of each other along ``c2``, the stiff axis perpendicular to d:
    either they came along one line, or the tool moved along c2 in contact to one end point (a
    funnel's or a hole's), and a start off that line may need compliance along c2 too."""
    if n_axes != 1:
        return []
    extent = float(np.ptp(np.asarray(ends, dtype=float) @ np.asarray(c2, dtype=float)))
    if extent >= ONE_LINE_M:
        return []
    n = len(ends)
    who = "one demonstration shows" if n == 1 else (
        f"the {n} demonstrations ended within {1e3 * extent:.0f} mm of each other across it, "
        "so they came along one line or slid together to one point; they show")
    return [f"one line of approach: {who} one compliant axis, but not whether a start off that "
            "line needs compliance across it too (a funnel or a hole approached along one line "
            "looks like a valley); add demonstrations from starts off that line"]


class Checks(NamedTuple):
    """What :func:`batch_checks` found: ``warnings`` (the spec is doubtful) and ``notes``
    (facts about the data that did not make the measured specs fail: docs/method.md)."""

    warnings: list[str]
    notes: list[str]


def batch_checks(d: np.ndarray, speed: float, speed_source: str, v_mean: np.ndarray,
                 f_hat: np.ndarray, v_f: np.ndarray, v_c: np.ndarray, starts: np.ndarray,
                 ends: np.ndarray, reports: Sequence[DemoReport], labels: Sequence[str],
                 n_axes: int, c2: np.ndarray,
                 min_compliance_ratio: float = MIN_COMPLIANCE_RATIO, geometric=None,
                 v_c_force: np.ndarray | None = None) -> Checks:
    """Every check, in order. Arrays (N, 3), one row per demonstration learned from: v̄, f̂, v_f,
    v_c [m/s or unit] of the estimator; ``starts``, ``ends``: the first and last in-contact
    positions [m]; ``n_axes`` the spec's compliant axes and ``c2`` (3,) the stiff axis
    perpendicular to d of its frame [c1, c2, d]. Ends that lie apart, and a one-sided batch of a
    two-axis spec, are notes; everything else a warning. With ``geometric`` (a
    :class:`learner.geometric.GeometricResult`) the checks of d against the force are the
    geometric ones (:func:`geometric_warnings`: there d leaves the force by design, up to the
    walls' slope) and ``v_c_force``, Eq. 3's v_c, says whether the tool moved across its force
    at all."""
    d = np.asarray(d, dtype=float)
    axis = _unit(np.mean(v_f, axis=0))  # the robust d, whatever the 2016 estimator; the geometric d
    travel = float(np.max((np.asarray(ends) - np.asarray(starts)) @ axis, initial=0.0))
    out = little_motion(reports, labels)
    out += speed_too_small(speed, travel, speed_source)
    spread_se = direction_uncertainty_deg(v_f, v_c)[1]
    tilt = max(END_TILT_ALLOWANCE_DEG, spread_se)
    notes = ends_apart(axis, ends, labels, tilt)
    across_force = v_c if v_c_force is None else v_c_force
    out += no_compliant_motion(v_mean, across_force, labels, min_compliance_ratio)
    if geometric is None:
        out += direction_against_force(d, f_hat, max(MAX_D_FORCE_ANGLE_DEG, 2 * spread_se))
    else:
        out += direction_against_force(d, f_hat, 90.0)  # only "against"
        out += geometric_warnings(geometric, labels)
    out += direction_away_from_motion(d, v_mean)
    if geometric is None:
        out += direction_spread(v_f, v_c)
    if has_compliant_motion(v_mean, across_force, min_compliance_ratio):  # else v_c is noise
        sided = one_sided(v_c, v_mean, axis, min_compliance_ratio)
        if n_axes == 1:
            out += sided
        else:
            notes += sided
        out += one_line(ends, n_axes, c2)
    return Checks(out, notes)


def geometric_warnings(result, labels: Sequence[str]) -> list[str]:
    """The geometric estimator's doubts (:mod:`learner.geometric`, G3): demonstrations whose arc
    shares no direction with the others' (left out of d), and arcs that no direction meets
    within their tolerances (d then reproduces the farthest ones only roughly)."""
    out = []
    left = np.asarray(result.left_out, dtype=bool)
    if left.any():
        out.append(f"constraints disagree: {_names(labels, left)} shares no direction with the "
                   "other demonstrations (its motion and force admit other directions) and was "
                   "left out of d: a failed attempt, or another task? check it or teach it again")
    miss = (np.asarray(result.arc_constraint) > 1.0) & ~left
    if result.agreement > 1.0 and miss.any():
        out.append(f"constraints do not meet: no direction reproduces every demonstration within "
                   f"{result.tolerance_deg:g}° (d misses {_names(labels, miss)} by up to "
                   f"{float(np.max(np.asarray(result.arc_distance_deg)[miss])):.0f}°); they were "
                   "pushed different ways: teach them again, more alike")
    return out
