/* modal.c -- undamped modes K phi = w^2 M phi, mass-normalised, with the
 * kinetic energy distribution per DOF: every mode from the dense
 * generalised eigenproblem (LAPACK dsygvd) up to MRB_DENSE_LIMIT DOFs, the
 * lowest ones from the sparse solver of lanczos.c above it. */
#include "config.h"
#include "mrb.h"
#include "dense.h"
#include "modal.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

extern void dsygvd_(const int *itype, const char *jobz, const char *uplo, const int *n, double *a,
                    const int *lda, double *b, const int *ldb, double *w, double *work,
                    const int *lwork, int *iwork, const int *liwork, int *info);

double *mrb_dense_sym(const cholmod_sparse *A, long n)
{
    double *D = calloc((size_t)n * (size_t)n, sizeof *D);
    if (!D)
        return NULL;
    const SuiteSparse_long *p = A->p, *i = A->i;
    const double *x = A->x;
    for (long j = 0; j < n; j++)
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            long r = i[k];
            D[r + j * n] = x[k];
            D[j + r * n] = x[k];
        }
    return D;
}

void mrb_sym_mult_abs(const cholmod_sparse *A, const double *x, double *y, double *ya)
{
    long n = (long)A->ncol;
    const SuiteSparse_long *p = A->p, *i = A->i;
    const double *v = A->x;
    memset(y, 0, (size_t)n * sizeof *y);
    if (ya)
        memset(ya, 0, (size_t)n * sizeof *ya);
    for (long j = 0; j < n; j++)
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            long r = i[k];
            y[r] += v[k] * x[j];
            if (r != j)
                y[j] += v[k] * x[r];
            if (ya) {
                ya[r] += fabs(v[k] * x[j]);
                if (r != j)
                    ya[j] += fabs(v[k] * x[r]);
            }
        }
}

void mrb_sym_mult(const cholmod_sparse *A, const double *x, double *y)
{
    mrb_sym_mult_abs(A, x, y, NULL);
}

SuiteSparse_long *mrb_pattern_map(const cholmod_sparse *A, const cholmod_sparse *P)
{
    const SuiteSparse_long *ap = A->p, *ai = A->i, *pp = P->p, *pi = P->i;
    long n = (long)A->ncol;
    SuiteSparse_long *map = malloc(((size_t)ap[n] + 1) * sizeof *map);
    if (!map)
        return NULL;
    for (long j = 0; j < n; j++) {
        SuiteSparse_long q = pp[j];
        for (SuiteSparse_long k = ap[j]; k < ap[j + 1]; k++) {
            while (q < pp[j + 1] && pi[q] < ai[k])
                q++;
            if (q == pp[j + 1] || pi[q] != ai[k]) {
                free(map);
                return NULL;
            }
            map[k] = q;
        }
    }
    return map;
}

int mrb_dense_geneig(long n, double *K, double *M, double *w)
{
    int itype = 1, nn = (int)n, info = 0, lwork = -1, liwork = -1, iw;
    double wq;
    dsygvd_(&itype, "V", "U", &nn, K, &nn, M, &nn, w, &wq, &lwork, &iw, &liwork, &info);
    if (info)
        return info;
    lwork = (int)wq + 1;
    liwork = iw;
    double *work = malloc((size_t)lwork * sizeof *work);
    int *iwork = malloc((size_t)liwork * sizeof *iwork);
    if (!work || !iwork) {
        free(work);
        free(iwork);
        return -1000;
    }
    dsygvd_(&itype, "V", "U", &nn, K, &nn, M, &nn, w, work, &lwork, iwork, &liwork, &info);
    free(work);
    free(iwork);
    return info;
}

void mrb_modal_free(mrb_modal *r)
{
    free(r->freq);
    free(r->lambda);
    free(r->phi);
    free(r->energy);
    memset(r, 0, sizeof *r);
}

int mrb_modal_alloc(mrb_modal *r, long n, int nmodes)
{
    memset(r, 0, sizeof *r);
    r->n = n;
    r->nmodes = nmodes;
    r->freq = malloc((size_t)nmodes * sizeof *r->freq);
    r->lambda = malloc((size_t)nmodes * sizeof *r->lambda);
    r->phi = malloc((size_t)n * (size_t)nmodes * sizeof *r->phi);
    r->energy = malloc((size_t)n * (size_t)nmodes * sizeof *r->energy);
    if (!r->freq || !r->lambda || !r->phi || !r->energy) {
        mrb_modal_free(r);
        return -1;
    }
    return 0;
}

void mrb_modal_store(const mrb_system *sys, mrb_modal *r, int k, double lam, const double *v, double *Mphi)
{
    long n = r->n;
    r->lambda[k] = lam;
    r->freq[k] = sqrt(lam) / (2 * M_PI);
    double *phi = r->phi + (size_t)k * (size_t)n;
    if (phi != v)
        memcpy(phi, v, (size_t)n * sizeof *phi);
    long big = 0;                         /* sign: largest component positive */
    for (long i = 1; i < n; i++)
        if (fabs(phi[i]) > fabs(phi[big]) * (1 + 1e-9))
            big = i;
    if (phi[big] < 0)
        for (long i = 0; i < n; i++)
            phi[i] = -phi[i];
    mrb_sym_mult(sys->M, phi, Mphi);
    double tot = 0;
    for (long i = 0; i < n; i++)
        tot += phi[i] * Mphi[i];
    double *en = r->energy + (size_t)k * (size_t)n;
    for (long i = 0; i < n; i++)
        en[i] = tot > 0 ? 100 * phi[i] * Mphi[i] / tot : 0;
}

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
    double *Mphi = malloc((size_t)n * sizeof *Mphi);
    if (!Mphi || mrb_modal_alloc(r, n, nmodes)) {
        free(K);
        free(w);
        free(Mphi);
        mrb_error(d, mrb_noloc, "modal: out of memory for %ld DOFs", n);
        return -1;
    }
    for (int k = 0; k < nmodes; k++) {
        double lam = w[k];
        /* roundoff leaves rigid-body modes at +-1e-16 of the largest */
        if (lam <= MRB_RIGID_TOL * wmax) {
            lam = 0;
            r->nrigid++;
        }
        mrb_modal_store(sys, r, k, lam, K + (size_t)k * (size_t)n, Mphi);
    }
    free(Mphi);
    free(K);
    free(w);
    return 0;
}

int mrb_modal_solve(const mrb_system *sys, int nmodes, mrb_modal *r, mrb_diag *d)
{
    memset(r, 0, sizeof *r);
    if (sys->n <= MRB_DENSE_LIMIT)
        return modal_dense(sys, nmodes, r, d);
    return mrb_modal_lanczos(sys, nmodes > 0 ? nmodes : MRB_LANCZOS_MODES, 0, r, d);
}
