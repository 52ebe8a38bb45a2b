/*
 * CPython 3 number semantics for C generated from Python by fmikit.compiler (bit-identical results).
 *
 * Each helper computes exactly what the Python expression computes. Where Python raises, the helper
 * returns a non-zero error code (enum fk_code) and leaves the result unset; the generated code turns
 * the code into the message Python gives (the table is written by the compiler from the running
 * interpreter's own messages). Mirrors CPython 3.11: Objects/floatobject.c (float_pow, float_div,
 * float_rem, float_floor_div), Objects/longobject.c (floor division and modulo of ints) and
 * Modules/mathmodule.c (math_1, math.ceil, math.floor).
 * pow, sin, cos and exp are fmikit_libm.h's: glibc's own on Linux (the functions CPython calls), the
 * same code compiled into the binary elsewhere; sqrt, fmod, floor, ceil, fabs, copysign are exact in
 * every libm.
 */
#ifndef FMIKIT_PYFLOAT_H
#define FMIKIT_PYFLOAT_H

#include <errno.h>
#include <math.h>

#include "fmikit_libm.h"

enum fk_code {
    FK_OK = 0,
    FK_FDIV,          /* x / 0.0 */
    FK_FFLOORDIV,     /* x // 0.0 */
    FK_FMOD,          /* x % 0.0 */
    FK_IDIV,          /* int / 0 */
    FK_IFLOORDIV,     /* int // 0 */
    FK_IMOD,          /* int % 0 */
    FK_POW_ZERO_NEG,  /* 0.0 ** negative */
    FK_POW_OVERFLOW,  /* x ** y out of range */
    FK_POW_COMPLEX,   /* negative ** fractional: complex in Python, refused here */
    FK_MATH_DOMAIN,   /* math.sqrt(-1), math.sin(inf), ... */
    FK_MATH_RANGE,    /* math.exp(1000) */
    FK_INT_NAN,       /* int(nan), math.ceil(nan) */
    FK_INT_INF,       /* int(inf), math.ceil(inf) */
    FK_INT_OVERFLOW,  /* an int beyond 64 bits (Python's ints are unbounded) */
    FK_INDEX,         /* list index out of range */
    FK_BIG_INT_FLOAT, /* an int beyond 2**53 mixed with a float */
    FK_N_CODES
};

#define FK_TWO53 9007199254740992.0

/* DOUBLE_IS_ODD_INTEGER of floatobject.c */
static inline int fk_is_odd_integer(double x) { return fmod(fabs(x), 2.0) == 1.0; }

/* x ** y for floats (float_pow) */
static inline int fk_pow(double iv, double iw, double *out) {
    int negate_result = 0;
    double ix;
    if (iw == 0) { *out = 1.0; return 0; }
    if (isnan(iv)) { *out = iv; return 0; }
    if (isnan(iw)) { *out = iv == 1.0 ? 1.0 : iw; return 0; }
    if (isinf(iw)) {
        iv = fabs(iv);
        if (iv == 1.0) *out = 1.0;
        else if ((iw > 0.0) == (iv > 1.0)) *out = fabs(iw);
        else *out = 0.0;
        return 0;
    }
    if (isinf(iv)) {
        int iw_is_odd = fk_is_odd_integer(iw);
        if (iw > 0.) *out = iw_is_odd ? iv : fabs(iv);
        else *out = iw_is_odd ? copysign(0.0, iv) : 0.0;
        return 0;
    }
    if (iv == 0.0) {
        int iw_is_odd = fk_is_odd_integer(iw);
        if (iw < 0.0) return FK_POW_ZERO_NEG;
        *out = iw_is_odd ? iv : 0.0;
        return 0;
    }
    if (iv < 0.0) {
        if (iw != floor(iw)) return FK_POW_COMPLEX;
        iv = -iv;
        negate_result = fk_is_odd_integer(iw);
    }
    if (iv == 1.0) { *out = negate_result ? -1.0 : 1.0; return 0; }
    errno = 0;
    ix = fmikit_pow(iv, iw);
    /* _Py_ADJUST_ERANGE1 */
    if (errno == 0) {
        if (ix == HUGE_VAL || ix == -HUGE_VAL) errno = ERANGE;
    } else if (errno == ERANGE && ix == 0.0) {
        errno = 0;
    }
    if (negate_result) ix = -ix;
    if (errno != 0) return errno == ERANGE ? FK_POW_OVERFLOW : FK_MATH_DOMAIN;
    *out = ix;
    return 0;
}

