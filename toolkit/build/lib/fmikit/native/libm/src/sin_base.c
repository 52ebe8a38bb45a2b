/* sin: the plain (SSE2) variant, compiled with the native build's flags (no contraction). */
#include <math.h>
#define __sin fmikit_sin_base
#define __cos fmikit_cos_base
#define __branred fmikit_branred
#include "s_sin.c"
