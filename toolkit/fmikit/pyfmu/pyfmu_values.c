/*
 * The values by type (pyfmu_values.h): every get and set of every FMI version, for the rows of
 * pyfmu_types.h. A call reads the rows whose call in its version is its <T>; the slave's getter or setter
 * of those rows answers it, with the values converted by the call's C type (TAKE, MAKE: one entry per C
 * type). Real values take the value table's fast path (pyfmu_table.h) when that is what the slave's
 * get_real/set_real would do.
 *
 * Typed versions (FMI 3.0) check each value reference here first: it exists, it is of a row the call
 * reads (the independent variable `time` is a Float64 after the slave's variables), and an array
 * variable's reference stands for its n elements, the slave's scalars vr..vr+n-1. FMI 2.0 leaves that to
 * the slave, whose messages say it in its words.
 */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pyfmu_values.h"

#include "pyfmu_files.h"

/* ---- conversions by C type ------------------------------------------------------------------------ */
typedef int (*take_fn)(pf_instance *s, PyObj *item, size_t i, void *out);   /* Python -> C; 0: exception */
typedef PyObj *(*make_fn)(const void *values, size_t i);                   /* C -> Python; NULL: exception */

static int take_f64(pf_instance *s, PyObj *item, size_t i, void *out) {
    (void)s;
    double x = py.Float_AsDouble(item);
    if (x == -1.0 && py.Err_Occurred()) return 0;
    ((double *)out)[i] = x;
    return 1;
}
static int take_i32(pf_instance *s, PyObj *item, size_t i, void *out) {
    (void)s;
    long x = py.Long_AsLong(item);
    if (x == -1 && py.Err_Occurred()) return 0;
    ((int32_t *)out)[i] = (int32_t)x;
    return 1;
}
#if !PF_FMI3_TYPES
static int take_i64(pf_instance *s, PyObj *item, size_t i, void *out) {
    (void)s;
    long x = py.Long_AsLong(item);   /* no call of the FMI 2.0 binary has this C type (see below) */
    if (x == -1 && py.Err_Occurred()) return 0;
    ((int64_t *)out)[i] = (int64_t)x;
    return 1;
}
#endif
static int take_bool_int(pf_instance *s, PyObj *item, size_t i, void *out) {
    (void)s;
    int x = py.Object_IsTrue(item);
    if (x < 0) return 0;
    ((int *)out)[i] = x ? 1 : 0;
    return 1;
}
static int take_bool_c(pf_instance *s, PyObj *item, size_t i, void *out) {
    (void)s;
    int x = py.Object_IsTrue(item);
    if (x < 0) return 0;
    ((bool *)out)[i] = x ? true : false;
    return 1;
}
static int take_text(pf_instance *s, PyObj *item, size_t i, void *out) {
    PyObj *str = py.Object_Str(item);
    const char *t = str ? py.Unicode_AsUTF8(str) : NULL;
    if (!t) { if (str) py.DecRef(str); return 0; }
    /* the text stays valid until the next string get or the instance is freed: kept in slave.strings */
    if (py.List_SetItem(s->slave.strings, (py_ssize)i, str) != 0) return 0;   /* steals str */
    ((const char **)out)[i] = t;
    return 1;
}

static PyObj *make_f64(const void *v, size_t i) { return py.Float_FromDouble(((const double *)v)[i]); }
static PyObj *make_i32(const void *v, size_t i) { return py.Long_FromLong((long)((const int32_t *)v)[i]); }
#if !PF_FMI3_TYPES
static PyObj *make_i64(const void *v, size_t i) {
    int64_t x = ((const int64_t *)v)[i];
    /* an Enumeration value outside 32 bits is no item of the spec's: as the nearest such value the
     * slave's check refuses it by name */
    if (x > INT32_MAX) x = (int64_t)INT32_MAX + 1;
    if (x < INT32_MIN) x = (int64_t)INT32_MIN - 1;
    return py.Long_FromLong((long)x);
}
#endif
static PyObj *make_bool_int(const void *v, size_t i) { return py.Bool_FromLong(((const int *)v)[i] ? 1 : 0); }
static PyObj *make_bool_c(const void *v, size_t i) { return py.Bool_FromLong(((const bool *)v)[i] ? 1 : 0); }
static PyObj *make_text(const void *v, size_t i) {
    const char *t = ((const char *const *)v)[i];
    if (!t) { py.IncRef(py.None_); return py.None_; }
    return py.Unicode_FromString(t);
}

