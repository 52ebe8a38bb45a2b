/* exp: glibc's FMA variant (GCC -mfma -mavx2, contraction on) for the functions of this file only:
   FMA/AVX2 code and contraction although the command line says -mcpu=baseline -ffp-contract=off. */
#include <math.h>
#define __FP_FAST_FMA 1
#pragma clang attribute push(__attribute__((target("fma,avx2"))), apply_to = function)
#pragma STDC FP_CONTRACT ON
#define exp fmikit_exp_fma
#include "exp.c"
#pragma clang attribute pop
