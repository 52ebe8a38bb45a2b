/* C twin of armcore/arm.py: every expression in Python's operation order. */
#include "arm.h"

void arm_init(arm_t *arm, const double p[7]) {
    double l1, l2, m1, m2;
    arm->l1 = p[0];
    arm->l2 = p[1];
    arm->m1 = p[2];
    arm->m2 = p[3];
    arm->J1 = p[4];
    arm->J2 = p[5];
    arm->g = p[6];
    l1 = arm->l1, l2 = arm->l2, m1 = arm->m1, m2 = arm->m2;
    arm->a = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + arm->J1;
    arm->b = m2 * l1 * l2;
    arm->c = m2 * l2 * l2;
    arm->d = m2 * l2 * l2 + arm->J2;
    arm->g1 = (m1 + m2) * arm->g * l1;
    arm->g2 = m2 * arm->g * l2;
}

void arm_mass_matrix(const arm_t *arm, double q2, double *m11, double *m12, double *m22, py_status *st) {
    double bc = arm->b * py_cos(q2, st);
    *m11 = arm->a + 2.0 * bc;
    *m12 = arm->c + bc;
    *m22 = arm->d;
}

void arm_bias(const arm_t *arm, double q1, double q2, double dq1, double dq2, double *b1, double *b2,
              py_status *st) {
    double h = arm->b * py_sin(q2, st);
    double p2 = arm->g2 * py_cos(q1 + q2, st);
    *b1 = -h * (2.0 * dq1 + dq2) * dq2 + arm->g1 * py_cos(q1, st) + p2;
    *b2 = h * dq1 * dq1 + p2;
}

void arm_mass_times(const arm_t *arm, double q2, double x1, double x2, double *y1, double *y2, py_status *st) {
    double bc = arm->b * py_cos(q2, st);
    double m12 = arm->c + bc;
    *y1 = (arm->a + 2.0 * bc) * x1 + m12 * x2;
    *y2 = m12 * x1 + arm->d * x2;
}

void arm_forward_dynamics(const arm_t *arm, double q1, double q2, double dq1, double dq2, double tau1,
                          double tau2, double *a1, double *a2, py_status *st) {
    double bc = arm->b * py_cos(q2, st);
    double h = arm->b * py_sin(q2, st);
    double p2 = arm->g2 * py_cos(q1 + q2, st);
    double r1 = tau1 + h * (2.0 * dq1 + dq2) * dq2 - arm->g1 * py_cos(q1, st) - p2;
    double r2 = tau2 - h * dq1 * dq1 - p2;
    double m11 = arm->a + 2.0 * bc;
    double m12 = arm->c + bc;
    double m22 = arm->d;
    double det = m11 * m22 - m12 * m12;
    *a1 = py_div(m22 * r1 - m12 * r2, det, st);
    *a2 = py_div(m11 * r2 - m12 * r1, det, st);
}

double arm_inverse_mass_spectral_norm(const arm_t *arm, double q2, py_status *st) {
    double m11, m12, m22, half_tr, disc;
    arm_mass_matrix(arm, q2, &m11, &m12, &m22, st);
    half_tr = 0.5 * (m11 + m22);
    disc = py_pow(0.25 * py_pow(m11 - m22, 2.0, st) + m12 * m12, 0.5, st);
    return py_div(1.0, half_tr - disc, st);
}
