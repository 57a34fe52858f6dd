/* Pose residuals and Jacobians of many configurations of one chain (C99, math.h), for the
   lockstep batch IK (moro._ik.batch): each configuration by itself, so a row's numbers never
   depend on the others. Compiled after chain_kinematics.c.

   q              (m, dof) joint values (rad or m), row-major;
   target_p       (3, m) target positions (m), component-major;
   target_columns (3, 3, m): target_columns[(k * 3 + i) * m + c] is entry (i, k) of target
                  c's rotation;
   e              (6, m) out: [p_t - p; log(R_t R^T)] (m, rad, world axes);
   J              (6, dof, m) out: the geometric Jacobian, rows [v; w] in world axes,
                  J[(a * dof + j) * m + c]. */

void moro_batch_pose_errors(const double *chain, int dof, int parent, const double *q,
                            const double *target_p, const double *target_columns, double *e,
                            double *J, int m) {
  double R[9], p[3], Jc[6 * (dof > 0 ? dof : 1)], E[9], log[3];
  for (long c = 0; c < m; c++) {
    kinematics(chain, dof, parent, q + c * dof, R, p, Jc, 0);
    for (int a = 0; a < 3; a++) {
      e[a * m + c] = target_p[a * m + c] - p[a];
      for (int b = 0; b < 3; b++) { /* E = R_t R^T */
        double s = 0.0;
        for (int k = 0; k < 3; k++) s += target_columns[(k * 3 + a) * m + c] * R[3 * b + k];
        E[3 * a + b] = s;
      }
    }
    rotation_log(E, log);
    for (int a = 0; a < 3; a++) e[(3 + a) * m + c] = log[a];
    for (int a = 0; a < 6; a++)
      for (int j = 0; j < dof; j++) J[((long)a * dof + j) * m + c] = Jc[a * dof + j];
  }
}
