/* RobotArmPlant on the fmikit native layer: binds armcore/native/plant.c to the variable table. */
#include <stdio.h>

#include "fmikit_variables.h"
#include "plant.h"

static int configure(void *data, const double *v, fmikit_error *err) {
    const double p[22] = {v[VR_l1], v[VR_l2], v[VR_m1], v[VR_m2], v[VR_J1], v[VR_J2], v[VR_g],
                          v[VR_q1_start], v[VR_q2_start], v[VR_dq1_start], v[VR_dq2_start],
                          v[VR_disturbance_on], v[VR_hf_amplitude1], v[VR_hf_amplitude2], v[VR_hf_frequency],
                          v[VR_lf_amplitude1], v[VR_lf_amplitude2], v[VR_lf_angular_frequency1],
                          v[VR_lf_angular_frequency2], v[VR_lf_phase1], v[VR_lf_phase2], v[VR_max_step]};
    (void)err;
    plant_init((plant_t *)data, p);
    return 0;
}

static int evaluate(void *data, double *v, double time, fmikit_error *err) {
    const plant_t *p = (const plant_t *)data;
    (void)time, (void)err;
    v[VR_q1] = p->q1;
    v[VR_q2] = p->q2;
    v[VR_dq1] = p->dq1;
    v[VR_dq2] = p->dq2;
    return 0;
}

static int advance(void *data, const double *v, double time, double h, fmikit_error *err) {
    py_status st = {0};
    if (plant_step((plant_t *)data, time, h, v[VR_tau1], v[VR_tau2], err->message, sizeof err->message, &st))
        return 1;
    return 0;
}

static void get_states(const void *data, double *x) {
    const plant_t *p = (const plant_t *)data;
    x[0] = p->q1, x[1] = p->q2, x[2] = p->dq1, x[3] = p->dq2;
}

static void set_states(void *data, const double *x) {
    plant_t *p = (plant_t *)data;
    p->q1 = x[0], p->q2 = x[1], p->dq1 = x[2], p->dq2 = x[3];
}

static int derivatives(const void *data, const double *v, double time, double *dx, fmikit_error *err) {
    py_status st = {0};
    plant_derivatives((const plant_t *)data, time, v[VR_tau1], v[VR_tau2], dx, &st);
    if (st.error) return fmikit_fail(err, "%s", st.error);
    return 0;
}

const fmikit_model FMIKIT_MODEL_SYMBOL = {
    FMIKIT_MODEL_IDENTIFIER, FMIKIT_GUID, FMIKIT_N_VARIABLES, FMIKIT_VARIABLES, sizeof(plant_t),
    0 /* feedthrough: outputs are the state */, 1 /* eager outputs */,
    configure, evaluate, advance,
    4, get_states, set_states, derivatives, 0,
};
