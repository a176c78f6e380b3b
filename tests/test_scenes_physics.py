"""The arm's physics: pinocchio agrees with MuJoCo, the sensor reads the tool, the spring works."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from scenes.kinematics import Kinematics, UnreachableStart
from scenes.replay import StartInsideFixture, place_at_start
from scenes.robot import HOME_Q
from scenes.sim import GRAVITY, SimulationUnstable, Simulator
from scenes.teaching import SpringController
from scenes.world import build_world


@pytest.fixture(scope="module")
def world():
    return build_world("valley")


def test_pinocchio_and_mujoco_agree_on_jacobian_gravity_and_dynamics(world):
    rng = np.random.default_rng(0)
    kin = Kinematics(world.pin_model, world.ids.pin_tip_frame)
    data = world.new_data()
    for _ in range(5):
        q = HOME_Q + rng.normal(0, 0.4, 7)
        qd = rng.normal(0, 1.0, 7)
        data.qpos[:7], data.qvel[:7] = q, qd
        mujoco.mj_forward(world.model, data)
        jp, jr = np.zeros((3, 7)), np.zeros((3, 7))
        mujoco.mj_jacSite(world.model, data, jp, jr, world.ids.tip_site)
        kin.update(q)
        J = kin.jacobian()
        assert np.allclose(J[:3], jp, atol=1e-10) and np.allclose(J[3:], jr, atol=1e-10)
        assert np.allclose(kin.tip_position(), data.site_xpos[world.ids.tip_site], atol=1e-10)
        # gravity alone: MuJoCo's bias force at zero velocity
        data.qvel[:] = 0
        mujoco.mj_forward(world.model, data)
        assert np.allclose(kin.gravity(q), data.qfrc_bias[:7], atol=1e-8)
        data.qvel[:7] = qd
        mujoco.mj_forward(world.model, data)
        assert np.allclose(kin.nonlinear(q, qd), data.qfrc_bias[:7], atol=1e-6)


def test_jacobian_matches_finite_differences_of_the_tip(world):
    kin = Kinematics(world.pin_model, world.ids.pin_tip_frame)
    q = HOME_Q + 0.1
    kin.update(q)
    J = kin.jacobian()
    eps = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = eps
        num = (kin.forward(q + dq)[0] - kin.forward(q - dq)[0]) / (2 * eps)
        assert np.allclose(J[:3, i], num, atol=1e-6)


def test_a_still_arm_sensor_reads_the_tool_weight(world):
    sim = Simulator(world, SpringController())
    place_at_start(sim, world.scene.start_region.center + [0.02, 0, 0.05])
    sim.set_controller(SpringController())
    sim.step(500)
    assert np.linalg.norm(sim.tip_velocity()) < 1e-3
    ids = world.ids
    R = sim.data.site_xmat[ids.ft_site].reshape(3, 3)
    raw_world = R @ sim.data.sensordata[ids.force_adr:ids.force_adr + 3]
    # the sensor holds the tool up: + m g upward, to the mN
    assert np.allclose(raw_world, -world.tool_mass * GRAVITY, atol=1e-3)
    assert world.tool_mass == pytest.approx(0.1)
    f, _ = sim.sensor_wrench()  # tared
    assert np.linalg.norm(f) < 1e-3


def test_pushing_down_on_a_surface_reads_negative_fz(world):
    sim = Simulator(world)
    start = world.scene.goal + [0, 0, 0.02]
    place_at_start(sim, start)
    spring = SpringController()
    sim.set_controller(spring)
    spring.set_anchor(world.scene.goal - [0, 0, 0.03])
    sim.step(1500)
    f, _ = sim.sensor_wrench()
    assert sim.in_contact()
    assert f[2] < -5.0
    # the sensor sees what the tool exerts on the world: it equals minus the contact force
    assert np.allclose(f, -sim.contact_force(), atol=0.3)


def test_the_spring_slides_the_tip_along_a_sloped_surface(world):
    """Anchor pulled straight down over a 45° plate: the tip slides sideways toward the bottom."""
    info = world.scene
    sim = Simulator(world)
    start = info.goal + [0.04, 0.0, 0.06]  # above the +x plate
    place_at_start(sim, start)
    spring = SpringController()
    sim.set_controller(spring)
    xs, contact = [], []
    anchor = sim.tip_position()
    for _ in range(250):  # 2.5 s
        anchor = anchor + [0, 0, -0.0004]
        x = sim.tip_position()
        anchor[:2] = x[:2]  # the hand follows the tool sideways, pushes only down
        spring.set_anchor(anchor)
        sim.step(10)
        xs.append(sim.tip_position())
        contact.append(sim.in_contact())
    xs = np.array(xs)
    assert any(contact)
    assert xs[0, 0] - xs[-1, 0] > 0.03  # slid ~4 cm sideways although pushed only down
    assert info.goal_distance(xs[-1]) < info.tolerance


def test_unreachable_start_and_start_inside_fixture_are_user_errors(world):
    sim = Simulator(world)
    with pytest.raises(UnreachableStart, match="reach"):
        place_at_start(sim, [1.5, 0.0, 0.2])
    info = world.scene
    inside_plate = info.goal + [0.03, 0.0, 0.026]  # just below the +x plate's surface
    with pytest.raises(StartInsideFixture, match="inside"):
        place_at_start(sim, inside_plate)


class _Wild:
    """A controller with an absurd stiffness: the physics must blow up, and be caught."""

    def reset(self, sim):
        pass

    def compute(self, sim):
        sim.data.ctrl[:] = 0.0
        sim.data.qfrc_applied[:7] = 1e9 * (sim.data.qvel[:7] + 1.0)


def test_an_unstable_simulation_is_stopped_and_reported(world):
    sim = Simulator(world, _Wild())
    with pytest.raises(SimulationUnstable, match="unstable"):
        for _ in range(100):
            sim.step(10)


@pytest.mark.parametrize("mu, slides", [(0.25, True), (1.3, False)])
def test_eq13_a_45_degree_wall_slides_only_while_tan_alpha_exceeds_mu(mu, slides):
    """Eq. 13: pushed straight down, the tip slides down a 45° plate iff tan(45°) = 1 > μ."""
    from types import SimpleNamespace

    from scenes.replay import run_replay

    world = build_world("valley", friction=mu)
    d = world.scene.expected_direction
    # two compliant axes: only the push along d is stiff
    spec = SimpleNamespace(stiffness=500.0 * np.outer(d, d), direction=d, speed=0.04)
    r = run_replay(world, spec, world.scene.goal + [0.045, 0.0, 0.08], max_duration=6.0)
    assert r.success == slides
