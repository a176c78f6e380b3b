/* Control periods on MuJoCo's own J and bias forces, as scenes/sim.py's Simulator._run_split
 * steps them from Python: for each period of `every` physics steps
 *
 *   mj_step1                  position and velocity stages at the current state: the tip site's
 *                             pose, qfrc_bias = f_dyn, what mj_jacSite needs
 *   mj_jacSite                the tip's J (6, 7): translational rows, then rotational, world axes
 *   [100 Hz] N τ_posture      null_space.c, on the first period of a 100 Hz tick
 *   τ = Jᵀ [F; M] + f_dyn + N τ_posture      impedance_law.c (Eq. 8, Eq. 14), into ctrl
 *   mj_step2                  actuation, acceleration, constraints, integration: with mj_step1
 *                             bit for bit the step mj_step makes
 *   mj_step × (every − 1)     the period's other steps, the torques held
 *
 * The 100 Hz logic (x* along d by Eq. 12, the stopping rule, the turn of R*) stays in Python:
 * at a tick it runs mj_step1 itself, updates the targets, then calls this with step1_done. */
#include "impedance.h"

size_t comply_impedance_size(void) { return sizeof(comply_impedance); }

/* n_steps physics steps from a control step; the last period is shorter when `every` does not
 * divide n_steps (as in Python). Returns 0, or -1 if the posture solve failed. */
int comply_run_periods(comply_impedance *c, int n_steps, int every, int step1_done, int refresh) {
  for (int k = 0; k < n_steps; k += every) {
    if (!(k == 0 && step1_done)) c->mj_step1(c->model, c->data);
    c->mj_jacSite(c->model, c->data, c->J, c->J + 3 * COMPLY_NV, c->site);
    if (k == 0 && refresh && comply_posture_torque(c)) return -1;
    comply_impedance_torque(c);
    c->mj_step2(c->model, c->data);
    int rest = (n_steps - k < every ? n_steps - k : every) - 1;
    for (int r = 0; r < rest; r++) c->mj_step(c->model, c->data);
  }
  return 0;
}
