/* A whole step of a walker in one call: Dormand-Prince 5(4) with error control, the input
   computed per sample inside C (ZOH feedforward plus a linear feedback about a sampled
   reference), events located on the dense output, every reset of a multi-phase walker, the
   falls, the actuators' work (only when asked: it is a fifth of a passive step's time), and
   the trial's missing sample. Compiled with each <model>.c, next to _support.c. The Python
   side is generated/_trial_loop.py. */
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
  int method;               /* 5: Dormand-Prince 5(4); 8: Dormand-Prince 8(5,3) */
  const ilc_fun* energy;    /* (x, params) -> (kinetic, potential) */
  const ilc_fun* swing_foot; /* (q, params) -> (x, y) */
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
  int missing;              /* compute the missing sample (learning trials) */
  double* event_energy;     /* max_events x 3: kinetic before, after, potential */
  double step_length;       /* the swing foot's x at the heel strike */
  int measure_work;         /* integrate the actuators' work (else positive_work and net_work
                               are NaN: not measured); the states do not depend on it */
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

/* Dormand-Prince 8(5,3) (Hairer, Norsett & Wanner, DOP853): the 12 stages, weights and the
   5th- and 3rd-order error estimators, as in scipy.integrate's dop853_coefficients. */
static const double D8_A[12][12] = {
    {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.05260015195876773, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.0197250569845379, 0.0591751709536137, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.02958758547680685, 0.0, 0.08876275643042054, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.2413651341592667, 0.0, -0.8845494793282861, 0.924834003261792, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.037037037037037035, 0.0, 0.0, 0.17082860872947386, 0.12546768756682242, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.037109375, 0.0, 0.0, 0.17025221101954405, 0.06021653898045596, -0.017578125, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.03709200011850479, 0.0, 0.0, 0.17038392571223998, 0.10726203044637328, -0.015319437748624402, 0.008273789163814023, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.6241109587160757, 0.0, 0.0, -3.3608926294469414, -0.868219346841726, 27.59209969944671, 20.154067550477894, -43.48988418106996, 0.0, 0.0, 0.0, 0.0},
    {0.47766253643826434, 0.0, 0.0, -2.4881146199716677, -0.590290826836843, 21.230051448181193, 15.279233632882423, -33.28821096898486, -0.020331201708508627, 0.0, 0.0, 0.0},
    {-0.9371424300859873, 0.0, 0.0, 5.186372428844064, 1.0914373489967295, -8.149787010746927, -18.52006565999696, 22.739487099350505, 2.4936055526796523, -3.0467644718982196, 0.0, 0.0},
    {2.273310147516538, 0.0, 0.0, -10.53449546673725, -2.0008720582248625, -17.9589318631188, 27.94888452941996, -2.8589982771350235, -8.87285693353063, 12.360567175794303, 0.6433927460157636, 0.0}};
static const double D8_B[12] = {0.054293734116568765, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585, 0.3111643669578199, -0.1521609496625161, 0.20136540080403034, 0.04471061572777259};
static const double D8_C[12] = {0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726, 0.3333333333333333, 0.25, 0.3076923076923077, 0.6512820512820513, 0.6, 0.8571428571428571, 1.0};
static const double D8_E3[13] = {-0.18980075407240762, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585, -0.4226823213237919, -0.1521609496625161, 0.20136540080403034, 0.02265179219836082, 0.0};
static const double D8_E5[13] = {0.01312004499419488, 0.0, 0.0, 0.0, 0.0, -1.2251564463762044, -0.4957589496572502, 1.6643771824549864, -0.35032884874997366, 0.3341791187130175, 0.08192320648511571, -0.022355307863886294, 0.0};
/* DOP853's dense output: three more stages (rows 13-15 of its tableau) and the 7th-order
   interpolant's coefficients D, as in scipy's dop853_coefficients. */
