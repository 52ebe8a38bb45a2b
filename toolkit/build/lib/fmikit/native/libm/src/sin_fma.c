/* sin: glibc's FMA variant (GCC -mfma -mavx2, contraction on) for the functions of this file only:
   FMA/AVX2 code and contraction although the command line says -mcpu=baseline -ffp-contract=off. */
#include <math.h>
#define __FP_FAST_FMA 1
#pragma clang attribute push(__attribute__((target("fma,avx2"))), apply_to = function)
#pragma STDC FP_CONTRACT ON
#define __sin fmikit_sin_fma
#define __cos fmikit_cos_fma
#define __branred fmikit_branred
#include "s_sin.c"
#pragma clang attribute pop
