/* fmikit/native/libm probe: reads quadruples (x, y, z, w) of doubles from argv[1] and writes
   (pow(x, y), sin(z), cos(z), exp(w)) to argv[2], computed by fmikit_libm.h's functions (built with
   FMIKIT_OWN_LIBM: the library's own code, not the platform's libm). tests/test_native_libm.py. */
#include <stdio.h>

#include "fmikit_libm.h"

int main(int argc, char **argv) {
    FILE *in, *out;
    double q[4], r[4];
    if (argc != 3) {
        fprintf(stderr, "usage: libm_twin_probe IN OUT\n");
        return 2;
    }
    in = fopen(argv[1], "rb");
    out = fopen(argv[2], "wb");
    if (!in || !out) {
        fprintf(stderr, "cannot open %s or %s\n", argv[1], argv[2]);
        return 2;
    }
    while (fread(q, sizeof q, 1, in) == 1) {
        r[0] = fmikit_pow(q[0], q[1]);
        r[1] = fmikit_sin(q[2]);
        r[2] = fmikit_cos(q[2]);
        r[3] = fmikit_exp(q[3]);
        if (fwrite(r, sizeof r, 1, out) != 1) return 3;
    }
    return fclose(out) == 0 ? 0 : 3;
}