#if PF_FMI3_TYPES
/* FMI 3.0's own C types. An integer is converted exactly, through 64 bits (no double; a C long has 32
 * bits on Windows); a value beyond the call's C type raises OverflowError, reported as the model's
 * exception: the slave keeps each value within its type, so this is a model's bug surfacing, never a
 * silent wrap. A Float32 the slave holds is rounded to float32 already: the cast is exact. */
static int beyond(const char *value, const char *c_type) {
    char text[96];
    snprintf(text, sizeof text, "the value %s does not fit in %s", value, c_type);
    py.Err_SetString(*py.Exc_OverflowError, text);
    return 0;
}
static int beyond_signed(long long x, const char *c_type) {
    char value[32];
    snprintf(value, sizeof value, "%lld", x);
    return beyond(value, c_type);
}
static int beyond_unsigned(unsigned long long x, const char *c_type) {
    char value[32];
    snprintf(value, sizeof value, "%llu", x);
    return beyond(value, c_type);
}
#define PF_SIGNED(name, ctype, lo, hi)                                                                \
    static int take_##name(pf_instance *s, PyObj *item, size_t i, void *out) {                        \
        (void)s;                                                                                      \
        long long x = py.Long_AsLongLong(item);                                                       \
        if (x == -1 && py.Err_Occurred()) return 0;                                                   \
        if (x < (lo) || x > (hi)) return beyond_signed(x, #ctype);                                    \
        ((ctype *)out)[i] = (ctype)x;                                                                 \
        return 1;                                                                                     \
    }                                                                                                 \
    static PyObj *make_##name(const void *v, size_t i) { return py.Long_FromLongLong(((const ctype *)v)[i]); }
#define PF_UNSIGNED(name, ctype, hi)                                                                  \
    static int take_##name(pf_instance *s, PyObj *item, size_t i, void *out) {                        \
        (void)s;                                                                                      \
        unsigned long long x = py.Long_AsUnsignedLongLong(item);   /* a negative int: OverflowError */ \
        if (x == (unsigned long long)-1 && py.Err_Occurred()) return 0;                               \
        if (x > (hi)) return beyond_unsigned(x, #ctype);                                              \
        ((ctype *)out)[i] = (ctype)x;                                                                 \
        return 1;                                                                                     \
    }                                                                                                 \
    static PyObj *make_##name(const void *v, size_t i) {                                              \
        return py.Long_FromUnsignedLongLong(((const ctype *)v)[i]);                                   \
    }
PF_SIGNED(i8, int8_t, INT8_MIN, INT8_MAX)
PF_SIGNED(i16, int16_t, INT16_MIN, INT16_MAX)
PF_SIGNED(i64, int64_t, INT64_MIN, INT64_MAX)
PF_UNSIGNED(u8, uint8_t, UINT8_MAX)
PF_UNSIGNED(u16, uint16_t, UINT16_MAX)
PF_UNSIGNED(u32, uint32_t, UINT32_MAX)
PF_UNSIGNED(u64, uint64_t, UINT64_MAX)

static int take_f32(pf_instance *s, PyObj *item, size_t i, void *out) {
    (void)s;
    double x = py.Float_AsDouble(item);
    if (x == -1.0 && py.Err_Occurred()) return 0;
    ((float *)out)[i] = (float)x;
    return 1;
}
static PyObj *make_f32(const void *v, size_t i) { return py.Float_FromDouble((double)((const float *)v)[i]); }

/* A Binary get's outputs and a Binary set's inputs: each value's size and pointer. A value got points into
 * the bytes object the instance keeps (slave.strings) until the next get of texts or bytes: the standard
 * lets the host use it until then. A value set is copied. */
typedef struct {
    size_t *sizes;
    const unsigned char **values;
} pf_binary_out;
typedef struct {
    const size_t *sizes;
    const unsigned char *const *values;
} pf_binary_in;

