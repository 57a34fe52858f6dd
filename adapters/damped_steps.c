/* The trial points of the lockstep batch IK (C99, math.h): moro._ik.batch._Lockstep._stepped,
   one system (a batch column) at a time, so a column's numbers never depend on the others.

   Layout (double, C-contiguous; component-major as moro._numeric.batch_kinematics gives it):
   J        (6, dof, m): J[(a * dof + j) * m + c] is row a, joint j of system c;
   e        (6, m): the residuals; lam (m): the damping lambda of each system;
   q        (m, dof): the accepted joint values, row-major; pending (m, bytes: NumPy bools):
            1 where a new attempt starts at q (no step);
   limits   (4 dof): lower, upper, stops (1.0 where a limit stops the joint), revolute;
   q_trial  (m, dof), out: q + dq brought into the limits (revolute values wrapped by 2 pi
            when that lands inside, else clipped), q where pending.
   The step dq is J^T (J J^T + lambda^2 I)^-1 e for dof >= 6, else (J^T J + lambda^2 I)^-1 J^T e
   (the same step on the smaller system); the joints at a limit that it pushes further out
   are left out (their columns of J zeroed) and the step solved again. A system whose matrix
   is not positive definite in floating point (a Cholesky pivot not > 0) gets a NaN step, kept
   NaN, which the caller rejects. Nothing is kept between calls. */
#include <math.h>

/* The damped step of one system: Jc (6 x dof, row-major), e (6), damping2. */
static void column_step(int dof, const double *Jc, const double *e, double damping2,
                        double *step) {
  int n = dof >= 6 ? 6 : dof;
  double A[36], b[6], x[6];
  if (dof >= 6) { /* the 6 x 6 system J J^T + lambda^2 I */
    for (int a = 0; a < 6; a++) {
      for (int k = 0; k <= a; k++) {
        double s = 0.0;
        for (int j = 0; j < dof; j++) s += Jc[a * dof + j] * Jc[k * dof + j];
        A[a * 6 + k] = A[k * 6 + a] = s;
      }
      A[a * 6 + a] += damping2;
      b[a] = e[a];
    }
  } else { /* the dof x dof system J^T J + lambda^2 I */
    for (int i = 0; i < dof; i++) {
      for (int k = 0; k <= i; k++) {
        double s = 0.0;
        for (int a = 0; a < 6; a++) s += Jc[a * dof + i] * Jc[a * dof + k];
        A[i * dof + k] = A[k * dof + i] = s;
      }
      A[i * dof + i] += damping2;
      double g = 0.0;
      for (int a = 0; a < 6; a++) g += Jc[a * dof + i] * e[a];
      b[i] = g;
    }
  }
  if (!cholesky_solve(n, A, b, x)) {
    for (int j = 0; j < dof; j++) step[j] = NAN;
    return;
  }
  for (int j = 0; j < dof; j++) {
    double s = 0.0;
    if (dof >= 6)
      for (int a = 0; a < 6; a++) s += Jc[a * dof + j] * x[a];
    else
      s = x[j];
    step[j] = s;
  }
}

void moro_batch_trial_points(const double *J, const double *e, const double *lam,
                             const double *q, const unsigned char *pending, const double *limits,
                             double *q_trial, int dof, int m) {
  const double *lower = limits, *upper = limits + dof, *stops = limits + 2 * dof;
  const double *revolute = limits + 3 * dof;
  double Jc[6 * (dof > 0 ? dof : 1)], ec[6], step[dof > 0 ? dof : 1];
  for (long c = 0; c < m; c++) {
    const double *qc = q + c * dof;
    double *out = q_trial + c * dof;
    if (pending[c]) {
      for (int j = 0; j < dof; j++) out[j] = qc[j];
      continue;
    }
    for (int a = 0; a < 6; a++) {
      for (int j = 0; j < dof; j++) Jc[a * dof + j] = J[((long)a * dof + j) * m + c];
      ec[a] = e[(long)a * m + c];
    }
    double damping2 = lam[c] * lam[c];
    column_step(dof, Jc, ec, damping2, step);
    int blocked = 0;
    for (int j = 0; j < dof; j++)
      if (stops[j] != 0.0 && ((qc[j] <= lower[j] && step[j] < 0.0) ||
                              (qc[j] >= upper[j] && step[j] > 0.0))) {
        blocked = 1;
        for (int a = 0; a < 6; a++) Jc[a * dof + j] = 0.0;
      }
    if (blocked) column_step(dof, Jc, ec, damping2, step);
    for (int j = 0; j < dof; j++) {
      double v = qc[j] + step[j];
      if (isnan(v) || (lower[j] <= v && v <= upper[j])) {
        out[j] = v;
        continue;
      }
      double clipped = v < lower[j] ? lower[j] : upper[j];
      if (revolute[j] != 0.0) {
        double w = v < lower[j] ? lower[j] + floor_mod(v - lower[j], TWO_PI)
                                : upper[j] - floor_mod(upper[j] - v, TWO_PI);
        if (lower[j] <= w && w <= upper[j]) clipped = w;
      }
      out[j] = clipped;
    }
  }
}
