"""A learned spec's JSON file: :class:`LearnedSpec`, :func:`save_spec`, :func:`load_spec`.

The JSON (``comply learn --json``) holds every field of the motion
(:class:`learner.spec.LearnedMotion`); vectors are lists, matrices lists of rows, ``theta`` is
``null`` when it is infinite (λ_c,2 = 0) or undefined. A 6-D spec (``rotational`` not None)
gains ``"dof": 6`` and the rotational keys (``rotational_stiffness``,
``n_rotational_compliant_axes``, ...); a 3-D spec writes exactly the JSON it always did, with no
``dof`` key, and a file without one reads as 3-D. A spec of the geometric estimator also holds
``geometric``, the intersection's figures (:mod:`learner.geometric`); the others have no such key. Reading checks every key's type and value
(:mod:`learner.formats.validation`); docs/formats.md has the keys and what each accepts.
"""

from __future__ import annotations

import copy
import json
from dataclasses import fields
from pathlib import Path
from typing import Any

from ..errors import FileFormatError
from ..spec import LearnedMotion
from ..spec6 import RotationalSpec
from .files import atomic_write, read_json
from .limits import DEFAULT_LIMITS, Limits
from .validation import (ROTATIONAL, TRANSLATIONAL, check_fields, dof_of, geometric_figures,
                         read_fields, write_fields)

SPEC_FORMAT = "comply-spec"
SPEC_FORMAT_VERSION = 1


class LearnedSpec(LearnedMotion):
    """A learned motion (:class:`learner.spec.LearnedMotion`, every field and property) that
    writes and reads its JSON file and checks its values; what ``learner.learn`` returns."""

    @classmethod
    def of(cls, motion: LearnedMotion) -> "LearnedSpec":
        """The same motion as a :class:`LearnedSpec` (its arrays shared, not copied)."""
        return cls(**{f.name: getattr(motion, f.name) for f in fields(motion)})

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"format": SPEC_FORMAT, "format_version": SPEC_FORMAT_VERSION}
        if self.rotational is not None:
            out["dof"] = 6
        out.update(write_fields(self, TRANSLATIONAL))
        if self.geometric is not None:  # the geometric estimator's figures; absent otherwise
            out["geometric"] = copy.deepcopy(self.geometric)
        if self.rotational is not None:
            out.update(write_fields(self.rotational, ROTATIONAL))
        out["n_demonstrations"] = self.n_demonstrations
        out["units"] = {"speed": "m/s", "stiffness": "N/m", "k": "N/m", "v_f": "m/s",
                        "v_c": "m/s", "eigenvalues": "(m/s)^2"}
        if self.rotational is not None:
            out["units"].update({"rotational_speed": "rad/s", "rotational_stiffness": "N m/rad",
                                 "k_rot": "N m/rad", "omega_f": "rad/s", "omega_c": "rad/s",
                                 "eigenvalues_rotational": "(rad/s)^2",
                                 "torque_threshold": "N m", "turn_deg": "deg"})
            out["frame"] = "world; torques about the tool tip"
            return out
        out["frame"] = "world"
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "spec") -> "LearnedSpec":
        """A spec from its JSON object, every key's type and value checked
        (:mod:`learner.formats.validation`); ``source`` names it in the one-line error."""
        if not isinstance(data, dict):
            raise FileFormatError(f"{source}: expected a JSON object (a learned spec)")
        if "phases" in data:  # learner.formats.chain_json reads it
            raise FileFormatError(f"{source}: a multi-phase spec (phases), not one compliant "
                                  "motion: comply replay and comply export take it, in Python "
                                  "learner.load_any_spec")
        kwargs = read_fields(data, TRANSLATIONAL, source)
        if data.get("format", SPEC_FORMAT) != SPEC_FORMAT:
            raise FileFormatError(f"{source}: format: expected {SPEC_FORMAT!r}")
        version = data.get("format_version", SPEC_FORMAT_VERSION)
        if isinstance(version, bool) or not isinstance(version, int) or version < 1:
            raise FileFormatError(f"{source}: format_version: expected an integer >= 1")
        if version > SPEC_FORMAT_VERSION:
            raise FileFormatError(f"{source}: format_version {version} is newer than this Comply "
                                  f"reads ({SPEC_FORMAT_VERSION}); upgrade Comply")
        if dof_of(data, source) == 6:
            kwargs["rotational"] = RotationalSpec(**read_fields(data, ROTATIONAL, source))
        kwargs["geometric"] = geometric_figures(data, source)
        return cls(**kwargs).validate(source)

    def validate(self, source: str = "spec") -> "LearnedSpec":
        """Refuse out-of-range values, each field of both halves checked by
        :func:`learner.formats.validation.check_fields` (speed, k, K symmetric PSD and not zero
        along d, integer axis counts...); returns the spec."""
        check_fields(self, TRANSLATIONAL, source)
        if self.rotational is not None:
            check_fields(self.rotational, ROTATIONAL, source)
        return self


def save_spec(spec: LearnedSpec, path: str | Path) -> None:
    """Write ``spec`` as JSON to ``path`` (atomically: a crash leaves the old file)."""
    atomic_write(path, (spec.to_json() + "\n").encode())


def load_spec(path: str | Path, limits: Limits = DEFAULT_LIMITS,
              label: str | None = None) -> LearnedSpec:
    """Read a spec JSON file, validated; :class:`FileFormatError` naming the file (``label``,
    default the path) and the key on any problem."""
    label = str(path) if label is None else label
    data = read_json(path, "a learned spec (JSON)", label, limits)
    return LearnedSpec.from_dict(data, source=label)
