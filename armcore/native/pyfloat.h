/*
 * CPython 3 float semantics for the C twins of armcore (bit-identical results).
 *
 * Each helper returns exactly what the Python expression returns, and where Python raises (an
 * ArithmeticError or ValueError, which the FMU adapter turns into fmi2Error) it records the first
 * such exception in `py_status` instead. Mirrors CPython 3.11: Objects/floatobject.c float_pow and
 * float_div, Modules/mathmodule.c math_1 (sqrt, sin, cos, exp) and math.ceil.
 * pow, sin, cos and exp are fmikit_libm.h's: glibc's own on Linux (the functions CPython calls), the
 * same code compiled into the binary elsewhere; sqrt, fmod, floor, ceil are exact in every libm.
 */
#ifndef ARMCORE_PYFLOAT_H
#define ARMCORE_PYFLOAT_H

#include <errno.h>
#include <math.h>

#include "fmikit_libm.h"

typedef struct {
    const char *error;   /* NULL, or the first Python exception the computation would have raised */
} py_status;

static inline void py_raise(py_status *st, const char *what) {
    if (!st->error) st->error = what;
}

/* DOUBLE_IS_ODD_INTEGER of floatobject.c */
static inline int py_is_odd_integer(double x) { return fmod(fabs(x), 2.0) == 1.0; }

/* x ** y for floats (float_pow) */
static inline double py_pow(double iv, double iw, py_status *st) {
    int negate_result = 0;
    double ix;
    if (iw == 0) return 1.0;
    if (isnan(iv)) return iv;
    if (isnan(iw)) return iv == 1.0 ? 1.0 : iw;
    if (isinf(iw)) {
        iv = fabs(iv);
        if (iv == 1.0) return 1.0;
        if ((iw > 0.0) == (iv > 1.0)) return fabs(iw);
        return 0.0;
    }
    if (isinf(iv)) {
        int iw_is_odd = py_is_odd_integer(iw);
        if (iw > 0.) return iw_is_odd ? iv : fabs(iv);
        return iw_is_odd ? copysign(0.0, iv) : 0.0;
    }
    if (iv == 0.0) {
        int iw_is_odd = py_is_odd_integer(iw);
        if (iw < 0.0) {
            py_raise(st, "ZeroDivisionError: 0.0 cannot be raised to a negative power");
            return NAN;
        }
        return iw_is_odd ? iv : 0.0;
    }
    if (iv < 0.0) {
        if (iw != floor(iw)) {
            /* Python returns a complex number here; no armcore expression can take this branch */
            py_raise(st, "TypeError: a negative number raised to a fractional power is complex");
            return NAN;
        }
        iv = -iv;
        negate_result = py_is_odd_integer(iw);
    }
    if (iv == 1.0) return negate_result ? -1.0 : 1.0;
    errno = 0;
    ix = fmikit_pow(iv, iw);
    /* _Py_ADJUST_ERANGE1 */
    if (errno == 0) {
        if (ix == HUGE_VAL || ix == -HUGE_VAL) errno = ERANGE;
    } else if (errno == ERANGE && ix == 0.0) {
        errno = 0;
    }
    if (negate_result) ix = -ix;
    if (errno != 0) {
        py_raise(st, errno == ERANGE ? "OverflowError: (34, 'Numerical result out of range') in x ** y"
                                     : "ValueError: math domain error in x ** y");
        return NAN;
    }
    return ix;
}

/* a / b for floats (float_div) */
static inline double py_div(double a, double b, py_status *st) {
    if (b == 0.0) {
        py_raise(st, "ZeroDivisionError: float division by zero");
        return NAN;
    }
    return a / b;
}

/* math_1 of mathmodule.c: a NaN from a non-NaN is a domain error, an infinity from a finite value a
   range error (can_overflow) or a domain error; a finite result with errno set and |r| >= 1.5 is an
   overflow (underflow ignored). */
static inline double py_math_1(double x, double (*func)(double), int can_overflow, const char *name,
                               py_status *st) {
    double r;
    errno = 0;
    r = func(x);
    if (isnan(r) && !isnan(x)) {
        py_raise(st, name);
        return NAN;
    }
    if (isinf(r) && isfinite(x)) {
        py_raise(st, name);
        return NAN;
    }
    if (isfinite(r) && errno) {
        if (errno == EDOM || (errno == ERANGE && fabs(r) >= 1.5)) {
            py_raise(st, name);
            return NAN;
        }
    }
    (void)can_overflow;
    return r;
}

static inline double py_sqrt(double x, py_status *st) {
    return py_math_1(x, sqrt, 0, "ValueError: math domain error in math.sqrt", st);
}
static inline double py_sin(double x, py_status *st) {
    return py_math_1(x, fmikit_sin, 0, "ValueError: math domain error in math.sin", st);
}
static inline double py_cos(double x, py_status *st) {
    return py_math_1(x, fmikit_cos, 0, "ValueError: math domain error in math.cos", st);
}
static inline double py_exp(double x, py_status *st) {
    return py_math_1(x, fmikit_exp, 1, "OverflowError: math range error in math.exp", st);
}

/* max(1, int(math.ceil(x))) as a substep count; Python raises for NaN (ValueError) and infinity
   (OverflowError). Counts beyond 2**53 (Python would loop for ages) are refused too. */
static inline long long py_ceil_count(double x, py_status *st) {
    double c;
    if (isnan(x)) {
        py_raise(st, "ValueError: cannot convert float NaN to integer in math.ceil");
        return 1;
    }
    if (isinf(x)) {
        py_raise(st, "OverflowError: cannot convert float infinity to integer in math.ceil");
        return 1;
    }
    c = ceil(x);
    if (c > 9007199254740992.0) {
        py_raise(st, "substep count above 2**53");
        return 1;
    }
    return c < 1.0 ? 1 : (long long)c;
}

/* the controllers' sign(x) with sign(0) = 0 */
static inline double py_sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

#endif
