/* dense.h -- dense copies of the sparse system, products with it, and the
 * LAPACK kernels the small-model analyses use (internal). */
#ifndef MRB_DENSE_H
#define MRB_DENSE_H

#include "mrb.h"

#include <cholmod.h>

/* Full n x n column-major copy of a symmetric CHOLMOD matrix (upper stored). */
double *mrb_dense_sym(const struct cholmod_sparse_struct *A, long n);
/* y = A x for a symmetric CHOLMOD matrix. */
void mrb_sym_mult(const struct cholmod_sparse_struct *A, const double *x, double *y);
/* The same, and ya = |A| |x| (the size of the roundoff in y) unless ya is NULL. */
void mrb_sym_mult_abs(const struct cholmod_sparse_struct *A, const double *x, double *y, double *ya);
/* Where each entry of A sits in the pattern P, a superset of A's (both
 * sorted by row): A->p[n] positions into P->i and P->x; NULL when an entry
 * is not in P or out of memory. */
SuiteSparse_long *mrb_pattern_map(const cholmod_sparse *A, const cholmod_sparse *P);
/* Generalised symmetric eigenproblem K v = lambda M v (LAPACK dsygvd):
 * w ascending, V (n x n) M-orthonormal.  Returns LAPACK's info. */
int mrb_dense_geneig(long n, double *K, double *M, double *w);

/* K factorised once (CHOLMOD, after scaling by diag(K)^-1/2) for many
 * solves K X = B; make reports an unrestrained model as mrb_static does. */
typedef struct mrb_kfactor {
    const mrb_system *sys;
    cholmod_factor *L;
    cholmod_dense *S;        /* the scaling diag(K)^-1/2 */
} mrb_kfactor;
int mrb_kfactor_make(const mrb_model *m, const mrb_system *sys, mrb_kfactor *f, mrb_diag *d);
int mrb_kfactor_solve(mrb_kfactor *f, double *B, int nrhs, mrb_diag *d);
void mrb_kfactor_free(mrb_kfactor *f);

#endif
