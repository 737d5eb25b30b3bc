/* A whole step of a walker in one call: Dormand-Prince 5(4) with error control, the input
   computed per sample inside C (ZOH feedforward plus a linear feedback about a sampled
   reference), events located on the dense output, every reset of a multi-phase walker, the
   falls, the actuators' work, and the trial's missing sample. Compiled with each <model>.c,
   next to _support.c. The Python side is generated/_trial_loop.py. */
#include <math.h>
#include <string.h>

typedef long long int cint; /* matches casadi_int of the generated code */
typedef int (*casadi_fn)(const double** arg, double** res, cint* iw, double* w, int mem);

/* One generated function with buffers of its own. */
typedef struct {
  casadi_fn f;
  const double** arg;
  double** res;
  cint* iw;
  double* w;
} ilc_fun;

/* The walker: per phase its vector field and monitor, per event its reset. Monitor kinds:
   0 walk_monitor [guard height, swing-foot x, hip height] (one-phase walkers: the heel strike
   needs the foot min_step ahead at both ends of the interval); 1 phase monitor [hip, s_1, a_1,
   ..., s_E, a_E] (event i is armed for the rest of the phase once a_i > arm_min[i] at a
   state). An event with next_phase < 0 is the heel strike: it ends the step. */
typedef struct {
  cint nx, nu, nq;
  int n_phases, first_phase;
  const ilc_fun* dynamics;  /* per phase: (x, u, params) -> dx */
  const ilc_fun* monitor;   /* per phase: (x, params) -> row */
  const int* monitor_kind;  /* per phase */
  const int* n_events;      /* per phase */
  const int* event_start;   /* per phase: index of its first event */
  const ilc_fun* impact;    /* per event: (x, params) -> x_plus */
  const int* next_phase;    /* per event; < 0: the heel strike */
  const double* params;
  const double* b_const;    /* nq x nu row-major input matrix, or NULL: b_fun(q, params) */
  const ilc_fun* b_fun;     /* column-major nq x nu */
  double min_step, min_hip, max_time, rtol, atol, event_tol, max_h;
} ilc_walker;

/* What one trial does (inputs) and what it returned (outputs). */
typedef struct {
  /* inputs */
  const double* x0;         /* nx */
  const double* u_ff;       /* m x nu row-major; the last sample is held past m Ts */
  cint m;
  double ts;
  const double* x_ref;      /* (m + 1) x nx: the feedback's target */
  const double* gain;       /* n_gain x nu x nx row-major (n_gain 1 or m) */
  cint n_gain;
  double alpha;             /* feedback scale (0: none) */
  double ground;            /* the next foothold's height (heel strike offset) */
  cint max_samples, max_events;
  /* outputs */
  double* samples;          /* (m + 1) x nx: the sample states, then the missing sample */
  cint n_samples;           /* rows written: min(K, m) + 1 */
  double* u_applied;        /* max_samples x nu */
  int* sample_phase;        /* max_samples: the phase each sample started in */
  cint k_started;           /* K: samples started before the heel strike */
  double fb_square, positive_work, net_work, t_end;
  double* x_pre;            /* nx: before the heel strike */
  double* x_post;           /* nx: after it */
  int* event_id;            /* max_events */
  double* event_t;          /* max_events */
  double* event_pre;        /* max_events x nx */
  double* event_post;       /* max_events x nx */
  cint n_events_out;
  int status;               /* 0 heel strike; 2 hip too low; 3 stance leg horizontal; 4 non-finite;
                               5 no heel strike within max_time; 6 step size underflow;
                               7 sample or event buffers full */
  double fall_t;
  double* fall_x;           /* nx */
  cint n_evals, n_accepted, n_rejected;
  double h;                 /* in: the first step (<= 0: Hairer's choice, as scipy's); out: the
                               last step size */
} ilc_trial;

/* Dormand-Prince 5(4) (Dormand & Prince 1980) with Shampine's quartic dense output: the
   tableau of scipy.integrate.RK45. */
