/* Levenberg-Marquardt steps of many independent systems (C99, math.h): the damped step of
   moro._ik.batch._damped_step, one system (a batch column) at a time, so a column's numbers
   never depend on the others.

   Layout (double, C-contiguous, component-major as moro._numeric.batch_kinematics gives it):
   J        (6, dof, m): J[(a * dof + j) * m + c] is row a, joint j of system c;
   e        (6, m): the residuals; damping2 (m): lambda^2 of each system;
   step     (dof, m), out: for dof >= 6, J^T (J J^T + lambda^2 I)^-1 e; else
            (J^T J + lambda^2 I)^-1 J^T e (the same step on the smaller system).
   A system whose matrix is not positive definite in floating point (a Cholesky pivot not
   > 0) gets a NaN step, which the caller rejects. Nothing is kept between calls. */
#include <math.h>

/* x = A^-1 b for the symmetric positive definite n x n A by Cholesky; 0 if A is not. */
static int cholesky_solve(int n, double *A, const double *b, double *x) {
  for (int i = 0; i < n; i++)
    for (int j = 0; j <= i; j++) {
      double s = A[i * n + j];
      for (int k = 0; k < j; k++) s -= A[i * n + k] * A[j * n + k];
      if (i == j) {
        if (!(s > 0.0)) return 0;
        A[i * n + i] = sqrt(s);
      } else {
        A[i * n + j] = s / A[j * n + j];
      }
    }
  for (int i = 0; i < n; i++) {
    double s = b[i];
    for (int k = 0; k < i; k++) s -= A[i * n + k] * x[k];
    x[i] = s / A[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = x[i];
    for (int k = i + 1; k < n; k++) s -= A[k * n + i] * x[k];
    x[i] = s / A[i * n + i];
  }
  return 1;
}

void moro_damped_steps(const double *J, const double *e, const double *damping2, double *step,
                       int dof, int m) {
  int n = dof >= 6 ? 6 : dof;
  double Jc[6 * (dof > 0 ? dof : 1)], A[36], b[6], x[6];
  for (long c = 0; c < m; c++) {
    for (int a = 0; a < 6; a++)
      for (int j = 0; j < dof; j++) Jc[a * dof + j] = J[((long)a * dof + j) * m + c];
    if (dof >= 6) { /* the 6 x 6 system J J^T + lambda^2 I */
      for (int a = 0; a < 6; a++) {
        for (int k = 0; k <= a; k++) {
          double s = 0.0;
          for (int j = 0; j < dof; j++) s += Jc[a * dof + j] * Jc[k * dof + j];
          A[a * 6 + k] = A[k * 6 + a] = s;
        }
        A[a * 6 + a] += damping2[c];
        b[a] = e[(long)a * m + c];
      }
    } else { /* the dof x dof system J^T J + lambda^2 I */
      for (int i = 0; i < dof; i++) {
        for (int k = 0; k <= i; k++) {
          double s = 0.0;
          for (int a = 0; a < 6; a++) s += Jc[a * dof + i] * Jc[a * dof + k];
          A[i * dof + k] = A[k * dof + i] = s;
        }
        A[i * dof + i] += damping2[c];
        double g = 0.0;
        for (int a = 0; a < 6; a++) g += Jc[a * dof + i] * e[(long)a * m + c];
        b[i] = g;
      }
    }
    if (!cholesky_solve(n, A, b, x)) {
      for (int j = 0; j < dof; j++) step[(long)j * m + c] = NAN;
      continue;
    }
    for (int j = 0; j < dof; j++) {
      double s = 0.0;
      if (dof >= 6)
        for (int a = 0; a < 6; a++) s += Jc[a * dof + j] * x[a];
      else
        s = x[j];
      step[(long)j * m + c] = s;
    }
  }
}
