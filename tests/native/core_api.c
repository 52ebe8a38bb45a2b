/* Test entry points over the C twins of armcore (tests/test_native_differential.py): each runs one
   core call from plain arrays, so Python can compare it with armcore bit for bit. Compiled with the
   FMU binaries' compiler and flags (fmikit.native.cs.build.compile_shared_library). */
#include <stdio.h>
#include <string.h>

#include "controllers.h"
#include "fmikit_model.h"
#include "plant.h"
#include "reference.h"

#define EXPORT __attribute__((visibility("default")))

static void message(char *msg, int size, const char *text) {
    if (msg && size > 0) snprintf(msg, (size_t)size, "%s", text ? text : "");
}

/* Plant(**params) in state `state`, then step(t, h, tau1, tau2): 0 with the new state in `state`,
   1 with the reason in msg (the state is left as it was) */
EXPORT int t_plant_step(const double params[22], double state[4], double t, double h, double tau1, double tau2,
                        long long *substeps, char *msg, int size) {
    plant_t p;
    py_status st = {0};
    char reason[512] = "";
    plant_init(&p, params);
    p.q1 = state[0], p.q2 = state[1], p.dq1 = state[2], p.dq2 = state[3];
    *substeps = plant_substeps(&p, h, &st);
    st.error = NULL;
    if (plant_step(&p, t, h, tau1, tau2, reason, sizeof reason, &st)) {
        message(msg, size, reason);
        return 1;
    }
    state[0] = p.q1, state[1] = p.q2, state[2] = p.dq1, state[3] = p.dq2;
    return 0;
}

/* the plant's right-hand side at (t, state, tau) */
EXPORT int t_plant_derivatives(const double params[22], const double state[4], double t, double tau1,
                               double tau2, double dx[4], char *msg, int size) {
    plant_t p;
    py_status st = {0};
    plant_init(&p, params);
    p.q1 = state[0], p.q2 = state[1], p.dq1 = state[2], p.dq2 = state[3];
    plant_derivatives(&p, t, tau1, tau2, dx, &st);
    message(msg, size, st.error);
    return st.error != NULL;
}

EXPORT int t_reference(const double params[8], double t, double out[6], char *msg, int size) {
    reference_t r;
    py_status st = {0};
    reference_init(&r, params);
    reference_evaluate(&r, t, out, &st);
    message(msg, size, st.error);
    return st.error != NULL;
}

typedef union {
    controller_base_t base;
    proposed_t proposed;
    anftsmc16_t anftsmc16;
    fntsmc17_t fntsmc17;
    sfsmc21_t sfsmc21;
} any_law;

/* law: 0 proposed, 1 anftsmc16, 2 fntsmc17, 3 sfsmc21. LAW(nominal, **gains) with estimates `est`,
   torque(*in), then advance(h). out: tau1, tau2, diag[3], rates[3], estimates after advance[3].
   Returns 0, 1 (construction raised) or 2 (torque raised), with the reason in msg. */
EXPORT int t_controller(int law, const double *gains, const double nominal[7], const double est[3],
                        const double in[10], double h, double out[11], char *msg, int size) {
    any_law c;
    py_status st = {0};
    double tau[2];
    int i;
    memset(&c, 0, sizeof c);
    switch (law) {
    case 0: proposed_init(&c.proposed, gains, nominal, &st); break;
    case 1: anftsmc16_init(&c.anftsmc16, gains, nominal, &st); break;
    case 2: fntsmc17_init(&c.fntsmc17, gains, nominal, &st); break;
    case 3: sfsmc21_init(&c.sfsmc21, gains, nominal, &st); break;
    default: message(msg, size, "unknown law"); return 1;
    }
    if (st.error) {
        message(msg, size, st.error);
        return 1;
    }
    for (i = 0; i < c.base.n_states; i++) c.base.estimates[i] = est[i];
    switch (law) {
    case 0: proposed_torque(&c.proposed, in, tau, &st); break;
    case 1: anftsmc16_torque(&c.anftsmc16, in, tau, &st); break;
    case 2: fntsmc17_torque(&c.fntsmc17, in, tau, &st); break;
    default: sfsmc21_torque(&c.sfsmc21, in, tau, &st); break;
    }
    if (st.error) {
        message(msg, size, st.error);
        return 2;
    }
    controller_advance(&c.base, h);
    out[0] = tau[0];
    out[1] = tau[1];
    for (i = 0; i < 3; i++) {
        out[2 + i] = i < c.base.n_diag ? c.base.diag[i] : 0.0;
        out[5 + i] = i < c.base.n_states ? c.base.rates[i] : 0.0;
        out[8 + i] = i < c.base.n_states ? c.base.estimates[i] : 0.0;
    }
    return 0;
}

EXPORT const char *t_repr(double x, char *buf) { return fmikit_repr(x, buf); }
