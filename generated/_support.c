/* Loops that keep hot paths in compiled code: batched evaluation and fixed-step rollouts
   over any CasADi-generated function. Compiled together with each <model>.c. */
#include <math.h>
#include <string.h>

typedef long long int cint; /* matches casadi_int of the generated code */
typedef int (*casadi_fn)(const double** arg, double** res, cint* iw, double* w, int mem);

#ifndef ILC_BUILD_KEY
#define ILC_BUILD_KEY "unset"
#endif

const char* ilc_build_key(void) { return ILC_BUILD_KEY; }

/* Evaluate f on n items. Input j of item i starts at in_base[j] + i * in_stride[j]
   (stride 0 broadcasts), output j at out_base[j] + i * out_stride[j]. */
int ilc_batch(casadi_fn f, cint n, int n_in, const double** in_base, const cint* in_stride,
              int n_out, double** out_base, const cint* out_stride,
              const double** arg, double** res, cint* iw, double* w) {
  for (cint i = 0; i < n; ++i) {
    for (int j = 0; j < n_in; ++j) arg[j] = in_base[j] + i * in_stride[j];
    for (int j = 0; j < n_out; ++j) res[j] = out_base[j] + i * out_stride[j];
    if (f(arg, res, iw, w, 0)) return 1;
  }
  return 0;
}

/* n_steps steps of x_{k+1} = step(x_k, u_k, h, params); traj holds (n_steps + 1) x nx.
   u_k starts at u + k * u_stride (u_stride 0: constant input). */
int ilc_rollout(casadi_fn step, cint n_steps, cint nx, const double* x0, const double* u,
                cint u_stride, const double* h, const double* params, double* traj,
                const double** arg, double** res, cint* iw, double* w) {
  memcpy(traj, x0, (size_t)nx * sizeof(double));
  arg[2] = h;
  arg[3] = params;
  for (cint k = 0; k < n_steps; ++k) {
    arg[0] = traj + k * nx;
    arg[1] = u + k * u_stride;
    res[0] = traj + (k + 1) * nx;
    if (step(arg, res, iw, w, 0)) return 1;
  }
  return 0;
}

/* Rollout with sensitivities for a constant input u: phi = dx_N/dx_0 (nx x nx) and
   gam = dx_N/du (nx x nu), column-major, chained from step_sens(x, u, h, params) ->
   (x_next, A, B). work must hold 2 nx^2 + 2 nx nu doubles. */
int ilc_rollout_sens(casadi_fn step_sens, cint n_steps, cint nx, cint nu, const double* x0, const double* u,
                     const double* h, const double* params, double* traj, double* phi, double* gam,
                     double* work, const double** arg, double** res, cint* iw, double* w) {
  double* A = work;
  double* B = A + nx * nx;
  double* tphi = B + nx * nu;
  double* tgam = tphi + nx * nx;
  memcpy(traj, x0, (size_t)nx * sizeof(double));
  for (cint i = 0; i < nx * nx; ++i) phi[i] = (i % (nx + 1) == 0) ? 1.0 : 0.0;
  for (cint i = 0; i < nx * nu; ++i) gam[i] = 0.0;
  arg[1] = u;
  arg[2] = h;
  arg[3] = params;
  for (cint k = 0; k < n_steps; ++k) {
    arg[0] = traj + k * nx;
    res[0] = traj + (k + 1) * nx;
    res[1] = A;
    res[2] = B;
    if (step_sens(arg, res, iw, w, 0)) return 1;
    for (cint j = 0; j < nx; ++j)
      for (cint i = 0; i < nx; ++i) {
        double s = 0.0;
        for (cint l = 0; l < nx; ++l) s += A[i + l * nx] * phi[l + j * nx];
        tphi[i + j * nx] = s;
      }
    for (cint j = 0; j < nu; ++j)
      for (cint i = 0; i < nx; ++i) {
        double s = B[i + j * nx];
        for (cint l = 0; l < nx; ++l) s += A[i + l * nx] * gam[l + j * nx];
        tgam[i + j * nx] = s;
      }
    memcpy(phi, tphi, (size_t)(nx * nx) * sizeof(double));
    memcpy(gam, tgam, (size_t)(nx * nu) * sizeof(double));
  }
  return 0;
}

/* Walking segment: up to n_steps RK4 steps of step(x, u, h, params), stopping at the first
   event seen by monitor(x, params) -> (guard height, swing-foot x, hip height), stored per
   state in mon (3 per row). Events: 0 none, 1 heel strike in the last interval (guard falls
   from > ground to <= ground, ground the height of the next foothold above the stance foot's
   ground line; the foot more than min_step ahead at both ends), 2 hip below min_hip, 3 hip on
   the ground line, 4 non-finite state (named by WalkEvent in generated/events.py: keep the two
   in step). *n_done is the index of the last state written. */
