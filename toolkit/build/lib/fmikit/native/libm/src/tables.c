/* The tables and the large-argument reduction, shared by both variants and built without FMA, as in
   glibc (branred.c is not an ifunc variant). */
#define __branred fmikit_branred
#include "exp_data.c"
#undef N
#include "pow_data.c"
#include "branred.c"
#include "sincostab.c"
