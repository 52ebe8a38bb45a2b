/* Stand-in for glibc's include/endian.h (_LIBC part): x86_64 is little endian. */
#if defined(__has_include_next)
#if __has_include_next(<endian.h>)
#include_next <endian.h>
#endif
#endif
#ifndef LITTLE_ENDI
#define LITTLE_ENDI 1
#define HIGH_HALF 1
#define LOW_HALF 0
#endif
