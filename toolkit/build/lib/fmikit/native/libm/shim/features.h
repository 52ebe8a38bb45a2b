/* exp_data.h / pow_data.h include <features.h> only for musl's `hidden` macro. */
#if defined(__has_include_next)
#if __has_include_next(<features.h>)
#include_next <features.h>
#endif
#endif
#ifndef hidden
#define hidden
#endif
