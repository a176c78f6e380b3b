"""A multi-phase spec (issue 21) as a robot controller's files: one export per phase, in its own
folder, and a top ``export.json`` that holds the sequence (docs/export.md, "A sequence").

No target controller runs a sequence of impedances by itself; each takes one phase's values at
a time. So the export is every phase's own export (``phase-1/``, ``phase-2/``..., each with the
target's files and its single-phase ``export.json``, which ``comply replay DIR/phase-1`` reads as
any export), and a top ``export.json`` (``format_version`` 2) with the phases in order (each
one's folder, motion, stiffness and **transition**: when to load the next one), the chain's
segmentation model (what the robot program's forward algorithm runs on the wrist's force and the
tool's position, :mod:`learner.phases.transition`) and, under ``sequence``, what this target can
take of a sequence (:data:`SEQUENCE`): whether its controller takes new values while it runs, and
what the robot program has to do. Each phase's own ``export.json`` says the same and which phase
it is (``sequence``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from learner import __version__
from learner.errors import FileFormatError
from learner.formats.files import read_json
from learner.formats.validation import PHASE_MODEL, TRANSITION, check_fields, read_fields
from learner.phases.model import PhaseModel
from learner.phases.transition import Transition

from .folder import export_files
from .plan import EXPORT_FORMAT, MANIFEST, Target, build_plan

CHAIN_EXPORT_VERSION = 2
#: What each target can take of a sequence (module docstring), by target name.
SEQUENCE = {
    "crisp": "one parameter file per phase; loading the next phase's values into the running "
             "controller (ros2 param set) is the robot program's, and whether CRISP takes them "
             "without a restart was not checked against its source",
    "franka-ros2": "one set_cartesian_stiffness request per phase: the example controller's "
                   "service takes a new stiffness while it runs (filtered in at 0.005 per "
                   "cycle); the robot program calls it when a phase's transition fires",
    "fzi": "one parameter file per phase; loading the next phase's stiffness.* into the running "
           "controller is the robot program's, and whether it takes them without a restart was "
           "not checked against its source",
    "libfranka": "one header per phase (each phase-N/comply_impedance.h; include them under "
                 "their own names): the example's stiffness and damping are plain arrays the "
                 "control loop can swap between two callbacks when a transition fires",
    "sunrise": "one ComplyImpedance class per phase (rename each, one package holds one class of "
               "a name): one motion per phase, each with its own control mode, in sequence",
    "ur": "one force_mode call per phase (force_mode can be called again with another task "
          "frame and selection) and one SetForceMode request per phase; the robot program calls "
          "the next when a transition fires",
}


def phase_folder(j: int) -> str:
    """The folder of phase ``j`` (0-based) inside a chain's export."""
    return f"phase-{j + 1}"


def chain_export_files(chain, target: Target, spec_label: str, rotational_stiffness=None,
                       base_frame: str = "base_link", ee_frame: str = "tool0", ee_rpy=None,
                       java_package: str = "application") -> tuple[dict[str, bytes], list]:
    """Every file of ``chain``'s export to ``target`` (module docstring), and the phases' plans."""
    files: dict[str, bytes] = {}
    plans, phases = [], []
    n = chain.n_phases
    for j, phase in enumerate(chain.phases):
        plan = build_plan(phase.spec, target, f"{spec_label} (phase {j + 1} of {n})",
                          rotational_stiffness, base_frame, ee_frame, ee_rpy, java_package)
        own = export_files(plan)
        m = json.loads(own[MANIFEST])
        m["sequence"] = {"phase": j + 1, "n_phases": n, "target_takes": SEQUENCE[target.name],
                         "transition": phase.transition.to_dict()}
        own[MANIFEST] = (json.dumps(m, indent=2, ensure_ascii=False) + "\n").encode()
        for name, data in own.items():
            files[f"{phase_folder(j)}/{name}"] = data
        plans.append(plan)
        phases.append({"phase": j + 1, "folder": phase_folder(j), "motion": m["motion"],
                       "stiffness_6x6": m["stiffness_6x6"],
                       "transition": phase.transition.to_dict(), "clamped": m["clamped"],
                       "cannot_express": m["cannot_express"]})
    d = chain.to_dict()
    top = {"format": EXPORT_FORMAT, "format_version": CHAIN_EXPORT_VERSION,
           "comply_version": __version__, "target": target.name, "title": target.title,
           "files": sorted(files), "n_phases": n, "phases": phases,
           "sequence": {"target_takes": SEQUENCE[target.name],
                        "switching": "the robot program's: run phase 1's files; when its "
                                     "transition fires (the forward probability of its end, "
                                     "from segmentation_model, over its threshold for its dwell, "
                                     "or its motion settled), load the next phase's, its "
                                     "target x* from where the tool is"},
           "segmentation_model": d["segmentation_model"],
           "spec": {"source": spec_label, "n_phases": n, "warnings": chain.all_warnings()}}
    files[MANIFEST] = (json.dumps(top, indent=2, ensure_ascii=False) + "\n").encode()
    return files, plans


