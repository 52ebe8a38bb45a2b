/* exp: the plain (SSE2) variant, compiled with the native build's flags (no contraction). */
#include <math.h>
#define exp fmikit_exp_base
#include "exp.c"