static int take_bytes(pf_instance *s, PyObj *item, size_t i, void *out) {
    char *data;
    py_ssize n;
    if (py.Bytes_AsStringAndSize(item, &data, &n) != 0) return 0;   /* not bytes: TypeError */
    py.IncRef(item);
    if (py.List_SetItem(s->slave.strings, (py_ssize)i, item) != 0) return 0;   /* steals the reference */
    pf_binary_out *o = (pf_binary_out *)out;
    o->sizes[i] = (size_t)n;
    o->values[i] = (const unsigned char *)data;
    return 1;
}
static PyObj *make_bytes(const void *v, size_t i) {
    const pf_binary_in *b = (const pf_binary_in *)v;
    /* NULL is the empty value (NULL with bytes is refused before: pf_set_binary) */
    return py.Bytes_FromStringAndSize(b->values[i] ? (const char *)b->values[i] : "", (py_ssize)b->sizes[i]);
}
/* the rows whose values are Python objects the instance keeps for the host until the next such get */
#define KEEPS_OBJECTS(id) ((id) == PF_STRING || (id) == PF_BINARY)
#define PF_FMI3_TAKE , [PF_F32] = take_f32, [PF_I8] = take_i8, [PF_U8] = take_u8, [PF_I16] = take_i16,     \
    [PF_U16] = take_u16, [PF_U32] = take_u32, [PF_U64] = take_u64, [PF_BYTES] = take_bytes
#define PF_FMI3_MAKE , [PF_F32] = make_f32, [PF_I8] = make_i8, [PF_U8] = make_u8, [PF_I16] = make_i16,     \
    [PF_U16] = make_u16, [PF_U32] = make_u32, [PF_U64] = make_u64, [PF_BYTES] = make_bytes
#else
/* The FMI 2.0 binary has no call of FMI 3.0's own C types: it is built without them (its bytes are those
 * it had before they came), and its Int64 conversion is that of 32-bit values. */
#define KEEPS_OBJECTS(id) ((id) == PF_STRING)
#define PF_FMI3_TAKE
#define PF_FMI3_MAKE
#endif

/* per C type (pf_storage); NULL: no row of that type yet */
static const take_fn TAKE[PF_N_STORAGES] = {
    [PF_F64] = take_f64, [PF_I32] = take_i32, [PF_I64] = take_i64, [PF_BOOL_INT] = take_bool_int,
    [PF_BOOL_C] = take_bool_c, [PF_TEXT] = take_text PF_FMI3_TAKE};
static const make_fn MAKE[PF_N_STORAGES] = {
    [PF_F64] = make_f64, [PF_I32] = make_i32, [PF_I64] = make_i64, [PF_BOOL_INT] = make_bool_int,
    [PF_BOOL_C] = make_bool_c, [PF_TEXT] = make_text PF_FMI3_MAKE};

/* The rows the api's call `index` reads (computed once per instance: calls never meet a name lookup). */
static unsigned rows_of(pf_instance *s, size_t index) {
    if (!s->calls_bound) {
        for (size_t c = 0; c < s->api->n_calls && c < PF_MAX_CALLS; c++) {
            const pf_call *call = &s->api->calls[c];
            s->call_rows[c] = 0;
            for (int id = 0; id < PF_N_TYPES && TAKE[call->storage] && MAKE[call->storage]; id++) {
                const char *t = pf_call_type(id, s->api->version);
                if (t && strcmp(t, call->type) == 0) s->call_rows[c] |= PF_ROW(id);
            }
        }
        s->calls_bound = 1;
    }
    return s->call_rows[index];
}

static int first_row(unsigned rows) {
    int id = 0;
    while (!(rows & PF_ROW(id))) id++;
    return id;
}

/* ---- typed checks ------------------------------------------------------------------------------- */
/* "an Int32", "an Enumeration", "a UInt8" (said "you-int") */
static const char *article(const char *word) { return strchr("AEIO", word[0]) ? "an" : "a"; }

/* The type of row id in messages: its FMI 3.0 element, and the calls that read it when they are named
 * otherwise ("Enumeration (read and written with fmi3GetInt64/fmi3SetInt64)"). */
