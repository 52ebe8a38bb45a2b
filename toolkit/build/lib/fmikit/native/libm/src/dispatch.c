/* The variant glibc 2.36 picks at run time on x86-64 (its ifunc selectors of sin, cos, exp, pow): the
   FMA code when FMA and AVX2 are usable (CPUID bits set and the OS saving the YMM state), else the SSE2
   code (glibc's AVX variant computes the same values; its FMA4 variant, for AMD family 15h only, is not
   reproduced). Other architectures: the plain code. */
#include "fmikit_libm.h"

double fmikit_sin_fma(double), fmikit_cos_fma(double), fmikit_exp_fma(double), fmikit_pow_fma(double, double);
double fmikit_sin_base(double), fmikit_cos_base(double), fmikit_exp_base(double), fmikit_pow_base(double, double);

#if defined(__x86_64__)
#include <cpuid.h>
static int detect(void) {
    unsigned a, b, c, d, lo, hi;
    if (!__get_cpuid(1, &a, &b, &c, &d)) return 0;
    if (!(c & bit_FMA) || !(c & bit_AVX) || !(c & bit_OSXSAVE)) return 0;
    __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    if ((lo & 6) != 6) return 0;    /* XMM and YMM state enabled by the OS */
    if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return 0;
    return (b & bit_AVX2) != 0;
}
#else
static int detect(void) { return 0; }
#endif

/* -1: not yet detected; the answer is the same whichever thread stores it first */
static volatile int use_fma = -1;
static int fma_usable(void) {
    if (use_fma < 0) use_fma = detect();
    return use_fma;
}

double fmikit_sin(double x) { return fma_usable() ? fmikit_sin_fma(x) : fmikit_sin_base(x); }
double fmikit_cos(double x) { return fma_usable() ? fmikit_cos_fma(x) : fmikit_cos_base(x); }
double fmikit_exp(double x) { return fma_usable() ? fmikit_exp_fma(x) : fmikit_exp_base(x); }
double fmikit_pow(double x, double y) { return fma_usable() ? fmikit_pow_fma(x, y) : fmikit_pow_base(x, y); }