static const double DP_C[6] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0};
static const double DP_A[6][5] = {
    {0, 0, 0, 0, 0},
    {1.0 / 5, 0, 0, 0, 0},
    {3.0 / 40, 9.0 / 40, 0, 0, 0},
    {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656}};
static const double DP_B[6] = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784,
                               11.0 / 84};
static const double DP_E[7] = {-71.0 / 57600, 0, 71.0 / 16695, -71.0 / 1920,
                               17253.0 / 339200, -22.0 / 525, 1.0 / 40};
static const double DP_P[7][4] = {
    {1, -8048581381.0 / 2820520608, 8663915743.0 / 2820520608, -12715105075.0 / 11282082432},
    {0, 0, 0, 0},
    {0, 131558114200.0 / 32700410799, -68118460800.0 / 10900136933,
     87487479700.0 / 32700410799},
    {0, -1754552775.0 / 470086768, 14199869525.0 / 1410260304, -10690763975.0 / 1880347072},
    {0, 127303824393.0 / 49829197408, -318862633887.0 / 49829197408,
     701980252875.0 / 199316789632},
    {0, -282668133.0 / 205662961, 2019193451.0 / 616988883, -1453857185.0 / 822651844},
    {0, 40617522.0 / 29380423, -110615467.0 / 29380423, 69997945.0 / 29380423}};

#define ILC_MAX_NX 64
#define ILC_MAX_MON 33

static int call2(const ilc_fun* fn, const double* a0, const double* a1, double* r0) {
  fn->arg[0] = a0;
  fn->arg[1] = a1;
  fn->res[0] = r0;
  return fn->f(fn->arg, fn->res, fn->iw, fn->w, 0);
}

static int call3(const ilc_fun* fn, const double* a0, const double* a1, const double* a2,
                 double* r0) {
  fn->arg[0] = a0;
  fn->arg[1] = a1;
  fn->arg[2] = a2;
  fn->res[0] = r0;
  return fn->f(fn->arg, fn->res, fn->iw, fn->w, 0);
}

/* The dense output at theta in [0, 1] of the step (y, h, K[7]). */
static void dense(cint nx, const double* y, double h, double K[7][ILC_MAX_NX], double theta,
                  double* out) {
  double p[4] = {theta, theta * theta, theta * theta * theta, theta * theta * theta * theta};
  for (cint i = 0; i < nx; ++i) {
    double s = 0.0;
    for (int j = 0; j < 7; ++j) {
      double q = DP_P[j][0] * p[0] + DP_P[j][1] * p[1] + DP_P[j][2] * p[2] + DP_P[j][3] * p[3];
      s += K[j][i] * q;
    }
    out[i] = y[i] + h * s;
  }
}

/* sum_j max(0, u_j w_j) and sum_j u_j w_j at x, w = B(q)^T dq. */
static int power(const ilc_walker* wk, const double* x, const double* u, double* pos,
                 double* net) {
  double bbuf[ILC_MAX_NX * 16];
  const double* dq = x + wk->nq;
  *pos = 0.0;
  *net = 0.0;
  if (wk->b_const == NULL && call2(wk->b_fun, x, wk->params, bbuf)) return 1;
  for (cint j = 0; j < wk->nu; ++j) {
    double w = 0.0;
    for (cint i = 0; i < wk->nq; ++i)
      w += (wk->b_const ? wk->b_const[i * wk->nu + j] : bbuf[i + j * wk->nq]) * dq[i];
    double p = u[j] * w;
    *net += p;
    if (p > 0) *pos += p;
  }
  return 0;
}

/* Simpson's rule for the work over [0, theta h] of the step, on the dense output. */
static int add_work(const ilc_walker* wk, ilc_trial* tr, const double* y, double h,
                    double K[7][ILC_MAX_NX], double theta, const double* y_end, const double* u) {
  double mid[ILC_MAX_NX], p0, n0, p1, n1, p2, n2;
  dense(wk->nx, y, h, K, 0.5 * theta, mid);
  if (power(wk, y, u, &p0, &n0) || power(wk, mid, u, &p1, &n1) || power(wk, y_end, u, &p2, &n2))
    return 1;
  double span = theta * h / 6.0;
  tr->positive_work += span * (p0 + 4 * p1 + p2);
  tr->net_work += span * (n0 + 4 * n1 + n2);
  return 0;
}

