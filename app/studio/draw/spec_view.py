"""Drawing a learned spec in the world: direction, compliant axes, per-demo v_f/v_c, Σ ellipsoids,
stiffness.

Everything scales with the scene, not with the data: the fixed lengths below are for a fixture
of :data:`REFERENCE_SIZE_M` (the funnel's rim radius) and grow or shrink with the scene's
(``size_m``). Velocities are drawn at ``s`` metres per m/s, chosen so that the mean |v_f| is
:data:`MEAN_ARROW_M` long, and then, when that would make any per-demonstration v_f or v_c arrow
or a Σ ellipsoid reach further than ``size_m``, smaller until none does (one scale for all of
them, so their lengths still compare). Σ ellipsoids have half sizes 2σ (2·sqrt(λ)) in the same
scale, centred at origin + s·μ; the stiffness is drawn as arrows along the columns of R (Eq. 9)
with length ∝ the diagonal of V (Eq. 10-11): a compliant axis has no arrow.
"""

from __future__ import annotations

import numpy as np
import viser

from app.palette import BLUE, CYAN, GREEN, ORANGE, PURPLE, RED

from .primitives import ArrowSet, Ellipsoid

REFERENCE_SIZE_M = 0.06  # [m] the fixture size the lengths below are for
MEAN_ARROW_M = 0.05  # [m] drawn length of the mean v_f
DIRECTION_LENGTH_M = 0.12
AXIS_LENGTH_M = 0.07
STIFF_LENGTH_M = 0.05


class SpecView:
    """Every overlay of a learned spec, under ``/learned``."""

    def __init__(self, scene: viser.SceneApi):
        self.direction = ArrowSet(scene, "/learned/direction", RED, shaft_radius=0.004)
        self.axes = ArrowSet(scene, "/learned/compliant_axes", GREEN, shaft_radius=0.0025)
        self.stiffness = ArrowSet(scene, "/learned/stiffness", PURPLE, shaft_radius=0.0025)
        self.v_f = ArrowSet(scene, "/learned/v_f", ORANGE, shaft_radius=0.0015)
        self.v_c = ArrowSet(scene, "/learned/v_c", CYAN, shaft_radius=0.0015)
        self.sigma_f = Ellipsoid(scene, "/learned/sigma_f", ORANGE, opacity=0.3)
        self.sigma_c = Ellipsoid(scene, "/learned/sigma_c", BLUE, opacity=0.3)

    def show(self, spec, origin: np.ndarray, demo_starts: np.ndarray | None = None,
             demo_arrows: bool = True, ellipsoids: bool = True,
             size_m: float = REFERENCE_SIZE_M) -> None:
        """Draw ``spec`` at ``origin`` (3,); per-demo arrows start at ``demo_starts`` (N, 3);
        ``size_m`` [m]: the fixture's size (module docstring)."""
        o = np.asarray(origin, dtype=float)
        S_VEL = self.velocity_scale(spec, size_m)
        zoom = size_m / REFERENCE_SIZE_M
        d = np.asarray(spec.direction, dtype=float)
        self.direction.set(o[None] - zoom * DIRECTION_LENGTH_M * d[None],
                           zoom * DIRECTION_LENGTH_M * d[None])
        axes = np.asarray(spec.compliant_axes, dtype=float).reshape(-1, 3)
        if axes.shape[0]:  # double-headed: two arrows out of the origin
            both = np.concatenate([axes, -axes]) * zoom * AXIS_LENGTH_M
            self.axes.set(np.repeat(o[None], len(both), 0), both)
        else:
            self.axes.hide()
        R = np.asarray(spec.rotation, dtype=float)
        K = np.asarray(spec.stiffness, dtype=float)
        v_diag = np.einsum("ij,jk,ki->i", R.T, K, R) / max(float(spec.k), 1e-9)  # diag(Rᵀ K R)/k
        vecs = (R * (v_diag * zoom * STIFF_LENGTH_M)[None, :]).T  # (3, 3) rows
        self.stiffness.set(np.repeat(o[None], 3, 0), vecs)
        v_f = np.asarray(spec.v_f, dtype=float).reshape(-1, 3)
        v_c = np.asarray(spec.v_c, dtype=float).reshape(-1, 3)
        if demo_arrows and demo_starts is not None and len(demo_starts) == len(v_f):
            self.v_f.set(demo_starts, S_VEL * v_f)
            self.v_c.set(demo_starts, S_VEL * v_c)
        else:
            self.v_f.hide()
            self.v_c.hide()
        if ellipsoids and len(v_f) >= 2:
            for ell, W, lam, mu in ((self.sigma_f, spec.eigenvectors_direction,
                                     spec.eigenvalues_direction, spec.mean_vf),
                                    (self.sigma_c, spec.eigenvectors_compliant,
                                     spec.eigenvalues_compliant, spec.mean_vc)):
                half = 2.0 * S_VEL * np.sqrt(np.maximum(np.asarray(lam, float), 0.0))
                ell.set(o + S_VEL * np.asarray(mu, float), np.asarray(W, float),
                        np.maximum(half, 0.002))
        else:
            self.sigma_f.hide()
            self.sigma_c.hide()

    @staticmethod
    def velocity_scale(spec, size_m: float = REFERENCE_SIZE_M) -> float:
        """[m per m/s] for the v_f, v_c arrows and the Σ ellipsoids: the mean |v_f| drawn
        :data:`MEAN_ARROW_M` long (scaled with the scene), unless then something would reach
        further than ``size_m`` [m] (module docstring)."""
        v_f = np.asarray(spec.v_f, float).reshape(-1, 3)
        v_c = np.asarray(spec.v_c, float).reshape(-1, 3)
        mean = float(np.mean(np.linalg.norm(v_f, axis=1)))
        scale = (size_m / REFERENCE_SIZE_M) * MEAN_ARROW_M / max(mean, 1e-4)
        reach = [float(np.max(np.linalg.norm(np.concatenate([v_f, v_c]), axis=1)))]
        if len(v_f) >= 2:  # an ellipsoid's farthest point from the origin: |μ| + 2σ_max
            for lam, mu in ((spec.eigenvalues_direction, spec.mean_vf),
                            (spec.eigenvalues_compliant, spec.mean_vc)):
                sigma = np.sqrt(np.maximum(np.asarray(lam, float), 0.0))
                reach.append(float(np.linalg.norm(np.asarray(mu, float)) + 2.0 * sigma.max()))
        longest = max(reach)
        if longest * scale > size_m:
            scale = size_m / longest
        return scale

    def hide(self) -> None:
        for part in (self.direction, self.axes, self.stiffness, self.v_f, self.v_c, self.sigma_f,
                     self.sigma_c):
            part.hide()
