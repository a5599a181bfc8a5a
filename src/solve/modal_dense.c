/* modal_dense.c -- undamped modes K phi = w^2 M phi of models up to
 * MRB_DENSE_LIMIT DOFs, every one from the dense generalised eigenproblem
 * (LAPACK dsygvd); and mrb_modal_solve, which sends larger models to the
 * sparse solver (modal_sparse.c). */
#include "config.h"
#include "mrb.h"
#include "solve/dense.h"
#include "solve/modal.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The dense path: every mode of the model from LAPACK dsygvd. */
static int modal_dense(const mrb_system *sys, int nmodes, mrb_modal *r, mrb_diag *d)
{
    long n = sys->n;
    if (nmodes <= 0 || nmodes > n)
        nmodes = (int)n;
    double *K = mrb_dense_sym(sys->K, n), *M = mrb_dense_sym(sys->M, n);
    double *w = malloc((size_t)n * sizeof *w);
    if (!K || !M || !w) {
        free(K);
        free(M);
        free(w);
        mrb_error(d, mrb_noloc, "modal: out of memory for %ld DOFs", n);
        return -1;
    }
    int info = mrb_dense_geneig(n, K, M, w);
    free(M);
    if (info) {
        free(K);
        free(w);
        if (info > n)
            mrb_error(d, mrb_noloc, "modal: the mass matrix is not positive definite (DOF %d)", info - (int)n);
        else
            mrb_error(d, mrb_noloc, "modal: the eigensolver did not converge (LAPACK dsygvd info %d)", info);
        return -1;
    }
    double wmax = 0;
    for (long i = 0; i < n; i++)
        wmax = fmax(wmax, fabs(w[i]));
    double *Mphi = malloc(2 * (size_t)n * sizeof *Mphi);   /* and the work of mrb_mode_rigid */
    if (!Mphi || mrb_modal_alloc(r, n, nmodes)) {
        free(K);
        free(w);
        free(Mphi);
        mrb_error(d, mrb_noloc, "modal: out of memory for %ld DOFs", n);
        return -1;
    }
    /* as many rigid-body modes as K has rigid motions (mrb_stiffness_nullity),
       the lowest ones; roundoff leaves them at +-1e-16 of the largest */
    int nrig = mrb_stiffness_nullity(sys);
    if (nrig < 0) {                    /* no memory for the count: the old rule */
        nrig = 0;
        while (nrig < n && w[nrig] <= MRB_RIGID_TOL * wmax)
            nrig++;
    }
    for (int k = 0; k < nmodes; k++) {
        double lam = w[k];
        if (k < nrig) {
            lam = 0;
            r->nrigid++;
        } else if (lam < 0)
            lam = 0;                   /* an elastic mode within roundoff of zero */
        mrb_modal_store(sys, r, k, lam, K + (size_t)k * (size_t)n, Mphi);
    }
    free(Mphi);
    free(K);
    free(w);
    return 0;
}

int mrb_modal_solve(const mrb_system *sys, int nmodes, mrb_modal *r, mrb_diag *d)
{
    int rc = mrb_modal_solve_q(sys, nmodes, r, d);
    if (!rc && mrb_modal_expand(sys, r)) {
        mrb_modal_free(r);
        mrb_error(d, mrb_noloc, "modal: out of memory");
        return -1;
    }
    return rc;
}

int mrb_modal_solve_q(const mrb_system *sys, int nmodes, mrb_modal *r, mrb_diag *d)
{
    memset(r, 0, sizeof *r);
    int rc = sys->n <= MRB_DENSE_LIMIT ? modal_dense(sys, nmodes, r, d)
                                       : mrb_modal_lanczos(sys, nmodes > 0 ? nmodes : MRB_LANCZOS_MODES, 0, r, d);
    if (rc)
        return rc;
    for (size_t i = 0; i < (size_t)r->n * (size_t)r->nmodes; i++)
        if (!isfinite(r->phi[i]) || !isfinite(r->energy[i])) {
            mrb_error(d, mrb_noloc, "modal: mode %zu has a shape that is not finite (the model's numbers overflow)",
                      i / (size_t)r->n + 1);
            mrb_modal_free(r);
            return -1;
        }
    for (int k = 0; k < r->nmodes; k++)
        if (!isfinite(r->freq[k])) {
            mrb_error(d, mrb_noloc, "modal: the frequency of mode %d is not finite (the model's numbers overflow)",
                      k + 1);
            mrb_modal_free(r);
            return -1;
        }
    return 0;
}
