"""Guiding modes (:mod:`app.studio.guiding`): the anchor stays on the set the mode allows, and a
pointer ray meets that set where a person would expect the hand to go."""

from __future__ import annotations

import numpy as np
import pytest

from app.studio.guiding import ALONG_X, ALONG_Y, FREE, HORIZONTAL, MODES, VERTICAL, Guiding

O = (0.55, 0.0, 0.20)


@pytest.mark.parametrize("mode, moves", [(FREE, (1, 1, 1)), (VERTICAL, (0, 0, 1)),
                                         (HORIZONTAL, (1, 1, 0)), (ALONG_X, (1, 0, 0)),
                                         (ALONG_Y, (0, 1, 0))])
def test_every_mode_projects_onto_its_set_through_the_origin(mode, moves):
    g = Guiding(mode, O)
    p = np.array([0.60, -0.03, 0.12])
    q = g.project(p)
    expected = np.where(np.array(moves, bool), p, np.array(O))
    np.testing.assert_allclose(q, expected)
    np.testing.assert_allclose(g.project(q), q)  # a projection
    assert g.active_axes == tuple(bool(m) for m in moves)


def test_a_move_is_allowed_only_along_what_the_mode_shows():
    assert Guiding(VERTICAL, O).allows([0, 0, -0.005])
    assert not Guiding(VERTICAL, O).allows([0.005, 0, 0])
    assert Guiding(HORIZONTAL, O).allows([0.003, -0.004, 0])
    assert not Guiding(HORIZONTAL, O).allows([0, 0, 0.005])
    assert all(Guiding(FREE, O).allows(v) for v in np.eye(3))


def test_an_unknown_mode_is_refused():
    with pytest.raises(ValueError, match="guiding mode"):
        Guiding("sideways", O)
    assert len(MODES) == 5


def test_a_ray_meets_a_vertical_line_where_it_passes_closest():
    g = Guiding(VERTICAL, O)
    camera = np.array([1.0, -0.4, 0.5])
    target = np.array([0.55, 0.0, 0.13])  # a point on the line
    through = camera + 0.7 * (target - camera)  # a point of the ray before it reaches the line
    np.testing.assert_allclose(g.on_ray(camera, through, fallback=O), target, atol=1e-12)


def test_a_ray_meets_the_horizontal_plane_at_its_crossing_and_never_behind_the_camera():
    g = Guiding(HORIZONTAL, O)
    camera = np.array([1.0, -0.4, 0.5])
    target = np.array([0.58, 0.03, O[2]])
    through = camera + 0.5 * (target - camera)
    np.testing.assert_allclose(g.on_ray(camera, through, fallback=O), target, atol=1e-12)
    up = camera + np.array([0.0, 0.0, 0.1])  # a ray upward never reaches the plane below
    np.testing.assert_allclose(g.on_ray(camera, up, fallback=O), O)


def test_a_ray_parallel_to_the_line_leaves_the_anchor_where_it_was():
    g = Guiding(ALONG_X, O)
    camera = np.array([0.0, 0.0, 0.2])
    np.testing.assert_allclose(g.on_ray(camera, [0.3, 0.0, 0.2], fallback=(1, 2, 3)), (1, 2, 3))


def test_free_mode_takes_the_pointer_as_it_is():
    p = (0.5, 0.1, 0.3)
    np.testing.assert_allclose(Guiding(FREE, O).on_ray((1, 1, 1), p, fallback=O), p)