static const double D8_A_EXTRA[3][16] = {
    {0.056167502283047954, 0.0, 0.0, 0.0, 0.0, 0.0, 0.25350021021662483, -0.2462390374708025, -0.12419142326381637, 0.15329179827876568, 0.00820105229563469, 0.007567897660545699, -0.008298, 0.0, 0.0, 0.0},
    {0.03183464816350214, 0.0, 0.0, 0.0, 0.0, 0.028300909672366776, 0.053541988307438566, -0.05492374857139099, 0.0, 0.0, -0.00010834732869724932, 0.0003825710908356584, -0.00034046500868740456, 0.1413124436746325, 0.0, 0.0},
    {-0.42889630158379194, 0.0, 0.0, 0.0, 0.0, -4.697621415361164, 7.683421196062599, 4.06898981839711, 0.3567271874552811, 0.0, 0.0, 0.0, -0.0013990241651590145, 2.9475147891527724, -9.15095847217987, 0.0}};
static const double D8_C_EXTRA[3] = {0.1, 0.2, 0.7777777777777778};
static const double D8_D[4][16] = {
    {-8.428938276109013, 0.0, 0.0, 0.0, 0.0, 0.5667149535193777, -3.0689499459498917, 2.38466765651207, 2.117034582445028, -0.871391583777973, 2.2404374302607883, 0.6315787787694688, -0.08899033645133331, 18.148505520854727, -9.194632392478356, -4.436036387594894},
    {10.427508642579134, 0.0, 0.0, 0.0, 0.0, 242.28349177525817, 165.20045171727028, -374.5467547226902, -22.113666853125306, 7.733432668472264, -30.674084731089398, -9.332130526430229, 15.697238121770845, -31.139403219565178, -9.35292435884448, 35.81684148639408},
    {19.985053242002433, 0.0, 0.0, 0.0, 0.0, -387.0373087493518, -189.17813819516758, 527.8081592054236, -11.57390253995963, 6.8812326946963, -1.0006050966910838, 0.7777137798053443, -2.778205752353508, -60.19669523126412, 84.32040550667716, 11.99229113618279},
    {-25.69393346270375, 0.0, 0.0, 0.0, 0.0, -154.18974869023643, -231.5293791760455, 357.6391179106141, 93.40532418362432, -37.45832313645163, 104.0996495089623, 29.8402934266605, -43.53345659001114, 96.32455395918828, -39.17726167561544, -149.72683625798564}};

#define ILC_MAX_NX 64
#define ILC_MAX_MON 33
#define ILC_STAGES 16 /* DOP853's 12 stages, f at the new point, 3 for its dense output */
typedef double stages_t[ILC_STAGES][ILC_MAX_NX];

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

