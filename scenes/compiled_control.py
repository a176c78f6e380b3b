"""The MuJoCo-dynamics control periods in compiled code (``dynamics="mujoco-compiled"``).

From Python every call into C costs 0.6-0.9 µs interleaved with the physics (numpy on a 3-vector,
a MuJoCo or pinocchio binding), and a control period of the Eq. 8 controller needs 10-15 of them
beside its 14 µs of physics (docs/scenes.md, Speed). Here one call runs every control period up
to the next 100 Hz tick (a replay's whole 10 ms tick: 5 periods, 10 physics steps), each as
``Simulator._run_split`` runs it from Python: ``mj_step1``, ``mj_jacSite``, the law of
:mod:`scenes.impedance` on MuJoCo's J and ``qfrc_bias`` (Eq. 8 and its rotational part, Eq. 14,
the null-space posture torque refreshed at 100 Hz), the torques into ``ctrl``, ``mj_step2``, then
the period's other step by ``mj_step``. The C code is ``scenes/compiled/`` (one concept a file);
the 100 Hz logic (x* along d by Eq. 12, the stopping rule, the turn of R*, recording, the
stability check) stays in Python, between calls.

No MuJoCo header and no Python header: the C code gets ``mjModel*``/``mjData*`` as opaque
addresses (``MjModel._address``, ``MjData._address``), MuJoCo's functions as pointers taken from
the very ``libmujoco`` the bindings loaded (``RTLD_NOLOAD``: the same handle, or an error), and
reads and writes only arrays whose addresses this module passes in (MjData's buffers, which never
move, and the controller's preallocated ones, shared with its Python path so the two can take
turns: a recording runs the Python path, :meth:`scenes.sim.Simulator.step` this one).

**Missing library: a one-line error, no fallback** (:class:`CompiledControlMissing`). The library
is built by ``pip install -e .`` (``setup.py``; ``python3 setup.py build_ext --inplace`` in a
checkout run with ``PYTHONPATH``). Falling back to the Python MuJoCo path would keep the verdicts
but not the figures: it is slower (the bench's speed figure) and rounds differently (a chaotic
peg replay's final tip moves by up to 1e-5 m), so a run would silently not be the run asked for.

A MuJoCo *error* (not a warning: those are counted in ``MjData.warning`` and
:meth:`~scenes.sim.Simulator.check_stable` reads them) inside a C call is not turned into
``mujoco.FatalError`` as the bindings do: MuJoCo's default handler prints it and ends the process.
"""

from __future__ import annotations

import ctypes
import functools
import importlib.util
import os
from pathlib import Path

import mujoco
import numpy as np

from learner.errors import ComplyError

from .robot import N_JOINTS
from .task_space import POSTURE_EPS

LIBRARY = "scenes._control_periods"  # built from scenes/compiled/*.c by setup.py
_P = ctypes.POINTER(ctypes.c_double)
_STEP = ctypes.c_void_p  # void (*)(const mjModel*, mjData*), taken from libmujoco
_MUJOCO_FUNCTIONS = ("mj_step1", "mj_step2", "mj_step", "mj_jacSite")


class CompiledControlMissing(ComplyError):
    """The compiled control periods are not built (or cannot be loaded)."""


class _Impedance(ctypes.Structure):
    """``comply_impedance`` of ``scenes/compiled/impedance.h``, field by field."""

    _fields_ = [("model", ctypes.c_void_p), ("data", ctypes.c_void_p),
                ("mj_step1", _STEP), ("mj_step2", _STEP), ("mj_step", _STEP),
                ("mj_jacSite", _STEP), ("site", ctypes.c_int),
                ("qpos", _P), ("qvel", _P), ("x", _P), ("R", _P), ("bias", _P), ("ctrl", _P),
                ("K", _P), ("K_rot", _P), ("damping", ctypes.c_double),
                ("c_rot", ctypes.c_double), ("k_null", ctypes.c_double),
                ("c_null", ctypes.c_double), ("eps", ctypes.c_double), ("q_posture", _P),
                ("anchor", _P), ("R_target", _P), ("J", _P), ("W", _P), ("tau_posture", _P)]


