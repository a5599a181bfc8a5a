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

void mrb_symv(const cholmod_sparse *A, double alpha, const double *x, double *y)
{
    long n = (long)A->ncol;
    const SuiteSparse_long *p = A->p, *ix = A->i;
    const double *v = A->x;
    for (long j = 0; j < n; j++) {
        double xj = alpha * x[j], s = 0;
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            long r = ix[k];
            y[r] += v[k] * xj;
            if (r != j)
                s += v[k] * x[r];
        }
        y[j] += alpha * s;
    }
}

void mrb_sym_mult_abs(const cholmod_sparse *A, const double *x, double *y, double *ya)
{
    if (!ya) {
        memset(y, 0, A->ncol * sizeof *y);
        mrb_symv(A, 1, x, y);
        return;
    }
    long n = (long)A->ncol;
    const SuiteSparse_long *p = A->p, *i = A->i;
    const double *v = A->x;
    memset(y, 0, (size_t)n * sizeof *y);
    memset(ya, 0, (size_t)n * sizeof *ya);
    for (long j = 0; j < n; j++)
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            long r = i[k];
            y[r] += v[k] * x[j];
            if (r != j)
                y[j] += v[k] * x[r];
            ya[r] += fabs(v[k] * x[j]);
            if (r != j)
                ya[j] += fabs(v[k] * x[r]);
        }
}

void mrb_sym_mult(const cholmod_sparse *A, const double *x, double *y)
{
    mrb_sym_mult_abs(A, x, y, NULL);
}

/* Walk A's entries through P's (both sorted by row): 1 when each is in P,
 * its position there in map[k] unless map is NULL. */
static int pattern_walk(const cholmod_sparse *A, const cholmod_sparse *P, SuiteSparse_long *map)
{
    const SuiteSparse_long *ap = A->p, *ai = A->i, *pp = P->p, *pi = P->i;
    for (long j = 0; j < (long)A->ncol; j++) {
        SuiteSparse_long q = pp[j];
        for (SuiteSparse_long k = ap[j]; k < ap[j + 1]; k++) {
            while (q < pp[j + 1] && pi[q] < ai[k])
                q++;
            if (q == pp[j + 1] || pi[q] != ai[k])
                return 0;
            if (map)
                map[k] = q;
        }
    }
    return 1;
}

SuiteSparse_long *mrb_pattern_map(const cholmod_sparse *A, const cholmod_sparse *P)
{
    SuiteSparse_long *map = malloc(((size_t)((const SuiteSparse_long *)A->p)[A->ncol] + 1) * sizeof *map);
    if (map && !pattern_walk(A, P, map)) {
        free(map);
        return NULL;
    }
    return map;
}

int mrb_pattern_holds(const cholmod_sparse *P, const cholmod_sparse *A)
{
    return P->stype == A->stype && P->ncol == A->ncol && pattern_walk(A, P, NULL);
}

/* The restriction of the union: the columns idx[0..n) of the system
 * (NULL: all n), their rows through pos (system row -> 0..n-1, -1 to leave
 * out; NULL: the same row). */
typedef struct sub_view {
    long n;
    const long *idx, *pos;
} sub_view;

/* The union of the upper triangles of A[0..na) (sorted, each stored as
 * its upper triangle) on the view into P and v, na values an entry; with P
 * NULL only its number of entries.  Returns that number. */
static long merge_upper(const cholmod_sparse *const *A, int na, sub_view w, cholmod_sparse *P, double *v,
                        SuiteSparse_long *head);

/* The union when A[0]'s pattern holds every other A[k]'s (K, C and M of
 * the assembly, which share K's pattern): P is a copy of A[0]'s pattern and
 * v its values side by side, in one pass.  NULL when an A[k] has an entry
 * A[0] has not (v is then freed), or out of memory. */
static cholmod_sparse *superset_union(const cholmod_sparse *const *A, int na, long n, double **vals,
                                      cholmod_common *cc)
{
    const SuiteSparse_long *p0 = A[0]->p, *i0 = A[0]->i;
    const double *x0 = A[0]->x;
    SuiteSparse_long nz = p0[n];
    double *v = calloc((size_t)(nz ? nz : 1) * (size_t)na, sizeof *v);
    if (!v)
        return NULL;
    for (SuiteSparse_long e = 0; e < nz; e++)
        v[(size_t)e * (size_t)na] = x0[e];
    for (int k = 1; k < na; k++) {
        const SuiteSparse_long *pk = A[k]->p, *ik = A[k]->i;
        const double *xk = A[k]->x;
        for (long j = 0; j < n; j++) {
            SuiteSparse_long e = p0[j];
            for (SuiteSparse_long q = pk[j]; q < pk[j + 1]; q++) {
                while (e < p0[j + 1] && i0[e] < ik[q])
                    e++;
                if (e == p0[j + 1] || i0[e] != ik[q]) {
                    free(v);
                    return NULL;
                }
                v[(size_t)e * (size_t)na + (size_t)k] = xk[q];
            }
        }
    }
    cholmod_sparse *P = cholmod_l_allocate_sparse((size_t)n, (size_t)n, (size_t)(nz ? nz : 1), 1, 1, 1,
                                                  CHOLMOD_REAL, cc);
    if (!P) {
        free(v);
        return NULL;
    }
    memcpy(P->p, p0, (size_t)(n + 1) * sizeof *p0);
    memcpy(P->i, i0, (size_t)nz * sizeof *i0);
    memset(P->x, 0, (size_t)(nz ? nz : 1) * sizeof(double));
    *vals = v;
    return P;
}

