/* sparse.c -- helpers on CHOLMOD's symmetric matrices (upper triangle
 * stored) that every stage uses: products, dense copies and pattern maps. */
#include "config.h"
#include "base/sparse.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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

cholmod_sparse *mrb_sym_add(const cholmod_sparse *A, const cholmod_sparse *B, double a, double b,
                            cholmod_common *cc)
{
    double ca[2] = {a, 0}, cb[2] = {b, 0};
    if (!A->sorted || !A->packed || !B->sorted || !B->packed || A->ncol != B->ncol || A->stype != B->stype)
        return cholmod_l_add((cholmod_sparse *)A, (cholmod_sparse *)B, ca, cb, 1, 1, cc);
    const SuiteSparse_long *ap = A->p, *ai = A->i, *bp = B->p, *bi = B->i;
    const double *ax = A->x, *bx = B->x;
    long n = (long)A->ncol;
    cholmod_sparse *C = cholmod_l_allocate_sparse(A->nrow, A->ncol, (size_t)(ap[n] + bp[n]), 1, 1, A->stype,
                                                  CHOLMOD_REAL, cc);
    if (!C)
        return NULL;
    SuiteSparse_long *cp = C->p, *ci = C->i, q = 0;
    double *cx = C->x;
    for (long j = 0; j < n; j++) {             /* merge the two sorted columns */
        cp[j] = q;
        SuiteSparse_long k = ap[j], l = bp[j];
        while (k < ap[j + 1] || l < bp[j + 1]) {
            SuiteSparse_long r = l == bp[j + 1] || (k < ap[j + 1] && ai[k] < bi[l]) ? ai[k] : bi[l];
            double v = 0;
            if (k < ap[j + 1] && ai[k] == r)
                v += a * ax[k++];
            if (l < bp[j + 1] && bi[l] == r)
                v += b * bx[l++];
            ci[q] = r;
            cx[q++] = v;
        }
    }
    cp[n] = q;
    return C;
}

int mrb_sparse_finite(const cholmod_sparse *A)
{
    if (!A)
        return 1;
    const double *x = A->x;
    long nz = ((const SuiteSparse_long *)A->p)[A->ncol];
    for (long k = 0; k < nz; k++)
        if (!isfinite(x[k]))
            return 0;
    return 1;
}
