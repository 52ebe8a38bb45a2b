/* Stand-in for glibc's math_private.h: only what s_sin.c / branred.c use. */
#ifndef SHIM_MATH_PRIVATE_H
#define SHIM_MATH_PRIVATE_H
#include <errno.h>
#define attribute_hidden
#define __set_errno(e) (errno = (e))
#ifndef __always_inline
#define __always_inline __inline __attribute__((__always_inline__))
#endif
/* as in a glibc build (GCC without -fno-builtin): exact operations, inlined */
#define fabs(x) __builtin_fabs(x)
#define copysign(x, y) __builtin_copysign(x, y)
#endif
