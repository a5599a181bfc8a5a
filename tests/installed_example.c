/* installed_example.c -- a program of a user of libmrb, built by
 * tests/installed.sh against the installed header and library with
 * pkg-config alone.  It reads a model from a string, assembles it, and
 * checks the modes of a block on one mount against their closed form
 * (a rigid block on a mount at its centre: f = sqrt(k / m) / 2 pi along
 * each axis and sqrt(kr / J) / 2 pi about it); with a file name it also
 * runs that model's static analysis through the whole library. */
#define _POSIX_C_SOURCE 200809L   /* M_PI */
#define _DEFAULT_SOURCE
#include <mrb.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const model =
    "title \"block on one mount\"\n"
    "body block { mass 10 kg; inertia (0.5, 0.8, 1.25) kg*m^2 }\n"
    "mount m { connect ground to block at block.center; stiffness (1e4, 2e4, 4e4) N/m;\n"
    "          rotational stiffness (100, 200, 300) N*m/rad }\n";

int main(int argc, char **argv)
{
    mrb_diag *d = mrb_diag_new(stderr);
    mrb_model *m = mrb_parse_string("block.mrb", model, NULL, 0, d);
    mrb_system sys;
    mrb_modal r;
    if (!m || mrb_assemble(m, &sys, d) || mrb_modal_solve(&sys, 0, &r, d)) {
        fprintf(stderr, "installed_example: the library failed\n");
        return 1;
    }
    /* closed forms, ascending */
    double want[6] = {sqrt(1e4 / 10), sqrt(100 / 0.5), sqrt(2e4 / 10), sqrt(200 / 0.8), sqrt(300 / 1.25),
                      sqrt(4e4 / 10)};
    for (int i = 0; i < 6; i++)
        for (int j = i + 1; j < 6; j++)
            if (want[j] < want[i]) {
                double t = want[i];
                want[i] = want[j];
                want[j] = t;
            }
    int bad = r.nmodes != 6;
    for (int k = 0; !bad && k < 6; k++) {
        double f = want[k] / (2 * M_PI);
        printf("mode %d: %.9g Hz (closed form %.9g Hz)\n", k + 1, r.freq[k], f);
        if (fabs(r.freq[k] - f) > 1e-9 * f)
            bad = 1;
    }
    mrb_modal_free(&r);
    mrb_system_free(&sys);
    mrb_model_free(&m);
    if (!bad && argc > 1) {                  /* a model file of the installed library */
        m = mrb_parse_file(argv[1], NULL, 0, d);
        bad = !m || mrb_assemble(m, &sys, d) || mrb_run_static(stdout, m, &sys, NULL, NULL, d);
        if (m)
            mrb_system_free(&sys);
        mrb_model_free(&m);
    }
    mrb_diag_free(&d);
    if (bad)
        fprintf(stderr, "installed_example: wrong result\n");
    return bad;
}
