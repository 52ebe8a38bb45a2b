/* C twin of armcore/controllers/sfsmc21.py: every expression in Python's operation order. */
#include "controllers.h"

/* GAIN_SPEC order */
enum { G_ALPHA, G_BETA, G_GAMMA1, G_GAMMA2, G_C1, G_C2, G_K1, G_K2, G_R, G_DELTA, G_B0, G_B1, G_SIGMA };

void sfsmc21_init(sfsmc21_t *c, const double *g, const double nominal[7], py_status *st) {
    double alpha = g[G_ALPHA], r = g[G_R], delta = g[G_DELTA];
    arm_init(&c->base.model, nominal);
    c->base.n_states = 0;
    c->base.n_diag = 2;
    c->alpha = alpha, c->r = r, c->delta = delta;
    c->am1 = alpha - 1.0;
    c->rm1 = r - 1.0;
    c->Ka = py_div(1.0 - alpha, 1.0 - r, st) * py_pow(delta, alpha - r, st);
    c->Kb = py_div(alpha - r, 1.0 - r, st) * py_pow(delta, alpha - 1.0, st);
    c->Kar = c->Ka * r;
    c->beta = g[G_BETA];
    c->bm1 = g[G_BETA] - 1.0;
    c->g1 = g[G_GAMMA1], c->g2 = g[G_GAMMA2];
    c->C1 = g[G_C1], c->C2 = g[G_C2];
    c->K1 = g[G_K1], c->K2 = g[G_K2];
    c->b0 = g[G_B0], c->b1 = g[G_B1];
    c->sigma = g[G_SIGMA];
    c->inv_1ms = py_div(1.0, 1.0 - g[G_SIGMA], st);
    controller_reset(&c->base);
}

void sfsmc21_f_terms(const sfsmc21_t *c, double x, double *f, double *fp, py_status *st) {
    double ax = fabs(x), p;
    if (ax >= c->delta) {
        p = py_pow(ax, c->am1, st);
        *f = copysign(p * ax, x);
        *fp = c->alpha * p;
        return;
    }
    p = py_pow(ax, c->rm1, st);
    *f = c->Ka * copysign(p * ax, x) + c->Kb * x;
    *fp = c->Kar * p + c->Kb;
}

void sfsmc21_torque(sfsmc21_t *c, const double in[10], double tau[2], py_status *st) {
    double q1 = in[IN_Q1], q2 = in[IN_Q2], dq1 = in[IN_DQ1], dq2 = in[IN_DQ2];
    double qd1 = in[IN_QD1], qd2 = in[IN_QD2], dqd1 = in[IN_DQD1], dqd2 = in[IN_DQD2];
    double ddqd1 = in[IN_DDQD1], ddqd2 = in[IN_DDQD2];
    double beta = c->beta, bm1 = c->bm1, C1 = c->C1, C2 = c->C2;
    double x11 = q1 - qd1;
    double x12 = q2 - qd2;
    double x21 = dq1 - dqd1;
    double x22 = dq2 - dqd2;
    double f1, fp1, f2, fp2, ax11, ax12, pb1, pb2, s1, s2, m1, m2, b1, b2, as1, as2;
    double g1, g2, K1, K2, t01, t02, t11, t12, ns, t21, t22;
    const arm_t *model = &c->base.model;
    sfsmc21_f_terms(c, x11, &f1, &fp1, st);
    sfsmc21_f_terms(c, x12, &f2, &fp2, st);
    ax11 = fabs(x11), ax12 = fabs(x12);
    pb1 = py_pow(ax11, bm1, st);
    pb2 = py_pow(ax12, bm1, st);
    s1 = x21 + C1 * f1 + C2 * copysign(pb1 * ax11, x11);
    s2 = x22 + C1 * f2 + C2 * copysign(pb2 * ax12, x12);
    arm_mass_times(model, q2, ddqd1 - (C1 * fp1 + C2 * beta * pb1) * x21,
                   ddqd2 - (C1 * fp2 + C2 * beta * pb2) * x22, &m1, &m2, st);
    arm_bias(model, q1, q2, dq1, dq2, &b1, &b2, st);
    as1 = fabs(s1), as2 = fabs(s2);
    g1 = c->g1, g2 = c->g2, K1 = c->K1, K2 = c->K2;
    t01 = m1 + b1;
    t02 = m2 + b2;
    t11 = -K1 * copysign(py_pow(as1, g1, st), s1) - K2 * copysign(py_pow(as1, g2, st), s1);
    t12 = -K1 * copysign(py_pow(as2, g1, st), s2) - K2 * copysign(py_pow(as2, g2, st), s2);
    ns = py_sqrt(s1 * s1 + s2 * s2, st);
    if (ns > 0.0) {
        double u1 = t01 + t11;
        double u2 = t02 + t12;
        double k = py_div(c->inv_1ms * (c->b0 + c->b1 * (dq1 * dq1 + dq2 * dq2) + c->sigma * py_sqrt(u1 * u1 + u2 * u2, st)),
                          ns, st);
        t21 = -k * s1;
        t22 = -k * s2;
    } else {
        t21 = t22 = 0.0;
    }
    c->base.diag[0] = s1;
    c->base.diag[1] = s2;
    tau[0] = t01 + t11 + t21;
    tau[1] = t02 + t12 + t22;
}
