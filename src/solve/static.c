/* static.c -- static deflection K q = f with CHOLMOD (K factorised after
 * diagonal scaling, solve/dense.c), and the static result: every body's
 * deflection and every mount's deflection and force. */
#include "config.h"
#include "mrb.h"
#include "element/element.h"
#include "solve/dense.h"
#include "base/sparse.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* K is factorised after symmetric diagonal scaling, Ks = S K S with
 * S = diag(K)^-1/2, so that the singularity test compares like with like
 * (N/m and N*m/rad alike become 1 on the diagonal). */
int mrb_static(const mrb_model *m, const mrb_system *sys, double t, double *q, mrb_diag *d)
{
    mrb_load_vector(m, t, 1, q);
    if (!sys->T)
        return mrb_static_solve(m, sys, q, 1, d);
    double *fq = malloc((size_t)sys->n * sizeof *fq);
    if (!fq) {
        mrb_error(d, mrb_noloc, "static: out of memory");
        return -1;
    }
    mrb_system_reduce(sys, q, fq);
    int rc = mrb_static_solve(m, sys, fq, 1, d);
    if (!rc)
        mrb_system_expand(sys, fq, q);
    free(fq);
    return rc;
}

int mrb_static_solve(const mrb_model *m, const mrb_system *sys, double *Q, int nrhs, mrb_diag *d)
{
    mrb_kfactor f;
    if (mrb_kfactor_make(m, sys, &f, d))
        return -1;
    int rc = mrb_kfactor_solve(&f, Q, nrhs, d);
    mrb_kfactor_free(&f);
    return rc;
}

void mrb_static_result_free(mrb_static_result *r)
{
    free(r->q);
    free(r->defl);
    free(r->force);
    free(r->reaction);
    memset(r, 0, sizeof *r);
}

/* The reaction of every joint and constraint: from g = K u - f. */
static int static_reactions(const mrb_model *m, const mrb_system *sys, mrb_static_result *r, mrb_diag *d)
{
    long nf = sys->nfull;
    r->nconstraint = mrb_constraint_count(m);
    r->reaction = calloc(6 * (size_t)r->nconstraint + 1, sizeof *r->reaction);
    double *g = malloc(2 * (size_t)nf * sizeof *g);
    mrb_reactions *re = r->reaction && g ? mrb_reactions_new(m, sys, d) : NULL;
    int rc = -1;
    if (re) {
        double *f = g + nf;
        mrb_load_vector(m, r->t, 1, f);
        mrb_sym_mult(sys->Kf, r->q, g);
        for (long i = 0; i < nf; i++)
            g[i] -= f[i];
        rc = mrb_reactions_eval(re, g, r->reaction);
        if (rc)
            mrb_error(d, mrb_noloc, "static: the reactions of the joints could not be computed");
    } else if (!r->reaction || !g)
        mrb_error(d, mrb_noloc, "static: out of memory");
    mrb_reactions_free(&re);
    free(g);
    return rc;
}

int mrb_static_analysis(const mrb_model *m, const mrb_system *sys, double t, mrb_static_result *r, mrb_diag *d)
{
    memset(r, 0, sizeof *r);
    r->t = t;
    r->n = sys->nfull;
    int ne = mrb_element_total(m);
    r->nmount = ne;
    r->q = malloc((size_t)r->n * sizeof *r->q + 1);
    r->defl = malloc(3 * (size_t)ne * sizeof *r->defl + 1);
    r->force = malloc(3 * (size_t)ne * sizeof *r->force + 1);
    if (!r->q || !r->defl || !r->force) {
        mrb_static_result_free(r);
        mrb_error(d, mrb_noloc, "static: out of memory");
        return -1;
    }
    if (mrb_static(m, sys, t, r->q, d)) {
        mrb_static_result_free(r);
        return -1;
    }
    for (int k = 0, i; k < ne; k++)
        mrb_element_at(m, k, &i)->response(m, i, r->q, NULL, 0, r->defl + 3 * k, r->force + 3 * k);
    if (sys->T && static_reactions(m, sys, r, d)) {
        mrb_static_result_free(r);
        return -1;
    }
    for (long i = 0; i < r->n; i++)
        if (!isfinite(r->q[i])) {
            char lab[300];
            mrb_error(d, mrb_noloc, "static: the deflection %s is not a finite number (the loads or the model's "
                      "numbers overflow)", mrb_dof_label(m, i, lab, sizeof lab));
            mrb_static_result_free(r);
            return -1;
        }
    for (long k = 0; k < 3L * ne; k++)
        if (!isfinite(r->force[k])) {
            int i;
            const mrb_element_ops *op = mrb_element_at(m, (int)(k / 3), &i);
            mrb_error(d, op->loc(m, i), "static: the force of %s '%s' is not a finite number", op->kind,
                      op->name(m, i));
            mrb_static_result_free(r);
            return -1;
        }
    return 0;
}