static const char *type_name(const pf_instance *s, int id, char *buf, size_t size) {
    if (id >= PF_N_TYPES) return "variable of an unknown type";
    const char *element = PF_TYPE_ROWS[id].element3, *call = pf_call_type(id, s->api->version);
    for (size_t c = 0; call && strcmp(element, call) != 0 && c < s->api->n_calls; c++)
        if (strcmp(s->api->calls[c].type, call) == 0) {
            snprintf(buf, size, "%s (read and written with %s/%s)", element, s->api->calls[c].get,
                     s->api->calls[c].set);
            return buf;
        }
    return element;
}

/* An array variable's value reference stands for its n elements, the slave's scalars vr..vr+n-1: n_values
 * must be the sum of the element counts; *vr and *nvr become the scalars (s->scalars) when they differ.
 * 0 (reported) when n_values is not that sum or a reference is a later scalar of an array (GIL held). */
static int expand_arrays(pf_instance *s, const char *fn, const unsigned **vr, size_t *nvr, size_t n_values) {
    const pf_slave *sl = &s->slave;
    const unsigned *v = *vr;
    if (!sl->counts || !sl->has_arrays) {
        if (n_values == *nvr) return 1;
        pf_say(s, PF_ERROR, "%s: %lu values for %lu value references: every variable of this FMU is a scalar", fn,
               (unsigned long)n_values, (unsigned long)*nvr);
        return 0;
    }
    size_t total = 0;
    int ok = 1;
    for (size_t i = 0; i < *nvr; i++) {
        long r = (long)v[i];
        unsigned c = r < sl->n_vars ? sl->counts[r] : 1;   /* time and unknown references: check_refs */
        if (c == 0) {
            long first = r;
            while (first > 0 && sl->counts[first] == 0) first--;
            char nm[300];
            pf_slave_variable_name(&s->slave, (unsigned)first, nm, sizeof nm);
            char *open = strchr(nm, '['), *close = open ? strstr(open, "] (") : NULL;
            if (close) memmove(open, close + 1, strlen(close + 1) + 1);   /* the array's name, not its first scalar's */
            pf_say(s, PF_ERROR, "%s: value reference %u is element %ld of the array %s, not an %s variable: the "
                   "array's value reference reads and writes all its elements", fn, v[i], r - first + 1, nm,
                   s->api->version_name);
            ok = 0;
        }
        total += c;
    }
    if (!ok) return 0;
    if (total != n_values) {
        pf_say(s, PF_ERROR, "%s: %lu values for %lu value references whose variables hold %lu values (an array "
               "variable holds all its elements)", fn, (unsigned long)n_values, (unsigned long)*nvr,
               (unsigned long)total);
        return 0;
    }
    if (total == *nvr) return 1;
    if (s->n_scalars < total) {
        unsigned *grown = (unsigned *)realloc(s->scalars, total * sizeof *grown);
        if (!grown) { pf_say(s, PF_ERROR, "%s: out of memory", fn); return 0; }
        s->scalars = grown;
        s->n_scalars = total;
    }
    size_t k = 0;
    for (size_t i = 0; i < *nvr; i++) {
        unsigned c = (long)v[i] < sl->n_vars ? sl->counts[v[i]] : 1;
        for (unsigned j = 0; j < c; j++) s->scalars[k++] = v[i] + j;
    }
    *vr = s->scalars;
    *nvr = total;
    return 1;
}

/* Every value reference exists and is of a row of `rows` (time too when allow_time); else each wrong one
 * is reported and 0 returned (GIL held). n_values must be the number of values of the variables (one per
 * scalar, n per array of n: expand_arrays, which makes *vrp, *nvrp the scalars). */
