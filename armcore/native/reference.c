/* C twin of armcore/reference.py. */
#include "reference.h"

void reference_init(reference_t *r, const double p[8]) {
    r->c10 = p[0], r->c11 = p[1], r->c12 = p[2];
    r->c20 = p[3], r->c21 = p[4], r->c22 = p[5];
    r->k1 = p[6], r->k2 = p[7];
}

void reference_evaluate(const reference_t *r, double t, double out[6], py_status *st) {
    double k1 = r->k1, k2 = r->k2;
    double e1 = py_exp(-k1 * t, st);
    double e2 = py_exp(-k2 * t, st);
    double a1 = r->c11 * e1, b1 = r->c12 * e2;
    double a2 = r->c21 * e1, b2 = r->c22 * e2;
    out[0] = r->c10 + a1 + b1;
    out[1] = r->c20 + a2 + b2;
    out[2] = -k1 * a1 - k2 * b1;
    out[3] = -k1 * a2 - k2 * b2;
    out[4] = k1 * k1 * a1 + k2 * k2 * b1;
    out[5] = k1 * k1 * a2 + k2 * k2 * b2;
}