int ilc_walk_segment(casadi_fn step, casadi_fn monitor, cint n_steps, cint nx, const double* x0,
                     const double* u, const double* h, const double* params, double min_step,
                     double min_hip, double ground, double* traj, double* mon, cint* n_done,
                     int* event,
                     const double** arg, double** res, cint* iw, double* w,
                     const double** marg, double** mres, cint* miw, double* mw) {
  memcpy(traj, x0, (size_t)nx * sizeof(double));
  marg[0] = traj;
  marg[1] = params;
  mres[0] = mon;
  if (monitor(marg, mres, miw, mw, 0)) return 1;
  arg[1] = u;
  arg[2] = h;
  arg[3] = params;
  *event = 0;
  *n_done = n_steps;
  for (cint k = 0; k < n_steps; ++k) {
    double* next = traj + (k + 1) * nx;
    arg[0] = traj + k * nx;
    res[0] = next;
    if (step(arg, res, iw, w, 0)) return 1;
    for (cint i = 0; i < nx; ++i) {
      if (!isfinite(next[i])) { *event = 4; *n_done = k + 1; return 0; }
    }
    double* m = mon + 3 * (k + 1);
    marg[0] = next;
    mres[0] = m;
    if (monitor(marg, mres, miw, mw, 0)) return 1;
    /* Foot ahead at both ends: a scuffing crossing starts with the foot behind (x < 0). */
    if (m[-3] > ground && m[0] <= ground && m[-2] > min_step && m[1] > min_step) *event = 1;
    else if (m[2] <= 0.0) *event = 3;
    else if (m[2] < min_hip) *event = 2;
    if (*event) { *n_done = k + 1; return 0; }
  }
  return 0;
}

/* Walking phase of a multi-phase walker: up to n_steps RK4 steps of step(x, u, h, params),
   stopping at the first event of the phase or a fall. monitor(x, params) -> [hip height,
   s_1, a_1, ..., s_E, a_E], stored per state in mon (1 + 2 E per row). Event i fires in the
   interval (k, k + 1] when it is armed and s_i falls from > offset[i] to <= offset[i] (the
   heel strike's offset: the next foothold's height); armed[i] (in/out)
   latches once a_i > arm_min[i] at a state, and is checked before that state's interval.
   *event: 0 none, 1 an event (*fired: bit i for event i), 2, 3, 4 the falls of
   ilc_walk_segment. *n_done is the index of the last state written. */
int ilc_walk_phase(casadi_fn step, casadi_fn monitor, cint n_steps, cint nx, cint n_events,
                   const double* x0, const double* u, const double* h, const double* params,
                   const double* arm_min, const double* offset, int* armed, double min_hip,
                   double* traj,
                   double* mon, cint* n_done, int* event, int* fired,
                   const double** arg, double** res, cint* iw, double* w,
                   const double** marg, double** mres, cint* miw, double* mw) {
  const cint width = 1 + 2 * n_events;
  memcpy(traj, x0, (size_t)nx * sizeof(double));
  marg[0] = traj;
  marg[1] = params;
  mres[0] = mon;
  if (monitor(marg, mres, miw, mw, 0)) return 1;
  for (cint i = 0; i < n_events; ++i)
    if (mon[2 + 2 * i] > arm_min[i]) armed[i] = 1;
  arg[1] = u;
  arg[2] = h;
  arg[3] = params;
  *event = 0;
  *fired = 0;
  *n_done = n_steps;
  for (cint k = 0; k < n_steps; ++k) {
    double* next = traj + (k + 1) * nx;
    arg[0] = traj + k * nx;
    res[0] = next;
    if (step(arg, res, iw, w, 0)) return 1;
    for (cint i = 0; i < nx; ++i) {
      if (!isfinite(next[i])) { *event = 4; *n_done = k + 1; return 0; }
    }
    double* m = mon + width * (k + 1);
    const double* m0 = m - width;
    marg[0] = next;
    mres[0] = m;
    if (monitor(marg, mres, miw, mw, 0)) return 1;
    for (cint i = 0; i < n_events; ++i)
      if (armed[i] && m0[1 + 2 * i] > offset[i] && m[1 + 2 * i] <= offset[i]) *fired |= 1 << i;
    if (*fired) *event = 1;
    else if (m[0] <= 0.0) *event = 3;
    else if (m[0] < min_hip) *event = 2;
    if (*event) { *n_done = k + 1; return 0; }
    for (cint i = 0; i < n_events; ++i)
      if (m[2 + 2 * i] > arm_min[i]) armed[i] = 1;
  }
  return 0;
}
