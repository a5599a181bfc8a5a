/* damped.c -- damped modes: the eigenvalues of the first-order matrix
 *   A = [ 0  I ; -M^-1 K  -M^-1 C ]
 * (dense LAPACK dgeev); each complex pair s gives the damped frequency
 * Im(s) / 2 pi and the damping ratio -Re(s) / |s| (doc/theory.md, "Damped
 * modes"). */
#include "config.h"
#include "mrb.h"
#include "solve/dense.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

extern void dgeev_(const char *jobvl, const char *jobvr, const int *n, double *a, const int *lda, double *wr,
                   double *wi, double *vl, const int *ldvl, double *vr, const int *ldvr, double *work,
                   const int *lwork, int *info);
extern void dpotrf_(const char *uplo, const int *n, double *a, const int *lda, int *info);
extern void dpotrs_(const char *uplo, const int *n, const int *nrhs, const double *a, const int *lda, double *b,
                    const int *ldb, int *info);

typedef struct pair {
    double fn, fd, zeta;
} pair;

static int by_fn(const void *a, const void *b)
{
    double x = ((const pair *)a)->fn, y = ((const pair *)b)->fn;
    return (x > y) - (x < y);
}

int mrb_damped_modes(const mrb_system *sys, double **fn, double **fd, double **zeta, int *nmodes, mrb_diag *d)
{
    long n = sys->n, N = 2 * n;
    *fn = *fd = *zeta = NULL;
    *nmodes = 0;
    if (N > MRB_DENSE_LIMIT) {
        mrb_error(d, mrb_noloc, "damped modes: %ld states are more than the dense limit of %ld", N, MRB_DENSE_LIMIT);
        return -1;
    }
    int nn = (int)n, NN = (int)N, info = 0;
    double *M = mrb_dense_sym(sys->M, n), *K = mrb_dense_sym(sys->K, n), *C = mrb_dense_sym(sys->C, n);
    double *A = calloc((size_t)N * (size_t)N, sizeof *A), *wr = malloc((size_t)N * sizeof *wr),
           *wi = malloc((size_t)N * sizeof *wi);
    pair *p = malloc((size_t)N * sizeof *p);
    int rc = -1;
    if (!M || !K || !C || !A || !wr || !wi || !p) {
        mrb_error(d, mrb_noloc, "damped modes: out of memory");
        goto done;
    }
    /* M^-1 K and M^-1 C with the Cholesky factor of M (column-major) */
    dpotrf_("U", &nn, M, &nn, &info);
    if (!info)
        dpotrs_("U", &nn, &nn, M, &nn, K, &nn, &info);
    if (!info)
        dpotrs_("U", &nn, &nn, M, &nn, C, &nn, &info);
    if (info) {
        mrb_error(d, mrb_noloc, "damped modes: the mass matrix is not positive definite");
        goto done;
    }
    for (long j = 0; j < n; j++) {
        A[j + (n + j) * N] = 1;                 /* top right: I */
        for (long i = 0; i < n; i++) {
            A[(n + i) + j * N] = -K[i + j * n];
            A[(n + i) + (n + j) * N] = -C[i + j * n];
        }
    }
    int lwork = -1, one = 1;
    double wq, dummy;
    dgeev_("N", "N", &NN, A, &NN, wr, wi, &dummy, &one, &dummy, &one, &wq, &lwork, &info);
    lwork = (int)wq + 1;
    double *work = malloc((size_t)lwork * sizeof *work);
    if (!work) {
        mrb_error(d, mrb_noloc, "damped modes: out of memory");
        goto done;
    }
    dgeev_("N", "N", &NN, A, &NN, wr, wi, &dummy, &one, &dummy, &one, work, &lwork, &info);
    free(work);
    if (info) {
        mrb_error(d, mrb_noloc, "damped modes: the eigensolver did not converge (LAPACK dgeev info %d)", info);
        goto done;
    }
    int k = 0;
    for (long i = 0; i < N; i++) {
        if (wi[i] <= 0)
            continue;                           /* one of each conjugate pair; overdamped roots skipped */
        double mag = hypot(wr[i], wi[i]);
        p[k].fn = mag / (2 * M_PI);
        p[k].fd = wi[i] / (2 * M_PI);
        p[k].zeta = -wr[i] / mag;
        k++;
    }
    qsort(p, (size_t)k, sizeof *p, by_fn);
    *fn = malloc((size_t)(k + 1) * sizeof **fn);
    *fd = malloc((size_t)(k + 1) * sizeof **fd);
    *zeta = malloc((size_t)(k + 1) * sizeof **zeta);
    for (int i = 0; i < k; i++) {
        (*fn)[i] = p[i].fn;
        (*fd)[i] = p[i].fd;
        (*zeta)[i] = p[i].zeta;
    }
    *nmodes = k;
    rc = 0;
done:
    free(M);
    free(K);
    free(C);
    free(A);
    free(wr);
    free(wi);
    free(p);
    return rc;
}

void mrb_damped_free(mrb_damped *dm)
{
    free(dm->fn);
    free(dm->fd);
    free(dm->zeta);
    memset(dm, 0, sizeof *dm);
}

int mrb_damped_analysis(const mrb_system *sys, mrb_damped *dm, mrb_diag *d)
{
    memset(dm, 0, sizeof *dm);
    long n = sys->n;
    const double *cx = sys->C->x;
    long cnz = ((SuiteSparse_long *)sys->C->p)[n];
    int damped = 0;
    for (long k = 0; k < cnz; k++)
        damped |= cx[k] != 0;
    if (!damped)
        return 0;
    if (2 * n > MRB_DENSE_LIMIT) {
        dm->state = MRB_DAMPED_TOO_LARGE;
        return 0;
    }
    if (mrb_damped_modes(sys, &dm->fn, &dm->fd, &dm->zeta, &dm->nmodes, d))
        return -1;
    dm->state = MRB_DAMPED_DONE;
    return 0;
}