cholmod_sparse *mrb_pattern_union_sub(const cholmod_sparse *const *Ain, int na, long n, const long *idx,
                                      const long *pos, double **vals, cholmod_common *cc)
{
    long cap = 0;
    sub_view w = {idx ? n : (long)Ain[0]->ncol, idx, idx ? pos : NULL};
    *vals = NULL;
    /* a matrix stored as its lower triangle (the reduced M of a model with
       joints is) is merged as its transpose, the same upper triangle */
    const cholmod_sparse *A[MRB_UNION_MAX];
    cholmod_sparse *own[MRB_UNION_MAX];
    if (na > MRB_UNION_MAX)
        return NULL;
    int bad = 0;
    for (int k = 0; k < na; k++) {
        own[k] = Ain[k]->stype < 0 ? cholmod_l_transpose((cholmod_sparse *)Ain[k], 1, cc) : NULL;
        A[k] = own[k] ? own[k] : Ain[k];
        bad |= (Ain[k]->stype < 0 && !own[k]) || !A[k]->sorted || A[k]->ncol != Ain[0]->ncol;
    }
    cholmod_sparse *P = NULL;
    double *v = NULL;
    SuiteSparse_long *head = bad ? NULL : malloc((size_t)na * sizeof *head);
    if (head && !idx && (P = superset_union(A, na, w.n, &v, cc))) {
        *vals = v;                       /* the assembly's shared pattern: one pass, no merge */
        free(head);
        for (int k = 0; k < na; k++)
            cholmod_l_free_sparse(&own[k], cc);
        return P;
    }
    if (head) {
        cap = merge_upper(A, na, w, NULL, NULL, head);     /* a pass to count: allocate no more */
        P = cholmod_l_allocate_sparse((size_t)w.n, (size_t)w.n, (size_t)(cap ? cap : 1), 1, 1, 1, CHOLMOD_REAL,
                                      cc);
        v = calloc((size_t)(cap ? cap : 1) * (size_t)na, sizeof *v);
    }
    if (P && v && head) {
        merge_upper(A, na, w, P, v, head);
        memset(P->x, 0, (size_t)(cap ? cap : 1) * sizeof(double));
        *vals = v;
    } else {
        cholmod_l_free_sparse(&P, cc);
        free(v);
    }
    free(head);
    for (int k = 0; k < na; k++)
        cholmod_l_free_sparse(&own[k], cc);
    return P;
}

cholmod_sparse *mrb_pattern_union(const cholmod_sparse *const *A, int na, double **vals, cholmod_common *cc)
{
    return mrb_pattern_union_sub(A, na, 0, NULL, NULL, vals, cc);
}

static long merge_upper(const cholmod_sparse *const *A, int na, sub_view w, cholmod_sparse *P, double *v,
                        SuiteSparse_long *head)
{
    SuiteSparse_long *pp = P ? P->p : NULL, *pi = P ? P->i : NULL, e = 0;
    for (long c = 0; c < w.n; c++) {
        long j = w.idx ? w.idx[c] : c;
        if (P)
            pp[c] = e;
        for (int k = 0; k < na; k++)
            head[k] = ((const SuiteSparse_long *)A[k]->p)[j];
        for (;;) {                       /* the least row kept among the heads of column j */
            SuiteSparse_long r = -1;
            for (int k = 0; k < na; k++) {
                const SuiteSparse_long *ik = A[k]->i, end = ((const SuiteSparse_long *)A[k]->p)[j + 1];
                while (w.pos && head[k] < end && w.pos[ik[head[k]]] < 0)
                    head[k]++;           /* rows outside the view */
                if (head[k] < end && (r < 0 || ik[head[k]] < r))
                    r = ik[head[k]];
            }
            if (r < 0)
                break;
            if (P)
                pi[e] = w.pos ? w.pos[r] : r;    /* pos increases with r: the rows stay sorted */
            for (int k = 0; k < na; k++)
                if (head[k] < ((const SuiteSparse_long *)A[k]->p)[j + 1] &&
                    ((const SuiteSparse_long *)A[k]->i)[head[k]] == r) {
                    if (P)
                        v[(size_t)e * (size_t)na + (size_t)k] = ((const double *)A[k]->x)[head[k]];
                    head[k]++;
                }
            e++;
        }
    }
    if (P)
        pp[w.n] = e;
    return e;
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

void mrb_sparse_free_sharing(cholmod_sparse **A, const cholmod_sparse *owner, cholmod_common *cc)
{
    if (*A && owner && *A != owner && (*A)->p == owner->p) {
        (*A)->p = NULL;
        (*A)->i = NULL;
    }
    cholmod_l_free_sparse(A, cc);
}

cholmod_sparse *mrb_sparse_export(const cholmod_sparse *A, int both, cholmod_common *cc)
{
    cholmod_sparse *B = both && A->stype ? cholmod_l_copy((cholmod_sparse *)A, 0, 1, cc)
                                         : cholmod_l_copy_sparse((cholmod_sparse *)A, cc);
    if (B && !cholmod_l_drop(0, B, cc))
        cholmod_l_free_sparse(&B, cc);
    return B;
}
