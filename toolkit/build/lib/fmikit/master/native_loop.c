/*
 * The master's step loop in C (fmikit/master/native_loop.py builds and drives it).
 *
 * Generic: it knows no model, only FMI 2.0 function pointers and the master's buffers. Per macro step
 * from communication point n (the same sequence as Simulation._steps):
 *   fmi2DoStep(t_n, h) of every instance in system order;
 *   the transfer ops of the ordering's plan in order: fmi2GetReal/fmi2SetReal on prebuilt buffers, or a
 *   gather I[j] = S[index[j]];
 *   at a point n+1 where the recorder is due (and that is not the end of the chunk): the extra reads the
 *   recorder needs, then one row copied from S into the recorder's array.
 * t_n = t0 + (double)n * h, as Python computes t0 + n*h (int * float converts n exactly below 2**53).
 *
 * Status: the loop stops at the first status != fmi2OK and reports where (step point n, position in the
 * step sequence, status); the caller logs a warning and resumes at the next position, or raises.
 * A chunk ends at point `end` before its observation: the caller observes there.
 */
#include <stddef.h>

#if defined(_WIN32)
#define NL_EXPORT __declspec(dllexport)
#else
#define NL_EXPORT __attribute__((visibility("default")))
#endif

typedef int (*nl_real_fn)(void *component, const unsigned *vrs, size_t n, double *values);
typedef int (*nl_dostep_fn)(void *component, double t, double h, int no_prior_state);

enum { NL_OP_REAL = 0, NL_OP_GATHER = 1 };

typedef struct {
    int kind;                 /* NL_OP_REAL or NL_OP_GATHER */
    void *fn;                 /* REAL: fmi2GetReal or fmi2SetReal */
    void *component;          /* REAL */
    const unsigned *vrs;      /* REAL */
    size_t n;                 /* REAL: number of value references; GATHER: number of values */
    double *buf;              /* REAL: values; GATHER: destination */
    const double *src;        /* GATHER: source buffer */
    const ptrdiff_t *index;   /* GATHER: indices into src */
} nl_op;

typedef struct {
    size_t n_dosteps;
    void *const *dostep_fns;
    void *const *dostep_components;
    size_t n_ops;             /* the step's transfer */
    const nl_op *ops;
    size_t n_extra;           /* reads before a recorded row (0 when the recorder reads none) */
    const nl_op *extra;
    double t0, h;
    int no_prior_state;
    long long record_every;
    double *rows;             /* recorder rows, row-major, n_cols each */
    size_t n_cols;
    const double *values;     /* S */
    const ptrdiff_t *columns; /* indices into S of the recorded columns */
} nl_loop;

typedef struct {
    long long n;              /* communication point the current step starts from */
    long long pos;            /* next position in the step sequence: dosteps, ops, extras, record */
    long long rows;           /* rows recorded so far */
    int status;               /* the non-OK status that stopped the loop (0: reached end) */
    long long failed_pos;     /* its position */
} nl_progress;

static int run_op(const nl_op *op) {
    if (op->kind == NL_OP_REAL)
        return ((nl_real_fn)op->fn)(op->component, op->vrs, op->n, op->buf);
    for (size_t j = 0; j < op->n; j++) op->buf[j] = op->src[op->index[j]];
    return 0;
}

/* Steps from p->n (resuming at p->pos) to the point `end`; returns the stopping status (0: reached). */
NL_EXPORT int fmikit_native_loop_run(const nl_loop *L, nl_progress *p, long long end) {
    const long long D = (long long)L->n_dosteps, K = (long long)L->n_ops, E = (long long)L->n_extra;
    long long n = p->n, pos = p->pos;
    p->status = 0;
    while (n < end) {
        int st;
        if (pos < D) {
            double t = L->t0 + (double)n * L->h;
            for (; pos < D; pos++) {
                st = ((nl_dostep_fn)L->dostep_fns[pos])(L->dostep_components[pos], t, L->h, L->no_prior_state);
                if (st) goto stopped;
            }
        }
        for (; pos < D + K; pos++) {
            st = run_op(&L->ops[pos - D]);
            if (st) goto stopped;
        }
        long long m = n + 1;
        if (m != end && m % L->record_every == 0) {
            for (; pos < D + K + E; pos++) {
                st = run_op(&L->extra[pos - D - K]);
                if (st) goto stopped;
            }
            double *row = L->rows + (size_t)(m / L->record_every) * L->n_cols;
            for (size_t j = 0; j < L->n_cols; j++) row[j] = L->values[L->columns[j]];
            p->rows = m / L->record_every + 1;
        }
        n = m;
        pos = 0;
        continue;
    stopped:
        p->n = n;
        p->pos = pos;
        p->status = st;
        p->failed_pos = pos;
        return st;
    }
    p->n = n;
    p->pos = 0;
    return 0;
}
