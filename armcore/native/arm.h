/* C twin of armcore/arm.py (class Arm): the two-link arm of Eq. 48. */
#ifndef ARMCORE_ARM_H
#define ARMCORE_ARM_H

#include "pyfloat.h"

typedef struct {
    double l1, l2, m1, m2, J1, J2, g;
    double a, b, c, d, g1, g2;   /* Arm._a, _b, _c, _d, _g1, _g2 */
} arm_t;

/* Arm.__init__ after validation: values in the order l1, l2, m1, m2, J1, J2, g */
void arm_init(arm_t *arm, const double p[7]);
void arm_mass_matrix(const arm_t *arm, double q2, double *m11, double *m12, double *m22, py_status *st);
void arm_bias(const arm_t *arm, double q1, double q2, double dq1, double dq2, double *b1, double *b2,
              py_status *st);
void arm_mass_times(const arm_t *arm, double q2, double x1, double x2, double *y1, double *y2, py_status *st);
void arm_forward_dynamics(const arm_t *arm, double q1, double q2, double dq1, double dq2, double tau1,
                          double tau2, double *a1, double *a2, py_status *st);
double arm_inverse_mass_spectral_norm(const arm_t *arm, double q2, py_status *st);

#endif
