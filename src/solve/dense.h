/* dense.h -- the dense generalised eigenproblem and K factorised once for
 * many solves, which the solvers share (internal). */
#ifndef MRB_DENSE_H
#define MRB_DENSE_H

#include "mrb.h"

#include "base/sparse.h"

#include <cholmod.h>

/* Generalised symmetric eigenproblem K v = lambda M v (LAPACK dsygvd):
 * w ascending, V (n x n) M-orthonormal.  Returns LAPACK's info. */
int mrb_dense_geneig(long n, double *K, double *M, double *w);

/* The rigid-body motions K leaves: the eigenvalues of the diagonally
 * scaled stiffness below MRB_NULLITY_TOL of its largest (dense LAPACK
 * dsyev; models up to MRB_DENSE_LIMIT DOFs).  -1 when out of memory or the
 * eigensolver fails. */
#define MRB_NULLITY_TOL 1e-11
int mrb_stiffness_nullity(const mrb_system *sys);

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
