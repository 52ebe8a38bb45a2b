/* C twin of armcore/plant.py: every expression in Python's operation order. */
#include <stdio.h>

#include "fmikit_model.h"
#include "plant.h"

void plant_init(plant_t *p, const double v[22]) {
    arm_init(&p->arm, v);
    disturbance_init(&p->disturbance, v + 11);
    p->max_step = v[21];
    p->start[0] = v[7];
    p->start[1] = v[8];
    p->start[2] = v[9];
    p->start[3] = v[10];
    p->q1 = p->start[0];
    p->q2 = p->start[1];
    p->dq1 = p->start[2];
    p->dq2 = p->start[3];
}

long long plant_substeps(const plant_t *p, double h, py_status *st) {
    return py_ceil_count(py_div(h, p->max_step, st) - 1e-9, st);
}

static void repr4(char *out, size_t size, const char *fmt, double a, double b, double c, double d) {
    char ra[32], rb[32], rc[32], rd[32];
    snprintf(out, size, fmt, fmikit_repr(a, ra), fmikit_repr(b, rb), fmikit_repr(c, rc), fmikit_repr(d, rd));
}

int plant_step(plant_t *p, double t, double h, double tau1, double tau2, char *msg, size_t size,
               py_status *st) {
    const arm_t *arm = &p->arm;
    const disturbance_t *dist = &p->disturbance;
    long long n, k;
    double dt, half, q1, q2, dq1, dq2;
    if (!(isfinite(tau1) && isfinite(tau2))) {
        char r1[32], r2[32], rt[32];
        snprintf(msg, size, "non-finite input torque tau1 = %s, tau2 = %s at t = %s s", fmikit_repr(tau1, r1),
                 fmikit_repr(tau2, r2), fmikit_repr(t, rt));
        return 1;
    }
    n = plant_substeps(p, h, st);
    if (st->error) goto raised;
    dt = py_div(h, (double)n, st);
    half = 0.5 * dt;
    q1 = p->q1, q2 = p->q2, dq1 = p->dq1, dq2 = p->dq2;
    for (k = 0; k < n; k++) {
        double ts = t + (double)k * dt;
        double u1a, u2a, u1b, u2b, u1c, u2c;
        double a1, a2, v1, v2, b1, b2, w1, w2, c1, c2, x1, x2, e1, e2;
        if (dist->on != 0.0) {
            double d1a, d2a, d1b, d2b, d1c, d2c;
            disturbance_torque(dist, ts, &d1a, &d2a, st);
            disturbance_torque(dist, ts + half, &d1b, &d2b, st);
            disturbance_torque(dist, ts + dt, &d1c, &d2c, st);
            u1a = tau1 + d1a, u2a = tau2 + d2a;
            u1b = tau1 + d1b, u2b = tau2 + d2b;
            u1c = tau1 + d1c, u2c = tau2 + d2c;
        } else {
            u1a = u1b = u1c = tau1;
            u2a = u2b = u2c = tau2;
        }
        arm_forward_dynamics(arm, q1, q2, dq1, dq2, u1a, u2a, &a1, &a2, st);
        v1 = dq1 + half * a1, v2 = dq2 + half * a2;
        arm_forward_dynamics(arm, q1 + half * dq1, q2 + half * dq2, v1, v2, u1b, u2b, &b1, &b2, st);
        w1 = dq1 + half * b1, w2 = dq2 + half * b2;
        arm_forward_dynamics(arm, q1 + half * v1, q2 + half * v2, w1, w2, u1b, u2b, &c1, &c2, st);
        x1 = dq1 + dt * c1, x2 = dq2 + dt * c2;
        arm_forward_dynamics(arm, q1 + dt * w1, q2 + dt * w2, x1, x2, u1c, u2c, &e1, &e2, st);
        q1 += dt / 6.0 * (dq1 + 2.0 * v1 + 2.0 * w1 + x1);
        q2 += dt / 6.0 * (dq2 + 2.0 * v2 + 2.0 * w2 + x2);
        dq1 += dt / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + e1);
        dq2 += dt / 6.0 * (a2 + 2.0 * b2 + 2.0 * c2 + e2);
        if (st->error) goto raised;   /* Python raised in this substep: the state is not updated */
    }
    if (!(isfinite(q1) && isfinite(q2) && isfinite(dq1) && isfinite(dq2))) {
        char rt[32];
        char tail[400];
        repr4(tail, sizeof tail, "(q = (%s, %s), dq = (%s, %s))", q1, q2, dq1, dq2);
        snprintf(msg, size, "plant state became non-finite during the step from t = %s s %s",
                 fmikit_repr(t, rt), tail);
        return 1;
    }
    p->q1 = q1, p->q2 = q2, p->dq1 = dq1, p->dq2 = dq2;
    return 0;
raised:
    snprintf(msg, size, "%s", st->error);
    return 1;
}

void plant_derivatives(const plant_t *p, double t, double tau1, double tau2, double dx[4], py_status *st) {
    double d1 = 0.0, d2 = 0.0;
    if (p->disturbance.on != 0.0) disturbance_torque(&p->disturbance, t, &d1, &d2, st);
    dx[0] = p->dq1;
    dx[1] = p->dq2;
    arm_forward_dynamics(&p->arm, p->q1, p->q2, p->dq1, p->dq2, tau1 + d1, tau2 + d2, &dx[2], &dx[3], st);
}
