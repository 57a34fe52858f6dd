/* One Levenberg-Marquardt attempt of pose inverse kinematics on a serial chain (C99, math.h).

   The same algorithm, step for step, as moro._ik.solvers.levenberg_marquardt on the pose task
   moro._ik.tasks.PinocchioPoseTask with unit weights: with E = T(q)^-1 T_target the residual
   is r = [E.translation; log(E.rotation)] (m, rad, tool-frame axes), its Jacobian the LOCAL
   (tool-frame) geometric Jacobian, the step dq = (J^T J + lambda^2 I)^-1 J^T r by Cholesky
   (the pseudo-inverse, as numpy.linalg.pinv, where the matrix is not positive definite).
   Rounding differs from NumPy and LAPACK, so q agrees with the Python path to rounding.
   Compiled after chain_kinematics.c (kinematics, rotation_log, CHAIN_JOINT).

   Layout (every array double, row-major, C-contiguous):
   chain   the chain as chain_kinematics.c reads it; `parent` the tool frame's joint.
   work    one attempt's numbers, in this order:
           options (WORK_OPTIONS values: the OPT_* indices below);
           target  (16) the 4x4 world pose of the tool (m);
           limits  (4 dof) lower (dof), upper (dof), stops (dof: 1.0 where a limit stops the
                   joint, 0.0 for a revolute joint whose limits span a full turn), revolute
                   (dof: 1.0 or 0.0);
           q       (dof) in: the initial guess (within the limits); out: the attempt's q;
           out     (2) out: the iterations, the error (the norm of the residual at q).
   Returns a STATUS_* code. Nothing is kept between calls: threads may call it at once. */
#include <math.h>

#define WORK_OPTIONS 16
#define OPT_DAMPING 0
#define OPT_DAMPING_SCALE 1
#define OPT_STEP_TOL 2
#define OPT_ERROR_CHANGE_TOL 3
#define OPT_STAGNATION_ITERATIONS 4
#define OPT_MAX_ITER 5
#define OPT_GIVE_UP 6 /* 1.0: the attempt gives up early (a restart follows) */
#define OPT_ADAPTIVE 7 /* 1.0: joints held at limits, lambda capped by the error */
#define OPT_POSITION_TOL 8
#define OPT_ORIENTATION_TOL 9
#define OPT_BOUND 10 /* converged residuals have a squared norm at most this */
#define OPT_ERROR_DAMPING 11
#define OPT_GIVE_UP_WINDOW 12 /* at most RING - 1 */
#define OPT_GIVE_UP_FACTOR 13
#define OPT_GIVE_UP_ITERATIONS 14
#define OPT_PINV_RCOND 15

#define STATUS_CONVERGED 0
#define STATUS_MAX_ITER 1
#define STATUS_STAGNATED_STEP 2
#define STATUS_STAGNATED_ERROR 3
#define STATUS_NUMERICAL_UPDATE 4
#define STATUS_NUMERICAL_FK 5
#define STATUS_NUMERICAL_JACOBIAN 6
#define STATUS_NOT_FINITE_START -1 /* the caller's Python path reports it */

#define RING 8

typedef struct {
  const double *chain, *limits, *target, *options;
  int dof, parent;
} Problem;

/* Residual r (6) at q, its squared norm and the convergence test; J (6 x dof) when given. */
static double evaluate(const Problem *P, const double *q, double *r, double *J, int *converged) {
  double R[9], p[3], E[9];
  const double *T = P->target;
  kinematics(P->chain, P->dof, P->parent, q, R, p, J, 1);
  double d[3] = {T[3] - p[0], T[7] - p[1], T[11] - p[2]};
  for (int a = 0; a < 3; a++) {
    r[a] = R[a] * d[0] + R[3 + a] * d[1] + R[6 + a] * d[2];
    for (int b = 0; b < 3; b++) /* E = R^T R_t */
      E[3 * a + b] = R[a] * T[b] + R[3 + a] * T[4 + b] + R[6 + a] * T[8 + b];
  }
  rotation_log(E, r + 3);
  double ep2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  double eo2 = r[3] * r[3] + r[4] * r[4] + r[5] * r[5];
  double e2 = ep2 + eo2;
  const double *o = P->options;
  *converged = e2 <= o[OPT_BOUND] && sqrt(ep2) <= o[OPT_POSITION_TOL] &&
               sqrt(eo2) <= o[OPT_ORIENTATION_TOL];
  return e2;
}

