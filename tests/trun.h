/* trun.h -- one transient run of a test: the model, its system, the record
 * of its outputs and the statistics, and their release (internal to the
 * tests; include after record.h). */
#ifndef MRB_TEST_TRUN_H
#define MRB_TEST_TRUN_H

#include "mrb.h"
#include "mrb_transient.h"

typedef struct run {
    mrb_diag *d;
    mrb_model *m;
    mrb_system sys;
    record rec;
    mrb_transient_stats st;
} run;

static void finish(run *r)
{
    record_free(&r->rec);
    mrb_system_free(&r->sys);
    mrb_model_free(&r->m);
    mrb_diag_free(&r->d);
}

#endif