/* Did event e of a phase (kind, local index i) cross from row m0 to row m1? */
static int crossed(int kind, int i, const double* m0, const double* m1, double offset,
                   double min_step, const int* armed) {
  if (kind == 0) return m0[0] > offset && m1[0] <= offset && m0[1] > min_step && m1[1] > min_step;
  return armed[i] && m0[1 + 2 * i] > offset && m1[1 + 2 * i] <= offset;
}

/* The monitor column of event i's guard. */
static int guard_col(int kind, int i) { return kind == 0 ? 0 : 1 + 2 * i; }

/* Where monitor column col falls to offset inside the step (y, h, K), on the dense output:
   Illinois regula falsi on g(theta) = row[col] - offset, g(0) = g0 > 0 >= g(1) = g1.
   theta (the first point found on or past the level) and the state there. */
static int locate(const ilc_walker* wk, int phase, int col, const double* y, double h,
                  double K[7][ILC_MAX_NX], double g0, double g1, double offset, double* theta,
                  double* x_at) {
  double lo = 0.0, hi = 1.0, glo = g0, ghi = g1, row[ILC_MAX_MON];
  int side = 0;
  const double tol = wk->event_tol / (h > 0 ? h : 1.0);
  for (int it = 0; it < 100 && hi - lo > tol; ++it) {
    double t = (glo * hi - ghi * lo) / (glo - ghi);
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    dense(wk->nx, y, h, K, t, x_at);
    if (call2(&wk->monitor[phase], x_at, wk->params, row)) return 1;
    double g = row[col] - offset;
    if (g > 0) {
      lo = t, glo = g;
      if (side == -1) ghi *= 0.5;
      side = -1;
    } else {
      hi = t, ghi = g;
      if (side == 1) glo *= 0.5;
      side = 1;
      if (g == 0) break;
    }
  }
  *theta = hi;
  dense(wk->nx, y, h, K, hi, x_at);
  return 0;
}

/* One phase's arming flags from a monitor row. */
static void arm(const ilc_walker* wk, int phase, const double* row, int* armed) {
  if (wk->monitor_kind[phase] != 1) return;
  const int ne = wk->n_events[phase], e0 = wk->event_start[phase];
  for (int i = 0; i < ne; ++i) {
    double arm_min = wk->next_phase[e0 + i] < 0 ? wk->min_step : 0.0;
    if (row[2 + 2 * i] > arm_min) armed[i] = 1;
  }
}

static int fall_code(int kind, const double* row, double min_hip) {
  double hip = kind == 0 ? row[2] : row[0];
  if (hip <= 0.0) return 3;
  if (hip < min_hip) return 2;
  return 0;
}

/* Integrate phase `phase` under u from (t, x) to t_end without events (the missing sample). */
static int free_flight(const ilc_walker* wk, ilc_trial* tr, int phase, const double* u,
                       double* x, double span, double h) {
  const cint nx = wk->nx;
  double K[7][ILC_MAX_NX], ynew[ILC_MAX_NX], tmp[ILC_MAX_NX];
  double t = 0.0;
  const ilc_fun* f = &wk->dynamics[phase];
  if (call3(f, x, u, wk->params, K[0])) return 1;
  tr->n_evals++;
  while (t < span) {
    double hs = h, left = span - t;
    if (hs >= left) hs = left;
    for (int s = 1; s < 6; ++s) {
      for (cint i = 0; i < nx; ++i) {
        double d = 0.0;
        for (int j = 0; j < s; ++j) d += DP_A[s][j] * K[j][i];
        tmp[i] = x[i] + hs * d;
      }
      if (call3(f, tmp, u, wk->params, K[s])) return 1;
    }
    for (cint i = 0; i < nx; ++i) {
      double d = 0.0;
      for (int j = 0; j < 6; ++j) d += DP_B[j] * K[j][i];
      ynew[i] = x[i] + hs * d;
    }
    if (call3(f, ynew, u, wk->params, K[6])) return 1;
    tr->n_evals += 6;
    double err = 0.0;
    for (cint i = 0; i < nx; ++i) {
      double e = 0.0;
      for (int j = 0; j < 7; ++j) e += DP_E[j] * K[j][i];
      double sc = wk->atol + wk->rtol * fmax(fabs(x[i]), fabs(ynew[i]));
      e *= hs / sc;
      err += e * e;
    }
    err = sqrt(err / (double)nx);
    if (!isfinite(err)) return 2;
    if (err > 1.0) {
      h = hs * fmax(0.2, 0.9 * pow(err, -0.2));
      if (h < 1e-14) return 2;
      continue;
    }
    t = (hs == left) ? span : t + hs;
    memcpy(x, ynew, (size_t)nx * sizeof(double));
    memcpy(K[0], K[6], (size_t)nx * sizeof(double));
    double grow = err == 0.0 ? 10.0 : fmin(10.0, 0.9 * pow(err, -0.2));
    h = fmin(hs * grow, wk->max_h);
  }
  return 0;
}

