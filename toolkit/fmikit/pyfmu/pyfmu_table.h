/*
 * The slave's value table: the binaries' fast path for Float64/Real values (fmikit/slave.py).
 *
 * A slave whose class has a truthy `_fmi_value_table` has its Real values read and written here, in C,
 * on `_fmi_values` when that is exactly what its get_real/set_real would do (up-to-date outputs, finite
 * unbounded inputs, no failure); every other case runs the model's methods. The contract is the slave's
 * (fmikit/slave.py's module docstring); both binaries use this one copy of it.
 */
#ifndef PYFMU_TABLE_H
#define PYFMU_TABLE_H

#include <stddef.h>

#include "pyfmu_cpython.h"

typedef struct {
    PyObj *slave;                 /* borrowed: the instance owns it */
    int fast;                     /* the slave has a value table (_fmi_value_table) */
    int can_refresh;              /* ... and a _fmi_refresh() for stale outputs */
    int feedthrough;              /* setting an input makes the outputs stale */
    PyObj *a_values, *a_is_input, *a_stale, *a_failure, *m_refresh, *a_is_real;   /* interned names */
} pf_table;

/* With the GIL held, for a new slave object. */
void pf_table_bind(pf_table *t, PyObj *cls, PyObj *slave);
/* With the GIL held (alive; else, after finalization, the references are only forgotten). */
void pf_table_release(pf_table *t, int alive);
/* Values read in C (GIL held): exactly what get_real returns. Stale outputs are first brought up to date
   by the slave's _fmi_refresh() (*refreshed = 1: the caller drains the log; an exception escaping it is
   handed to report(ctx) while still set; it returned False: an error is logged, the values are NaN, as
   get_real gives them). 0: get_real must answer (no table, a stopped instance, a value reference out of
   range or of a variable that is not a Real: _fmi_is_real). */
int pf_table_get(pf_table *t, const unsigned int vr[], size_t nvr, double value[], int *refreshed,
                 void (*report)(void *), void *ctx);
/* Finite inputs written in C (GIL held): exactly what set_real does in that case. 0: set_real must. */
int pf_table_set(pf_table *t, const unsigned int vr[], size_t nvr, const double value[]);

#endif
