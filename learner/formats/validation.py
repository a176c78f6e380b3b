"""What a learned spec's fields may be: one table per half of a spec, read and checked alike.

A spec drives a robot (Eq. 8: F = K (x_d - x), x_d moving along d at v_des), so a spec file is
checked before it is used, whoever wrote it. :data:`TRANSLATIONAL` lists the fields of the motion
(:class:`learner.spec.LearnedMotion`) and :data:`ROTATIONAL` those of a 6-D spec's rotational
half (:class:`learner.spec6.RotationalSpec`), in the order they are checked. Each :class:`Field`
names its JSON key and its attribute, how its JSON is read and what its value may be. Three
functions serve both halves:

- :func:`read_fields` reads a JSON object: every key has the right JSON type (a bool is not a
  number, ``1.7`` is not an axis count, ``"fast"`` is not a speed), arrays have their shapes, a
  unit vector off by rounding is normalised, absent keys get their defaults. Unknown keys are
  ignored (forward compatibility).
- :func:`check_fields` checks the values of a half, loaded or built in code, so the replay side
  can call it too (``spec.validate()``). What each key accepts is listed in docs/formats.md
  ("A learned spec (JSON)"): ranges up to :data:`learner.spec.MAX_SPEED_M_S`,
  :data:`~learner.spec.MAX_K_N_PER_M`, :data:`learner.spec6.MAX_K_ROT_N_M_PER_RAD` and
  :data:`~learner.spec6.MAX_ROTATIONAL_SPEED_RAD_S`; a stiffness finite, symmetric, positive
  semi-definite and able to push along the direction (:data:`MIN_STIFFNESS_ALONG_D`); compliant
  axes unit rows along which it is zero.
- :func:`write_fields` writes a half's keys (``theta`` ``null`` when infinite).

A spec's ``dof`` (:func:`dof_of`) says whether it has the rotational half: absent, 3; else the
integer 3 or 6, and a 3-D spec holding ``rotational_stiffness`` is refused (a 6-D spec that lost
its ``dof``). Every refusal is one :class:`~learner.errors.FileFormatError` line naming the
source and the key.
"""

from __future__ import annotations

import copy
import json
import math
from dataclasses import dataclass, fields
from typing import Any, Callable

import numpy as np

from ..combine import DEFAULT_ESTIMATOR, ESTIMATORS
from ..errors import FileFormatError
from ..spec import DEFAULT_THETA_THRESHOLD, MAX_K_N_PER_M, MAX_SPEED_M_S
from ..errors import ComplyError
from ..perpendicular import AXIS_COUNTS, DEFAULT_AXIS_THRESHOLD, LEGACY_AXIS_COUNT
from ..phases.features import FeatureConfig
from ..phases.model import STATES_PER_PHASE, allowed_transitions
from ..phases.transition import RULES
from ..spec6 import (DEFAULT_K_ROT, DEFAULT_ROTATIONAL_THETA_THRESHOLD, DEFAULT_TORQUE_THRESHOLD,
                     MAX_K_ROT_N_M_PER_RAD, MAX_ROTATIONAL_SPEED_RAD_S)
from ..stiffness import LEGACY_STIFFNESS_RULE, STIFFNESS_RULES, stiff_subspace_angle_deg

MIN_STIFFNESS_ALONG_D = 0.01  # dᵀ K d / λ_max(K): the controller must be able to push along d
_SYMMETRY_TOL = 1e-6  # relative to the largest |K_ij|
_ZERO_TOL = 1e-6  # relative to λ_max(K): eigenvalues above -tol
_AXIS_TOL = 1e-3  # |K c| / λ_max(K) along a compliant axis c; | |c| - 1 |
MAX_PERPENDICULAR_ANGLE_DEG = 1.0  # [deg] d from K's stiff subspace in a "perpendicular" spec

Reader = Callable[[Any, str, str], Any]  # (JSON value, key, source) -> the attribute's value
Check = Callable[[Any, "Field", "Half", str], None]  # (half, field, table, source); raises


@dataclass(frozen=True)
class Field:
    """One field of a spec: its JSON key, its attribute ``name`` in the half, ``read`` (the
    JSON value's type, checked), ``check`` (its value, on the half: None, none beyond its type),
    ``default`` (a factory for an absent key; None: the dataclass's own, or ``required``) and
    ``write`` (the value as JSON)."""

    key: str
    name: str
    read: Reader
    check: Check | None = None
    required: bool = False
    default: Callable[[], Any] | None = None
    write: Callable[[Any], Any] | None = None


