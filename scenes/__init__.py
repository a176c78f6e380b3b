"""Comply's simulated world: the LWR4+ arm in MuJoCo (the world) and pinocchio (the controller's
model), the assembly fixtures with their ground truth, the teaching spring, the scripted teacher,
and the reproduction controller of the paper (Eq. 8, 12, 14). Never imports a UI.

Public API (one concept per module):

- :mod:`scenes.registry`: ``SCENES`` (sorted dict of frozen :class:`SceneInfo`),
  ``scene_info(name, friction=None, tilt_deg=None, fixture_offset=None)``,
  ``StartRegion.sample/contains``.
- :mod:`scenes.world`: ``build_world(name, friction=None, tilt_deg=None, fixture_offset=None)
  -> World`` (``fixture_offset`` (3,) [m]: the fixture displaced from its published pose).
- :mod:`scenes.sim`: ``Simulator(world, controller=None, q=None)`` with ``step(n)``,
  ``control_tick``, ``state()``, ``contacts()``, ``sensor_wrench()``,
  ``start_recording()/recorded(key)/stop_recording()``.
- :mod:`scenes.task_space`: ``TaskSpace`` (J, J q̇, the null-space posture torque) and the
  small-angle rotation error, shared by both controllers.
- :mod:`scenes.teaching`: ``SpringController`` (``set_anchor(p)``,
  ``set_orientation_anchor(R)``), the operator's hand; ``SOFT_HOLD``, a loose grip.
- :mod:`scenes.impedance`: ``ImpedanceController.from_spec(spec)`` (6-D for a 6-D spec),
  ``.stiff_baseline(d, v)``; ``dynamics`` in :data:`scenes.impedance.DYNAMICS`.
- :mod:`scenes.compiled_control`: the ``"mujoco-compiled"`` control periods, in C
  (``scenes/compiled/``, built by ``pip install -e .``); ``CompiledControlMissing``.
- :mod:`scenes.replay`: ``ReplayRun(world, spec, start, sim=None, start_rpy_deg=None)``
  (``tick()``, ``done``, ``result()``),
  ``run_replay(world, spec, start, baseline=None, start_rpy_deg=None) -> ReplayResult``,
  ``place_at_start``, ``start_rotation(rpy)``.
- :mod:`scenes.teacher`: ``scripted_demonstration(world, rng, noise_deg, side, style,
  tilt_start_deg=0)``,
  ``scripted_batch(..., teacher="scripted"|"human")``, ``rerun_anchor_path``, ``teach_session``.
- :mod:`scenes.human_teacher`: ``human_demonstration(world, rng, noise_deg, side, style,
  failure="random")``, a human-like teacher (aim error, tremor, hesitation, rest, failures).
- :mod:`scenes.crested_valley`: the geometry of ``crested-valley``, the scene where the axis
  count matters; :mod:`scenes.measure_axis_scene`: ``measure(...)`` (``python -m
  scenes.measure_axis_scene``), the learned one-axis spec against K = k d dᵀ there, and
  ``bench_section(result)``.

Its speed against raw ``mj_step`` is measured by :mod:`app.bench.speed`.

Errors (all :class:`learner.errors.ComplyError`): ``SceneError``, ``UnreachableStart``,
``StartInsideFixture``, ``SimulationUnstable``, ``TeacherError``, ``CompiledControlMissing``.
"""
