/* pow: the plain (SSE2) variant, compiled with the native build's flags (no contraction). */
#include <math.h>
#define pow fmikit_pow_base
#include "pow.c"
