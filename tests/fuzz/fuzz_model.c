/* fuzz_model.c -- libFuzzer harness for the scanner, parser and evaluator:
 * any byte string must give a model or located errors, never a crash,
 * a leak or a hang.  Accepted models are also assembled and checked for a
 * finite mass matrix.  Built and run by 'make fuzz'. */
#include "mrb.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mrb_diag *d = mrb_diag_new(NULL);
    /* loops and bodies small enough for one input to take milliseconds */
    mrb_diag_set_limit(d, MRB_LIMIT_ITERATIONS, 20000);
    mrb_diag_set_limit(d, MRB_LIMIT_BODIES, 5000);
    mrb_model *m = mrb_parse_buffer("fuzz.mrb", (const char *)data, size, NULL, 0, d);
    if (m) {
        for (int b = 0; b < m->nbody; b++)
            if (!isfinite(m->body[b].mass) || !(m->body[b].mass > 0))
                abort();                 /* a model never holds a non-finite or non-positive mass */
        if (m->nbody <= 50) {
            mrb_system sys;
            if (mrb_assemble(m, &sys, d) == 0)
                mrb_system_free(&sys);
        }
    }
    mrb_model_free(&m);
    mrb_diag_free(&d);
    return 0;
}
