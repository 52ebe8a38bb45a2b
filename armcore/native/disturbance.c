/* C twin of armcore/disturbance.py. */
#include "disturbance.h"

#define PY_PI 3.141592653589793   /* math.pi */

void disturbance_init(disturbance_t *d, const double p[10]) {
    d->on = p[0] != 0.0 ? 1.0 : 0.0;
    d->a1 = p[1];
    d->a2 = p[2];
    d->w_hf = 2.0 * PY_PI * p[3];
    d->b1 = p[4];
    d->b2 = p[5];
    d->w1 = p[6];
    d->w2 = p[7];
    d->p1 = p[8];
    d->p2 = p[9];
}

void disturbance_torque(const disturbance_t *d, double t, double *d1, double *d2, py_status *st) {
    double hf;
    if (d->on == 0.0) {
        *d1 = 0.0;
        *d2 = 0.0;
        return;
    }
    hf = py_sin(d->w_hf * t, st);
    *d1 = d->a1 * hf + d->b1 * py_sin(d->w1 * t + d->p1, st);
    *d2 = d->a2 * hf + d->b2 * py_sin(d->w2 * t + d->p2, st);
}
