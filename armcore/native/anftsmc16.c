/* C twin of armcore/controllers/anftsmc16.py: every expression in Python's operation order. */
#include "controllers.h"

/* GAIN_SPEC order */
enum { G_ALPHA, G_BETA, G_K1, G_K2, G_ETA, G_K, G_RHO0, G_RHO1, G_RHO2, G_W1, G_W2, G_W3 };

void anftsmc16_init(anftsmc16_t *c, const double *g, const double nominal[7], py_status *st) {
    arm_init(&c->base.model, nominal);
    c->base.n_states = 3;
    c->base.n_diag = 2;
    c->alpha = g[G_ALPHA], c->beta = g[G_BETA];
    c->am1 = g[G_ALPHA] - 1.0;
    c->bm1 = g[G_BETA] - 1.0;
    c->tmb = 2.0 - g[G_BETA];
    c->k1 = g[G_K1], c->k2 = g[G_K2];
    c->ak1 = g[G_ALPHA] * g[G_K1];
    c->inv_bk2 = py_div(1.0, g[G_BETA] * g[G_K2], st);
    c->eta = g[G_ETA], c->k = g[G_K];
    c->rho0 = g[G_RHO0], c->rho1 = g[G_RHO1], c->rho2 = g[G_RHO2];
    c->base.start[0] = g[G_W1];
    c->base.start[1] = g[G_W2];
    c->base.start[2] = g[G_W3];
    controller_reset(&c->base);
}

void anftsmc16_torque(anftsmc16_t *c, const double in[10], double tau[2], py_status *st) {
    double q1 = in[IN_Q1], q2 = in[IN_Q2], dq1 = in[IN_DQ1], dq2 = in[IN_DQ2];
    double qd1 = in[IN_QD1], qd2 = in[IN_QD2], dqd1 = in[IN_DQD1], dqd2 = in[IN_DQD2];
    double ddqd1 = in[IN_DDQD1], ddqd2 = in[IN_DDQD2];
    double alpha = c->alpha, beta = c->beta, k1 = c->k1, k2 = c->k2;
    double x11 = q1 - qd1;
    double x12 = q2 - qd2;
    double x21 = dq1 - dqd1;
    double x22 = dq2 - dqd2;
    double ax11 = fabs(x11), ax12 = fabs(x12), ax21 = fabs(x21), ax22 = fabs(x22);
    double s1 = x11 + k1 * copysign(py_pow(ax11, alpha, st), x11) + k2 * copysign(py_pow(ax21, beta, st), x21);
    double s2 = x12 + k1 * copysign(py_pow(ax12, alpha, st), x12) + k2 * copysign(py_pow(ax22, beta, st), x22);
    double nq = py_sqrt(q1 * q1 + q2 * q2, st);
    double ndq2 = dq1 * dq1 + dq2 * dq2;
    const double *est = c->base.estimates;
    double sw = est[0] + est[1] * nq + est[2] * ndq2 + c->eta;
    double ak1 = c->ak1, am1 = c->am1, tmb = c->tmb, ibk2 = c->inv_bk2, k = c->k;
    double u1 = (-ibk2 * py_pow(ax21, tmb, st) * (1.0 + ak1 * py_pow(ax11, am1, st)) * py_sign(x21)
                 - k * s1 - sw * py_sign(s1));
    double u2 = (-ibk2 * py_pow(ax22, tmb, st) * (1.0 + ak1 * py_pow(ax12, am1, st)) * py_sign(x22)
                 - k * s2 - sw * py_sign(s2));
    double m1, m2, b1, b2, g;
    arm_mass_times(&c->base.model, q2, ddqd1 + u1, ddqd2 + u2, &m1, &m2, st);
    arm_bias(&c->base.model, q1, q2, dq1, dq2, &b1, &b2, st);
    g = py_sqrt(s1 * s1 + s2 * s2, st) * py_pow(py_sqrt(x21 * x21 + x22 * x22, st), c->bm1, st);
    c->base.rates[0] = c->rho0 * g;
    c->base.rates[1] = c->rho1 * g * nq;
    c->base.rates[2] = c->rho2 * g * ndq2;
    c->base.diag[0] = s1;
    c->base.diag[1] = s2;
    tau[0] = m1 + b1;
    tau[1] = m2 + b2;
}
