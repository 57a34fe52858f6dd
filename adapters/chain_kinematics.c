/* Forward kinematics, Jacobian and rotation log of a serial chain, a Cholesky solve and
   Python's float modulo (C99, math.h), shared by the compiled inverse-kinematics kernels
   (pose_lm.c, damped_steps.c, batch_pose.c), which are compiled after this file into one
   library.

   chain   dof joints of CHAIN_JOINT values each: R (9, row-major), p (3) of the joint's
           placement in the frame of the previous joint after its motion (the world for the
           first one), its axis turned into z (as moro._numeric.batch_kinematics holds them);
           then 1.0 revolute / 0.0 prismatic; then the tool frame: R (9), p (3) in the moved
           frame of joint `parent` (1-based; 0: the world). Metres, radians. */
#include <math.h>

#define CHAIN_JOINT 13
#define PI_VALUE 3.141592653589793
#define TWO_PI 6.283185307179586

/* Python's float modulo: the result has the sign of the (positive) divisor. */
static double floor_mod(double x, double m) {
  double r = fmod(x, m);
  return (r != 0.0 && r < 0.0) ? r + m : r;
}

/* x = A^-1 b for the symmetric positive definite n x n A by Cholesky; 0 if A is not. The
   lower triangle of A is overwritten by the factor. */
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

/* The tool pose (R, p: world) at q and, when J is given, its geometric Jacobian (6 x dof,
   row-major, rows [v; w] of the tool frame's origin): in tool-frame axes (Pinocchio's LOCAL)
   when `local`, else in world axes (LOCAL_WORLD_ALIGNED). */
static void kinematics(const double *chain, int dof, int parent, const double *q, double *R,
                       double *p, double *J, int local) {
  double Rc[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, pc[3] = {0, 0, 0};
  double axes[dof > 0 ? dof : 1][3], origins[dof > 0 ? dof : 1][3];
  for (int i = 0; i < parent; i++) {
    const double *Ri = chain + CHAIN_JOINT * i, *pi = Ri + 9;
    double Rj[9], pj[3];
    for (int a = 0; a < 3; a++) {
      for (int b = 0; b < 3; b++)
        Rj[3 * a + b] = Rc[3 * a] * Ri[b] + Rc[3 * a + 1] * Ri[3 + b] + Rc[3 * a + 2] * Ri[6 + b];
      pj[a] = Rc[3 * a] * pi[0] + Rc[3 * a + 1] * pi[1] + Rc[3 * a + 2] * pi[2] + pc[a];
    }
    for (int a = 0; a < 3; a++) {
      axes[i][a] = Rj[3 * a + 2];
      origins[i][a] = pj[a];
    }
    if (Ri[12] != 0.0) { /* revolute about z: columns x, y turn */
      double c = cos(q[i]), s = sin(q[i]);
      for (int a = 0; a < 3; a++) {
        double x = Rj[3 * a], y = Rj[3 * a + 1];
        Rc[3 * a] = c * x + s * y;
        Rc[3 * a + 1] = c * y - s * x;
        Rc[3 * a + 2] = Rj[3 * a + 2];
        pc[a] = pj[a];
      }
    } else { /* prismatic along z */
      for (int a = 0; a < 9; a++) Rc[a] = Rj[a];
      for (int a = 0; a < 3; a++) pc[a] = pj[a] + q[i] * Rj[3 * a + 2];
    }
  }
  const double *Rt = chain + CHAIN_JOINT * dof, *pt = Rt + 9;
  for (int a = 0; a < 3; a++) {
    for (int b = 0; b < 3; b++)
      R[3 * a + b] = Rc[3 * a] * Rt[b] + Rc[3 * a + 1] * Rt[3 + b] + Rc[3 * a + 2] * Rt[6 + b];
    p[a] = Rc[3 * a] * pt[0] + Rc[3 * a + 1] * pt[1] + Rc[3 * a + 2] * pt[2] + pc[a];
  }
  if (J == 0) return;
  for (int i = 0; i < dof; i++) {
    double v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
    if (i < parent) {
      const double *z = axes[i], *o = origins[i];
      if (chain[CHAIN_JOINT * i + 12] != 0.0) {
        double l[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
        v[0] = z[1] * l[2] - z[2] * l[1];
        v[1] = z[2] * l[0] - z[0] * l[2];
        v[2] = z[0] * l[1] - z[1] * l[0];
        w[0] = z[0], w[1] = z[1], w[2] = z[2];
      } else {
        v[0] = z[0], v[1] = z[1], v[2] = z[2];
      }
    }
    for (int a = 0; a < 3; a++) { /* local: tool-frame axes R^T v, R^T w */
      J[a * dof + i] = local ? R[a] * v[0] + R[3 + a] * v[1] + R[6 + a] * v[2] : v[a];
      J[(3 + a) * dof + i] = local ? R[a] * w[0] + R[3 + a] * w[1] + R[6 + a] * w[2] : w[a];
    }
  }
}

/* The rotation vector log(E) of a rotation matrix E (rad, |log| <= pi). */
static void rotation_log(const double *E, double *out) {
  double vee[3] = {E[7] - E[5], E[2] - E[6], E[3] - E[1]};
  double norm = sqrt(vee[0] * vee[0] + vee[1] * vee[1] + vee[2] * vee[2]); /* 2 sin(theta) */
  double cosine = 0.5 * (E[0] + E[4] + E[8] - 1.0);
  double theta = atan2(0.5 * norm, cosine);
  if (theta < PI_VALUE - 1e-2) {
    double factor = theta > 1e-4 ? theta / norm : 0.5 * (1.0 + theta * theta / 6.0);
    for (int a = 0; a < 3; a++) out[a] = factor * vee[a];
    return;
  }
  /* near pi: (E + E^T) / 2 = cos I + (1 - cos) a a^T; the signs from E - E^T */
  double diagonal[3] = {E[0], E[4], E[8]};
  for (int a = 0; a < 3; a++) {
    double square = (diagonal[a] - cosine) / (1.0 - cosine);
    out[a] = square > 0.0 ? theta * sqrt(square) : 0.0;
  }
  int largest = 0;
  for (int a = 1; a < 3; a++)
    if (out[a] > out[largest]) largest = a;
  double sign = vee[largest] < 0.0 ? -1.0 : 1.0;
  const double symmetric[3][3] = {{E[0], 0.5 * (E[1] + E[3]), 0.5 * (E[2] + E[6])},
                                  {0.5 * (E[1] + E[3]), E[4], 0.5 * (E[5] + E[7])},
                                  {0.5 * (E[2] + E[6]), 0.5 * (E[5] + E[7]), E[8]}};
  double pivot = out[largest];
  for (int a = 0; a < 3; a++) /* a_a a_largest from the symmetric part: the relative signs */
    if (a != largest && pivot > 0.0)
      out[a] = theta * theta * symmetric[a][largest] / ((1.0 - cosine) * pivot);
  for (int a = 0; a < 3; a++) out[a] *= sign;
}

