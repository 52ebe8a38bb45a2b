/*
 * The continuous part of the native layer, for any model with continuous states (fmikit_model.h): the
 * work of the Model Exchange calls (fmi2_me.c and fmi3_me.c check the state machine and forward here),
 * the derivative and indicator variables computed when read (in either interface), and the
 * Co-Simulation step (fk_do_step: the model's own advance, or RK4 for a model declared with advance=RK4).
 *
 * Its twin is the Python slave's fmikit/slave_me.py: the same operations in the same order, the same
 * messages, so that the Python and the native FMU of one spec give the same bits. A model's failure
 * stops the instance (fk_fail); a bad argument (a non-finite state, a wrong count) does not (fk_error).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fmikit_layer.h"

#define N_STATES (MODEL->n_continuous_states)
#define N_INDICATORS (MODEL->n_event_indicators)
/* fmikit.continuous.MAX_EVENT_ITERATIONS, MAX_BISECTIONS, MAX_SUBSTEPS */
#define MAX_EVENT_ITERATIONS 1000
#define MAX_BISECTIONS 200
#define MAX_SUBSTEPS 100000000.0

/* the instance's work arrays (fk_init allocates them: no allocation per call) */
#define X(k) (c->work + (size_t)(k) * N_STATES)
#define Z(k) (c->work + FK_WORK_STATES * N_STATES + (size_t)(k) * N_INDICATORS)

/* what a call of the continuous part gave: its message is in c->err.message */
enum { DONE = 0, FAILED_MODEL = 1, FAILED_INTERNAL = 2, FAILED_CONTINUOUS = 3 };

static int model_call(fk_instance *c, int failed) {
    if (!failed) return DONE;
    return c->err.internal ? FAILED_INTERNAL : FAILED_MODEL;
}

static void clear_error(fk_instance *c) {
    c->err.message[0] = 0;
    c->err.internal = 0;
}

static const char *state_name(size_t k) { return VAR(MODEL->state_vrs[k])->name; }

/* ------------------------------------------------------------------------------------------------ */
/* the model's functions, their results checked (slave_me.py: _derivatives_at, _indicators_at, ...)   */

static int derivatives_at(fk_instance *c, double t, const double *x, double *dx) {
    size_t k;
    char r[32], rt[32];
    clear_error(c);
    if (MODEL->derivatives(c->data, c->values, t, x, dx, &c->err)) return model_call(c, 1);
    for (k = 0; k < N_STATES; k++)
        if (!isfinite(dx[k])) {
            fmikit_fail(&c->err, "derivative %s = %s is not finite (at t = %s s)", VAR(MODEL->derivative_vrs[k])->name,
                        fmikit_repr(dx[k], r), fmikit_repr(t, rt));
            return FAILED_CONTINUOUS;
        }
    return DONE;
}

static int indicators_at(fk_instance *c, double t, const double *x, double *z) {
    size_t k;
    char r[32], rt[32];
    clear_error(c);
    if (MODEL->event_indicators(c->data, c->values, t, x, z, &c->err)) return model_call(c, 1);
    for (k = 0; k < N_INDICATORS; k++)
        if (!isfinite(z[k])) {
            fmikit_fail(&c->err, "event indicator %s = %s is not finite (at t = %s s)",
                        VAR(MODEL->indicator_vrs[k])->name, fmikit_repr(z[k], r), fmikit_repr(t, rt));
            return FAILED_CONTINUOUS;
        }
    return DONE;
}

/* one call of on_event at t: *changed when it changed a state (the states are then its result) */
static int discrete_update(fk_instance *c, double t, int *changed) {
    size_t k;
    char r[32], rt[32];
    double *x = X(0), *x_new = X(1);
    *changed = 0;
    if (!MODEL->on_event) return DONE;
    MODEL->get_continuous_states(c->data, x);
    clear_error(c);
    if (MODEL->on_event(c->data, c->values, t, x, x_new, &c->err)) return model_call(c, 1);
    for (k = 0; k < N_STATES; k++)
        if (!isfinite(x_new[k])) {
            fmikit_fail(&c->err, "on_event: continuous state %s = %s is not finite (at t = %s s)", state_name(k),
                        fmikit_repr(x_new[k], r), fmikit_repr(t, rt));
            return FAILED_CONTINUOUS;
        }
    for (k = 0; k < N_STATES; k++) *changed |= x_new[k] != x[k];
    MODEL->set_continuous_states(c->data, x_new);
    c->s->dirty = 1;              /* discrete variables may have changed too */
    return DONE;
}