static int check_refs(pf_instance *s, const char *fn, const char *type, unsigned rows, int allow_time,
                      const unsigned **vrp, size_t *nvrp, size_t n_values) {
    if (!expand_arrays(s, fn, vrp, nvrp, n_values)) return 0;
    const pf_slave *sl = &s->slave;
    const unsigned *vr = *vrp;
    if (!sl->types) return 1;   /* a slave without a type table: its methods check */
    int ok = 1;
    for (size_t i = 0; i < *nvrp; i++) {
        long r = (long)vr[i];
        int is_time = r == sl->n_vars && s->api->time_variable;
        if (r >= sl->n_vars && !is_time) {
            pf_say(s, PF_ERROR, "%s: unknown value reference %u (this FMU has value references 0..%ld)", fn, vr[i],
                   sl->n_vars);
            ok = 0;
        } else if (is_time ? !allow_time : !(sl->types[r] < PF_N_TYPES && (rows & PF_ROW(sl->types[r])))) {
            char nm[300], buf[160];
            const char *is;
            if (is_time) {
                snprintf(nm, sizeof nm, "time (value reference %ld)", sl->n_vars);
                snprintf(buf, sizeof buf, "%s (the independent variable)", PF_TYPE_ROWS[PF_REAL].element3);
                is = buf;
            } else {
                pf_slave_variable_name(&s->slave, vr[i], nm, sizeof nm);
                is = type_name(s, sl->types[r], buf, sizeof buf);
            }
            pf_say(s, PF_ERROR, "%s: variable %s is %s %s, not %s %s", fn, nm, article(is), is, article(type), type);
            ok = 0;
        }
    }
    return ok;
}

int pf_no_such_type(pf_instance *s, const char *call, const char *type, const unsigned vr[], size_t nvr) {
    if (nvr > 0 && !vr) { pf_say(s, PF_ERROR, "%s: NULL value reference array", call); return PF_ERROR; }
    if (!pf_python(s)) return PF_ERROR;
    int g = py.GILState_Ensure();
    check_refs(s, call, type, 0, 0, &vr, &nvr, nvr);   /* each reference: what it is instead */
    py.GILState_Release(g);
    if (nvr) pf_say(s, PF_ERROR, "%s: this FMU has no %s variables", call, type);
    return nvr ? PF_ERROR : PF_OK;
}

/* ---- the slave's getters and setters ------------------------------------------------------------------ */
/* slave.<getter of row id>(vrs), each element handed to `take` (GIL held) */
static int get_values(pf_instance *s, const char *fn, int id, const unsigned vr[], size_t nvr, void *out,
                      take_fn take) {
    PyObj *vrs = pf_vr_list(vr, nvr);
    PyObj *r = vrs ? pf_slave_get(&s->slave, id, vrs) : NULL;
    if (vrs && !r) pf_report_exception(s, fn);
    if (vrs) py.DecRef(vrs);
    else pf_report_exception(s, fn);
    if (r) {
        py_ssize n = py.List_Size(r);
        if (n != (py_ssize)nvr) {
            if (py.Err_Occurred()) py.Err_Clear();
            pf_say(s, PF_ERROR, "%s: the model returned %ld values for %lu value references (a list is expected)",
                   fn, (long)n, (unsigned long)nvr);
        } else {
            for (size_t i = 0; i < nvr; i++) {
                if (!take(s, py.List_GetItem(r, (py_ssize)i), i, out)) {
                    pf_report_exception(s, fn);
                    break;
                }
            }
        }
        py.DecRef(r);
    }
    pf_drain(s);
    return pf_finish(s, PF_OK);
}

/* slave.<setter of row id>(vrs, values) with the values built by `make` (GIL held) */
static int set_values(pf_instance *s, const char *fn, int id, const unsigned vr[], size_t nvr, const void *values,
                      make_fn make) {
    PyObj *vrs = pf_vr_list(vr, nvr);
    PyObj *vals = py.List_New((py_ssize)nvr);
    int built = vrs && vals;
    for (size_t i = 0; built && i < nvr; i++) {
        PyObj *x = make(values, i);
        if (!x) built = 0;
        else py.List_SetItem(vals, (py_ssize)i, x);
    }
    if (built) {
        PyObj *r = pf_slave_set(&s->slave, id, vrs, vals);
        if (r) py.DecRef(r);
        else pf_report_exception(s, fn);
    } else {
        pf_report_exception(s, fn);
    }
    if (vrs) py.DecRef(vrs);
    if (vals) py.DecRef(vals);
    pf_drain(s);
    return pf_finish(s, PF_OK);
}

