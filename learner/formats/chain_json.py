"""A multi-phase spec (issue 21): :class:`LearnedChain`, its JSON and its checks.

``comply learn --phases auto`` on a batch of several phases writes (``format_version`` 2; a
one-phase batch writes the single-phase spec of :mod:`learner.formats.spec_json`, version 1,
exactly as before)::

    {"format": "comply-spec", "format_version": 2, "n_phases": 2,
     "phases": [{"phase": 1, <every key of a single-phase spec>, "transition": {...}}, ...],
     "segmentation_model": {...}, "selection": {...}, "demonstrations": [...],
     "warnings": [...], ...}

Each entry of ``phases`` is a complete single-phase spec (its keys, types and checks:
:data:`learner.formats.validation.TRANSLATIONAL`, and the rotational ones of a 6-D spec), plus
its ``phase`` number and its ``transition`` (:data:`~learner.formats.validation.TRANSITION`).
``segmentation_model`` is the phase model the replay's forward algorithm runs
(:data:`~learner.formats.validation.PHASE_MODEL`). An older Comply refuses the file in one line
(its version is newer than it reads) rather than replaying its first phase alone. Reading
checks every key of every phase and of the model and refuses with one line naming the file, the
phase and the key; docs/formats.md has the keys.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import FileFormatError
from ..phases.model import PhaseModel
from ..phases.transition import SETTLED, Transition, end_states
from .files import atomic_write, read_json
from .limits import DEFAULT_LIMITS, Limits
from .spec_json import SPEC_FORMAT, LearnedSpec
from .validation import PHASE_MODEL, TRANSITION, check_fields, read_fields, write_fields

CHAIN_FORMAT_VERSION = 2


@dataclass(frozen=True, eq=False)
class ChainPhase:
    """One phase of a chain: the single-phase spec learned from its samples, and how it ends."""

    spec: LearnedSpec
    transition: Transition


@dataclass(frozen=True, eq=False)
class LearnedChain:
    """A multi-phase spec (module docstring): its phases in order, the phase model, the
    demonstrations it was learned from, how the count was chosen (``selection``) and the
    warnings about the batch (the per-phase ones are each phase's spec's)."""

    phases: tuple[ChainPhase, ...]
    model: PhaseModel
    demonstrations: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    selection: dict = field(default_factory=dict)
    comply_version: str = __version__

    @property
    def n_phases(self) -> int:
        return len(self.phases)

    @property
    def specs(self) -> tuple[LearnedSpec, ...]:
        return tuple(p.spec for p in self.phases)

    @property
    def dof(self) -> int:
        return self.phases[0].spec.dof

    def all_warnings(self) -> list[str]:
        """The batch's warnings, then each phase's, prefixed with its number."""
        return list(self.warnings) + [f"phase {j + 1}: {w}" for j, p in enumerate(self.phases)
                                      for w in p.spec.warnings]

    def to_dict(self) -> dict[str, Any]:
        phases = []
        for j, p in enumerate(self.phases):
            entry = {"phase": j + 1, **p.spec.to_dict(), "transition": p.transition.to_dict()}
            phases.append(entry)
        return {"format": SPEC_FORMAT, "format_version": CHAIN_FORMAT_VERSION,
                "comply_version": self.comply_version, "n_phases": self.n_phases,
                "phases": phases, "segmentation_model": write_fields(self.model, PHASE_MODEL),
                "selection": json.loads(json.dumps(self.selection)),
                "demonstrations": list(self.demonstrations),
                "n_demonstrations": len(self.demonstrations), "warnings": list(self.warnings),
                "frame": "world"}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "spec") -> "LearnedChain":
        """A chain from its JSON object, every key checked (one line naming ``source``, the
        phase and the key)."""
        if not isinstance(data, dict):
            raise FileFormatError(f"{source}: expected a JSON object (a learned spec)")
        entries = data.get("phases")
        if not isinstance(entries, list) or len(entries) < 2 \
                or not all(isinstance(e, dict) for e in entries):
            raise FileFormatError(f"{source}: phases: expected a list of at least 2 objects "
                                  "(one per phase)")
        raw = data.get("segmentation_model")
        if not isinstance(raw, dict):
            raise FileFormatError(f"{source}: segmentation_model: expected an object (a "
                                  "multi-phase spec's phase model)")
        model = PhaseModel(**read_fields(raw, PHASE_MODEL, f"{source}: segmentation_model"))
        phases = []
        for j, entry in enumerate(entries):
            where = f"{source}: phases[{j}]"
            spec = LearnedSpec.from_dict({k: v for k, v in entry.items()
                                          if k not in ("format", "format_version")}, where)
            t = entry.get("transition")
            if not isinstance(t, dict):
                raise FileFormatError(f"{where}: transition: expected an object (how the phase "
                                      "ends)")
            phases.append(ChainPhase(spec, Transition(**read_fields(t, TRANSITION,
                                                                    f"{where}: transition"))))
        chain = cls(tuple(phases), model, _texts(data, "demonstrations", source),
                    _texts(data, "warnings", source), _object(data, "selection", source),
                    str(data.get("comply_version", "unknown")))
        return chain.validate(source)

    def validate(self, source: str = "spec") -> "LearnedChain":
        """Every phase's spec and transition, the model, and that they fit one another: as many
        phases as the model has, the same dof, each transition's end the model's states of that
        phase's end, the last one ``settled``."""
        check_fields(self.model, PHASE_MODEL, f"{source}: segmentation_model")
        if self.model.n_phases != self.n_phases:
            raise FileFormatError(f"{source}: phases: {self.n_phases} phases, but the "
                                  f"segmentation_model has {self.model.n_phases}")
        for j, p in enumerate(self.phases):
            where = f"{source}: phases[{j}]"
            p.spec.validate(where)
            check_fields(p.transition, TRANSITION, f"{where}: transition")
            if p.spec.dof != self.dof:
                raise FileFormatError(f"{where}: dof {p.spec.dof}, not the first phase's "
                                      f"{self.dof}")
            last = j == self.n_phases - 1
            if last != (p.transition.rule == SETTLED):
                want = "settled (the last phase ends as a replay does)" if last \
                    else "forward-or-settled (a phase before the last)"
                raise FileFormatError(f"{where}: transition: rule: expected {want}")
            if not last and tuple(p.transition.end_states) != end_states(self.model, j):
                raise FileFormatError(f"{where}: transition: end_states: expected "
                                      f"{list(end_states(self.model, j))}, the model's states "
                                      f"of phase {j + 1}'s end")
        if not math.isfinite(self.model.v_scale):
            raise FileFormatError(f"{source}: segmentation_model: v_scale_m_per_s: not finite")
        return self