/* the next time event after t (c->s->has_next_event, c->s->next_event) */
static int query_next_event(fk_instance *c, double t) {
    double te = INFINITY;
    char r[32], rt[32];
    c->s->has_next_event = 0;
    if (!MODEL->next_event_time) return DONE;
    clear_error(c);
    if (MODEL->next_event_time(c->data, c->values, t, &te, &c->err)) return model_call(c, 1);
    if (te == INFINITY) return DONE;
    if (!(te > t)) {
        fmikit_fail(&c->err, "next_event_time = %s s at t = %s s: a time event must come after the current time "
                    "(inf: none)", fmikit_repr(te, r), fmikit_repr(t, rt));
        return FAILED_CONTINUOUS;
    }
    c->s->has_next_event = 1;
    c->s->next_event = te;
    return DONE;
}

static int no_convergence(fk_instance *c, double t) {
    char rt[32];
    fmikit_fail(&c->err, "the event iteration does not converge: %d discrete updates at t = %s s each changed the "
                "states (on_event must reach a fixed point)", MAX_EVENT_ITERATIONS, fmikit_repr(t, rt));
    return FAILED_CONTINUOUS;
}

/* the discrete updates at an event of the toolkit's integrator until one changes no state; then the
   next time event */
static int event_iteration(fk_instance *c, double t) {
    int i, changed = 1, kind;
    for (i = 0; i < MAX_EVENT_ITERATIONS && changed; i++)
        if ((kind = discrete_update(c, t, &changed)) != DONE) return kind;
    if (changed) return no_convergence(c, t);
    return query_next_event(c, t);
}

/* ------------------------------------------------------------------------------------------------ */
/* Co-Simulation: RK4 with events (slave_me.py: _rk4, _integrate, _locate)                           */

static int crossed(const double *z0, const double *z1) {
    size_t k;
    for (k = 0; k < N_INDICATORS; k++)
        if ((z0[k] < 0.0 && z1[k] >= 0.0) || (z0[k] > 0.0 && z1[k] <= 0.0)) return 1;
    return 0;
}

