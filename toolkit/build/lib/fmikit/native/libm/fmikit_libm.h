/*
 * sin, cos, exp and pow with glibc's results on every platform (fmikit/native/libm/README.md).
 *
 * A native model calls fmikit_sin, fmikit_cos, fmikit_exp and fmikit_pow where it wants the values
 * CPython computes on Linux (math.sin, math.cos, math.exp, float ** float). Built for a glibc platform
 * they are glibc's own functions (the system libm, as CPython calls them); for the others
 * (FMIKIT_OWN_LIBM, defined by the native build) they are these sources compiled into the binary.
 */
#ifndef FMIKIT_LIBM_H
#define FMIKIT_LIBM_H

#include <math.h>

#ifdef FMIKIT_OWN_LIBM
double fmikit_sin(double x);
double fmikit_cos(double x);
double fmikit_exp(double x);
double fmikit_pow(double x, double y);
#else
#define fmikit_sin sin
#define fmikit_cos cos
#define fmikit_exp exp
#define fmikit_pow pow
#endif

#endif
