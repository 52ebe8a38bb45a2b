/* Only raises the underflow flag for tiny subnormal x in glibc; no effect on the value. */
#define math_check_force_underflow(x) ((void)0)
