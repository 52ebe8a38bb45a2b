/* Helpers of fmikit_model.h that a model may call (compiled into every native FMU). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmikit_model.h"

/* ------------------------------------------------------------------------------------------------ */
/* helpers the model may use                                                                         */

int fmikit_fail(fmikit_error *err, const char *format, ...) {
    va_list ap;
    va_start(ap, format);
    vsnprintf(err->message, sizeof err->message, format, ap);
    va_end(ap);
    return 1;
}

/* Python's repr(float): the shortest digit string that reads back to x (CPython's repr mode 0), in
   fixed notation when the decimal exponent is in [-4, 16), else as d[.ddd]e[+-]XX; '.0' appended to
   integers in fixed form. For each length, the correctly rounded digits (printf) are tried, then their
   neighbours in the last digit: at a power of two the rounding interval is asymmetric, and the
   shortest string that reads back can be the neighbour (e.g. 2**-24 -> 5.960464477539063e-08). */
static int shortest_digits(double x, char *digits, int *decpt) {
    char tmp[48];
    int prec;
    for (prec = 1; prec <= 17; prec++) {
        unsigned long long d = 0, cand[2];
        int e, k, i, n = 0;
        const char *p;
        snprintf(tmp, sizeof tmp, "%.*e", prec - 1, x);
        if (strtod(tmp, NULL) == x) {
            p = tmp;
            for (; *p && *p != 'e'; p++)
                if (*p >= '0' && *p <= '9') digits[n++] = *p;
            digits[n] = 0;
            *decpt = atoi(p + 1) + 1;
            return n;
        }
        for (p = tmp; *p && *p != 'e'; p++)
            if (*p >= '0' && *p <= '9') d = d * 10 + (unsigned long long)(*p - '0');
        e = atoi(p + 1) - (prec - 1);    /* |x| ~ d * 10**e */
        cand[0] = d - 1, cand[1] = d + 1;
        for (k = 0; k < 2; k++) {
            char num[48];
            snprintf(num, sizeof num, "%s%llue%d", x < 0 ? "-" : "", cand[k], e);
            if (cand[k] > 0 && strtod(num, NULL) == x) {
                char dec[32];
                snprintf(dec, sizeof dec, "%llu", cand[k]);
                n = (int)strlen(dec);
                for (i = 0; i < n; i++) digits[i] = dec[i];
                digits[n] = 0;
                *decpt = n + e;
                return n;
            }
        }
    }
    digits[0] = '0', digits[1] = 0, *decpt = 1;   /* not reached: 17 digits always read back */
    return 1;
}

const char *fmikit_repr(double x, char *buf) {
    char digits[24];
    int ndigits, exp10, decpt, i;
    char *out = buf;
    if (isnan(x)) return strcpy(buf, "nan");
    if (isinf(x)) return strcpy(buf, x > 0 ? "inf" : "-inf");
    if (x == 0.0) return strcpy(buf, signbit(x) ? "-0.0" : "0.0");
    if (x < 0) *out++ = '-';
    ndigits = shortest_digits(x, digits, &decpt);
    while (ndigits > 1 && digits[ndigits - 1] == '0') ndigits--;
    digits[ndigits] = 0;
    exp10 = decpt - 1;
    if (decpt <= -4 || decpt > 16) {
        *out++ = digits[0];
        if (ndigits > 1) {
            *out++ = '.';
            for (i = 1; i < ndigits; i++) *out++ = digits[i];
        }
        out += sprintf(out, "e%c%02d", exp10 < 0 ? '-' : '+', exp10 < 0 ? -exp10 : exp10);
    } else if (decpt <= 0) {
        *out++ = '0';
        *out++ = '.';
        for (i = 0; i < -decpt; i++) *out++ = '0';
        for (i = 0; i < ndigits; i++) *out++ = digits[i];
        *out = 0;
    } else if (decpt >= ndigits) {
        for (i = 0; i < ndigits; i++) *out++ = digits[i];
        for (i = ndigits; i < decpt; i++) *out++ = '0';
        *out++ = '.';
        *out++ = '0';
        *out = 0;
    } else {
        for (i = 0; i < decpt; i++) *out++ = digits[i];
        *out++ = '.';
        for (i = decpt; i < ndigits; i++) *out++ = digits[i];
        *out = 0;
    }
    return buf;
}