/* a / b (float_div) */
static inline int fk_div(double a, double b, double *out) {
    if (b == 0.0) return FK_FDIV;
    *out = a / b;
    return 0;
}

/* a % b (float_rem) */
static inline int fk_mod(double vx, double wx, double *out) {
    double mod;
    if (wx == 0.0) return FK_FMOD;
    mod = fmod(vx, wx);
    if (mod) {
        if ((wx < 0) != (mod < 0)) mod += wx;
    } else {
        mod = copysign(0.0, wx);
    }
    *out = mod;
    return 0;
}

/* a // b (float_floor_div over _float_div_mod) */
static inline int fk_floordiv(double vx, double wx, double *out) {
    double mod, div, floordiv;
    if (wx == 0.0) return FK_FFLOORDIV;
    mod = fmod(vx, wx);
    div = (vx - mod) / wx;
    if (mod) {
        if ((wx < 0) != (mod < 0)) div -= 1.0;
    }
    if (div) {
        floordiv = floor(div);
        if (div - floordiv > 0.5) floordiv += 1.0;
    } else {
        floordiv = copysign(0.0, vx / wx);
    }
    *out = floordiv;
    return 0;
}

/* 64-bit ints: Python's results, or FK_INT_OVERFLOW where Python would need more bits */
static inline int fk_iadd(long long a, long long b, long long *out) {
    return __builtin_add_overflow(a, b, out) ? FK_INT_OVERFLOW : 0;
}
static inline int fk_isub(long long a, long long b, long long *out) {
    return __builtin_sub_overflow(a, b, out) ? FK_INT_OVERFLOW : 0;
}
static inline int fk_imul(long long a, long long b, long long *out) {
    return __builtin_mul_overflow(a, b, out) ? FK_INT_OVERFLOW : 0;
}
static inline int fk_ineg(long long a, long long *out) {
    if (a == (-9223372036854775807LL - 1)) return FK_INT_OVERFLOW;
    *out = -a;
    return 0;
}
static inline int fk_iabs(long long a, long long *out) {
    if (a == (-9223372036854775807LL - 1)) return FK_INT_OVERFLOW;
    *out = a < 0 ? -a : a;
    return 0;
}
static inline int fk_ifloordiv(long long a, long long b, long long *out) {
    long long q;
    if (b == 0) return FK_IFLOORDIV;
    if (b == -1 && a == (-9223372036854775807LL - 1)) return FK_INT_OVERFLOW;
    q = a / b;
    if ((a % b != 0) && ((a < 0) != (b < 0))) q -= 1;
    *out = q;
    return 0;
}
static inline int fk_imod(long long a, long long b, long long *out) {
    long long r;
    if (b == 0) return FK_IMOD;
    if (b == -1) { *out = 0; return 0; }
    r = a % b;
    if (r != 0 && ((r < 0) != (b < 0))) r += b;
    *out = r;
    return 0;
}
/* int ** non-negative int */
static inline int fk_ipow(long long base, long long exp, long long *out) {
    long long r = 1;
    while (exp > 0) {
        if (exp & 1) {
            if (__builtin_mul_overflow(r, base, &r)) return FK_INT_OVERFLOW;
        }
        exp >>= 1;
        if (exp > 0 && __builtin_mul_overflow(base, base, &base)) return FK_INT_OVERFLOW;
    }
    *out = r;
    return 0;
}
/* an int as a float where Python mixes them: exact below 2**53 (larger ints are refused: Python
   would round them, or compare them exactly) */
