/* The Cartesian impedance law of scenes/impedance.py on MuJoCo's J and bias forces, one control
 * step (the Python MuJoCo path's ImpedanceController._compute_mujoco, written as its equation).
 *
 *   [ẋ; ω] = J q̇                                   twist of the tool tip
 *   F = K (x* − x) − D ẋ                            Eq. 8 (translational part)
 *   M = K_rot e_rot − D_rot ω                       its rotational part, about the tip
 *   e_rot = ½ vee(R* Rᵀ − R R*ᵀ)                    small-angle rotation error [rad]
 *   τ = Jᵀ [F; M] + f_dyn + N τ_posture             Eq. 14, f_dyn = qfrc_bias
 *
 * The stiff baseline is the same law with K = 3000 N/m I; a 6-D spec only changes K_rot and D_rot.
 * N τ_posture is null_space.c's, refreshed at 100 Hz. */
#include "impedance.h"

void comply_impedance_torque(comply_impedance *c) {
  const double *J = c->J, *x = c->x, *R = c->R, *Rd = c->R_target;
  double twist[6], e[3], e_rot[3], E[3][3];
  for (int i = 0; i < 6; i++) {
    twist[i] = 0.0;
    for (int j = 0; j < COMPLY_NV; j++) twist[i] += J[i * COMPLY_NV + j] * c->qvel[j];
  }
  for (int i = 0; i < 3; i++) e[i] = c->anchor[i] - x[i];
  for (int i = 0; i < 3; i++) /* E = R* Rᵀ */
    for (int j = 0; j < 3; j++)
      E[i][j] = Rd[3 * i] * R[3 * j] + Rd[3 * i + 1] * R[3 * j + 1] + Rd[3 * i + 2] * R[3 * j + 2];
  e_rot[0] = 0.5 * (E[2][1] - E[1][2]);
  e_rot[1] = 0.5 * (E[0][2] - E[2][0]);
  e_rot[2] = 0.5 * (E[1][0] - E[0][1]);
  for (int i = 0; i < 3; i++) {
    double F = -c->damping * twist[i], M = -c->c_rot * twist[3 + i];
    for (int j = 0; j < 3; j++) {
      F += c->K[3 * i + j] * e[j];
      M += c->K_rot[3 * i + j] * e_rot[j];
    }
    c->W[i] = F;
    c->W[3 + i] = M;
  }
  for (int j = 0; j < COMPLY_NV; j++) {
    double tau = 0.0;
    for (int i = 0; i < 6; i++) tau += J[i * COMPLY_NV + j] * c->W[i];
    c->ctrl[j] = tau + c->bias[j] + c->tau_posture[j];
  }
}
