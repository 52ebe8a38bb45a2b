/* C twin of armcore/disturbance.py (class Disturbance): Eq. 49. */
#ifndef ARMCORE_DISTURBANCE_H
#define ARMCORE_DISTURBANCE_H

#include "pyfloat.h"

typedef struct {
    double on;   /* 0.0 or 1.0 */
    double a1, a2, w_hf, b1, b2, w1, w2, p1, p2;
} disturbance_t;

/* values in DISTURBANCE_SPEC order: disturbance_on, hf_amplitude1, hf_amplitude2, hf_frequency,
   lf_amplitude1, lf_amplitude2, lf_angular_frequency1, lf_angular_frequency2, lf_phase1, lf_phase2 */
void disturbance_init(disturbance_t *d, const double p[10]);
void disturbance_torque(const disturbance_t *d, double t, double *d1, double *d2, py_status *st);

#endif
