/* Common binding of the four controllers to the fmikit native layer (included by fmu_<law>.c, which
   defines LAW_T, LAW_INIT, LAW_TORQUE, N_GAINS, the GAIN_VRS list and the DIAG_VRS/STATE_VRS lists).
   Every controller has the same ports (controller_fmu/common.py): inputs q1..ddqd2, outputs
   tau1, tau2, the diagnostics, then the estimates. Direct feedthrough; the law is evaluated when an
   output is read (or at fmi2DoStep if stale); fmi2DoStep advances the estimates with its rates. */
#include "controllers.h"
#include "fmikit_variables.h"

static const unsigned GAIN_VR[N_GAINS] = {GAIN_VRS};
static const unsigned NOMINAL_VR[7] = {VR_nominal_l1, VR_nominal_l2, VR_nominal_m1, VR_nominal_m2,
                                       VR_nominal_J1, VR_nominal_J2, VR_nominal_g};
static const unsigned INPUT_VR[10] = {VR_q1, VR_q2, VR_dq1, VR_dq2, VR_qd1, VR_qd2, VR_dqd1, VR_dqd2,
                                      VR_ddqd1, VR_ddqd2};
static const unsigned DIAG_VR[] = {DIAG_VRS};
#ifdef STATE_VRS
static const unsigned STATE_VR[] = {STATE_VRS};
#define N_STATE_VR (sizeof STATE_VR / sizeof STATE_VR[0])
#else
static const unsigned STATE_VR[1] = {0};
#define N_STATE_VR 0
#endif

static int configure(void *data, const double *v, fmikit_error *err) {
    double gains[N_GAINS], nominal[7];
    py_status st = {0};
    size_t i;
    for (i = 0; i < N_GAINS; i++) gains[i] = v[GAIN_VR[i]];
    for (i = 0; i < 7; i++) nominal[i] = v[NOMINAL_VR[i]];
    LAW_INIT((LAW_T *)data, gains, nominal, &st);
    if (st.error) return fmikit_fail(err, "internal error %s", st.error);
    return 0;
}

static int evaluate(void *data, double *v, double time, fmikit_error *err) {
    LAW_T *c = (LAW_T *)data;
    double in[10], tau[2];
    py_status st = {0};
    size_t i;
    (void)time;
    for (i = 0; i < 10; i++) in[i] = v[INPUT_VR[i]];
    LAW_TORQUE(c, in, tau, &st);
    if (st.error) return fmikit_fail(err, "%s", st.error);
    v[VR_tau1] = tau[0];
    v[VR_tau2] = tau[1];
    for (i = 0; i < sizeof DIAG_VR / sizeof DIAG_VR[0]; i++) v[DIAG_VR[i]] = c->base.diag[i];
    for (i = 0; i < N_STATE_VR; i++) v[STATE_VR[i]] = c->base.estimates[i];
    return 0;
}

static int advance(void *data, const double *v, double time, double h, fmikit_error *err) {
    (void)v, (void)time, (void)err;
    controller_advance(&((LAW_T *)data)->base, h);
    return 0;
}

const fmikit_model FMIKIT_MODEL_SYMBOL = {
    FMIKIT_MODEL_IDENTIFIER, FMIKIT_GUID, FMIKIT_N_VARIABLES, FMIKIT_VARIABLES, sizeof(LAW_T),
    1 /* feedthrough */, 0 /* outputs evaluated when read */,
    configure, evaluate, advance, 0, NULL, NULL, NULL, 0,
};