/* a UInt64 value as the compiled int (fmikit.compiler.values: every int is a long long): FK_INT_OVERFLOW
   beyond 2**63 - 1, as every int the compiled code cannot hold */
static inline int fk_utoi(unsigned long long a, long long *out) {
    if (a > 9223372036854775807ULL) return FK_INT_OVERFLOW;
    *out = (long long)a;
    return 0;
}

static inline int fk_itof(long long a, double *out) {
    if (a > 9007199254740992LL || a < -9007199254740992LL) return FK_BIG_INT_FLOAT;
    *out = (double)a;
    return 0;
}
/* int / int (long_true_divide: exact operands below 2**53, one rounding) */
static inline int fk_idiv(long long a, long long b, double *out) {
    if (b == 0) return FK_IDIV;
    if (a > 9007199254740992LL || a < -9007199254740992LL || b > 9007199254740992LL ||
        b < -9007199254740992LL)
        return FK_BIG_INT_FLOAT;
    *out = (double)a / (double)b;
    return 0;
}

/* int(x), math.trunc(x) for a float */
static inline int fk_ftoi(double x, long long *out) {
    if (isnan(x)) return FK_INT_NAN;
    if (isinf(x)) return FK_INT_INF;
    x = trunc(x);
    if (!(x >= -9223372036854775808.0 && x < 9223372036854775808.0)) return FK_INT_OVERFLOW;
    *out = (long long)x;
    return 0;
}
static inline int fk_ceil(double x, long long *out) { return fk_ftoi(ceil(x), out); }
static inline int fk_floor(double x, long long *out) { return fk_ftoi(floor(x), out); }

/* math_1 of mathmodule.c: a NaN from a non-NaN is a domain error; an infinity from a finite value a
   range error when the function can overflow, else a domain error. CPython then also looks at errno for
   a finite result, but only |r| >= 1.5 with ERANGE or EDOM counts: for sqrt, sin, cos and exp a finite
   result never carries either (sin and cos are bounded by 1, exp's ERANGE with a finite result is an
   underflow, sqrt and the domain errors of sin and cos give NaN), so errno is not read: it is a
   thread-local access per call on the hot path. */
static inline int fk_math_1(double x, double r, int can_overflow, double *out) {
    if (isnan(r) && !isnan(x)) return FK_MATH_DOMAIN;
    if (isinf(r) && isfinite(x)) return can_overflow ? FK_MATH_RANGE : FK_MATH_DOMAIN;
    *out = r;
    return 0;
}
static inline int fk_sqrt(double x, double *out) { return fk_math_1(x, sqrt(x), 0, out); }
static inline int fk_sin(double x, double *out) { return fk_math_1(x, fmikit_sin(x), 0, out); }
static inline int fk_cos(double x, double *out) { return fk_math_1(x, fmikit_cos(x), 0, out); }
static inline int fk_exp(double x, double *out) { return fk_math_1(x, fmikit_exp(x), 1, out); }

/* min(a, b) and max(a, b): Python keeps the first argument unless the second is strictly smaller
   (larger) */
static inline double fk_fmin2(double a, double b) { return b < a ? b : a; }
static inline double fk_fmax2(double a, double b) { return b > a ? b : a; }
static inline long long fk_imin2(long long a, long long b) { return b < a ? b : a; }
static inline long long fk_imax2(long long a, long long b) { return b > a ? b : a; }

/* math.isfinite &c. */
static inline int fk_isfinite(double x) { return isfinite(x) != 0; }
static inline int fk_isnan(double x) { return isnan(x) != 0; }
static inline int fk_isinf(double x) { return isinf(x) != 0; }

#endif
