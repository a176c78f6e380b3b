/* The null-space posture torque (scenes/task_space.py, TaskSpace.refresh_posture), refreshed at
 * 100 Hz and held in between:
 *
 *   v = k_q (q₀ − q) − c_q q̇                        a weak joint spring toward the start posture
 *   N v = v − Jᵀ (J Jᵀ + ε I)⁻¹ J v                  projected out of the tip's motion
 *
 * without forming N; the 6×6 system by Cholesky (J Jᵀ + ε I is symmetric positive definite). */
#include <math.h>

#include "impedance.h"

/* Solves A y = b in place (b becomes y) for a symmetric positive definite A (6, 6), which it
 * overwrites with its Cholesky factor L (A = L Lᵀ, lower triangle). Returns -1 if A is not. */
static int cholesky_solve6(double A[6][6], double b[6]) {
  for (int j = 0; j < 6; j++) {
    double d = A[j][j];
    for (int k = 0; k < j; k++) d -= A[j][k] * A[j][k];
    if (!(d > 0.0)) return -1;
    A[j][j] = sqrt(d);
    for (int i = j + 1; i < 6; i++) {
      double s = A[i][j];
      for (int k = 0; k < j; k++) s -= A[i][k] * A[j][k];
      A[i][j] = s / A[j][j];
    }
  }
  for (int i = 0; i < 6; i++) { /* L z = b */
    for (int k = 0; k < i; k++) b[i] -= A[i][k] * b[k];
    b[i] /= A[i][i];
  }
  for (int i = 5; i >= 0; i--) { /* Lᵀ y = z */
    for (int k = i + 1; k < 6; k++) b[i] -= A[k][i] * b[k];
    b[i] /= A[i][i];
  }
  return 0;
}

/* N τ_posture into c->tau_posture from the current J, q, q̇; returns -1 if J Jᵀ + ε I is not
 * positive definite (tau_posture is then left as it was). */
int comply_posture_torque(comply_impedance *c) {
  const double *J = c->J;
  double v[COMPLY_NV], A[6][6], y[6];
  for (int j = 0; j < COMPLY_NV; j++)
    v[j] = (c->q_posture[j] - c->qpos[j]) * c->k_null - c->qvel[j] * c->c_null;
  for (int i = 0; i < 6; i++) {
    y[i] = 0.0; /* J v */
    for (int j = 0; j < COMPLY_NV; j++) y[i] += J[i * COMPLY_NV + j] * v[j];
    for (int k = 0; k < 6; k++) { /* J Jᵀ + ε I */
      double s = 0.0;
      for (int j = 0; j < COMPLY_NV; j++) s += J[i * COMPLY_NV + j] * J[k * COMPLY_NV + j];
      A[i][k] = s + (i == k ? c->eps : 0.0);
    }
  }
  if (cholesky_solve6(A, y)) return -1;
  for (int j = 0; j < COMPLY_NV; j++) {
    double s = 0.0; /* Jᵀ y */
    for (int i = 0; i < 6; i++) s += J[i * COMPLY_NV + j] * y[i];
    c->tau_posture[j] = v[j] - s;
  }
  return 0;
}
