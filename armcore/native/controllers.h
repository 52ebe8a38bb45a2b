/* C twins of the laws in armcore/controllers/ (one file each): the four laws over one common shape (base.py). */
#ifndef ARMCORE_CONTROLLERS_H
#define ARMCORE_CONTROLLERS_H

#include "arm.h"

/* inputs of torque(), in the order of Controller.torque's arguments */
enum { IN_Q1, IN_Q2, IN_DQ1, IN_DQ2, IN_QD1, IN_QD2, IN_DQD1, IN_DQD2, IN_DDQD1, IN_DDQD2, N_CONTROLLER_INPUTS };

/* state and outputs common to every law (Controller in base.py) */
typedef struct {
    arm_t model;            /* nominal arm */
    int n_states, n_diag;
    double start[3];        /* <state>_start gains */
    double estimates[3];
    double rates[3];
    double diag[3];
} controller_base_t;

/* Controller.reset */
void controller_reset(controller_base_t *c);
/* Controller.advance */
void controller_advance(controller_base_t *c, double h);

typedef struct {
    controller_base_t base;
    double a, a3, beta, delta, a1, a2, r2, inv_r2, eo1, eo3, ei1, ei2, r2m1, two_m_r2, r4, r5, l1, l2, mu, c,
        eps;
} proposed_t;

typedef struct {
    controller_base_t base;
    double alpha, beta, am1, bm1, tmb, k1, k2, ak1, inv_bk2, eta, k, rho0, rho1, rho2;
} anftsmc16_t;

typedef struct {
    controller_base_t base;
    double g1, g2, g1m1, tmg2, inv_g2, K1, K2, b0, b1, b2;
} fntsmc17_t;

typedef struct {
    controller_base_t base;
    double alpha, r, delta, am1, rm1, Ka, Kb, Kar, beta, bm1, g1, g2, C1, C2, K1, K2, b0, b1, sigma, inv_1ms;
} sfsmc21_t;

/* init: gains in GAIN_SPEC order, then the nominal arm (l1..g); then reset.
   torque: Controller.torque (writes rates and diag); returns (tau1, tau2) in tau. */
void proposed_init(proposed_t *c, const double *gains, const double nominal[7], py_status *st);
void proposed_torque(proposed_t *c, const double in[10], double tau[2], py_status *st);
void proposed_h_terms(const proposed_t *c, double x, double *h, double *hs, py_status *st);
double proposed_rho_over_x(const proposed_t *c, double x, py_status *st);

void anftsmc16_init(anftsmc16_t *c, const double *gains, const double nominal[7], py_status *st);
void anftsmc16_torque(anftsmc16_t *c, const double in[10], double tau[2], py_status *st);

void fntsmc17_init(fntsmc17_t *c, const double *gains, const double nominal[7], py_status *st);
void fntsmc17_torque(fntsmc17_t *c, const double in[10], double tau[2], py_status *st);

void sfsmc21_init(sfsmc21_t *c, const double *gains, const double nominal[7], py_status *st);
void sfsmc21_torque(sfsmc21_t *c, const double in[10], double tau[2], py_status *st);
void sfsmc21_f_terms(const sfsmc21_t *c, double x, double *f, double *fp, py_status *st);

#endif