@dataclass(frozen=True)
class Half:
    """The fields of one half of a spec, in the order they are checked; ``missing`` completes
    the refusal of a required key that is absent."""

    fields: tuple[Field, ...]
    missing: str = ""

    def key(self, name: str) -> str:
        """The JSON key of the attribute ``name``."""
        return next(f.key for f in self.fields if f.name == name)


# ---- refusals -------------------------------------------------------------------------------
def json_text(value: Any) -> str:
    """A JSON value for a message, short: ``"one"``, ``null``, ``NaN``, ``[1, 2]``."""
    try:
        text = json.dumps(value, allow_nan=True)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:40] + "..."


def _bad(source: str, key: str, expected: str, value: Any = None, show: bool = True
         ) -> FileFormatError:
    got = f", got {json_text(value)}" if show else ""
    return FileFormatError(f"{source}: {key}: expected {expected}{got}")


def _plain(value: Any) -> Any:
    """A numpy scalar as a plain Python one, so no message prints ``np.float64(0.8)``."""
    return value.item() if isinstance(value, np.generic) else value


# ---- reading: a JSON value's type -----------------------------------------------------------
def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _to_float(value: Any, key: str, source: str, expected: str) -> float:
    if not _is_number(value):
        raise _bad(source, key, expected, value)
    try:
        return float(value)
    except OverflowError:  # an integer too large for a float
        raise _bad(source, key, expected, value) from None


def number(expected: str) -> Reader:
    """A JSON number (not a bool)."""
    return lambda value, key, source: _to_float(value, key, source, expected)


def theta_number(value: Any, key: str, source: str) -> float:
    """``null`` (infinite: λ_c,2 = 0) or a finite number."""
    if value is None:
        return math.inf
    expected = "null or a finite number >= 1"
    out = _to_float(value, key, source, expected)
    if not math.isfinite(out):
        raise _bad(source, key, expected, value)
    return out


def _nested_numbers(value: Any) -> bool:
    if isinstance(value, list):
        return all(_nested_numbers(v) for v in value)
    return _is_number(value)


def _numbers_array(value: Any, key: str, source: str, want: str, ragged: str) -> np.ndarray:
    """``value``, a list (of lists) of numbers, as a float array; one line saying ``want`` (or
    ``ragged`` for rows of unequal lengths) otherwise."""
    if not isinstance(value, list) or not _nested_numbers(value):
        raise _bad(source, key, f"{want} (not strings or booleans)", value)
    try:
        return np.array(value, dtype=float)
    except (ValueError, OverflowError):
        raise _bad(source, key, ragged, value) from None


def array(shape: tuple[int, ...] | None) -> Reader:
    """A list (of lists) of finite numbers of ``shape``; None: rows of 3 (any number of
    rows)."""
    want = {None: "a list of rows of 3 numbers", (3,): "3 numbers", (2,): "2 numbers",
            (3, 3): "a 3x3 matrix (3 lists of 3 numbers)"}[shape]

    def read(value: Any, key: str, source: str) -> np.ndarray:
        arr = _numbers_array(value, key, source, want, want)
        if shape is None:
            if arr.size == 0:
                return np.zeros((0, 3))
            if arr.ndim != 2 or arr.shape[1] != 3:
                raise _bad(source, key, want, value)
        elif arr.shape != shape:
            raise _bad(source, key, want, value)
        if not np.isfinite(arr).all():
            raise _bad(source, key, f"{want}, all finite", value)
        return arr
    return read


def unit_vector(value: Any, key: str, source: str) -> np.ndarray:
    """3 numbers; normalised when they are a unit vector but for rounding (0.99 < |d| < 1.01;
    the value check refuses the others)."""
    d = array((3,))(value, key, source)
    norm = float(np.linalg.norm(d))
    return d / norm if 0.99 < norm < 1.01 and abs(norm - 1) > 1e-12 else d


def optional_unit_vector(value: Any, key: str, source: str) -> np.ndarray | None:
    """``null`` (none) or :func:`unit_vector`."""
    return None if value is None else unit_vector(value, key, source)


def axis_count(value: Any, key: str, source: str) -> int:
    """The integer 0, 1 or 2 (``1.0``, ``1.7`` and ``true`` are not)."""
    if isinstance(value, bool) or not isinstance(value, int) or value not in (0, 1, 2):
        raise _bad(source, key, "the integer 0, 1 or 2", value)
    return value