/* one classical Runge-Kutta step of dt from (t, x) into out (the work arrays 4..8) */
static int rk4(fk_instance *c, double t, double dt, const double *x, double *out) {
    double *k1 = X(4), *k2 = X(5), *k3 = X(6), *k4 = X(7), *stage = X(8);
    double half = 0.5 * dt, sixth;
    size_t i;
    int kind;
    if ((kind = derivatives_at(c, t, x, k1)) != DONE) return kind;
    for (i = 0; i < N_STATES; i++) stage[i] = x[i] + half * k1[i];
    if ((kind = derivatives_at(c, t + half, stage, k2)) != DONE) return kind;
    for (i = 0; i < N_STATES; i++) stage[i] = x[i] + half * k2[i];
    if ((kind = derivatives_at(c, t + half, stage, k3)) != DONE) return kind;
    for (i = 0; i < N_STATES; i++) stage[i] = x[i] + dt * k3[i];
    if ((kind = derivatives_at(c, t + dt, stage, k4)) != DONE) return kind;
    sixth = dt / 6.0;
    for (i = 0; i < N_STATES; i++) out[i] = x[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    return DONE;
}

/* the state event within (tc, *t_end]: its time into *t_end, the states and indicators there into
   x_end and z_end, by bisection of the RK4 step from (tc, x) (the earliest time found at which an
   indicator has changed sign) */
static int locate(fk_instance *c, double tc, double *t_end, const double *x, const double *z, double *x_end,
                  double *z_end) {
    double lo = 0.0, hi = *t_end - tc, t_hi = *t_end, mid;
    double *xm = X(3), *zm = Z(2);
    int i, kind;
    for (i = 0; i < MAX_BISECTIONS; i++) {
        mid = lo + 0.5 * (hi - lo);
        if (!(lo < mid && mid < hi)) break;
        if ((kind = rk4(c, tc, mid, x, xm)) != DONE || (kind = indicators_at(c, tc + mid, xm, zm)) != DONE)
            return kind;
        if (crossed(z, zm)) {
            hi = mid;
            t_hi = tc + mid;
            memcpy(x_end, xm, N_STATES * sizeof(double));
            memcpy(z_end, zm, N_INDICATORS * sizeof(double));
        } else {
            lo = mid;
        }
    }
    *t_end = t_hi;
    return DONE;
}

/* the number of substeps of a step h (fmikit.continuous.substeps), or 0 with the reason */
static double substeps(fk_instance *c, double h, double max_step) {
    char r[32], rh[32];
    double q;
    if (!(max_step > 0.0 && isfinite(max_step))) {
        fmikit_fail(&c->err, "RK4 max_step = %s s must be finite and > 0", fmikit_repr(max_step, r));
        return 0.0;
    }
    q = ceil(h / max_step - 1e-9);
    if (q > MAX_SUBSTEPS) {
        fmikit_fail(&c->err, "a step of %s s is %.0f RK4 substeps of at most %s s: more than %.0f", fmikit_repr(h, rh),
                    q, fmikit_repr(max_step, r), MAX_SUBSTEPS);
        return 0.0;
    }
    return q < 1.0 ? 1.0 : q;
}

/* the integration of one substep [tc, end], cut at time and state events */
static int substep(fk_instance *c, double *tc, double end, double *x, double *z) {
    double *x1 = X(2), *z1 = Z(1), seg_end;
    int kind, event;
    while (*tc < end) {
        seg_end = end;
        if (c->s->has_next_event && c->s->next_event <= seg_end) seg_end = c->s->next_event;
        if ((kind = rk4(c, *tc, seg_end - *tc, x, x1)) != DONE) return kind;
        event = c->s->has_next_event && seg_end == c->s->next_event;
        if (N_INDICATORS) {
            if ((kind = indicators_at(c, seg_end, x1, z1)) != DONE) return kind;
            if (crossed(z, z1)) {
                if ((kind = locate(c, *tc, &seg_end, x, z, x1, z1)) != DONE) return kind;
                event = 1;
            }
        }
        *tc = seg_end;
        memcpy(x, x1, N_STATES * sizeof(double));
        MODEL->set_continuous_states(c->data, x);
        if (event) {
            if ((kind = event_iteration(c, *tc)) != DONE) return kind;
            MODEL->get_continuous_states(c->data, x);
            if (N_INDICATORS && (kind = indicators_at(c, *tc, x, z)) != DONE) return kind;
        } else if (N_INDICATORS) {
            memcpy(z, z1, N_INDICATORS * sizeof(double));
        }
    }
    return DONE;
}

static int integrate(fk_instance *c, double t, double h) {
    double max_step = MODEL->max_step_vr >= 0 ? c->values[MODEL->max_step_vr] : MODEL->max_step;
    double n = substeps(c, h, max_step), dt, tc = t, end, k;
    double *x = X(9), *z = Z(0);
    size_t i;
    char r[32], rt[32];
    int kind;
    if (n == 0.0) return FAILED_CONTINUOUS;
    dt = h / n;
    MODEL->get_continuous_states(c->data, x);
    if (N_INDICATORS && (kind = indicators_at(c, t, x, z)) != DONE) return kind;
    for (k = 0.0; k < n; k += 1.0) {
        end = k == n - 1.0 ? t + h : t + (k + 1.0) * dt;
        if ((kind = substep(c, &tc, end, x, z)) != DONE) return kind;
    }
    for (i = 0; i < N_STATES; i++)
        if (!isfinite(x[i])) {
            fmikit_fail(&c->err, "continuous state %s = %s is not finite (at t = %s s)", state_name(i),
                        fmikit_repr(x[i], r), fmikit_repr(tc, rt));
            return FAILED_CONTINUOUS;
        }
    return DONE;
}

int fk_do_step(fk_instance *c, const char *call, double t, double h) {
    char rt[32], rh[32];
    if (c->s->failed && fk_refused(c, call)) return FK_ERROR;
    /* a refused argument, not a failure: the instance goes on (the Python slave's words and rule) */
    if (!(h > 0.0 && isfinite(h) && isfinite(t)))
        return fk_error(c, call, "communication step %s s at t = %s s: the step must be finite and > 0 "
                        "and the time finite", fmikit_repr(h, rh), fmikit_repr(t, rt));
    if (c->s->dirty && fk_refresh(c, call, &t) != FK_OK) return FK_ERROR;
    c->err.message[0] = 0;
    c->err.internal = 0;
    if (MODEL->rk4) {       /* the toolkit's integrator */
        int kind = integrate(c, t, h);
        if (kind != DONE)
            return fk_fail(c, call, kind == FAILED_INTERNAL ? "%s at t = %s s" : "%s (step from t = %s s)",
                           c->err.message, fmikit_repr(t, rt));
    } else if (MODEL->advance(c->data, c->values, t, h, &c->err))
        return fk_fail(c, call, c->err.internal ? "%s at t = %s s" : "%s (step from t = %s s)", c->err.message,
                       fmikit_repr(t, rt));
    c->s->time = t + h;
    if (MODEL->eager_outputs) return fk_refresh(c, call, &t);
    c->s->dirty = 1;
    return FK_OK;
}

int fk_initial_event(fk_instance *c, const char *call) {
    if (!MODEL->rk4 || c->model_exchange) return FK_OK;
    if (event_iteration(c, c->s->time) != DONE) return fk_fail(c, call, "%s", c->err.message);
    return FK_OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* Model Exchange (slave_me.py: the me_* methods)                                                    */

int fk_me_instance(fk_instance *c, const char *call) {
    if (c->model_exchange) return 1;
    fk_error(c, call, "not allowed: the instance was instantiated for Co-Simulation");
    return 0;
}

static int me_size(fk_instance *c, const char *call, size_t n, size_t expected, const char *what) {
    if (n == expected) return 1;
    fk_error(c, call, "%s: %u given, the model has %u", what, (unsigned)n, (unsigned)expected);
    return 0;
}

/* configure (after a parameter change) and evaluate as the Real getter would */
static int me_ready(fk_instance *c, const char *call) {
    if (fk_refused(c, call)) return FK_ERROR;
    if ((c->s->dirty || !c->s->configured || c->s->params_changed) && fk_refresh(c, call, NULL) != FK_OK)
        return FK_ERROR;
    return FK_OK;
}

/* a failure of the model's continuous part in a Model Exchange call (or a read of its variables) */
static int me_failed(fk_instance *c, const char *call, int kind) {
    char rt[32];
    if (kind == FAILED_CONTINUOUS) return fk_fail(c, call, "%s", c->err.message);
    return fk_fail(c, call, "%s (at t = %s s)", c->err.message, fmikit_repr(c->s->time, rt));
}

int fk_me_fill_computed(fk_instance *c, const char *call, const unsigned vr[], size_t nvr) {
    size_t i, k;
    int need_dx = 0, need_z = 0, kind;
    double *x = X(0), *out = X(1);
    if (N_STATES == 0) return FK_OK;
    for (i = 0; i < nvr; i++) {
        if (vr[i] < c->first_computed || vr[i] >= N_VARS) continue;
        for (k = 0; k < N_STATES; k++) need_dx |= MODEL->derivative_computed[k] && vr[i] == MODEL->derivative_vrs[k];
        for (k = 0; k < N_INDICATORS; k++) need_z |= vr[i] == MODEL->indicator_vrs[k];
    }
    if (!need_dx && !need_z) return FK_OK;
    MODEL->get_continuous_states(c->data, x);
    if (need_dx) {
        if ((kind = derivatives_at(c, c->s->time, x, out)) != DONE) return me_failed(c, call, kind);
        for (k = 0; k < N_STATES; k++)
            if (MODEL->derivative_computed[k]) c->values[MODEL->derivative_vrs[k]] = out[k];
    }
    if (need_z) {
        if ((kind = indicators_at(c, c->s->time, x, Z(0))) != DONE) return me_failed(c, call, kind);
        for (k = 0; k < N_INDICATORS; k++) c->values[MODEL->indicator_vrs[k]] = Z(0)[k];
    }
    return FK_OK;
}

int fk_me_set_time(fk_instance *c, const char *call, double time) {
    char r[32];
    if (!fk_me_instance(c, call) || fk_refused(c, call)) return FK_ERROR;
    if (!isfinite(time)) return fk_error(c, call, "time %s s must be finite", fmikit_repr(time, r));
    c->s->time = time;
    c->s->dirty = 1;
    return FK_OK;
}

int fk_me_set_states(fk_instance *c, const char *call, const double x[], size_t nx) {
    size_t i;
    char r[32];
    if (!fk_me_instance(c, call) || me_ready(c, call) != FK_OK) return FK_ERROR;
    if (!me_size(c, call, nx, N_STATES, "continuous states")) return FK_ERROR;
    if (nx > 0 && !x) return fk_error(c, call, "NULL array");
    for (i = 0; i < nx; i++)   /* refused, the old states kept, as a non-finite input */
        if (!isfinite(x[i]))
            return fk_error(c, call, "continuous state %u = %s is not finite", (unsigned)i, fmikit_repr(x[i], r));
    MODEL->set_continuous_states(c->data, x);
    c->s->dirty = 1;
    return FK_OK;
}

int fk_me_get_states(fk_instance *c, const char *call, double x[], size_t nx) {
    if (!fk_me_instance(c, call) || me_ready(c, call) != FK_OK) return FK_ERROR;
    if (!me_size(c, call, nx, N_STATES, "continuous states")) return FK_ERROR;
    if (nx > 0 && !x) return fk_error(c, call, "NULL array");
    MODEL->get_continuous_states(c->data, x);
    return FK_OK;
}

int fk_me_get_derivatives(fk_instance *c, const char *call, double dx[], size_t nx) {
    int kind;
    if (!fk_me_instance(c, call) || me_ready(c, call) != FK_OK) return FK_ERROR;
    if (!me_size(c, call, nx, N_STATES, "derivatives")) return FK_ERROR;
    if (nx > 0 && !dx) return fk_error(c, call, "NULL array");
    MODEL->get_continuous_states(c->data, X(0));
    if ((kind = derivatives_at(c, c->s->time, X(0), dx)) != DONE) return me_failed(c, call, kind);
    return FK_OK;
}

int fk_me_get_event_indicators(fk_instance *c, const char *call, double z[], size_t ni) {
    int kind;
    if (!fk_me_instance(c, call) || me_ready(c, call) != FK_OK) return FK_ERROR;
    if (!me_size(c, call, ni, N_INDICATORS, "event indicators")) return FK_ERROR;
    if (ni == 0) return FK_OK;
    if (!z) return fk_error(c, call, "NULL array");
    MODEL->get_continuous_states(c->data, X(0));
    if ((kind = indicators_at(c, c->s->time, X(0), z)) != DONE) return me_failed(c, call, kind);
    return FK_OK;
}

int fk_me_get_nominals(fk_instance *c, const char *call, double x_nominal[], size_t nx) {
    if (!fk_me_instance(c, call)) return FK_ERROR;
    if (!me_size(c, call, nx, N_STATES, "continuous states")) return FK_ERROR;
    if (nx > 0 && !x_nominal) return fk_error(c, call, "NULL array");
    if (nx > 0) memcpy(x_nominal, MODEL->nominals, nx * sizeof(double));
    return FK_OK;
}

int fk_me_enter_mode(fk_instance *c, const char *call, int mode) {
    if (!fk_me_instance(c, call) || fk_refused(c, call)) return FK_ERROR;
    c->s->event_updates = 0;     /* a new event iteration starts at the next update */
    c->s->mode = mode;
    return FK_OK;
}

int fk_me_update(fk_instance *c, const char *call, int *needed, int *values_changed, int *next_defined,
                 double *next) {
    int changed, kind;
    if (!fk_me_instance(c, call) || me_ready(c, call) != FK_OK) return FK_ERROR;
    if ((kind = discrete_update(c, c->s->time, &changed)) != DONE) return me_failed(c, call, kind);
    c->s->event_updates++;
    if (changed && c->s->event_updates >= MAX_EVENT_ITERATIONS)
        return me_failed(c, call, no_convergence(c, c->s->time));
    if ((kind = query_next_event(c, c->s->time)) != DONE) return me_failed(c, call, kind);
    *needed = changed;
    *values_changed = changed;
    *next_defined = c->s->has_next_event;
    *next = c->s->has_next_event ? c->s->next_event : 0.0;
    return FK_OK;
}