@functools.cache
def library() -> ctypes.CDLL:
    """The compiled control periods, loaded once; :class:`CompiledControlMissing` if not built."""
    spec = importlib.util.find_spec(LIBRARY)
    if spec is None or not spec.origin:
        raise CompiledControlMissing(
            f"dynamics='mujoco-compiled': the compiled control periods ({LIBRARY}, from "
            f"scenes/compiled/*.c) are not built; run `pip install -e .` (or `python3 setup.py "
            f"build_ext --inplace` in a checkout)")
    try:
        lib = ctypes.CDLL(spec.origin)
        size = ctypes.CFUNCTYPE(ctypes.c_size_t)(("comply_impedance_size", lib))()
    except (OSError, AttributeError) as e:
        raise CompiledControlMissing(f"dynamics='mujoco-compiled': cannot load {spec.origin} "
                                     f"({e}); rebuild it with `pip install -e .`") from None
    if size != ctypes.sizeof(_Impedance):
        raise CompiledControlMissing(f"dynamics='mujoco-compiled': {spec.origin} was built from "
                                     f"another impedance.h ({size} bytes, expected "
                                     f"{ctypes.sizeof(_Impedance)}); rebuild it")
    run = lib.comply_run_periods
    run.argtypes = [ctypes.POINTER(_Impedance)] + [ctypes.c_int] * 4
    run.restype = ctypes.c_int
    return lib


@functools.cache
def _mujoco_functions() -> dict[str, int]:
    """The addresses of :data:`_MUJOCO_FUNCTIONS` in the libmujoco the bindings loaded."""
    here = Path(mujoco.__file__).parent
    paths = sorted(here.glob("libmujoco.so*")) + sorted(here.glob("libmujoco*.dylib"))
    for path in paths:
        try:
            lib = ctypes.CDLL(str(path), mode=os.RTLD_NOLOAD)  # loaded already, or an error
        except OSError:
            continue
        return {name: ctypes.cast(getattr(lib, name), ctypes.c_void_p).value
                for name in _MUJOCO_FUNCTIONS}
    raise CompiledControlMissing(f"dynamics='mujoco-compiled': found no loaded libmujoco in "
                                 f"{here}")


def _address(a: np.ndarray):
    """A C pointer to ``a``'s first double (``a`` must be a C-contiguous float64 array)."""
    assert a.dtype == np.float64 and a.flags.c_contiguous, (a.dtype, a.flags)
    return a.ctypes.data_as(_P)


class CompiledPeriods:
    """The C side of one :class:`scenes.impedance.ImpedanceController` on one simulator, bound
    once (at the controller's ``reset``): MjData's arrays, the controller's gains, its J, W and
    posture-torque arrays (``J``, ``W``, ``tau_posture``: the ones its Python MuJoCo path
    fills), and a target buffer that :meth:`run` fills from the controller's x* and R*."""

    def __init__(self, sim, controller, J: np.ndarray, W: np.ndarray, tau_posture: np.ndarray):
        self._call = library().comply_run_periods
        m, d, site = sim.model, sim.data, sim.world.ids.tip_site
        p = controller.params
        self._targets = np.zeros(12)  # [x* (3); R* (3, 3) row-major]
        self._anchor, self._R_target = self._targets[:3], self._targets[3:].reshape(3, 3)
        # every array the struct points into, kept alive here
        self._keep = (np.ascontiguousarray(controller.K, dtype=float),
                      np.ascontiguousarray(controller.K_rot, dtype=float),
                      np.array(controller.q_posture, dtype=float), J, W, tau_posture)
        K, K_rot, q_posture = self._keep[:3]
        fn = _mujoco_functions()
        self._s = _Impedance(
            m._address, d._address, fn["mj_step1"], fn["mj_step2"], fn["mj_step"],
            fn["mj_jacSite"], site, _address(d.qpos), _address(d.qvel),
            _address(d.site_xpos[site]), _address(d.site_xmat[site]), _address(d.qfrc_bias),
            _address(d.ctrl), _address(K), _address(K_rot), p.damping, p.c_rot, p.k_null,
            p.c_null, POSTURE_EPS, _address(q_posture), _address(self._anchor),
            _address(self._R_target), _address(J), _address(W), _address(tau_posture))
        assert J.shape == (6, N_JOINTS) and W.shape == (6,) and tau_posture.shape == (N_JOINTS,)
        self._ref = ctypes.byref(self._s)

    def run(self, controller, n_steps: int, every: int, tick: bool) -> None:
        """``n_steps`` physics steps from a control step in one C call; ``tick``: the first
        period starts a 100 Hz tick, ``mj_step1`` has run (the caller's 100 Hz update read its
        tip pose) and the posture torque is refreshed."""
        self._anchor[:] = controller.anchor
        self._R_target[:] = controller.R_target
        if self._call(self._ref, n_steps, every, tick, tick):
            raise np.linalg.LinAlgError("compiled posture refresh: J Jᵀ + ε is not positive "
                                        "definite")
