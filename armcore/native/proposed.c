/* C twin of armcore/controllers/proposed.py: every expression in Python's operation order. */
#include "controllers.h"

#define PY_PI 3.141592653589793   /* math.pi */
#define SINC_SERIES 1e-4          /* _SINC_SERIES */

/* GAIN_SPEC order */
enum { G_A, G_A3, G_BETA, G_DELTA, G_MU, G_R1, G_R2, G_R3, G_R4, G_R5, G_LAMBDA1, G_LAMBDA2, G_EPSILON,
       G_PHI0, G_PHI1, G_PHI2 };

void proposed_init(proposed_t *c, const double *g, const double nominal[7], py_status *st) {
    double a = g[G_A], a3 = g[G_A3], r1 = g[G_R1], r2 = g[G_R2], r3 = g[G_R3], delta = g[G_DELTA];
    double p = 1.0 / r2;
    arm_init(&c->base.model, nominal);
    c->base.n_states = 3;
    c->base.n_diag = 3;
    c->a = a, c->a3 = a3, c->beta = g[G_BETA], c->delta = delta;
    c->a1 = a * (2.0 - r1) * py_pow(delta, r1 - 1.0, st) + a3 * (2.0 - r3) * py_pow(delta, r3 - 1.0, st);
    c->a2 = a * (r1 - 1.0) * py_pow(delta, r1 - 2.0, st) + a3 * (r3 - 1.0) * py_pow(delta, r3 - 2.0, st);
    c->r2 = r2;
    c->inv_r2 = p;
    c->eo1 = r1 - p, c->eo3 = r3 - p;
    c->ei1 = 1.0 - p, c->ei2 = 2.0 - p;
    c->r2m1 = r2 - 1.0;
    c->two_m_r2 = 2.0 - r2;
    c->r4 = g[G_R4], c->r5 = g[G_R5];
    c->l1 = g[G_LAMBDA1], c->l2 = g[G_LAMBDA2];
    c->mu = g[G_MU];
    c->c = PY_PI / (2.0 * g[G_MU]);
    c->eps = g[G_EPSILON];
    c->base.start[0] = g[G_PHI0];
    c->base.start[1] = g[G_PHI1];
    c->base.start[2] = g[G_PHI2];
    controller_reset(&c->base);
}

void proposed_h_terms(const proposed_t *c, double x, double *h, double *hs, py_status *st) {
    double ax = fabs(x), u, w, du, P, hh;
    if (ax >= c->delta) {
        u = c->a * py_pow(ax, c->eo1, st);
        w = c->a3 * py_pow(ax, c->eo3, st);
        du = c->eo1 * u + c->eo3 * w;
    } else {
        u = c->a1 * py_pow(ax, c->ei1, st);
        w = c->a2 * py_pow(ax, c->ei2, st);
        du = c->ei1 * u + c->ei2 * w;
    }
    P = u + w + c->beta;
    hh = py_pow(P, c->r2, st);
    *h = hh;
    *hs = hh + py_div(c->r2 * hh, P, st) * du;
}

double proposed_rho_over_x(const proposed_t *c, double x, py_status *st) {
    double cx;
    if (x >= c->mu) return py_div(1.0, x, st);
    cx = c->c * x;
    if (cx < SINC_SERIES) return c->c * (1.0 - cx * cx / 6.0);
    return py_div(py_sin(cx, st), x, st);
}

void proposed_torque(proposed_t *c, const double in[10], double tau[2], py_status *st) {
    double q1 = in[IN_Q1], q2 = in[IN_Q2], dq1 = in[IN_DQ1], dq2 = in[IN_DQ2];
    double qd1 = in[IN_QD1], qd2 = in[IN_QD2], dqd1 = in[IN_DQD1], dqd2 = in[IN_DQD2];
    double ddqd1 = in[IN_DDQD1], ddqd2 = in[IN_DDQD2];
    double r2 = c->r2, inv_r2 = c->inv_r2, r2m1 = c->r2m1, tmr = c->two_m_r2;
    double r4 = c->r4, r5 = c->r5, l1 = c->l1, l2 = c->l2;
    double e1 = q1 - qd1;
    double e2 = q2 - qd2;
    double de1 = dq1 - dqd1;
    double de2 = dq2 - dqd2;
    double h1, hs1, h2, hs2;
    double ade1, ade2, x1, x2, s1, s2, as1, as2, th1, th2, ts1, ts2, nts, nq, ndq2, eta, den, k, v1, v2;
    double m1, m2, b1, b2;
    const double *est = c->base.estimates;
    proposed_h_terms(c, e1, &h1, &hs1, st);
    proposed_h_terms(c, e2, &h2, &hs2, st);
    ade1 = fabs(de1);
    ade2 = fabs(de2);
    x1 = py_pow(ade1, r2m1, st);
    x2 = py_pow(ade2, r2m1, st);
    s1 = h1 * e1 + copysign(py_pow(ade1, r2, st), de1);
    s2 = h2 * e2 + copysign(py_pow(ade2, r2, st), de2);
    as1 = fabs(s1);
    as2 = fabs(s2);
    th1 = r2 * x1;
    th2 = r2 * x2;
    ts1 = th1 * s1;
    ts2 = th2 * s2;
    nts = py_sqrt(ts1 * ts1 + ts2 * ts2, st);
    nq = py_sqrt(q1 * q1 + q2 * q2, st);
    ndq2 = dq1 * dq1 + dq2 * dq2;
    eta = est[0] + est[1] * nq + est[2] * ndq2;
    den = nts + c->eps;
    k = den > 0.0 ? py_div(eta, den, st) : 0.0;
    v1 = (-inv_r2 * hs1 * copysign(py_pow(ade1, tmr, st), de1)
          - inv_r2 * proposed_rho_over_x(c, x1, st)
                * (l1 * copysign(py_pow(as1, r4, st), s1) + l2 * copysign(py_pow(as1, r5, st), s1))
          - ts1 * k);
    v2 = (-inv_r2 * hs2 * copysign(py_pow(ade2, tmr, st), de2)
          - inv_r2 * proposed_rho_over_x(c, x2, st)
                * (l1 * copysign(py_pow(as2, r4, st), s2) + l2 * copysign(py_pow(as2, r5, st), s2))
          - ts2 * k);
    arm_mass_times(&c->base.model, q2, ddqd1 + v1, ddqd2 + v2, &m1, &m2, st);
    arm_bias(&c->base.model, q1, q2, dq1, dq2, &b1, &b2, st);
    c->base.rates[0] = nts;
    c->base.rates[1] = nts * nq;
    c->base.rates[2] = nts * ndq2;
    c->base.diag[0] = s1;
    c->base.diag[1] = s2;
    c->base.diag[2] = eta;
    tau[0] = m1 + b1;
    tau[1] = m2 + b2;
}
