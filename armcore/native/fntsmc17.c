/* C twin of armcore/controllers/fntsmc17.py: every expression in Python's operation order. */
#include "controllers.h"

/* GAIN_SPEC order */
enum { G_GAMMA1, G_GAMMA2, G_K1, G_K2, G_B0, G_B1, G_B2 };

void fntsmc17_init(fntsmc17_t *c, const double *g, const double nominal[7], py_status *st) {
    arm_init(&c->base.model, nominal);
    c->base.n_states = 0;
    c->base.n_diag = 3;
    c->g1 = g[G_GAMMA1], c->g2 = g[G_GAMMA2];
    c->g1m1 = g[G_GAMMA1] - 1.0;
    c->tmg2 = 2.0 - g[G_GAMMA2];
    c->inv_g2 = py_div(1.0, g[G_GAMMA2], st);
    c->K1 = g[G_K1], c->K2 = g[G_K2];
    c->b0 = g[G_B0], c->b1 = g[G_B1], c->b2 = g[G_B2];
    controller_reset(&c->base);
}

void fntsmc17_torque(fntsmc17_t *c, const double in[10], double tau[2], py_status *st) {
    double q1 = in[IN_Q1], q2 = in[IN_Q2], dq1 = in[IN_DQ1], dq2 = in[IN_DQ2];
    double qd1 = in[IN_QD1], qd2 = in[IN_QD2], dqd1 = in[IN_DQD1], dqd2 = in[IN_DQD2];
    double ddqd1 = in[IN_DDQD1], ddqd2 = in[IN_DDQD2];
    double g1 = c->g1, g2 = c->g2;
    double x11 = q1 - qd1;
    double x12 = q2 - qd2;
    double x21 = dq1 - dqd1;
    double x22 = dq2 - dqd2;
    double ax11 = fabs(x11), ax12 = fabs(x12), ax21 = fabs(x21), ax22 = fabs(x22);
    double s1 = x11 + copysign(py_pow(ax11, g1, st), x11) + copysign(py_pow(ax21, g2, st), x21);
    double s2 = x12 + copysign(py_pow(ax12, g1, st), x12) + copysign(py_pow(ax22, g2, st), x22);
    const arm_t *model = &c->base.model;
    double xi = arm_inverse_mass_spectral_norm(model, q2, st)
                * (c->b0 + c->b1 * py_sqrt(q1 * q1 + q2 * q2, st) + c->b2 * (dq1 * dq1 + dq2 * dq2));
    double ns = py_sqrt(s1 * s1 + s2 * s2, st);
    double ku = ns > 0.0 ? py_div(xi + c->K1, ns, st) : 0.0;
    double K2 = c->K2, ig2 = c->inv_g2, g1m1 = c->g1m1, tmg2 = c->tmg2;
    double u1 = -K2 * s1 - ku * s1 - ig2 * (1.0 + g1 * py_pow(ax11, g1m1, st)) * copysign(py_pow(ax21, tmg2, st), x21);
    double u2 = -K2 * s2 - ku * s2 - ig2 * (1.0 + g1 * py_pow(ax12, g1m1, st)) * copysign(py_pow(ax22, tmg2, st), x22);
    double m1, m2, b1, b2;
    arm_mass_times(model, q2, ddqd1 + u1, ddqd2 + u2, &m1, &m2, st);
    arm_bias(model, q1, q2, dq1, dq2, &b1, &b2, st);
    c->base.diag[0] = s1;
    c->base.diag[1] = s2;
    c->base.diag[2] = xi;
    tau[0] = m1 + b1;
    tau[1] = m2 + b2;
}
