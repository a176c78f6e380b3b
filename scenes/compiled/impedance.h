/* The state one compiled control period reads and writes (scenes/compiled_control.py).
 *
 * No MuJoCo header: mjModel and mjData stay opaque pointers, MuJoCo's functions are pointers
 * Python took from the libmujoco its bindings loaded, and every array is one whose address Python
 * passed in (MjData's own buffers, the controller's preallocated ones). Row-major, world frame,
 * SI units. scenes/compiled_control.py mirrors this struct field by field (its size is checked
 * against comply_impedance_size() on load): keep the two the same. */
#ifndef COMPLY_IMPEDANCE_H
#define COMPLY_IMPEDANCE_H

#include <stddef.h>

#define COMPLY_NV 7 /* the arm's joints: the world's only degrees of freedom and motors */

typedef void (*comply_mj_step_fn)(const void *m, void *d);
typedef void (*comply_mj_jac_site_fn)(const void *m, const void *d, double *jacp, double *jacr,
                                      int site);

typedef struct {
  /* MuJoCo: the model, the data and the four functions the period calls */
  const void *model;
  void *data;
  comply_mj_step_fn mj_step1, mj_step2, mj_step;
  comply_mj_jac_site_fn mj_jacSite;
  int site; /* the tool tip's site id */
  /* MjData's arrays */
  const double *qpos, *qvel; /* (7) [rad], [rad/s] */
  const double *x;           /* site_xpos[site] (3) [m] */
  const double *R;           /* site_xmat[site] (3, 3) */
  const double *bias;        /* qfrc_bias (7) [N·m]: f_dyn */
  double *ctrl;              /* (7) [N·m] the motors' torques */
  /* gains (fixed for a controller) */
  const double *K;     /* (3, 3) [N/m] */
  const double *K_rot; /* (3, 3) [N·m/rad] */
  double damping;      /* D [N·s/m], isotropic */
  double c_rot;        /* D_rot [N·m·s/rad], isotropic */
  double k_null;       /* posture spring [N·m/rad] */
  double c_null;       /* posture damper [N·m·s/rad] */
  double eps;          /* regularisation of J Jᵀ */
  const double *q_posture; /* (7) [rad] q₀ */
  /* targets, written by Python at 100 Hz (Eq. 12) */
  const double *anchor;   /* x* (3) [m] */
  const double *R_target; /* R* (3, 3) */
  /* outputs, the controller's own arrays */
  double *J;           /* (6, 7) tip Jacobian, translational rows then rotational */
  double *W;           /* (6) [F; M] [N], [N·m] */
  double *tau_posture; /* (7) [N·m] N τ_posture, held between 100 Hz refreshes */
} comply_impedance;

size_t comply_impedance_size(void);
void comply_impedance_torque(comply_impedance *c);
int comply_posture_torque(comply_impedance *c);
int comply_run_periods(comply_impedance *c, int n_steps, int every, int step1_done, int refresh);

#endif
