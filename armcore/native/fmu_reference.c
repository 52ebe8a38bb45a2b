/* ReferenceTrajectory on the fmikit native layer: binds armcore/native/reference.c. */
#include "fmikit_variables.h"
#include "reference.h"

static int configure(void *data, const double *v, fmikit_error *err) {
    const double p[8] = {v[VR_qd1_offset], v[VR_qd1_slow], v[VR_qd1_fast], v[VR_qd2_offset],
                         v[VR_qd2_slow], v[VR_qd2_fast], v[VR_slow_rate], v[VR_fast_rate]};
    (void)err;
    reference_init((reference_t *)data, p);
    return 0;
}

static int evaluate(void *data, double *v, double time, fmikit_error *err) {
    double out[6];
    py_status st = {0};
    reference_evaluate((const reference_t *)data, time, out, &st);
    if (st.error) return fmikit_fail(err, "%s", st.error);
    v[VR_qd1] = out[0];
    v[VR_qd2] = out[1];
    v[VR_dqd1] = out[2];
    v[VR_dqd2] = out[3];
    v[VR_ddqd1] = out[4];
    v[VR_ddqd2] = out[5];
    return 0;
}

static int advance(void *data, const double *v, double time, double h, fmikit_error *err) {
    (void)data, (void)v, (void)time, (void)h, (void)err;
    return 0;   /* a function of time only: the layer advances the time */
}

const fmikit_model FMIKIT_MODEL_SYMBOL = {
    FMIKIT_MODEL_IDENTIFIER, FMIKIT_GUID, FMIKIT_N_VARIABLES, FMIKIT_VARIABLES, sizeof(reference_t),
    0, 1, configure, evaluate, advance, 0, NULL, NULL, NULL, 0,
};
