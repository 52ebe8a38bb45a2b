/* C twin of armcore/reference.py (class Reference): Eq. 50. */
#ifndef ARMCORE_REFERENCE_H
#define ARMCORE_REFERENCE_H

#include "pyfloat.h"

typedef struct {
    double c10, c11, c12, c20, c21, c22, k1, k2;
} reference_t;

/* values in REFERENCE_SPEC order: qd1_offset, qd1_slow, qd1_fast, qd2_offset, qd2_slow, qd2_fast,
   slow_rate, fast_rate */
void reference_init(reference_t *r, const double p[8]);
/* (qd1, qd2, dqd1, dqd2, ddqd1, ddqd2) at t */
void reference_evaluate(const reference_t *r, double t, double out[6], py_status *st);

#endif
