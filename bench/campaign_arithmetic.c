/*
 * The models' own arithmetic: a closed loop over generated model C with no FMI in between
 * (bench/campaign_arithmetic.py builds and drives it).
 *
 * It knows no model, only fmikit_model.h: each model is the `fmikit_model` object of a native FMU's
 * shipped sources, with a value table and a data block of its own. Per macro step from point n, the
 * sequence the master's loop makes the layer run (docs/ARCHITECTURE.md, timing contract):
 *   evaluation pass: for each model in evaluation order, its inputs copied from their sources, then
 *     evaluate(data, values, time of the model);
 *   advance pass: for each model, its inputs copied again (a model without direct feedthrough is
 *     evaluated before the model that feeds it), then advance(data, values, t_n, h) and the model's
 *     time set to t_n + h, as the layer does.
 * t_n = t0 + (double)n * h as the master computes it. What this loop leaves out is what the FMI layer and
 * the master add: state machine, value-reference and bound checks, finiteness checks, the step loop's
 * bookkeeping, recording. A failing model call stops the loop with its message.
 */
#define _POSIX_C_SOURCE 199309L   /* clock_gettime under -std=c99 */
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "fmikit_model.h"

#if defined(_WIN32)
#define DA_EXPORT __declspec(dllexport)
#else
#define DA_EXPORT __attribute__((visibility("default")))
#endif

typedef struct {
    const fmikit_model *model;
    void *data;               /* model->data_size bytes */
    double *values;           /* model->n_variables values */
    double time;              /* the model's time, as the layer keeps it */
    size_t first_link, n_links; /* its inputs: links[first_link .. first_link + n_links) */
    double seconds;           /* da_run_timed: time spent in this model's calls */
} da_model;

typedef struct {
    size_t src_model, src_vr, dst_vr;
} da_link;

typedef struct {
    size_t n_models;
    da_model *models;
    const size_t *order;      /* evaluation order */
    const da_link *links;     /* grouped by destination model */
    double t0, h;
    fmikit_error err;
    char failed_call[16];
    size_t failed_model;
} da_loop;

DA_EXPORT size_t da_model_variables(const fmikit_model *m) { return m->n_variables; }
DA_EXPORT size_t da_model_data_size(const fmikit_model *m) { return m->data_size; }
DA_EXPORT int da_model_feedthrough(const fmikit_model *m) { return m->feedthrough; }
DA_EXPORT const char *da_variable_name(const fmikit_model *m, size_t i) { return m->variables[i].name; }
DA_EXPORT double da_variable_start(const fmikit_model *m, size_t i) { return m->variables[i].start; }

static void copy_inputs(const da_loop *L, const da_model *m) {
    for (size_t k = m->first_link; k < m->first_link + m->n_links; k++) {
        const da_link *l = &L->links[k];
        m->values[l->dst_vr] = L->models[l->src_model].values[l->src_vr];
    }
}

static int failed(da_loop *L, size_t model, const char *call) {
    snprintf(L->failed_call, sizeof L->failed_call, "%s", call);
    L->failed_model = model;
    return 1;
}

/* configure every model (its table holds its start and parameter values) and evaluate at t0 */
DA_EXPORT int da_start(da_loop *L) {
    for (size_t i = 0; i < L->n_models; i++) {
        da_model *m = &L->models[i];
        memset(m->data, 0, m->model->data_size);
        m->time = L->t0;
        if (m->model->configure(m->data, m->values, &L->err)) return failed(L, i, "configure");
    }
    return 0;
}

static int evaluate_all(da_loop *L) {
    for (size_t k = 0; k < L->n_models; k++) {
        da_model *m = &L->models[L->order[k]];
        copy_inputs(L, m);
        if (m->model->evaluate(m->data, m->values, m->time, &L->err)) return failed(L, L->order[k], "evaluate");
    }
    return 0;
}

static int advance_all(da_loop *L, double t) {
    for (size_t i = 0; i < L->n_models; i++) {
        da_model *m = &L->models[i];
        copy_inputs(L, m);
        if (m->model->advance(m->data, m->values, t, L->h, &L->err)) return failed(L, i, "advance");
        m->time = t + L->h;
    }
    return 0;
}

/* macro steps from point n0 to n0 + n_steps, then the evaluation at the last point (the outputs there) */
DA_EXPORT int da_run(da_loop *L, long long n0, long long n_steps) {
    for (long long n = n0; n < n0 + n_steps; n++) {
        if (evaluate_all(L) || advance_all(L, L->t0 + (double)n * L->h)) return 1;
    }
    return evaluate_all(L);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* da_run with each model's calls timed (models[i].seconds): the share of each model (the clock reads
   add their own cost, so the shares, not the sum, are the figure) */
DA_EXPORT int da_run_timed(da_loop *L, long long n0, long long n_steps) {
    for (long long n = n0; n < n0 + n_steps; n++) {
        double t = L->t0 + (double)n * L->h;
        for (size_t k = 0; k < L->n_models; k++) {
            da_model *m = &L->models[L->order[k]];
            double a = now();
            copy_inputs(L, m);
            if (m->model->evaluate(m->data, m->values, m->time, &L->err)) return failed(L, L->order[k], "evaluate");
            m->seconds += now() - a;
        }
        for (size_t i = 0; i < L->n_models; i++) {
            da_model *m = &L->models[i];
            double a = now();
            copy_inputs(L, m);
            if (m->model->advance(m->data, m->values, t, L->h, &L->err)) return failed(L, i, "advance");
            m->time = t + L->h;
            m->seconds += now() - a;
        }
    }
    return evaluate_all(L);
}
