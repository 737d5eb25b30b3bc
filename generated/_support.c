/* Loops that keep hot paths in compiled code: batched evaluation and fixed-step rollouts
   over any CasADi-generated function. Compiled together with each <model>.c. */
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