def _texts(data: dict, key: str, source: str) -> tuple[str, ...]:
    value = data.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise FileFormatError(f"{source}: {key}: expected a list of strings")
    return tuple(value)


def _object(data: dict, key: str, source: str) -> dict:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise FileFormatError(f"{source}: {key}: expected an object")
    return value


def is_chain_dict(data: Any) -> bool:
    """Whether a spec's JSON object is a multi-phase spec (it has ``phases``)."""
    return isinstance(data, dict) and "phases" in data


def spec_from_dict(data: dict, source: str = "spec") -> LearnedSpec | LearnedChain:
    """A single-phase spec or a chain, whichever the JSON object is."""
    if is_chain_dict(data):
        version = data.get("format_version")
        if version != CHAIN_FORMAT_VERSION or isinstance(version, bool):
            raise FileFormatError(f"{source}: format_version: expected {CHAIN_FORMAT_VERSION} "
                                  "for a multi-phase spec (it has phases)")
        if data.get("format", SPEC_FORMAT) != SPEC_FORMAT:
            raise FileFormatError(f"{source}: format: expected {SPEC_FORMAT!r}")
        return LearnedChain.from_dict(data, source)
    if isinstance(data, dict) and data.get("format_version") == CHAIN_FORMAT_VERSION:
        raise FileFormatError(f"{source}: phases: missing (format_version "
                              f"{CHAIN_FORMAT_VERSION} is a multi-phase spec)")
    return LearnedSpec.from_dict(data, source)


def load_any_spec(path: str | Path, limits: Limits = DEFAULT_LIMITS,
                  label: str | None = None) -> LearnedSpec | LearnedChain:
    """A spec file, single-phase or multi-phase, validated (one line naming the file on any
    problem)."""
    label = str(path) if label is None else label
    return spec_from_dict(read_json(path, "a learned spec (JSON)", label, limits), label)


def save_chain(chain: LearnedChain, path: str | Path) -> None:
    """Write ``chain`` as JSON to ``path`` (atomically)."""
    atomic_write(path, (chain.to_json() + "\n").encode())


__all__ = ["ChainPhase", "LearnedChain", "CHAIN_FORMAT_VERSION", "load_any_spec", "save_chain",
           "spec_from_dict", "is_chain_dict"]
