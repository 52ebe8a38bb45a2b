/* libm probe: prints pow, sin, cos, exp, sqrt of 200 000 pseudo-random arguments in hex (%a), one line
   each, so the outputs of two platforms' libm can be diffed (docs/NATIVE.md, "win64"). Build it like the
   FMU binaries, e.g. python -m ziglang cc -target x86_64-windows-gnu -O2 -ffp-contract=off -fno-builtin
   -mcpu=baseline -o probe.exe libm_probe.c, and run it under Wine against the linux64 build. */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
static uint64_t s = 88172645463325252ull;
static double rnd(void) { s ^= s << 13; s ^= s >> 7; s ^= s << 17; return (double)(s >> 11) / 9007199254740992.0; }
int main(void) {
    int i;
    for (i = 0; i < 200000; i++) {
        double x = rnd() * 20.0, y = rnd() * 3.0, z = (rnd() - 0.5) * 200.0;
        printf("%a %a %a %a %a\n", pow(x, y), sin(z), cos(z), exp(-y * 3), sqrt(x));
    }
    return 0;
}