static int all_finite(const double *x, int n) {
  for (int k = 0; k < n; k++)
    if (!isfinite(x[k])) return 0;
  return 1;
}

/* Eigen-decomposition A = V diag(values) V^T of a symmetric n x n matrix (cyclic Jacobi). */
static void symmetric_eigen(int n, double *A, double *V, double *values) {
  for (int i = 0; i < n * n; i++) V[i] = 0.0;
  for (int i = 0; i < n; i++) V[i * n + i] = 1.0;
  for (int sweep = 0; sweep < 100; sweep++) {
    double off = 0.0, total = 0.0;
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        total += A[i * n + j] * A[i * n + j];
        if (i != j) off += A[i * n + j] * A[i * n + j];
      }
    if (off <= 1e-32 * total) break;
    for (int i = 0; i < n - 1; i++)
      for (int j = i + 1; j < n; j++) {
        double aij = A[i * n + j];
        if (aij == 0.0) continue;
        double tau = (A[j * n + j] - A[i * n + i]) / (2.0 * aij);
        double t = (tau >= 0.0 ? 1.0 : -1.0) / (fabs(tau) + sqrt(1.0 + tau * tau));
        double c = 1.0 / sqrt(1.0 + t * t), s = t * c;
        for (int k = 0; k < n; k++) { /* A <- A G */
          double x = A[k * n + i], y = A[k * n + j];
          A[k * n + i] = c * x - s * y;
          A[k * n + j] = s * x + c * y;
        }
        for (int k = 0; k < n; k++) { /* A <- G^T A */
          double x = A[i * n + k], y = A[j * n + k];
          A[i * n + k] = c * x - s * y;
          A[j * n + k] = s * x + c * y;
        }
        for (int k = 0; k < n; k++) {
          double x = V[k * n + i], y = V[k * n + j];
          V[k * n + i] = c * x - s * y;
          V[k * n + j] = s * x + c * y;
        }
      }
  }
  for (int i = 0; i < n; i++) values[i] = A[i * n + i];
}

/* x = A^-1 b for the symmetric n x n matrix A: Cholesky, else the pseudo-inverse (singular
   values below rcond times the largest dropped, as numpy.linalg.pinv). A is not changed. */
static void damped_solve(int n, const double *A, const double *b, double *x, double rcond) {
  double L[n * n];
  for (int i = 0; i < n * n; i++) L[i] = A[i];
  if (cholesky_solve(n, L, b, x)) return;
  double work[n * n], V[n * n], values[n], largest = 0.0;
  for (int i = 0; i < n * n; i++) work[i] = A[i];
  symmetric_eigen(n, work, V, values);
  for (int i = 0; i < n; i++)
    if (fabs(values[i]) > largest) largest = fabs(values[i]);
  for (int i = 0; i < n; i++) x[i] = 0.0;
  for (int k = 0; k < n; k++) {
    if (!(fabs(values[k]) > rcond * largest)) continue;
    double projection = 0.0;
    for (int i = 0; i < n; i++) projection += V[i * n + k] * b[i];
    projection /= values[k];
    for (int i = 0; i < n; i++) x[i] += V[i * n + k] * projection;
  }
}

/* q_trial = q + dq wrapped (revolute, by 2 pi when that lands inside) and clipped into the
   limits, as JointBox.project_with_contacts; clipped[i] = 1 for a joint clipped onto a limit.
   Returns whether a joint was wrapped or clipped. */