/* The state at theta in [0, 1] of the step (y, h, K) by DP5's quartic dense output. */
static void dense5(cint nx, const double* y, double h, stages_t K, double theta, double* out) {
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

/* Cubic Hermite through (y0, f0) and (y1, f1) at theta: DOP853's cheap in-step state for the
   work integral (its own dense output needs three more evaluations per step). */
static void hermite(cint nx, const double* y0, const double* f0, const double* y1,
                    const double* f1, double h, double theta, double* out) {
  const double t2 = theta * theta, t3 = t2 * theta;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + theta, h01 = -2 * t3 + 3 * t2,
               h11 = t3 - t2;
  for (cint i = 0; i < nx; ++i) out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
}

/* One embedded Runge-Kutta step of length h from x, K[0] = f(x) given: ynew, the stages
   (K[last] = f(ynew): the next step's K[0]) and scipy's error norm of the method. */
static int rk_step(const ilc_walker* wk, ilc_trial* tr, const ilc_fun* f, const double* x,
                   const double* u, double h, stages_t K, double* ynew, double* err) {
  const cint nx = wk->nx;
  double tmp[ILC_MAX_NX];
  const int eight = wk->method == 8, ns = eight ? 12 : 6;
  for (int s = 1; s < ns; ++s) {
    for (cint i = 0; i < nx; ++i) {
      double d = 0.0;
      for (int j = 0; j < s; ++j) d += (eight ? D8_A[s][j] : DP_A[s][j]) * K[j][i];
      tmp[i] = x[i] + h * d;
    }
    if (call3(f, tmp, u, wk->params, K[s])) return 1;
  }
  for (cint i = 0; i < nx; ++i) {
    double d = 0.0;
    for (int j = 0; j < ns; ++j) d += (eight ? D8_B[j] : DP_B[j]) * K[j][i];
    ynew[i] = x[i] + h * d;
  }
  if (call3(f, ynew, u, wk->params, K[ns])) return 1;
  tr->n_evals += ns;
  double e5 = 0.0, e3 = 0.0;
  for (cint i = 0; i < nx; ++i) {
    const double sc = wk->atol + wk->rtol * fmax(fabs(x[i]), fabs(ynew[i]));
    double a = 0.0, b = 0.0;
    if (eight) {
      for (int j = 0; j <= ns; ++j) a += D8_E5[j] * K[j][i], b += D8_E3[j] * K[j][i];
      b /= sc;
    } else {
      for (int j = 0; j <= ns; ++j) a += DP_E[j] * K[j][i];
    }
    a /= sc;
    e5 += a * a;
    e3 += b * b;
  }
  if (eight) {
    *err = (e5 == 0.0 && e3 == 0.0) ? 0.0 : fabs(h) * e5 / sqrt((e5 + 0.01 * e3) * (double)nx);
  } else {
    *err = fabs(h) * sqrt(e5 / (double)nx);
  }
  return 0;
}

/* The step-size factor after a step of error err (accepted when err <= 1). */
static double step_factor(const ilc_walker* wk, double err, int accepted) {
  const double exponent = wk->method == 8 ? -1.0 / 8.0 : -0.2;
  if (!isfinite(err)) return 0.2;
  if (accepted) return err == 0.0 ? 10.0 : fmin(10.0, 0.9 * pow(err, exponent));
  return fmax(0.2, 0.9 * pow(err, exponent));
}

/* One accepted step, for states inside it: DP5's quartic dense output from its stages, or
   DOP853's 7th-order interpolant (three more evaluations, made the first time it is asked). */
typedef struct {
  const ilc_fun* f;
  const double* x;
  const double* ynew;
  const double* u;
  double h;
  double (*K)[ILC_MAX_NX];
  double F[7][ILC_MAX_NX];
  int ready;
} ilc_step;

static int state_at(const ilc_walker* wk, ilc_trial* tr, ilc_step* st, double theta,
                    double* out) {
  const cint nx = wk->nx;
  if (wk->method != 8) {
    dense5(nx, st->x, st->h, st->K, theta, out);
    return 0;
  }
  double (*K)[ILC_MAX_NX] = st->K;
  if (!st->ready) {
    double tmp[ILC_MAX_NX];
    for (int s = 13; s < 16; ++s) {
      for (cint i = 0; i < nx; ++i) {
        double d = 0.0;
        for (int j = 0; j < s; ++j) d += D8_A_EXTRA[s - 13][j] * K[j][i];
        tmp[i] = st->x[i] + st->h * d;
      }
      if (call3(st->f, tmp, st->u, wk->params, K[s])) return 1;
    }
    tr->n_evals += 3;
    for (cint i = 0; i < nx; ++i) {
      const double dy = st->ynew[i] - st->x[i];
      st->F[0][i] = dy;
      st->F[1][i] = st->h * K[0][i] - dy;
      st->F[2][i] = 2 * dy - st->h * (K[12][i] + K[0][i]);
      for (int r = 0; r < 4; ++r) {
        double d = 0.0;
        for (int j = 0; j < 16; ++j) d += D8_D[r][j] * K[j][i];
        st->F[3 + r][i] = st->h * d;
      }
    }
    st->ready = 1;
  }
  for (cint i = 0; i < nx; ++i) {
    double y = 0.0;
    for (int r = 6, k = 0; r >= 0; --r, ++k) {
      y += st->F[r][i];
      y *= (k % 2 == 0) ? theta : 1.0 - theta;
    }
    out[i] = st->x[i] + y;
  }
  return 0;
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

/* Composite Simpson's rule for the work over [0, theta h] of the step (y, h, K), on the
   states inside the step: DP5's dense output, or for DOP853 the cubic Hermite of the whole
   step (y_full and K[12] = f at its end). Several panels per step, because a joint's positive
   power has a kink where it changes sign. */
static int add_work(const ilc_walker* wk, ilc_trial* tr, const double* y, double h, stages_t K,
                    double theta, const double* y_end, const double* y_full, const double* u) {
  const int panels = wk->method == 8 ? 8 : 2;
  double z[ILC_MAX_NX], pos = 0.0, net = 0.0;
  for (int j = 0; j <= 2 * panels; ++j) {
    const double th = theta * (double)j / (2.0 * panels);
    const double* at = z;
    if (j == 0) at = y;
    else if (j == 2 * panels) at = y_end;
    else if (wk->method == 8) hermite(wk->nx, y, K[0], y_full, K[12], h, th, z);
    else dense5(wk->nx, y, h, K, th, z);
    double p, n;
    if (power(wk, at, u, &p, &n)) return 1;
    const double wgt = (j == 0 || j == 2 * panels) ? 1.0 : (j % 2 ? 4.0 : 2.0);
    pos += wgt * p;
    net += wgt * n;
  }
  const double span = theta * h / (6.0 * panels);
  tr->positive_work += span * pos;
  tr->net_work += span * net;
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
static int locate(const ilc_walker* wk, ilc_trial* tr, ilc_step* st, int phase, int col,
                  double g0, double g1, double offset, double* theta, double* x_at) {
  double lo = 0.0, hi = 1.0, glo = g0, ghi = g1, row[ILC_MAX_MON];
  int side = 0;
  const double tol = wk->event_tol / (st->h > 0 ? st->h : 1.0);
  for (int it = 0; it < 100 && hi - lo > tol; ++it) {
    double t = (glo * hi - ghi * lo) / (glo - ghi);
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    if (state_at(wk, tr, st, t, x_at)) return 1;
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
  return state_at(wk, tr, st, hi, x_at);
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

/* Integrate phase `phase` under u from x over span without events (the missing sample). */
static int free_flight(const ilc_walker* wk, ilc_trial* tr, int phase, const double* u,
                       double* x, double span, double h) {
  const cint nx = wk->nx;
  const int last = wk->method == 8 ? 12 : 6;
  stages_t K;
  double ynew[ILC_MAX_NX], err, t = 0.0;
  const ilc_fun* f = &wk->dynamics[phase];
  if (call3(f, x, u, wk->params, K[0])) return 1;
  tr->n_evals++;
  while (t < span) {
    const double left = span - t, hs = h < left ? h : left;
    if (rk_step(wk, tr, f, x, u, hs, K, ynew, &err)) return 1;
    if (!isfinite(err) || err > 1.0) {
      h = hs * step_factor(wk, err, 0);
      if (h < 1e-14) return 2;
      continue;
    }
    t = (hs == left) ? span : t + hs;
    memcpy(x, ynew, (size_t)nx * sizeof(double));
    memcpy(K[0], K[last], (size_t)nx * sizeof(double));
    h = fmin(hs * step_factor(wk, err, 1), wk->max_h);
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
                                            : pow(0.01 / fmax(d1, d2),
                                                  1.0 / (wk->method == 8 ? 8.0 : 5.0));
  double h = fmin(100 * h0, h1);
  *h_out = fmin(h, fmin(span, wk->max_h));
  return 0;
}

/* One step from x0 until the heel strike (status 0) or a fall (status > 0). Returns nonzero
   only when a generated function reports an error. */
int ilc_walk_trial(const ilc_walker* wk, ilc_trial* tr) {
  const cint nx = wk->nx, nu = wk->nu;
  if (nx > ILC_MAX_NX || wk->nu > 16) return 1;
  double x[ILC_MAX_NX], ynew[ILC_MAX_NX], xe[ILC_MAX_NX], u[16];
  double m0[ILC_MAX_MON], m1[ILC_MAX_MON];
  stages_t K;
  ilc_step st; /* the accepted step, for states inside it (F filled on demand) */
  int armed[16];
  int phase = wk->first_phase;
  double t = 0.0, h = tr->h;
  memcpy(x, tr->x0, (size_t)nx * sizeof(double));
  tr->fb_square = 0.0;
  tr->positive_work = tr->net_work = tr->measure_work ? 0.0 : NAN;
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
      double hs = h < left ? h : left, err;
      if (hs < 1e-14 * (1.0 + fabs(t))) { tr->status = 6; goto fell; }
      if (rk_step(wk, tr, f, x, u, hs, K, ynew, &err)) return 1;
      if (!isfinite(err) || err > 1.0) {
        tr->n_rejected++;
        h = hs * step_factor(wk, err, 0);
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
      st.f = f, st.x = x, st.ynew = ynew, st.u = u, st.h = hs, st.K = K, st.ready = 0;
      /* The earliest event that fired in this interval, located inside the step. */
      const int ne = wk->n_events[phase], e0 = wk->event_start[phase];
      int hit = -1, located = -1;
      double theta_hit = 2.0;
      for (int i = 0; i < ne; ++i) {
        const int is_heel = wk->next_phase[e0 + i] < 0;
        const double off = is_heel ? tr->ground : 0.0;
        if (!crossed(kind, i, m0, m1, off, wk->min_step, armed)) continue;
        double th;
        const int col = guard_col(kind, i);
        if (locate(wk, tr, &st, phase, col, m0[col] - off, m1[col] - off, off, &th, xe))
          return 1;
        if (th < theta_hit) theta_hit = th, hit = i;
        located = i;
      }
      const double grow = step_factor(wk, err, 1);
      const double h_next = fmin(fmax(hs * grow, hs == left ? h : 0.0), wk->max_h);
      if (hit >= 0) {
        const int ev = e0 + hit;
        if (located != hit && state_at(wk, tr, &st, theta_hit, xe)) return 1;
        if (tr->measure_work && add_work(wk, tr, x, hs, K, theta_hit, xe, ynew, u)) return 1;
        if (tr->n_events_out >= tr->max_events) { tr->status = 7; break; }
        const cint r = tr->n_events_out++;
        tr->event_id[r] = ev;
        tr->event_t[r] = t + theta_hit * hs;
        memcpy(tr->event_pre + r * nx, xe, (size_t)nx * sizeof(double));
        if (call2(&wk->impact[ev], xe, wk->params, tr->event_post + r * nx)) return 1;
        {
          double* en = tr->event_energy + 3 * r;
          wk->energy->arg[0] = xe, wk->energy->arg[1] = wk->params;
          wk->energy->res[0] = en, wk->energy->res[1] = en + 2;
          if (wk->energy->f(wk->energy->arg, wk->energy->res, wk->energy->iw, wk->energy->w, 0))
            return 1;
          double pe_after;
          wk->energy->arg[0] = tr->event_post + r * nx;
          wk->energy->res[0] = en + 1, wk->energy->res[1] = &pe_after;
          if (wk->energy->f(wk->energy->arg, wk->energy->res, wk->energy->iw, wk->energy->w, 0))
            return 1;
        }
        t = t + theta_hit * hs;
        h = h_next;
        if (wk->next_phase[ev] < 0) {
          memcpy(tr->x_pre, xe, (size_t)nx * sizeof(double));
          memcpy(tr->x_post, tr->event_post + r * nx, (size_t)nx * sizeof(double));
          tr->t_end = t;
          double foot[2];
          if (call2(wk->swing_foot, xe, wk->params, foot)) return 1;
          tr->step_length = foot[0];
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
            locate(wk, tr, &st, phase, col, m0[col] - level, m1[col] - level, level, &th, xe))
          return 1;
        tr->status = level > 0 ? 2 : code;
        t += th * hs;
        memcpy(x, xe, (size_t)nx * sizeof(double));
        goto fell;
      }
      if (tr->measure_work && add_work(wk, tr, x, hs, K, 1.0, ynew, ynew, u)) return 1;
      t = hs == left ? t_end : t + hs;
      memcpy(x, ynew, (size_t)nx * sizeof(double));
      memcpy(K[0], K[wk->method == 8 ? 12 : 6], (size_t)nx * sizeof(double));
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
      if (!tr->missing) {
        tr->n_samples = kk <= tr->m ? kk : tr->m + 1;
      } else if (kk <= tr->m) {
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

/* A walk: n_steps trials in a row, each from the last one's post-impact state, the same
   input every step; with impulse_fn, velocity_impulse(x, tau) first (an impulse at the start
   of every step). ground: per-step foothold heights, or NULL (flat). Per step k: its start
   state, pre- and post-impact states, time, work, and up to ev_max events (ids, times, states);
   *n_done steps completed. A fall ends the walk with tr->status set (0 when none). */
int ilc_walk_many(const ilc_walker* wk, ilc_trial* tr, cint n_steps, const double* ground,
                  const ilc_fun* impulse_fn, const double* tau, double* starts, double* pres,
                  double* posts, double* times, double* work, double* net, cint* n_events,
                  int* ev_id, double* ev_t, double* ev_pre, double* ev_post, cint ev_max,
                  cint* n_done, cint* n_evals, double* ev_energy, double* lengths) {
  const cint nx = wk->nx;
  const double* x0_given = tr->x0; /* restored on return: tr points into x meanwhile */
  double x[ILC_MAX_NX];
  int rc = 0;
  memcpy(x, tr->x0, (size_t)nx * sizeof(double));
  *n_done = 0;
  *n_evals = 0;
  for (cint k = 0; k < n_steps; ++k) {
    memcpy(starts + k * nx, x, (size_t)nx * sizeof(double));
    if (impulse_fn) {
      double xi[ILC_MAX_NX];
      if (call3(impulse_fn, x, tau, wk->params, xi)) { rc = 1; break; }
      memcpy(x, xi, (size_t)nx * sizeof(double));
    }
    tr->x0 = x;
    tr->ground = ground ? ground[k] : 0.0;
    tr->h = 0.0;
    if (ilc_walk_trial(wk, tr)) { rc = 1; break; }
    *n_evals += tr->n_evals;
    if (tr->status) break;
    if (tr->n_events_out > ev_max) { tr->status = 7; break; }
    memcpy(pres + k * nx, tr->x_pre, (size_t)nx * sizeof(double));
    memcpy(posts + k * nx, tr->x_post, (size_t)nx * sizeof(double));
    times[k] = tr->t_end;
    work[k] = tr->positive_work;
    net[k] = tr->net_work;
    n_events[k] = tr->n_events_out;
    lengths[k] = tr->step_length;
    memcpy(ev_energy + 3 * k * ev_max, tr->event_energy,
           (size_t)(3 * tr->n_events_out) * sizeof(double));
    for (cint e = 0; e < tr->n_events_out; ++e) {
      ev_id[k * ev_max + e] = tr->event_id[e];
      ev_t[k * ev_max + e] = tr->event_t[e];
      memcpy(ev_pre + (k * ev_max + e) * nx, tr->event_pre + e * nx, (size_t)nx * sizeof(double));
      memcpy(ev_post + (k * ev_max + e) * nx, tr->event_post + e * nx,
             (size_t)nx * sizeof(double));
    }
    memcpy(x, tr->x_post, (size_t)nx * sizeof(double));
    *n_done = k + 1;
  }
  tr->x0 = x0_given;
  return rc;
}