@dataclass(frozen=True)
class MotionPhase:
    """One phase to replay: a motion (what ``scenes.replay`` needs of a spec) and its end."""

    spec: Any
    transition: Transition


@dataclass(frozen=True)
class MotionChain:
    """A chain to replay (what ``scenes.chain_replay`` needs of a :class:`learner.LearnedChain`):
    its phases and the model their transitions run on."""

    phases: tuple[MotionPhase, ...]
    model: PhaseModel

    @property
    def n_phases(self) -> int:
        return len(self.phases)


@dataclass(frozen=True)
class ExportedChain:
    """A sequence's export folder read back: every phase's export (:class:`app.export.readback.
    Exported`, from its own folder), its transition and the segmentation model."""

    folder: Path
    manifest: dict
    phases: tuple
    transitions: tuple[Transition, ...]
    model: PhaseModel

    @property
    def target(self) -> Target:
        return self.phases[0].target

    def files_chain(self) -> MotionChain:
        """The chain as the target's files give it (every phase's read-back K)."""
        return MotionChain(tuple(MotionPhase(e.motion(), t)
                                 for e, t in zip(self.phases, self.transitions)), self.model)

    def learned_chain(self) -> MotionChain:
        """The chain as export.json's learned K6 of every phase give it (the reference)."""
        return MotionChain(tuple(MotionPhase(e.learned()[0], t)
                                 for e, t in zip(self.phases, self.transitions)), self.model)


def is_chain_export(folder) -> bool:
    """Whether ``folder``'s export.json is a sequence's (it has ``phases``)."""
    try:
        data = json.loads((Path(folder) / MANIFEST).read_bytes())
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and "phases" in data


def load_chain_export(folder) -> ExportedChain:
    """Read a sequence's export folder back (module docstring); one line naming the file and
    the key on any problem."""
    from .readback import load_export
    folder = Path(folder)
    where = f"{folder}/{MANIFEST}"
    data = read_json(folder / MANIFEST, "a comply export manifest (JSON)", where)
    if data.get("format") != EXPORT_FORMAT or data.get("format_version") != CHAIN_EXPORT_VERSION:
        raise FileFormatError(f"{where}: format_version: expected {CHAIN_EXPORT_VERSION} for a "
                              "sequence (it has phases)")
    entries = data.get("phases")
    if not isinstance(entries, list) or len(entries) < 2 or \
            not all(isinstance(e, dict) and isinstance(e.get("folder"), str) for e in entries):
        raise FileFormatError(f"{where}: phases: expected a list of at least 2 objects with a "
                              "folder each")
    raw = data.get("segmentation_model")
    if not isinstance(raw, dict):
        raise FileFormatError(f"{where}: segmentation_model: expected an object")
    model = PhaseModel(**read_fields(raw, PHASE_MODEL, f"{where}: segmentation_model"))
    check_fields(model, PHASE_MODEL, f"{where}: segmentation_model")
    phases, transitions = [], []
    for j, e in enumerate(entries):
        if e["folder"] != phase_folder(j):
            raise FileFormatError(f"{where}: phases[{j}].folder: expected {phase_folder(j)!r}")
        t = e.get("transition")
        if not isinstance(t, dict):
            raise FileFormatError(f"{where}: phases[{j}].transition: expected an object")
        transitions.append(Transition(**read_fields(t, TRANSITION,
                                                    f"{where}: phases[{j}].transition")))
        phases.append(load_export(folder / e["folder"]))
    if model.n_phases != len(phases) or len({p.target.name for p in phases}) != 1 \
            or phases[0].target.name != data.get("target"):
        raise FileFormatError(f"{where}: phases: expected {model.n_phases} phase folders of "
                              f"the target {data.get('target')!r}")
    return ExportedChain(folder, data, tuple(phases), tuple(transitions), model)


__all__ = ["SEQUENCE", "chain_export_files", "phase_folder", "CHAIN_EXPORT_VERSION",
           "ExportedChain", "MotionChain", "MotionPhase", "is_chain_export",
           "load_chain_export"]