static int project(const Problem *P, double *q_trial, int *clipped) {
  int dof = P->dof, moved = 0;
  const double *lower = P->limits, *upper = lower + dof, *revolute = lower + 3 * dof;
  for (int i = 0; i < dof; i++) {
    double v = q_trial[i];
    clipped[i] = 0;
    if (lower[i] <= v && v <= upper[i]) continue;
    moved = 1;
    if (revolute[i] != 0.0) {
      double w = v < lower[i] ? lower[i] + floor_mod(v - lower[i], TWO_PI)
                              : upper[i] - floor_mod(upper[i] - v, TWO_PI);
      if (lower[i] <= w && w <= upper[i]) {
        q_trial[i] = w;
        continue;
      }
    }
    q_trial[i] = v < lower[i] ? lower[i] : upper[i];
    clipped[i] = 1;
  }
  return moved;
}

/* J^T J (dof x dof) and g = J^T r; whether both are finite. */
static int normal_equations(int dof, const double *J, const double *r, double *JtJ, double *g) {
  for (int i = 0; i < dof; i++) {
    double s = 0.0;
    for (int a = 0; a < 6; a++) s += J[a * dof + i] * r[a];
    g[i] = s;
    for (int k = 0; k <= i; k++) {
      double t = 0.0;
      for (int a = 0; a < 6; a++) t += J[a * dof + i] * J[a * dof + k];
      JtJ[i * dof + k] = JtJ[k * dof + i] = t;
    }
  }
  return all_finite(JtJ, dof * dof) && all_finite(g, dof);
}

static int gradient_status(int dof, const double *J, const double *JtJ, const double *g) {
  double gg = 0.0;
  for (int i = 0; i < dof; i++) gg += g[i] * g[i];
  if (gg < INFINITY) return -2; /* fine */
  if (!all_finite(J, 6 * dof)) return STATUS_NUMERICAL_JACOBIAN;
  if (!(all_finite(JtJ, dof * dof) && all_finite(g, dof))) return STATUS_NUMERICAL_UPDATE;
  return -2; /* only the squared norm overflowed */
}