/* An exception escaping the slave's _fmi_refresh() in the fast path of a Real get (GIL held). */
static void report_refresh(void *ctx) {
    pf_instance *s = (pf_instance *)ctx;
    pf_report_exception(s, s->call);
}

/* Real values, time among them (answered here: the slave's time), the rest by the value table or the
 * getter, in one call, in the order asked (GIL held). */
static int get_reals(pf_instance *s, const char *fn, const unsigned vr[], size_t nvr, double values[]) {
    size_t n_time = 0;
    for (size_t i = 0; s->api->time_variable && i < nvr; i++) n_time += (long)vr[i] == s->slave.n_vars;
    int refreshed = 0;
    if (n_time == 0 && s->slave.table.fast &&
        pf_table_get(&s->slave.table, vr, nvr, values, &refreshed, report_refresh, s)) {
        if (refreshed) pf_drain(s);
        return pf_finish(s, PF_OK);
    }
    if (n_time == 0) return get_values(s, fn, PF_REAL, vr, nvr, values, take_f64);
    int st;
    double t = 0.0;
    unsigned *rest = (unsigned *)malloc((nvr - n_time + 1) * sizeof *rest);
    double *got = (double *)malloc((nvr - n_time + 1) * sizeof *got);
    if (!rest || !got || !pf_slave_time(&s->slave, &t)) {
        pf_say(s, PF_ERROR, "%s: the time of the model could not be read", fn);
        st = pf_finish(s, PF_ERROR);
    } else {
        size_t k = 0;
        for (size_t i = 0; i < nvr; i++) if ((long)vr[i] != s->slave.n_vars) rest[k++] = vr[i];
        st = k ? get_values(s, fn, PF_REAL, rest, k, got, take_f64) : PF_OK;
        k = 0;
        for (size_t i = 0; i < nvr; i++) values[i] = (long)vr[i] == s->slave.n_vars ? t : got[k++];
    }
    free(rest);
    free(got);
    return st;
}

/* A fresh list for the texts of a string get (the bytes of a Binary get) (GIL held); 0: reported */
static int fresh_strings(pf_instance *s, const char *fn, size_t nvr) {
    if (s->slave.strings) py.DecRef(s->slave.strings);
    s->slave.strings = py.List_New((py_ssize)nvr);
    if (!s->slave.strings) { pf_report_exception(s, fn); return 0; }
    for (size_t i = 0; i < nvr; i++) { py.IncRef(py.None_); py.List_SetItem(s->slave.strings, (py_ssize)i, py.None_); }
    return 1;
}

/* What a get or a set checks before it reaches Python: the call reads rows (else each reference is refused:
 * *st), its arrays are not NULL, it has values, Python is alive. 1: go on, with the GIL to take. */
static int ready(pf_instance *s, size_t index, const char *fn, const unsigned vr[], size_t nvr, const void *values,
                 size_t n_values, int *st) {
    const pf_call *call = &s->api->calls[index];
    if (!rows_of(s, index)) {
        *st = pf_no_such_type(s, fn, call->type, vr, nvr);
        return 0;
    }
    *st = PF_ERROR;
    if (nvr > 0 && (!vr || !values)) pf_say(s, PF_ERROR, "%s: NULL value reference or value array", fn);
    else if (nvr == 0 && n_values == 0) *st = PF_OK;
    else return pf_python(s);
    return 0;
}

int pf_get(pf_instance *s, size_t index, const unsigned vr[], size_t nvr, void *values, size_t n_values) {
    const pf_call *call = &s->api->calls[index];
    int st;
    if (!ready(s, index, call->get, vr, nvr, values, n_values, &st)) return st;
    unsigned rows = s->call_rows[index];
    int id = first_row(rows);
    int g = py.GILState_Ensure();
    if (s->api->typed && !check_refs(s, call->get, call->type, rows, id == PF_REAL, &vr, &nvr, n_values))
        st = pf_finish(s, PF_ERROR);
    else if (KEEPS_OBJECTS(id) && !fresh_strings(s, call->get, nvr))
        st = pf_finish(s, PF_ERROR);
    else if (rows == PF_ROW(PF_REAL) && call->storage == PF_F64)
        st = get_reals(s, call->get, vr, nvr, (double *)values);
    else
        st = get_values(s, call->get, id, vr, nvr, values, TAKE[call->storage]);
    py.GILState_Release(g);
    return st;
}