/* Hairer's initial step (scipy's select_initial_step, error order 4) for (x, u) over span;
   f0 = f(x, u). One more evaluation. */
static int initial_step(const ilc_walker* wk, ilc_trial* tr, const ilc_fun* f, const double* x,
                        const double* u, const double* f0, double span, double* h_out) {
  const cint nx = wk->nx;
  double y1[ILC_MAX_NX], f1[ILC_MAX_NX], d0 = 0.0, d1 = 0.0, d2 = 0.0;
  for (cint i = 0; i < nx; ++i) {
    double sc = wk->atol + fabs(x[i]) * wk->rtol;
    d0 += (x[i] / sc) * (x[i] / sc);
    d1 += (f0[i] / sc) * (f0[i] / sc);
  }
  d0 = sqrt(d0 / (double)nx);
  d1 = sqrt(d1 / (double)nx);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  if (h0 > span) h0 = span;
  for (cint i = 0; i < nx; ++i) y1[i] = x[i] + h0 * f0[i];
  if (call3(f, y1, u, wk->params, f1)) return 1;
  tr->n_evals++;
  for (cint i = 0; i < nx; ++i) {
    double sc = wk->atol + fabs(x[i]) * wk->rtol;
    d2 += ((f1[i] - f0[i]) / sc) * ((f1[i] - f0[i]) / sc);
  }
  d2 = sqrt(d2 / (double)nx) / h0;
  double h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? fmax(1e-6, h0 * 1e-3)
                                            : pow(0.01 / fmax(d1, d2), 0.2);
  double h = fmin(100 * h0, h1);
  *h_out = fmin(h, fmin(span, wk->max_h));
  return 0;
}

/* One step from x0 until the heel strike (status 0) or a fall (status > 0). Returns nonzero
   only when a generated function reports an error. */