int moro_pose_lm(const double *chain, double *work, int dof, int parent) {
  const double *options = work, *target = work + WORK_OPTIONS, *limits = target + 16;
  double *q = work + WORK_OPTIONS + 16 + 4 * dof, *out = q + dof;
  Problem P = {chain, limits, target, options, dof, parent};
  const double *o = options, *lower = limits, *upper = limits + dof, *stops = limits + 2 * dof;
  double r[6], J[6 * dof], JtJ[dof * dof], g[dof], A[dof * dof], dq[dof];
  double q_trial[dof], r_trial[6], J_trial[6 * dof];
  int contact[dof], clipped[dof], held[dof], converged, iterations = 0, status = -2;
  double e2 = evaluate(&P, q, r, J, &converged), error = sqrt(e2);
  out[0] = 0.0, out[1] = error;
  if (!isfinite(error)) return STATUS_NOT_FINITE_START;
  if (converged) return STATUS_CONVERGED;
  if (!all_finite(J, 6 * dof)) return STATUS_NOT_FINITE_START;
  int adaptive = o[OPT_ADAPTIVE] != 0.0, give_up = o[OPT_GIVE_UP] != 0.0;
  for (int i = 0; i < dof; i++) contact[i] = adaptive && !(lower[i] < q[i] && q[i] < upper[i]);
  normal_equations(dof, J, r, JtJ, g);
  if ((status = gradient_status(dof, J, JtJ, g)) != -2) return status;
  double lam = o[OPT_DAMPING], scale = o[OPT_DAMPING_SCALE], cap = o[OPT_ERROR_DAMPING];
  if (adaptive && cap * error < lam) lam = cap * error;
  int window = (int)o[OPT_GIVE_UP_WINDOW], stagnation = (int)o[OPT_STAGNATION_ITERATIONS];
  int max_iter = (int)o[OPT_MAX_ITER], steps = 0, errors = 0;
  double history[RING];
  history[0] = error;
  for (;;) {
    double lam2 = lam * lam;
    if (!(0.0 <= lam2 && lam2 < INFINITY)) {
      status = STATUS_NUMERICAL_UPDATE;
      break;
    }
    for (int i = 0; i < dof * dof; i++) A[i] = JtJ[i];
    for (int i = 0; i < dof; i++) A[i * dof + i] += lam2;
    damped_solve(dof, A, g, dq, o[OPT_PINV_RCOND]);
    int any_held = 0;
    for (int i = 0; i < dof; i++) { /* JointBox.blocked */
      held[i] = contact[i] && stops[i] != 0.0 &&
                ((dq[i] < 0.0 && q[i] <= lower[i]) || (dq[i] > 0.0 && q[i] >= upper[i]));
      any_held |= held[i];
    }
    if (any_held) { /* the step without the held joints: their rows and columns zeroed */
      double g_free[dof];
      for (int i = 0; i < dof; i++) {
        for (int k = 0; k < dof; k++) {
          double mask = (held[i] || held[k]) ? 0.0 : 1.0;
          A[i * dof + k] *= mask;
        }
        if (held[i]) A[i * dof + i] = 1.0;
        g_free[i] = held[i] ? 0.0 : g[i];
      }
      damped_solve(dof, A, g_free, dq, o[OPT_PINV_RCOND]);
    }
    double dq2 = 0.0;
    for (int i = 0; i < dof; i++) dq2 += dq[i] * dq[i];
    if (!(dq2 < INFINITY)) {
      status = STATUS_NUMERICAL_UPDATE;
      break;
    }
    for (int i = 0; i < dof; i++) q_trial[i] = q[i] + dq[i];
    int moved = project(&P, q_trial, clipped), converged_trial;
    double e2_trial = evaluate(&P, q_trial, r_trial, J_trial, &converged_trial);
    double error_trial = sqrt(e2_trial);
    if (!(error_trial < INFINITY)) {
      status = STATUS_NUMERICAL_FK;
      break;
    }
    iterations++;
    int accepted = error_trial < error;
    double step = 0.0, improvement = 0.0;
    if (accepted) {
      if (moved) {
        double s = 0.0;
        for (int i = 0; i < dof; i++) s += (q_trial[i] - q[i]) * (q_trial[i] - q[i]);
        step = sqrt(s);
      } else {
        step = sqrt(dq2);
      }
      improvement = error - error_trial;
      for (int i = 0; i < dof; i++) q[i] = q_trial[i];
      for (int a = 0; a < 6; a++) r[a] = r_trial[a];
      error = error_trial;
      if (adaptive)
        for (int i = 0; i < dof; i++) contact[i] = clipped[i] || (any_held && held[i]);
      lam *= scale;
      if (adaptive && cap * error < lam) lam = cap * error;
      if (converged_trial) {
        status = STATUS_CONVERGED;
        break;
      }
      for (int k = 0; k < 6 * dof; k++) J[k] = J_trial[k];
      normal_equations(dof, J, r, JtJ, g);
      if ((status = gradient_status(dof, J, JtJ, g)) != -2) break;
    } else {
      lam /= scale;
    }
    /* the stop rules of moro._ik.solvers._StopRules */
    steps = (o[OPT_STEP_TOL] > 0.0 && step <= o[OPT_STEP_TOL]) ? steps + 1 : 0;
    errors = improvement <= o[OPT_ERROR_CHANGE_TOL] ? errors + 1 : 0;
    if (steps >= stagnation && (accepted || stagnation > 1)) {
      status = STATUS_STAGNATED_STEP;
      break;
    }
    if (errors >= stagnation) {
      status = STATUS_STAGNATED_ERROR;
      break;
    }
    if (iterations >= max_iter) {
      status = STATUS_MAX_ITER;
      break;
    }
    if (give_up) {
      history[iterations % RING] = error;
      if (iterations >= (int)o[OPT_GIVE_UP_ITERATIONS] ||
          (iterations >= window &&
           error * o[OPT_GIVE_UP_FACTOR] > history[(iterations - window) % RING])) {
        status = STATUS_STAGNATED_ERROR;
        break;
      }
    }
  }
  out[0] = iterations, out[1] = error;
  return status;
}