/* A time among vr[] of a Real set (the independent variable: only the step advances it) */
static int sets_time(const pf_instance *s, int id, const unsigned vr[], size_t nvr) {
    int is_time = 0;
    for (size_t i = 0; s->api->time_variable && id == PF_REAL && i < nvr; i++) is_time |= (long)vr[i] == s->slave.n_vars;
    return is_time;
}

int pf_set(pf_instance *s, size_t index, const unsigned vr[], size_t nvr, const void *values, size_t n_values) {
    const pf_call *call = &s->api->calls[index];
    int st;
    if (!ready(s, index, call->set, vr, nvr, values, n_values, &st)) return st;
    unsigned rows = s->call_rows[index];
    int id = first_row(rows);
    int g = py.GILState_Ensure();
    if (sets_time(s, id, vr, nvr)) {
        pf_say(s, PF_ERROR, "%s: time is the independent variable: only %s advances it", call->set,
               s->api->do_step_call);
        st = pf_finish(s, PF_ERROR);
    } else if (s->api->typed && !check_refs(s, call->set, call->type, rows, 0, &vr, &nvr, n_values)) {
        st = pf_finish(s, PF_ERROR);
    } else if (rows == PF_ROW(PF_REAL) && call->storage == PF_F64 && s->slave.table.fast &&
               pf_table_set(&s->slave.table, vr, nvr, (const double *)values)) {
        st = PF_OK;
    } else {
        st = set_values(s, call->set, id, vr, nvr, values, MAKE[call->storage]);
    }
    py.GILState_Release(g);
    return st;
}

#if PF_FMI3_TYPES
/* ---- Binary: values with their sizes ------------------------------------------------------------------ */
int pf_get_binary(pf_instance *s, size_t index, const unsigned vr[], size_t nvr, size_t sizes[],
                  const unsigned char *values[], size_t n_values) {
    if (n_values > 0 && !sizes) {
        pf_say(s, PF_ERROR, "%s: NULL value size array", s->api->calls[index].get);
        return PF_ERROR;
    }
    pf_binary_out out = {sizes, values};
    return pf_get(s, index, vr, nvr, values ? (void *)&out : NULL, n_values);
}

/* value i of a Binary set is NULL with bytes: refused, naming its variable when values are one per
 * reference (GIL taken here) */
static int null_bytes(pf_instance *s, const char *fn, const unsigned vr[], size_t nvr, const size_t sizes[],
                      size_t i, size_t n_values) {
    char nm[300];
    snprintf(nm, sizeof nm, "value %lu of %lu", (unsigned long)i + 1, (unsigned long)n_values);
    if (vr && n_values == nvr && pf_python(s)) {
        int g = py.GILState_Ensure();
        pf_slave_variable_name(&s->slave, vr[i], nm, sizeof nm);
        py.GILState_Release(g);
    }
    pf_say(s, PF_ERROR, "%s: %s: a NULL pointer with a size of %lu bytes (NULL is the empty value only)", fn, nm,
           (unsigned long)sizes[i]);
    return PF_ERROR;
}

int pf_set_binary(pf_instance *s, size_t index, const unsigned vr[], size_t nvr, const size_t sizes[],
                  const unsigned char *const values[], size_t n_values) {
    const char *fn = s->api->calls[index].set;
    if (n_values > 0 && !sizes) {
        pf_say(s, PF_ERROR, "%s: NULL value size array", fn);
        return PF_ERROR;
    }
    for (size_t i = 0; values && i < n_values; i++)
        if (!values[i] && sizes[i] > 0) return null_bytes(s, fn, vr, nvr, sizes, i, n_values);
    pf_binary_in in = {sizes, values};
    return pf_set(s, index, vr, nvr, values ? (const void *)&in : NULL, n_values);
}
#endif