int ilc_walk_trial(const ilc_walker* wk, ilc_trial* tr) {
  const cint nx = wk->nx, nu = wk->nu;
  if (nx > ILC_MAX_NX || wk->nu > 16) return 1;
  double x[ILC_MAX_NX], ynew[ILC_MAX_NX], tmp[ILC_MAX_NX], xe[ILC_MAX_NX], u[16];
  double K[7][ILC_MAX_NX], m0[ILC_MAX_MON], m1[ILC_MAX_MON];
  int armed[16];
  int phase = wk->first_phase;
  double t = 0.0, h = tr->h;
  memcpy(x, tr->x0, (size_t)nx * sizeof(double));
  tr->fb_square = tr->positive_work = tr->net_work = 0.0;
  tr->n_events_out = tr->n_evals = tr->n_accepted = tr->n_rejected = 0;
  tr->status = 0;
  memset(armed, 0, sizeof armed);
  if (call2(&wk->monitor[phase], x, wk->params, m0)) return 1;
  arm(wk, phase, m0, armed);
  for (cint k = 0;; ++k) {
    if (k >= tr->max_samples) { tr->status = 7; break; }
    if (t >= wk->max_time - 1e-12) { tr->status = 5; break; }
    /* The sample's input: feedforward plus the feedback about x*(min(k, m)). */
    const cint kf = k < tr->m ? k : tr->m - 1;
    const double* g = tr->gain + (tr->n_gain > 1 ? kf : 0) * nu * nx;
    const double* xr = tr->x_ref + (k < tr->m ? k : tr->m) * nx;
    for (cint j = 0; j < nu; ++j) {
      double fb = 0.0;
      if (tr->alpha != 0.0) {
        for (cint i = 0; i < nx; ++i) fb += g[j * nx + i] * (xr[i] - x[i]);
        fb *= tr->alpha;
        tr->fb_square += fb * fb;
      }
      u[j] = tr->u_ff[kf * nu + j] + fb;
    }
    memcpy(tr->u_applied + k * nu, u, (size_t)nu * sizeof(double));
    if (k <= tr->m) memcpy(tr->samples + k * nx, x, (size_t)nx * sizeof(double));
    tr->sample_phase[k] = phase;
    tr->k_started = k + 1;
    const double t_end = (double)(k + 1) * tr->ts;
    if (call3(&wk->dynamics[phase], x, u, wk->params, K[0])) return 1;
    tr->n_evals++;
    if (k == 0 && !(h > 0) &&
        initial_step(wk, tr, &wk->dynamics[phase], x, u, K[0], tr->ts, &h))
      return 1;
    int heel = 0;
    while (t < t_end) {
      const ilc_fun* f = &wk->dynamics[phase];
      const double left = t_end - t;
      double hs = h < left ? h : left;
      if (hs < 1e-14 * (1.0 + fabs(t))) { tr->status = 6; goto fell; }
      for (int s = 1; s < 6; ++s) {
        for (cint i = 0; i < nx; ++i) {
          double d = 0.0;
          for (int j = 0; j < s; ++j) d += DP_A[s][j] * K[j][i];
          tmp[i] = x[i] + hs * d;
        }
        if (call3(f, tmp, u, wk->params, K[s])) return 1;
      }
      for (cint i = 0; i < nx; ++i) {
        double d = 0.0;
        for (int j = 0; j < 6; ++j) d += DP_B[j] * K[j][i];
        ynew[i] = x[i] + hs * d;
      }
      if (call3(f, ynew, u, wk->params, K[6])) return 1;
      tr->n_evals += 6;
      double err = 0.0;
      for (cint i = 0; i < nx; ++i) {
        double e = 0.0;
        for (int j = 0; j < 7; ++j) e += DP_E[j] * K[j][i];
        double sc = wk->atol + wk->rtol * fmax(fabs(x[i]), fabs(ynew[i]));
        e *= hs / sc;
        err += e * e;
      }
      err = sqrt(err / (double)nx);
      if (!isfinite(err) || err > 1.0) {
        tr->n_rejected++;
        h = hs * (isfinite(err) ? fmax(0.2, 0.9 * pow(err, -0.2)) : 0.2);
        continue;
      }
      tr->n_accepted++;
      for (cint i = 0; i < nx; ++i)
        if (!isfinite(ynew[i])) {
          tr->status = 4;
          t += hs;
          memcpy(x, ynew, (size_t)nx * sizeof(double));
          goto fell;
        }
      const int kind = wk->monitor_kind[phase];
      if (call2(&wk->monitor[phase], ynew, wk->params, m1)) return 1;
      /* The earliest event that fired in this interval, located on the dense output. */
      const int ne = wk->n_events[phase], e0 = wk->event_start[phase];
      int hit = -1;
      double theta_hit = 2.0;
      for (int i = 0; i < ne; ++i) {
        const int is_heel = wk->next_phase[e0 + i] < 0;
        const double off = is_heel ? tr->ground : 0.0;
        if (!crossed(kind, i, m0, m1, off, wk->min_step, armed)) continue;
        double th;
        const int col = guard_col(kind, i);
        if (locate(wk, phase, col, x, hs, K, m0[col] - off, m1[col] - off, off, &th, xe))
          return 1;
        if (th < theta_hit) theta_hit = th, hit = i;
      }
      const double grow = err == 0.0 ? 10.0 : fmin(10.0, 0.9 * pow(err, -0.2));
      const double h_next = fmin(fmax(hs * grow, hs == left ? h : 0.0), wk->max_h);
      if (hit >= 0) {
        const int ev = e0 + hit;
        dense(nx, x, hs, K, theta_hit, xe);
        if (add_work(wk, tr, x, hs, K, theta_hit, xe, u)) return 1;
        if (tr->n_events_out >= tr->max_events) { tr->status = 7; break; }
        const cint r = tr->n_events_out++;
        tr->event_id[r] = ev;
        tr->event_t[r] = t + theta_hit * hs;
        memcpy(tr->event_pre + r * nx, xe, (size_t)nx * sizeof(double));
        if (call2(&wk->impact[ev], xe, wk->params, tr->event_post + r * nx)) return 1;
        t = t + theta_hit * hs;
        h = h_next;
        if (wk->next_phase[ev] < 0) {
          memcpy(tr->x_pre, xe, (size_t)nx * sizeof(double));
          memcpy(tr->x_post, tr->event_post + r * nx, (size_t)nx * sizeof(double));
          tr->t_end = t;
          heel = 1;
          break;
        }
        phase = wk->next_phase[ev];
        memcpy(x, tr->event_post + r * nx, (size_t)nx * sizeof(double));
        memset(armed, 0, sizeof armed);
        if (call2(&wk->monitor[phase], x, wk->params, m0)) return 1;
        arm(wk, phase, m0, armed);
        if (t_end - t <= 1e-12) t = t_end;
        else {
          if (call3(&wk->dynamics[phase], x, u, wk->params, K[0])) return 1;
          tr->n_evals++;
        }
        continue;
      }
      int code = fall_code(kind, m1, wk->min_hip);
      if (code) { /* located like an event: the hip's first crossing of its limit */
        const int col = kind == 0 ? 2 : 0;
        const double level = (wk->min_hip > 0 && m0[col] > wk->min_hip) ? wk->min_hip : 0.0;
        double th = 1.0;
        memcpy(xe, ynew, (size_t)nx * sizeof(double));
        if (m0[col] > level && m1[col] <= level &&
            locate(wk, phase, col, x, hs, K, m0[col] - level, m1[col] - level, level, &th, xe))
          return 1;
        tr->status = level > 0 ? 2 : code;
        t += th * hs;
        memcpy(x, xe, (size_t)nx * sizeof(double));
        goto fell;
      }
      if (add_work(wk, tr, x, hs, K, 1.0, ynew, u)) return 1;
      t = hs == left ? t_end : t + hs;
      memcpy(x, ynew, (size_t)nx * sizeof(double));
      memcpy(K[0], K[6], (size_t)nx * sizeof(double));
      memcpy(m0, m1, sizeof m1);
      arm(wk, phase, m0, armed);
      h = h_next;
    }
    if (tr->status) break;
    if (heel) {
      tr->h = h;
      /* The missing sample: x at k_started Ts from the last sample's start, by the phase it
         started in, with no event. */
      const cint kk = tr->k_started;
      if (kk <= tr->m) {
        double xm[ILC_MAX_NX];
        memcpy(xm, tr->samples + (kk - 1) * nx, (size_t)nx * sizeof(double));
        int rc = free_flight(wk, tr, tr->sample_phase[kk - 1], tr->u_applied + (kk - 1) * nu,
                             xm, tr->ts, h);
        if (rc == 1) return 1;
        if (rc == 2) { tr->status = 6; memcpy(x, xm, (size_t)nx * sizeof(double)); goto fell; }
        memcpy(tr->samples + kk * nx, xm, (size_t)nx * sizeof(double));
        tr->n_samples = kk + 1;
      } else {
        tr->n_samples = tr->m + 1;
      }
      return 0;
    }
  }
fell:
  if (tr->status == 0) tr->status = 7;
  tr->fall_t = t;
  memcpy(tr->fall_x, x, (size_t)nx * sizeof(double));
  tr->h = h;
  return 0;
}