def flag(value: Any, key: str, source: str) -> bool:
    if not isinstance(value, bool):
        raise _bad(source, key, "true or false", value)
    return value


def text(value: Any, key: str, source: str) -> str:
    if not isinstance(value, str):
        raise _bad(source, key, "a string", value)
    return value


def texts(value: Any, key: str, source: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise _bad(source, key, "a list of strings", value)
    return tuple(value)


def flags(value: Any, key: str, source: str) -> tuple[bool, ...]:
    if not isinstance(value, list) or not all(isinstance(v, bool) for v in value):
        raise _bad(source, key, "a list of true/false", value)
    return tuple(value)


def numbers(value: Any, key: str, source: str) -> tuple[float, ...]:
    expected = "a list of numbers"
    if not isinstance(value, list) or not all(_is_number(v) for v in value):
        raise _bad(source, key, expected, value)
    try:
        return tuple(float(v) for v in value)
    except OverflowError:  # an integer too large for a float
        raise _bad(source, key, expected, value) from None


def settings(value: Any, key: str, source: str) -> dict:
    if not isinstance(value, dict):
        raise _bad(source, key, "an object (the contact-detection settings)", value)
    return dict(value)


# ---- checking: a value's range --------------------------------------------------------------
def in_range(low: float, high: float, expected: str, low_open: bool = False) -> Check:
    """A finite number in [low, high] ((low, high] when ``low_open``)."""
    def check(half: Any, f: Field, table: Half, source: str) -> None:
        v = float(getattr(half, f.name))
        if not (math.isfinite(v) and (v > low if low_open else v >= low) and v <= high):
            raise _bad(source, f.key, expected, v)
    return check


def theta_at_least_one(expected: str) -> Check:
    """θ = λ_c,1 / λ_c,2 (Eq. 7): infinite, undefined (NaN, built in code) or >= 1."""
    def check(half: Any, f: Field, table: Half, source: str) -> None:
        v = float(getattr(half, f.name))
        if not (math.isnan(v) or v >= 1 - 1e-9):
            raise _bad(source, f.key, expected, v)
    return check


def integer_axis_count(half: Any, f: Field, table: Half, source: str) -> None:
    n = getattr(half, f.name)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n not in (0, 1, 2):
        raise _bad(source, f.key, "the integer 0, 1 or 2", _plain(n))


def boolean(half: Any, f: Field, table: Half, source: str) -> None:
    value = getattr(half, f.name)
    if not isinstance(value, (bool, np.bool_)):
        raise _bad(source, f.key, "true or false", _plain(value))


def eigenvalues(half: Any, f: Field, table: Half, source: str) -> None:
    values = np.asarray(getattr(half, f.name), dtype=float)
    if values.shape != (3,) or not np.isfinite(values).all() or (values < -1e-12).any():
        raise _bad(source, f.key, "3 finite numbers >= 0", show=False)


def plane_eigenvalues(half: Any, f: Field, table: Half, source: str) -> None:
    """μ1, μ2 of the compliant motion in the plane perpendicular to d (θ⊥'s)."""
    values = np.asarray(getattr(half, f.name), dtype=float)
    if values.shape != (2,) or not np.isfinite(values).all() or (values < -1e-12).any():
        raise _bad(source, f.key, "2 finite numbers >= 0", show=False)


def one_of(choices: tuple[str, ...]) -> Check:
    def check(half: Any, f: Field, table: Half, source: str) -> None:
        if getattr(half, f.name) not in choices:
            raise _bad(source, f.key, f"one of {', '.join(choices)}", getattr(half, f.name))
    return check


def stiffness_rule(half: Any, f: Field, table: Half, source: str) -> None:
    """One of :data:`learner.stiffness.STIFFNESS_RULES`; ``perpendicular`` promises d in K's
    stiff subspace (within :data:`MAX_PERPENDICULAR_ANGLE_DEG`), and a file that breaks the
    promise is refused."""
    one_of(STIFFNESS_RULES)(half, f, table, source)
    if half.stiffness_rule == "perpendicular":
        angle = stiff_subspace_angle_deg(np.asarray(half.stiffness, dtype=float),
                                         np.asarray(half.direction, dtype=float))
        if angle > MAX_PERPENDICULAR_ANGLE_DEG:
            raise _bad(source, table.key("stiffness"), f"d in the stiff subspace of K (the "
                       f"perpendicular rule; d is {angle:.1f}° from it)", show=False)


def finite(half: Any, f: Field, table: Half, source: str) -> None:
    if not np.isfinite(np.asarray(getattr(half, f.name), dtype=float)).all():
        raise _bad(source, f.key, "finite numbers", show=False)


def estimator(half: Any, f: Field, table: Half, source: str) -> None:
    value = getattr(half, f.name)
    if value not in ESTIMATORS:
        raise _bad(source, f.key, f"one of {', '.join(ESTIMATORS)}", value)


def an_object(half: Any, f: Field, table: Half, source: str) -> None:
    if not isinstance(getattr(half, f.name), dict):
        raise _bad(source, f.key, "an object", show=False)


def _unit(d: Any) -> tuple[np.ndarray, float] | None:
    """(d, |d|) when ``d`` is 3 finite numbers, else None."""
    d = np.asarray(d, dtype=float)
    if d.shape != (3,) or not np.isfinite(d).all():
        return None
    return d, float(np.linalg.norm(d))


def direction(half: Any, f: Field, table: Half, source: str) -> None:
    """d (Eq. 6): a unit vector (0.99 < |d| < 1.01)."""
    unit = _unit(getattr(half, f.name))
    if unit is None:
        raise _bad(source, f.key, "3 finite numbers", show=False)
    if not 0.99 < unit[1] < 1.01:
        raise _bad(source, f.key, f"a unit vector (|d| = {unit[1]:.3g})", show=False)


def _top_eigenvalue(K: np.ndarray) -> float:
    return float(np.linalg.eigvalsh(0.5 * (K + K.T)).max())


def _along(d: np.ndarray, K: np.ndarray) -> bool:
    """Whether the spring can push along the unit ``d``: dᵀ K d >= MIN_STIFFNESS_ALONG_D λ_max."""
    top = _top_eigenvalue(K)
    return top > 0 and float(d @ K @ d) >= MIN_STIFFNESS_ALONG_D * top


@dataclass(frozen=True)
class Stiffness:
    """The rule for a half's stiffness matrix (Eq. 9-11): eigenvalues at most ``max_eigenvalue``
    [``unit``], written ``symbol`` in messages; ``zero_allowed`` (a free wrist); and, for the
    translational half, able to push along the direction d (checked before d is known for the
    rotational half, whose direction is optional: :func:`rotational_direction` checks it)."""

    max_eigenvalue: float
    unit: str
    symbol: str
    noun: str
    zero_allowed: bool = False
    along_direction: bool = False

    def __call__(self, half: Any, f: Field, table: Half, source: str) -> None:
        K, key = np.asarray(getattr(half, f.name), dtype=float), f.key
        if K.shape != (3, 3) or not np.isfinite(K).all():
            raise _bad(source, key, "a 3x3 matrix of finite numbers", show=False)
        scale = float(np.abs(K).max())
        if scale == 0 and not self.zero_allowed:
            raise _bad(source, key, "a non-zero matrix (K = 0 cannot move the tool)", show=False)
        if float(np.abs(K - K.T).max()) > _SYMMETRY_TOL * max(scale, 1e-300):
            raise _bad(source, key, f"a symmetric matrix ({self.symbol} = {self.symbol}ᵀ)",
                       show=False)
        eig = np.linalg.eigvalsh(0.5 * (K + K.T))
        top = float(eig.max())
        if float(eig.min()) < -_ZERO_TOL * max(top, scale, 1e-300):
            raise _bad(source, key, "a positive semi-definite matrix (eigenvalues "
                       f"{', '.join(f'{v:.4g}' for v in eig)} {self.unit})", show=False)
        if top > self.max_eigenvalue * (1 + 1e-9):
            raise _bad(source, key, f"eigenvalues at most {self.max_eigenvalue:g} {self.unit} "
                       f"(largest {top:.4g})", show=False)
        if self.along_direction:
            d = np.asarray(half.direction, dtype=float)
            d = d / np.linalg.norm(d)
            if not _along(d, K):
                raise _bad(source, key, f"a stiffness along the direction d (dᵀ K d = "
                           f"{float(d @ K @ d):.4g} {self.unit}, at least "
                           f"{MIN_STIFFNESS_ALONG_D:g} of the largest eigenvalue): a spring "
                           "that cannot push along d cannot move the tool", show=False)

    def compliant_axes(self, half: Any, f: Field, table: Half, source: str) -> None:
        """When given: one unit row per compliant axis, along which the stiffness is zero."""
        axes = np.asarray(getattr(half, f.name), dtype=float).reshape(-1, 3)
        if not axes.shape[0]:
            return
        n, n_key = half.n_compliant_axes, table.key("n_compliant_axes")
        if axes.shape[0] != n:
            raise _bad(source, f.key, f"one row per compliant axis ({n_key} = {n}), got "
                       f"{axes.shape[0]}", show=False)
        if not np.isfinite(axes).all() or \
                not np.allclose(np.linalg.norm(axes, axis=1), 1.0, atol=_AXIS_TOL):
            raise _bad(source, f.key, "unit vectors", show=False)
        K = np.asarray(half.stiffness, dtype=float)
        if (np.linalg.norm(axes @ K, axis=1) > _AXIS_TOL * max(_top_eigenvalue(K), 1e-300)).any():
            raise _bad(source, f.key, f"axes along which the {self.noun} is zero "
                       f"({self.symbol} c = 0)", show=False)


def rotational_direction(half: Any, f: Field, table: Half, source: str) -> None:
    """d_r: none (no intended rotation), or a unit vector with a speed about which the wrist's
    stiffness is not zero."""
    if half.direction is None:
        return
    unit = _unit(half.direction)
    if unit is None or not 0.99 < unit[1] < 1.01:
        raise _bad(source, f.key, "null or a unit vector (3 numbers)", show=False)
    speed = float(half.speed)
    if speed <= 0:
        raise _bad(source, table.key("speed"), "a speed > 0 rad/s with a rotational direction",
                   speed)
    if not _along(unit[0] / unit[1], np.asarray(half.stiffness, dtype=float)):
        raise _bad(source, table.key("stiffness"), "a stiffness about the rotational direction "
                   "d_r (the wrist must be able to turn the tool along it)", show=False)


# ---- the two tables -------------------------------------------------------------------------
def _null_if_infinite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _rows() -> np.ndarray:
    return np.zeros((0, 3))


def _zeros() -> np.ndarray:
    return np.zeros(3)


_K = Stiffness(MAX_K_N_PER_M, "N/m", "K", "stiffness", along_direction=True)
_K_ROT = Stiffness(MAX_K_ROT_N_M_PER_RAD, "N·m/rad", "K_rot", "rotational stiffness",
                   zero_allowed=True)
_THETA = dict(read=theta_number, default=lambda: math.inf, write=_null_if_infinite)
_AT_LEAST_ONE = in_range(1, math.inf, "a finite number >= 1")

#: The translational half (:class:`learner.spec.LearnedMotion`), every field but ``rotational``.
TRANSLATIONAL = Half((
    Field("direction", "direction", unit_vector, direction, required=True),
    Field("speed", "speed", number("a speed in m/s (a number)"),
          in_range(0, MAX_SPEED_M_S, f"a speed in (0, {MAX_SPEED_M_S:g}] m/s", low_open=True),
          required=True),
    Field("k", "k", number("a stiffness in N/m (a number)"),
          in_range(0, MAX_K_N_PER_M, f"a stiffness in (0, {MAX_K_N_PER_M:g}] N/m",
                   low_open=True), required=True),
    Field("n_compliant_axes", "n_compliant_axes", axis_count, integer_axis_count, required=True),
    Field("stiffness", "stiffness", array((3, 3)), _K, required=True),
    Field("compliant_axes", "compliant_axes", array(None), _K.compliant_axes, default=_rows),
    Field("theta", "theta", check=theta_at_least_one("null or a number >= 1 (λ_c,1 / λ_c,2)"),
          **_THETA),
    Field("theta_threshold", "theta_threshold", number("a number >= 1"), _AT_LEAST_ONE,
          default=lambda: DEFAULT_THETA_THRESHOLD),
    Field("eigenvalues_compliant", "eigenvalues_compliant", array((3,)), eigenvalues,
          default=_zeros),
    Field("eigenvalues_direction", "eigenvalues_direction", array((3,)), eigenvalues,
          default=_zeros),
    Field("estimator", "estimator", text, estimator, default=lambda: DEFAULT_ESTIMATOR),
    Field("covariance_centred", "covariance_centred", flag, boolean),
    Field("v_f", "v_f", array(None), finite, default=_rows),
    Field("v_c", "v_c", array(None), finite, default=_rows),
    Field("mean_vf", "mean_vf", array((3,)), finite, default=_zeros),
    Field("mean_vc", "mean_vc", array((3,)), finite, default=_zeros),
    Field("rotation", "rotation", array((3, 3)), finite, default=lambda: np.eye(3)),
    Field("eigenvectors_compliant", "eigenvectors_compliant", array((3, 3)), finite,
          default=lambda: np.eye(3)),
    Field("eigenvectors_direction", "eigenvectors_direction", array((3, 3)), finite,
          default=lambda: np.eye(3)),
    Field("segmentation", "segmentation", settings, an_object),
    Field("speed_source", "speed_source", text),
    Field("comply_version", "comply_version", text, default=lambda: "unknown"),
    Field("demonstrations", "demonstrations", texts, default=tuple),
    Field("warnings", "warnings", texts, default=tuple),
    Field("notes", "notes", texts, default=tuple),
    Field("stiffness_rule", "stiffness_rule", text, stiffness_rule,
          default=lambda: LEGACY_STIFFNESS_RULE),
    Field("axis_count", "axis_count", text, one_of(AXIS_COUNTS),
          default=lambda: LEGACY_AXIS_COUNT),
    Field("axis_ratio", "axis_ratio", theta_number,
          theta_at_least_one("null or a number >= 1 (μ1 / μ2)"), default=lambda: math.nan,
          write=_null_if_infinite),
    Field("axis_threshold", "axis_threshold", number("a number >= 1"), _AT_LEAST_ONE,
          default=lambda: DEFAULT_AXIS_THRESHOLD),
    Field("eigenvalues_perpendicular", "eigenvalues_perpendicular", array((2,)),
          plane_eigenvalues, default=lambda: np.zeros(2)),
))

#: The rotational half of a 6-D spec (:class:`learner.spec6.RotationalSpec`): the same fields
#: about the tool tip, under their own keys.
ROTATIONAL = Half((
    Field("k_rot", "k", number("a stiffness in N·m/rad (a number)"),
          in_range(0, MAX_K_ROT_N_M_PER_RAD,
                   f"a stiffness in (0, {MAX_K_ROT_N_M_PER_RAD:g}] N·m/rad", low_open=True),
          default=lambda: DEFAULT_K_ROT),
    Field("n_rotational_compliant_axes", "n_compliant_axes", axis_count, integer_axis_count,
          required=True),
    Field("rotational_stiffness", "stiffness", array((3, 3)), _K_ROT, required=True),
    Field("rotational_compliant_axes", "compliant_axes", array(None), _K_ROT.compliant_axes,
          default=_rows),
    Field("rotational_speed", "speed", number("a speed in rad/s (a number)"),
          in_range(0, MAX_ROTATIONAL_SPEED_RAD_S,
                   f"a speed in [0, {MAX_ROTATIONAL_SPEED_RAD_S:g}] rad/s"),
          default=lambda: 0.0),
    Field("rotational_direction", "direction", optional_unit_vector, rotational_direction,
          default=lambda: None),
    Field("rotational_theta", "theta", check=theta_at_least_one("null or a number >= 1"),
          **_THETA),
    Field("rotational_theta_threshold", "theta_threshold", number("a number >= 1"),
          _AT_LEAST_ONE, default=lambda: DEFAULT_ROTATIONAL_THETA_THRESHOLD),
    Field("torque_threshold", "torque_threshold", number("a torque in N·m (a number)"),
          in_range(0, math.inf, "a finite number >= 0 N·m"),
          default=lambda: DEFAULT_TORQUE_THRESHOLD),
    Field("eigenvalues_rotational_compliant", "eigenvalues_compliant", array((3,)), eigenvalues,
          default=_zeros),
    Field("eigenvalues_rotational_direction", "eigenvalues_direction", array((3,)), eigenvalues,
          default=_zeros),
    Field("omega_f", "omega_f", array(None), finite, default=_rows),
    Field("omega_c", "omega_c", array(None), finite, default=_rows),
    Field("mean_omega_f", "mean_omega_f", array((3,)), finite, default=_zeros),
    Field("mean_omega_c", "mean_omega_c", array((3,)), finite, default=_zeros),
    Field("rotational_rotation", "rotation", array((3, 3)), finite, default=lambda: np.eye(3)),
    Field("eigenvectors_rotational_compliant", "eigenvectors_compliant", array((3, 3)), finite,
          default=lambda: np.eye(3)),
    Field("eigenvectors_rotational_direction", "eigenvectors_direction", array((3, 3)), finite,
          default=lambda: np.eye(3)),
    Field("rotational_covariance_centred", "covariance_centred", flag, boolean),
    Field("torque_applied", "torque_applied", flags, default=tuple),
    Field("turn_deg", "turn_deg", numbers, default=tuple),
), missing=" (a 6-D spec)")


# ---- the three functions --------------------------------------------------------------------
def read_fields(data: dict, half: Half, source: str) -> dict[str, Any]:
    """The constructor arguments of ``half`` from a spec's JSON object, each key's type checked
    (:class:`FileFormatError` naming ``source`` and the key), defaults for absent keys."""
    for f in half.fields:
        if f.required and f.key not in data:
            raise FileFormatError(f"{source}: missing key {f.key!r}{half.missing}")
    out: dict[str, Any] = {}
    for f in half.fields:
        if f.key in data:
            out[f.name] = f.read(data[f.key], f.key, source)
        elif f.default is not None:
            out[f.name] = f.default()
    return out


def check_fields(obj: Any, half: Half, source: str = "spec") -> None:
    """Refuse a half (``obj``: a motion or a rotational half) whose values are out of range,
    field by field in the table's order."""
    for f in half.fields:
        if f.check is not None:
            f.check(obj, f, half, source)


def write_fields(obj: Any, half: Half) -> dict[str, Any]:
    """``obj``'s fields under their JSON keys, in the dataclass's order (arrays and tuples as
    lists; ``rotational``, the other half, left out)."""
    by_name = {f.name: f for f in half.fields}
    out: dict[str, Any] = {}
    for name in (f.name for f in fields(obj) if f.name in by_name):
        f, value = by_name[name], copy.deepcopy(getattr(obj, name))
        if f.write is not None:
            value = f.write(value)
        elif isinstance(value, np.ndarray):
            value = value.tolist()
        elif isinstance(value, tuple):
            value = list(value)
        out[f.key] = value
    return out


def geometric_figures(data: dict, source: str) -> dict | None:
    """A spec's ``geometric`` (the geometric estimator's figures, :mod:`learner.geometric`):
    absent or null, None; else a JSON object, kept as read (its keys are the estimator's)."""
    value = data.get("geometric")
    if value is None:
        return None
    if not isinstance(value, dict):
        raise _bad(source, "geometric", "an object (the geometric estimator's figures) or null",
                   value)
    return copy.deepcopy(value)


def dof_of(data: dict, source: str) -> int:
    """A spec's ``dof``: 3 when the key is absent; one line unless it is the integer 3 or 6."""
    dof = data.get("dof", 3)
    if isinstance(dof, bool) or not isinstance(dof, int) or dof not in (3, 6):
        raise _bad(source, "dof", "the integer 3 or 6", dof)
    if dof == 3 and "rotational_stiffness" in data:
        raise FileFormatError(f"{source}: rotational_stiffness: given in a 3-D spec; a 6-D spec "
                              f"says \"dof\": 6")
    return dof


# ---- multi-phase chains (issue 21) ----------------------------------------------------------
def whole_number(expected: str) -> Reader:
    """A JSON integer (not a bool, not ``2.0``)."""
    def read(value: Any, key: str, source: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise _bad(source, key, expected, value)
        return value
    return read


def nested(ndim: int) -> Reader:
    """Finite numbers nested ``ndim`` lists deep, of equal lengths (a vector, a matrix, a stack
    of matrices), as an array; its shape is checked against the others' by the half's check."""
    want = {1: "a list of numbers", 2: "a list of rows of numbers",
            3: "a list of matrices of numbers"}[ndim]

    def read(value: Any, key: str, source: str) -> np.ndarray:
        arr = _numbers_array(value, key, source, want, f"{want} of equal lengths")
        if arr.ndim != ndim or not np.isfinite(arr).all():
            raise _bad(source, key, f"{want} of equal lengths, all finite", value)
        return arr
    return read


def whole_numbers(value: Any, key: str, source: str) -> tuple[int, ...]:
    if not isinstance(value, list) or not all(isinstance(v, int) and not isinstance(v, bool)
                                              for v in value):
        raise _bad(source, key, "a list of integers", value)
    return tuple(value)


def json_object(value: Any, key: str, source: str) -> dict:
    if not isinstance(value, dict):
        raise _bad(source, key, "an object", value)
    return dict(value)


def feature_settings(value: Any, key: str, source: str) -> FeatureConfig:
    """The observation settings of a phase model (:class:`learner.phases.features.
    FeatureConfig`): thresholds [N], the gap [s], the samples, the window [s]."""
    expected = ("an object with numbers on_threshold_n, off_threshold_n, max_gap_s, min_samples, "
                "window_s")
    if not isinstance(value, dict):
        raise _bad(source, key, expected, value)
    numbers_ok = all(_is_number(value.get(k)) for k in
                     ("on_threshold_n", "off_threshold_n", "max_gap_s", "window_s"))
    samples = value.get("min_samples")
    if not numbers_ok or isinstance(samples, bool) or not isinstance(samples, int):
        raise _bad(source, key, expected, value)
    window = float(value["window_s"])
    if not (math.isfinite(window) and 0 < window <= 1.0):
        raise _bad(source, key, "a window_s in (0, 1] s", window)
    try:
        return FeatureConfig.from_dict(value)
    except ComplyError as exc:
        raise FileFormatError(f"{source}: {key}: {exc}") from None


def phase_model_shapes(half: Any, f: Field, table: Half, source: str) -> None:
    """A phase model's arrays fit its ``n_phases`` (two states each) and are a model: Gaussian
    covariances symmetric positive definite, rows of ``transmat`` and ``startprob`` probabilities
    summing to 1, with no transition the block left-to-right order forbids
    (:func:`learner.phases.model.allowed_transitions`): a file cannot make a chain go back."""
    n = half.n_phases
    s = STATES_PER_PHASE * n
    shapes = {"means": (s, 6), "covars": (s, 6, 6), "transmat": (s, s), "startprob": (s,)}
    for name, shape in shapes.items():
        if np.shape(getattr(half, name)) != shape:
            raise _bad(source, table.key(name), f"shape {shape} for {n} phases, got "
                       f"{np.shape(getattr(half, name))}", show=False)
    C = np.asarray(half.covars)
    if float(np.abs(C - C.transpose(0, 2, 1)).max()) > 1e-9 * max(float(np.abs(C).max()), 1e-300) \
            or (np.linalg.eigvalsh(0.5 * (C + C.transpose(0, 2, 1))).min(axis=1) <= 0).any():
        raise _bad(source, table.key("covars"), "symmetric positive definite matrices",
                   show=False)
    T, p = np.asarray(half.transmat), np.asarray(half.startprob)
    for name, rows in (("transmat", T), ("startprob", p[None])):
        if (rows < 0).any() or not np.allclose(rows.sum(axis=-1), 1.0, atol=1e-6):
            raise _bad(source, table.key(name), "probabilities >= 0 summing to 1 in each row",
                       show=False)
    if (T[~allowed_transitions(n)] > 0).any() or (p[STATES_PER_PHASE:] > 0).any():
        raise _bad(source, table.key("transmat"), "phases in order only (no transition back "
                   "to an earlier phase or beyond the next, starting in the first)", show=False)


#: A chain's segmentation model (:class:`learner.phases.model.PhaseModel`), ``segmentation_model``
#: of a multi-phase spec.
PHASE_MODEL = Half((
    Field("n_phases", "n_phases", whole_number("an integer >= 2"),
          in_range(2, 16, "an integer from 2 to 16"), required=True),
    Field("means", "means", nested(2), required=True),
    Field("covars", "covars", nested(3), required=True),
    Field("transmat", "transmat", nested(2), required=True),
    Field("startprob", "startprob", nested(1), phase_model_shapes, required=True),
    Field("v_scale_m_per_s", "v_scale", number("a speed in m/s (a number)"),
          in_range(0, MAX_SPEED_M_S, f"a speed in (0, {MAX_SPEED_M_S:g}] m/s", low_open=True),
          required=True),
    Field("features", "features", feature_settings, required=True, write=lambda c: c.to_dict()),
    Field("log_likelihood", "log_likelihood",
          lambda v, k, s: math.nan if v is None else _to_float(v, k, s, "null or a number"),
          default=lambda: math.nan, write=_null_if_infinite),
), missing=" (a multi-phase spec's segmentation_model)")

#: How a phase of a chain ends (:class:`learner.phases.transition.Transition`), ``transition`` of
#: every entry of ``phases``.
TRANSITION = Half((
    Field("rule", "rule", text, one_of(RULES), required=True),
    Field("probability", "probability", number("a probability (a number)"),
          in_range(0, 1, "a probability in (0, 1]", low_open=True), default=lambda: 0.9),
    Field("dwell_s", "dwell_s", number("a duration in s (a number)"),
          in_range(0, 10, "a duration in [0, 10] s"), default=lambda: 0.05),
    Field("end_states", "end_states", whole_numbers, default=tuple),
    Field("agreement", "agreement", json_object, default=dict),
), missing=" (a phase's transition)")
