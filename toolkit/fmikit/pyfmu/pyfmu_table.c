/*
 * The slave's value table (pyfmu_table.h).
 */
#include "pyfmu_table.h"

#include <math.h>
#include <string.h>

/* With the GIL held, for a new slave object. */
void pf_table_bind(pf_table *t, PyObj *cls, PyObj *slave) {
    memset(t, 0, sizeof *t);
    t->slave = slave;
    PyObj *table = py.Object_GetAttrString(cls, "_fmi_value_table");
    t->fast = table ? py.Object_IsTrue(table) == 1 : 0;
    if (table) py.DecRef(table);
    PyObj *refresh = py.Object_GetAttrString(cls, "_fmi_refresh");
    t->can_refresh = t->fast && refresh != NULL;
    if (refresh) py.DecRef(refresh);
    PyObj *ft = py.Object_GetAttrString(cls, "FEEDTHROUGH");
    t->feedthrough = ft ? py.Object_IsTrue(ft) != 0 : 1;
    if (ft) py.DecRef(ft);
    if (py.Err_Occurred()) py.Err_Clear();
    t->a_values = py.Unicode_InternFromString("_fmi_values");
    t->a_is_input = py.Unicode_InternFromString("_fmi_is_input");
    t->a_stale = py.Unicode_InternFromString("_fmi_stale");
    t->a_failure = py.Unicode_InternFromString("_fmi_failure");
    t->m_refresh = py.Unicode_InternFromString("_fmi_refresh");
    t->a_is_real = py.Unicode_InternFromString("_fmi_is_real");
    if (!t->a_values || !t->a_is_input || !t->a_stale || !t->a_failure || !t->m_refresh || !t->a_is_real) {
        t->fast = t->can_refresh = 0;
        if (py.Err_Occurred()) py.Err_Clear();
    }
}

/* With the GIL held (or after finalization: only forgotten). */
void pf_table_release(pf_table *t, int alive) {
    PyObj **refs[] = {&t->a_values, &t->a_is_input, &t->a_stale, &t->a_failure, &t->m_refresh, &t->a_is_real};
    for (size_t i = 0; i < sizeof refs / sizeof refs[0]; i++) {
        if (*refs[i] && alive) py.DecRef(*refs[i]);
        *refs[i] = NULL;
    }
    t->slave = NULL;
    t->fast = t->can_refresh = 0;
}

/* Values read in C: exactly what get_real returns (pyfmu_table.h). */
int pf_table_get(pf_table *t, const unsigned int vr[], size_t nvr, double value[], int *refreshed,
                 void (*report)(void *), void *ctx) {
    int done = 0;
    PyObj *vals = py.Object_GetAttr(t->slave, t->a_values);
    PyObj *stale = py.Object_GetAttr(t->slave, t->a_stale);
    PyObj *fail = py.Object_GetAttr(t->slave, t->a_failure);
    PyObj *isreal = py.Object_GetAttr(t->slave, t->a_is_real);
    py_ssize len = vals ? py.List_Size(vals) : -1;
    int in_range = len >= 0 && isreal && py.List_Size(isreal) == len;
    for (size_t i = 0; in_range && i < nvr; i++)
        in_range = vr[i] < (size_t)len && py.List_GetItem(isreal, (py_ssize)vr[i]) == py.True_;
    if (in_range && fail == py.None_ && stale && stale != py.False_ && t->can_refresh && !py.Err_Occurred()) {
        PyObj *r = py.Object_CallMethodObjArgs(t->slave, t->m_refresh, NULL);
        *refreshed = 1;
        if (!r) {
            report(ctx);
            r = py.False_;
            py.IncRef(r);
        }
        if (r == py.True_) {
            /* _refresh replaces no table: the list read above holds the new outputs */
            if (stale) py.DecRef(stale);
            stale = py.False_;
            py.IncRef(stale);
        } else {
            for (size_t i = 0; i < nvr; i++) value[i] = NAN;
            done = 1;
        }
        py.DecRef(r);
    }
    if (!done && in_range && stale == py.False_ && fail == py.None_) {
        done = 1;
        for (size_t i = 0; i < nvr; i++) value[i] = py.Float_AsDouble(py.List_GetItem(vals, (py_ssize)vr[i]));
    }
    if (py.Err_Occurred()) { py.Err_Clear(); done = 0; }
    if (vals) py.DecRef(vals);
    if (stale) py.DecRef(stale);
    if (fail) py.DecRef(fail);
    if (isreal) py.DecRef(isreal);
    return done;
}

/* Finite inputs written in C (GIL held): exactly what set_real does in that case. 0: set_real must. */
int pf_table_set(pf_table *t, const unsigned int vr[], size_t nvr, const double value[]) {
    int done = 0;
    PyObj *vals = py.Object_GetAttr(t->slave, t->a_values);
    PyObj *isin = py.Object_GetAttr(t->slave, t->a_is_input);
    PyObj *fail = py.Object_GetAttr(t->slave, t->a_failure);
    if (vals && isin && fail == py.None_) {
        py_ssize len = py.List_Size(vals);
        done = len >= 0 && py.List_Size(isin) == len;
        for (size_t i = 0; done && i < nvr; i++)
            done = vr[i] < (size_t)len && py.List_GetItem(isin, (py_ssize)vr[i]) == py.True_ && isfinite(value[i]);
        for (size_t i = 0; done && i < nvr; i++) {
            PyObj *x = py.Float_FromDouble(value[i]);
            if (!x || py.List_SetItem(vals, (py_ssize)vr[i], x) != 0) done = 0;   /* steals x */
        }
        if (done && t->feedthrough && py.Object_SetAttr(t->slave, t->a_stale, py.True_) != 0) done = 0;
    }
    if (py.Err_Occurred()) { py.Err_Clear(); done = 0; }
    if (vals) py.DecRef(vals);
    if (isin) py.DecRef(isin);
    if (fail) py.DecRef(fail);
    return done;
}
