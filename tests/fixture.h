/* fixture.h -- a model parsed from a string and assembled, for the C tests. */
#ifndef MRB_FIXTURE_H
#define MRB_FIXTURE_H

#include "mrb.h"
#include "check.h"

#include <string.h>

static mrb_model *parse(const char *src, mrb_diag *d)
{
    mrb_model *m = mrb_parse_string("test.mrb", src, NULL, 0, d);
    TRUE("model parses", m != NULL);
    return m;
}

/* A parsed and assembled model, and its teardown. */
typedef struct fixture {
    mrb_diag *d;
    mrb_model *m;
    mrb_system sys;
} fixture;

static int setup(fixture *f, const char *src, FILE *out)
{
    memset(f, 0, sizeof *f);
    f->d = mrb_diag_new(out);
    f->m = parse(src, f->d);
    if (!f->m) {
        mrb_diag_free(&f->d);
        return 0;
    }
    TRUE("model assembles", mrb_assemble(f->m, &f->sys, f->d) == 0);
    return 1;
}

static void teardown(fixture *f)
{
    mrb_system_free(&f->sys);
    mrb_model_free(&f->m);
    mrb_diag_free(&f->d);
}

#endif
