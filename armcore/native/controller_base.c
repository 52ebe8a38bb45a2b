/* C twin of armcore/controllers/base.py (reset, advance). */
#include "controllers.h"

void controller_reset(controller_base_t *c) {
    int i;
    for (i = 0; i < c->n_states; i++) {
        c->estimates[i] = c->start[i];
        c->rates[i] = 0.0;
    }
    for (i = 0; i < c->n_diag; i++) c->diag[i] = 0.0;
}

void controller_advance(controller_base_t *c, double h) {
    int i;
    for (i = 0; i < c->n_states; i++) c->estimates[i] += h * c->rates[i];
}
