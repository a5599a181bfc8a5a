/* modal_sparse.c -- the lowest modes of large models by shift-invert Lanczos:
 * ARPACK dsaupd/dseupd in mode 3 (OP = (K - sigma M)^-1 M, B = M) with
 * K - sigma M factorised once by CHOLMOD (simplicial LDL'), a
 * Rayleigh-Ritz step with K and M on the modes found, a Sturm sequence
 * count that proves no eigenvalue below the last mode reported was missed
 * (missed ones are looked for again with the found modes deflated), and
 * the residuals K phi - lambda M phi.  doc/theory.md (Sparse modal
 * analysis) states the rules. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "solve/dense.h"
#include "solve/modal.h"

#include <cholmod.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ARPACK and BLAS (Fortran: the lengths of the strings come last) */
extern void dsaupd_(int *ido, const char *bmat, const int *n, const char *which, const int *nev,
                    const double *tol, double *resid, const int *ncv, double *v, const int *ldv, int *iparam,
                    int *ipntr, double *workd, double *workl, const int *lworkl, int *info, size_t lbmat,
                    size_t lwhich);
extern void dseupd_(const int *rvec, const char *howmny, int *select, double *d, double *z, const int *ldz,
                    const double *sigma, const char *bmat, const int *n, const char *which, const int *nev,
                    const double *tol, double *resid, const int *ncv, double *v, const int *ldv, int *iparam,
                    int *ipntr, double *workd, double *workl, const int *lworkl, int *info, size_t lhowmny,
                    size_t lbmat, size_t lwhich);
extern void dgemv_(const char *trans, const int *m, const int *n, const double *alpha, const double *a,
                   const int *lda, const double *x, const int *incx, const double *beta, double *y,
                   const int *incy, size_t ltrans);
extern void dgemm_(const char *ta, const char *tb, const int *m, const int *n, const int *k, const double *alpha,
                   const double *a, const int *lda, const double *b, const int *ldb, const double *beta, double *c,
                   const int *ldc, size_t lta, size_t ltb);

enum {
    EXTRA = 6,          /* modes computed beyond those asked for: the gap above them for the Sturm check */
    MAX_ROUNDS = 8,     /* ARPACK runs in all, the first one included */
    MAXIT = 40          /* implicit restarts of the first run; doubled with ncv on a retry, twice at most */
};
#define ARPACK_TOL 1e-13        /* relative accuracy of the Ritz values of OP */
#define CLUSTER_REL 1e-10       /* eigenvalues closer than this (relative, + tau) are one cluster */
#define RESID_FAIL 1e-8         /* backward error above which the modes are refused */
/* The supernodal LL' is used for the tests of positive definiteness and the
 * shift's factor when the factorisation's flops are above SUPER_FILL times
 * the factor's entries (about its mean column count).  Measured on 2
 * cores: a 2-D deck of 12000 cabinets (72000 DOFs, 358) 13.0-14.9 s ->
 * 8.9 s; the grid of 100 x 100 (176) the same 3.2 s; the chain of 10^5
 * (3: tiny supernodes) 5.1 s -> 7.1 s, so it stays on LDL'. */
#define SUPER_FILL 50

int mrb_lanczos_drop, mrb_lanczos_supernodal;

/* The solver's state. */
typedef struct lz {
    const mrb_system *sys;
    cholmod_common *cc;
    long n;
    int in;                     /* n as ARPACK's and BLAS's int */
    double scale;               /* max_i K_ii / M_ii */
    double sigma;
    cholmod_sparse *A;          /* P (K - s M) P' on the pattern of P (K + M) P' */
    SuiteSparse_long *mapK, *mapM;  /* where K's and M's entries sit in A */
    SuiteSparse_long *perm;     /* P: row i of A is DOF perm[i] */
    cholmod_factor *Lsym;       /* symbolic LDL' of A in its own (natural) order */
    cholmod_factor *Lsup;       /* symbolic supernodal LL' of A, in the same order (postordered);
                                   NULL when the factor is too sparse for it to pay (SUPER_FILL) */
    cholmod_factor *Ls, *Lc;    /* K - sigma M (LDL' or supernodal LL'); K - s M for the Sturm counts */
    cholmod_factor *Lp;         /* K - s M by supernodal LL': is it positive definite? */
    cholmod_dense *B, *X, *Y, *E;
    double *w0;                 /* n: the right-hand side before P */
    double *phi, *lam;          /* the modes found: n x p, M-orthonormal, lam ascending after ritz() */
    int p, cap;
    double *w1, *w2, *c;        /* n, n and cap of workspace */
    long nsolve;
    int nfact;
} lz;

/* A = P (K - s M) P'. */
static void shifted(lz *z, double s)
{
    const cholmod_sparse *K = z->sys->K, *M = z->sys->M;
    const double *kx = K->x, *mx = M->x;
    double *ax = z->A->x;
    memset(ax, 0, (size_t)((SuiteSparse_long *)z->A->p)[z->n] * sizeof *ax);
    for (SuiteSparse_long k = 0; k < ((SuiteSparse_long *)K->p)[z->n]; k++)
        ax[z->mapK[k]] += kx[k];
    for (SuiteSparse_long k = 0; k < ((SuiteSparse_long *)M->p)[z->n]; k++)
        ax[z->mapM[k]] -= s * mx[k];
}

/* *L a fresh copy of symbolic factor S unless it is already of S's kind
 * (a factor moved between the slots by raise_shift may be of the other). */
static cholmod_factor *kind_of(lz *z, cholmod_factor **L, const cholmod_factor *S)
{
    if (*L && (*L)->is_super != S->is_super)
        cholmod_l_free_factor(L, z->cc);
    if (!*L)
        *L = cholmod_l_copy_factor((cholmod_factor *)S, z->cc);
    return *L;
}

/* Factorise K - s M into *L (LDL', copied from the symbolic analysis on
 * first use); *neg is the number of negative entries of D, which by
 * Sylvester's law of inertia is the number of eigenvalues below s.
 * Returns 0, 1 for a zero pivot (the count is then unreliable), -1 on a
 * CHOLMOD failure. */
static int factor_at(lz *z, double s, cholmod_factor **L, long *neg)
{
    cholmod_common *cc = z->cc;
    shifted(z, s);
    kind_of(z, L, z->Lsym);
    if (!*L || !cholmod_l_factorize(z->A, *L, cc) || cc->status < 0 || (*L)->is_super || (*L)->is_ll)
        return -1;
    z->nfact++;
    const SuiteSparse_long *Lp = (*L)->p;
    const double *Lx = (*L)->x;
    long c = 0;
    int zero = cc->status == CHOLMOD_NOT_POSDEF;
    for (long j = 0; j < z->n; j++) {
        double dj = Lx[Lp[j]];                  /* D(j,j) leads column j of a simplicial LDL' */
        c += dj < 0;
        zero |= !(dj != 0) || !isfinite(dj);
    }
    *neg = c;
    return zero ? 1 : 0;
}

/* Factorise K - s M by supernodal LL' (BLAS on dense blocks, several times
 * faster than the LDL' of factor_at once the factor fills in, as on a
 * lattice) into *L: 0 when it is positive definite, 1 when not (then *L
 * is unusable), -1 on a CHOLMOD failure.  Only a test of "no eigenvalue
 * at or below s" and a factor to solve with: no inertia. */
static int factor_pd(lz *z, double s, cholmod_factor **L)
{
    cholmod_common *cc = z->cc;
    if (!z->Lsup) {                             /* a sparse factor: LDL' as always */
        long neg;
        int rc = factor_at(z, s, L, &neg);
        return rc < 0 ? -1 : rc == 0 && neg == 0 ? 0 : 1;
    }
    shifted(z, s);
    if (!kind_of(z, L, z->Lsup))
        return -1;
    int quick = cc->quick_return_if_not_posdef;
    cc->quick_return_if_not_posdef = 1;
    int ok = cholmod_l_factorize(z->A, *L, cc);
    cc->quick_return_if_not_posdef = quick;
    if (!ok || cc->status < 0 || !(*L)->is_super)
        return -1;
    z->nfact++;
    return cc->status == CHOLMOD_NOT_POSDEF ? 1 : 0;
}

/* The number of eigenvalues below s (a zero pivot moves s by a hair). */
static long count_below(lz *z, double s)
{
    for (int t = 0; t < 4; t++) {
        long neg;
        int rc = factor_at(z, s, &z->Lc, &neg);
        if (rc < 0)
            return -1;
        if (rc == 0)
            return neg;
        s += 1e-9 * (fabs(s) + DBL_EPSILON * z->scale);
    }
    return -1;
}

/* v -= Phi (Phi^T Mv): the M-orthogonal projection away from the modes found. */
static void project(lz *z, double *v, const double *Mv)
{
    if (!z->p)
        return;
    const int inc = 1;
    const double one = 1, zero = 0, mone = -1;
    dgemv_("T", &z->in, &z->p, &one, z->phi, &z->in, Mv, &inc, &zero, z->c, &inc, 1);
    dgemv_("N", &z->in, &z->p, &mone, z->phi, &z->in, z->c, &inc, &one, v, &inc, 1);
}

/* y = P (K - sigma M)^-1 M P x, P = I - Phi Phi^T M (P = I before any mode
 * is found); Bx is M x when ARPACK has it, else NULL. */
static int op(lz *z, const double *x, const double *Bx, double *y)
{
    size_t bytes = (size_t)z->n * sizeof *y;
    double *b = z->w0, *pb = z->B->x;
    const cholmod_sparse *M = z->sys->M;
    if (z->p) {
        if (!Bx) {
            mrb_sym_mult(M, x, z->w1);
            Bx = z->w1;
        }
        memcpy(z->w2, x, bytes);
        project(z, z->w2, Bx);
        mrb_sym_mult(M, z->w2, b);
    } else if (Bx)
        b = (double *)Bx;
    else
        mrb_sym_mult(M, x, b);
    const SuiteSparse_long *perm = z->perm;
    for (long i = 0; i < z->n; i++)
        pb[i] = b[perm[i]];
    if (!cholmod_l_solve2(CHOLMOD_A, z->Ls, z->B, NULL, &z->X, NULL, &z->Y, &z->E, z->cc))
        return -1;
    z->nsolve++;
    const double *px = z->X->x;
    for (long i = 0; i < z->n; i++)
        y[perm[i]] = px[i];
    if (z->p) {
        mrb_sym_mult(M, y, z->w1);
        project(z, y, z->w1);
    }
    return 0;
}

/* Room for k more modes. */
static int grow(lz *z, int k)
{
    if (z->p + k <= z->cap)
        return 0;
    int cap = z->p + k + EXTRA;
    double *phi = mrb_big_alloc((size_t)z->n * (size_t)cap * sizeof *phi);
    if (!phi)
        return -1;
    if (z->p)
        memcpy(phi, z->phi, (size_t)z->n * (size_t)z->p * sizeof *phi);
    free(z->phi);
    z->phi = phi;
    double *lam = realloc(z->lam, (size_t)cap * sizeof *lam), *c = lam ? realloc(z->c, (size_t)cap * sizeof *c) : NULL;
    if (lam)
        z->lam = lam;
    if (c)
        z->c = c;
    if (!lam || !c)
        return -1;
    z->cap = cap;
    return 0;
}

/* Append v as a mode after M-orthogonalising it against those found (twice,
 * classical Gram-Schmidt); a v that lies in their span is dropped. */
static void append(lz *z, const double *v, double lam)
{
    long n = z->n;
    double *u = z->phi + (size_t)z->p * (size_t)n;
    memcpy(u, v, (size_t)n * sizeof *u);
    double before = 0, after = 0;
    for (int pass = 0; pass < 3; pass++) {
        mrb_sym_mult(z->sys->M, u, z->w1);
        double s = 0;
        for (long i = 0; i < n; i++)
            s += u[i] * z->w1[i];
        if (pass == 0)
            before = s;
        else
            after = s;
        if (pass < 2)
            project(z, u, z->w1);
    }
    if (!(after > 1e-12 * before) || !(after > 0))
        return;
    double f = 1 / sqrt(after);
    for (long i = 0; i < n; i++)
        u[i] *= f;
    z->lam[z->p++] = lam;
}

/* One ARPACK run for the nev modes of lowest omega^2 that are M-orthogonal to
 * those found, from a fixed pseudo-random start.  Appends what converged.
 * Returns the number of modes added, -1 on a failure (reported). */
static int arpack_round(lz *z, int nev, int ncv, int maxit, int first, mrb_diag *d)
{
    long n = z->n;
    int lworkl = ncv * (ncv + 8), added = -1;
    double *resid = malloc((size_t)n * sizeof *resid), *v = mrb_big_alloc((size_t)n * (size_t)ncv * sizeof *v);
    double *workd = malloc(3 * (size_t)n * sizeof *workd), *workl = malloc((size_t)lworkl * sizeof *workl);
    double *dv = malloc((size_t)ncv * sizeof *dv);
    int *select = malloc((size_t)ncv * sizeof *select);
    if (!resid || !v || !workd || !workl || !dv || !select || grow(z, nev)) {
        mrb_error(d, mrb_noloc, "modal: out of memory for the Lanczos vectors (%ld DOFs x %d)", n, ncv);
        goto done;
    }
    unsigned long long seed = 0x9e3779b97f4a7c15ULL + (unsigned long long)z->p;
    for (long i = 0; i < n; i++) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        resid[i] = (double)(seed >> 11) / 9007199254740992.0 - 0.5;
    }
    mrb_sym_mult(z->sys->M, resid, z->w1);
    project(z, resid, z->w1);
    int iparam[11] = {0}, ipntr[11] = {0}, ido = 0, info = 1;
    iparam[0] = 1;                      /* exact shifts */
    iparam[2] = maxit;
    iparam[3] = 1;
    iparam[6] = 3;                      /* shift-invert, B = M */
    const double tol = ARPACK_TOL;
    for (;;) {
        dsaupd_(&ido, "G", &z->in, "LM", &nev, &tol, resid, &ncv, v, &z->in, iparam, ipntr, workd, workl, &lworkl,
                &info, 1, 2);
        if (ido == -1 || ido == 1) {
            if (op(z, workd + ipntr[0] - 1, ido == 1 ? workd + ipntr[2] - 1 : NULL, workd + ipntr[1] - 1)) {
                mrb_error(d, mrb_noloc, "modal: CHOLMOD solve failed (status %d)", z->cc->status);
                goto done;
            }
        } else if (ido == 2)
            mrb_sym_mult(z->sys->M, workd + ipntr[0] - 1, workd + ipntr[1] - 1);
        else
            break;
    }
    if (info < 0) {
        mrb_error(d, mrb_noloc, "modal: ARPACK dsaupd failed (info %d)", info);
        goto done;
    }
    added = 0;
    if (iparam[4] < 1)
        goto done;                      /* nothing converged: the caller retries */
    const int rvec = 1;
    int ierr = 0;
    dseupd_(&rvec, "A", select, dv, v, &z->in, &z->sigma, "G", &z->in, "LM", &nev, &tol, resid, &ncv, v, &z->in,
            iparam, ipntr, workd, workl, &lworkl, &ierr, 1, 1, 2);
    if (ierr < 0) {
        mrb_error(d, mrb_noloc, "modal: ARPACK dseupd failed (info %d)", ierr);
        added = -1;
        goto done;
    }
    int nconv = iparam[4] < nev ? iparam[4] : nev;
    for (int k = 0; k < nconv; k++) {
        int drop = abs(mrb_lanczos_drop);
        if (drop && ((first && k % drop == drop - 1) || (!first && mrb_lanczos_drop < 0)))
            continue;                   /* a test's stand-in for a mode ARPACK missed */
        int p0 = z->p;
        append(z, v + (size_t)k * (size_t)n, dv[k]);
        added += z->p - p0;
    }
done:
    free(resid);
    free(v);
    free(workd);
    free(workl);
    free(dv);
    free(select);
    return added;
}

/* Rayleigh-Ritz with K and M on the span of the modes found: they become
 * its Ritz vectors, M-orthonormal, lam their Rayleigh quotients, ascending. */
static int ritz(lz *z)
{
    int p = z->p;
    long n = z->n;
    if (!p)
        return 0;
    double *Kp = malloc((size_t)p * (size_t)p * sizeof *Kp), *Mp = malloc((size_t)p * (size_t)p * sizeof *Mp);
    double *w = malloc((size_t)p * sizeof *w);
    const int bs = 512;
    double *blk = malloc((size_t)bs * (size_t)p * sizeof *blk);
    int rc = -1;
    if (!Kp || !Mp || !w || !blk)
        goto done;
    const int inc = 1;
    const double one = 1, zero = 0;
    for (int j = 0; j < p; j++) {
        const double *u = z->phi + (size_t)j * (size_t)n;
        mrb_sym_mult(z->sys->K, u, z->w1);
        dgemv_("T", &z->in, &p, &one, z->phi, &z->in, z->w1, &inc, &zero, Kp + (size_t)j * p, &inc, 1);
        mrb_sym_mult(z->sys->M, u, z->w1);
        dgemv_("T", &z->in, &p, &one, z->phi, &z->in, z->w1, &inc, &zero, Mp + (size_t)j * p, &inc, 1);
    }
    for (int j = 0; j < p; j++)
        for (int i = 0; i < j; i++) {
            double k = (Kp[i + (size_t)j * p] + Kp[j + (size_t)i * p]) / 2;
            double m = (Mp[i + (size_t)j * p] + Mp[j + (size_t)i * p]) / 2;
            Kp[i + (size_t)j * p] = Kp[j + (size_t)i * p] = k;
            Mp[i + (size_t)j * p] = Mp[j + (size_t)i * p] = m;
        }
    if (mrb_dense_geneig(p, Kp, Mp, w))
        goto done;
    /* Phi <- Phi V, a block of rows at a time */
    for (long i0 = 0; i0 < n; i0 += bs) {
        int m = n - i0 < bs ? (int)(n - i0) : bs;
        dgemm_("N", "N", &m, &p, &p, &one, z->phi + i0, &z->in, Kp, &p, &zero, blk, &m, 1, 1);
        for (int j = 0; j < p; j++)
            memcpy(z->phi + (size_t)j * (size_t)n + (size_t)i0, blk + (size_t)j * (size_t)m, (size_t)m * sizeof *blk);
    }
    memcpy(z->lam, w, (size_t)p * sizeof *w);
    rc = 0;
done:
    free(Kp);
    free(Mp);
    free(w);
    free(blk);
    return rc;
}

/* The backward error of mode k: ||K phi - lam M phi|| / || |K| |phi| + |lam| |M| |phi| ||,
 * the relative change of K and M that makes it exact (the size of the
 * roundoff in K phi itself when the mode is as accurate as it can be). */
static double residual(lz *z, int k, double *w3, double *w4)
{
    long n = z->n;
    const double *u = z->phi + (size_t)k * (size_t)n;
    double lam = z->lam[k], rr = 0, aa = 0;
    mrb_sym_mult_abs(z->sys->K, u, z->w1, z->w2);
    mrb_sym_mult_abs(z->sys->M, u, w3, w4);
    for (long i = 0; i < n; i++) {
        double t = z->w1[i] - lam * w3[i], a = z->w2[i] + fabs(lam) * w4[i];
        rr += t * t;
        aa += a * a;
    }
    return aa > 0 ? sqrt(rr / aa) : 0;
}

static double thr(const lz *z, double lam)
{
    return CLUSTER_REL * fabs(lam) + MRB_RIGID_TOL_SPARSE * z->scale;
}

/* The Sturm check of the lowest nmodes of the p found (p > nmodes is best:
 * the gap above them is known).  Returns 0 when every eigenvalue below the
 * check point was found, or the last mode reported cuts a cluster whose
 * missing members all lie within the cluster's width; >0 the number of
 * eigenvalues missed; -1 for a failed count; -2 when the count is below
 * the number found (some computed modes are not eigenvectors).  *below is
 * the count at the check point and *s the point. */
static long sturm_check(lz *z, int nmodes, long *below, double *s, int *cut, mrb_diag *d)
{
    const double *lam = z->lam;
    int p = z->p, a = nmodes - 1, b = nmodes - 1;
    *cut = 0;
    while (a > 0 && lam[a] - lam[a - 1] <= thr(z, lam[a]))
        a--;
    while (b + 1 < p && lam[b + 1] - lam[b] <= thr(z, lam[b + 1]))
        b++;
    *s = b + 1 < p ? (lam[b] + lam[b + 1]) / 2 : lam[b] + 2 * thr(z, lam[b]);
    long c = count_below(z, *s);
    *below = c;
    if (c < 0) {
        mrb_error(d, mrb_noloc, "modal: the Sturm sequence check failed: CHOLMOD could not factorise K - s M "
                  "at s = %g (status %d)", *s, z->cc->status);
        return -1;
    }
    if (c == b + 1)
        return 0;
    if (c < b + 1)
        return -2;
    /* more eigenvalues than found below s: are they all members of the last
       cluster (an eigenvalue of high multiplicity cut by nmodes)? */
    double lo = lam[a] - thr(z, lam[a]), hi = lam[b] + thr(z, lam[b]);
    long clo = count_below(z, lo), chi = hi < *s ? count_below(z, hi) : c;
    if (clo == a && chi == c) {
        *cut = (int)(chi - clo);
        return 0;
    }
    return c - (b + 1);
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* The scale of omega^2: max_i K_ii / M_ii; 0 when M has a diagonal entry <= 0. */
static double omega2_scale(const mrb_system *sys)
{
    long n = sys->n;
    const SuiteSparse_long *Kp = sys->K->p, *Ki = sys->K->i, *Mp = sys->M->p, *Mi = sys->M->i;
    const double *Kx = sys->K->x, *Mx = sys->M->x;
    double scale = 0;
    for (long j = 0; j < n; j++) {
        double kj = 0, mj = 0;
        for (SuiteSparse_long k = Kp[j]; k < Kp[j + 1]; k++)
            if (Ki[k] == j)
                kj = Kx[k];
        for (SuiteSparse_long k = Mp[j]; k < Mp[j + 1]; k++)
            if (Mi[k] == j)
                mj = Mx[k];
        if (!(mj > 0))
            return 0;
        scale = fmax(scale, kj / mj);
    }
    return scale > 0 ? scale : 1;       /* no stiffness at all: every mode is rigid */
}

/* The pattern A = P (K + M) P', upper, with P the fill-reducing order of
 * CHOLMOD's analysis of K + M, the maps of K's and M's entries into it,
 * and A's symbolic factor in A's own order.  Every factorisation then
 * takes A as it stands, where with the order kept in the factor each one
 * would first permute K - s M (two transposes of the whole matrix). */
static int permuted_pattern(lz *z)
{
    cholmod_common *cc = z->cc;
    long n = z->n;
    cholmod_sparse *A0 = mrb_sym_add(z->sys->K, z->sys->M, 1, 1, cc), *T = NULL;
    cholmod_factor *L0 = A0 ? cholmod_l_analyze(A0, cc) : NULL;
    SuiteSparse_long *at = NULL;
    int rc = -1;
    if (!L0)
        goto done;
    z->perm = malloc((size_t)n * sizeof *z->perm);
    SuiteSparse_long nz = ((SuiteSparse_long *)A0->p)[n];
    at = malloc((size_t)(nz > 0 ? nz : 1) * sizeof *at);
    if (!z->perm || !at)
        goto done;
    memcpy(z->perm, L0->Perm, (size_t)n * sizeof *z->perm);
    double *x0 = A0->x;
    for (SuiteSparse_long k = 0; k < nz; k++)
        x0[k] = (double)k;                     /* each entry carries its position through P */
    T = cholmod_l_ptranspose(A0, 1, z->perm, NULL, 0, cc);     /* tril (P A0 P') */
    z->A = T ? cholmod_l_transpose(T, 1, cc) : NULL;          /* triu */
    if (!z->A || ((SuiteSparse_long *)z->A->p)[n] != nz)
        goto done;
    const double *x = z->A->x;
    for (SuiteSparse_long q = 0; q < nz; q++)
        at[(SuiteSparse_long)x[q]] = q;
    z->mapK = mrb_pattern_map(z->sys->K, A0);
    z->mapM = mrb_pattern_map(z->sys->M, A0);
    if (!z->mapK || !z->mapM)
        goto done;
    for (SuiteSparse_long k = 0; k < ((SuiteSparse_long *)z->sys->K->p)[n]; k++)
        z->mapK[k] = at[z->mapK[k]];
    for (SuiteSparse_long k = 0; k < ((SuiteSparse_long *)z->sys->M->p)[n]; k++)
        z->mapM[k] = at[z->mapM[k]];
    int nmethods = cc->nmethods, ordering = cc->method[0].ordering, postorder = cc->postorder;
    cc->nmethods = 1;
    cc->method[0].ordering = CHOLMOD_NATURAL;
    cc->postorder = 0;
    z->Lsym = cholmod_l_analyze(z->A, cc);
    int super = cc->supernodal, dense = z->Lsym && cc->fl > SUPER_FILL * cc->lnz;
    cc->supernodal = CHOLMOD_SUPERNODAL;
    cc->postorder = 1;                         /* larger supernodes: the factor carries the postorder */
    z->Lsup = dense ? cholmod_l_analyze(z->A, cc) : NULL;
    mrb_lanczos_supernodal = dense;
    cc->supernodal = super;
    cc->nmethods = nmethods;
    cc->method[0].ordering = ordering;
    cc->postorder = postorder;
    rc = z->Lsym && z->Lsym->ordering == CHOLMOD_NATURAL && (!dense || (z->Lsup && z->Lsup->is_super)) ? 0 : -1;
done:
    cholmod_l_free_sparse(&A0, cc);
    cholmod_l_free_sparse(&T, cc);
    cholmod_l_free_factor(&L0, cc);
    free(at);
    return rc;
}

/* Set up the solver: the scale, the shift and the factor of K - sigma M.
 * A default shift that turns out not to leave K - sigma M positive
 * definite (roundoff in a singular K) moves down 100 times, at most 3
 * times; a shift given by the caller is refused instead. */
static int setup(lz *z, const mrb_system *sys, double shift, mrb_diag *d)
{
    long n = sys->n;
    z->sys = sys;
    z->cc = sys->cc;
    z->n = n;
    z->in = (int)n;
    z->scale = omega2_scale(sys);
    if (!(z->scale > 0)) {
        mrb_error(d, mrb_noloc, "modal: the mass matrix is not positive definite (a zero diagonal entry)");
        return -1;
    }
    cholmod_common *cc = z->cc;
    z->B = cholmod_l_zeros((size_t)n, 1, CHOLMOD_REAL, cc);
    z->w0 = malloc((size_t)n * sizeof *z->w0);
    z->w1 = malloc((size_t)n * sizeof *z->w1);
    z->w2 = malloc((size_t)n * sizeof *z->w2);
    if (permuted_pattern(z) || !z->B || !z->w0 || !z->w1 || !z->w2) {
        mrb_error(d, mrb_noloc, "modal: out of memory for the sparse eigensolver (%ld DOFs)", n);
        return -1;
    }
    /* the default sigma = -tau: below zero by the rigid-body tolerance, so
       that K - sigma M is positive definite although rigid-body modes make
       K singular, and no farther, so that 1 / (lambda - sigma) keeps the
       lowest eigenvalues of a long chain (1e-9 of the largest, or less)
       as far apart as their ratios */
    double tau = MRB_RIGID_TOL_SPARSE * z->scale;
    z->sigma = shift != 0 ? shift : -tau;
    for (int t = 0;; t++) {
        long neg = 0;
        int rc = factor_pd(z, z->sigma, &z->Ls);
        if (rc < 0) {
            mrb_error(d, mrb_noloc, "modal: CHOLMOD could not factorise K - sigma M (status %d)", cc->status);
            return -1;
        }
        if (rc == 0)
            return 0;
        if (shift != 0 || t == 3) {
            rc = factor_at(z, z->sigma, &z->Lc, &neg);      /* how many below it, for the message */
            if (rc < 0) {
                mrb_error(d, mrb_noloc, "modal: CHOLMOD could not factorise K - sigma M (status %d)", cc->status);
                return -1;
            }
            mrb_error(d, mrb_noloc, "modal: K - sigma M is not positive definite at the shift sigma = %g "
                      "(%ld eigenvalue%s below it%s): the shift must lie below the lowest eigenvalue", z->sigma,
                      neg, neg == 1 ? "" : "s", rc > 0 ? ", or one at it" : "");
            return -1;
        }
        z->sigma *= 100;
    }
}

/* b rigid-body modes by block inverse iteration X <- (K - sigma M)^-1 M X
 * with a Rayleigh-Ritz step each time.  With the default shift a rigid
 * mode's 1 / (0 - sigma) is at least twice the elastic ones' (their
 * omega^2 is above tau = -sigma), so the elastic part of X shrinks by that
 * factor or more per step however many rigid modes there are, where
 * single-vector Lanczos must resolve a cluster as wide as the roundoff.
 * Done when every column's backward error is at roundoff (1e-13), or has
 * stopped falling below 1e-11.  Appends the modes when done; returns the
 * number added (0 when it did not converge), -1 when out of memory. */
static int rigid_block(lz *z, int b)
{
    long n = z->n;
    double *w3 = malloc((size_t)n * sizeof *w3), *w4 = malloc((size_t)n * sizeof *w4);
    if (z->p || grow(z, b) || !w3 || !w4) {
        free(w3);
        free(w4);
        return -1;
    }
    double *X = z->phi;
    unsigned long long seed = 0x2545f4914f6cdd1dULL;
    for (size_t i = 0; i < (size_t)n * (size_t)b; i++) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        X[i] = (double)(seed >> 11) / 9007199254740992.0 - 0.5;
    }
    int done = 0;
    double last = INFINITY;
    for (int it = 0; it < 40 && !done; it++) {
        z->p = 0;                       /* op() projects against the modes before X: none */
        for (int j = 0; j < b; j++)
            if (op(z, X + (size_t)j * (size_t)n, NULL, X + (size_t)j * (size_t)n))
                break;
        z->p = b;
        if (ritz(z))
            break;
        double worst = 0;
        for (int j = 0; j < b; j++)
            worst = fmax(worst, residual(z, j, w3, w4));
        done = worst <= 1e-13 || (worst <= 1e-11 && worst > 0.5 * last);
        last = worst;
    }
    free(w3);
    free(w4);
    if (!done)
        z->p = 0;
    return z->p;
}

/* Six steps of inverse iteration on x outside the modes found; returns
 * the Rayleigh quotient, an upper bound on the lowest eigenvalue left,
 * close to it or (when the bottom of the spectrum is a cluster narrow
 * beside lambda - sigma) somewhere in the cluster. */
static double inverse_iteration(lz *z, double *x)
{
    long n = z->n;
    double q = NAN;
    for (int it = 0; it < 6; it++) {
        if (op(z, x, NULL, x))
            return NAN;
        mrb_sym_mult(z->sys->K, x, z->w1);
        double kk = 0, mm = 0;
        for (long i = 0; i < n; i++)
            kk += x[i] * z->w1[i];
        mrb_sym_mult(z->sys->M, x, z->w1);
        for (long i = 0; i < n; i++)
            mm += x[i] * z->w1[i];
        q = kk / mm;
        double f = 1 / sqrt(mm);
        for (long i = 0; i < n; i++)
            x[i] *= f;
    }
    return q;
}

/* The number of eigenvalues below s where it is most likely none: a
 * supernodal LL' that succeeds says so at its price, else count_below. */
static long count_below_maybe_none(lz *z, double s)
{
    if (!z->Lsup)
        return count_below(z, s);
    int rc = factor_pd(z, s, &z->Lp);
    if (rc < 0)
        return -1;
    return rc == 0 ? 0 : count_below(z, s);
}

/* Move the default shift up to the lowest elastic eigenvalues, until the
 * want lowest of them are spread out once inverted.  A shift near zero
 * leaves a spectrum whose bottom is a narrow cluster (a chain with a
 * ground mount on every body: at 10^4 bodies, 20 modes within 2e-5) just
 * as narrow, 1 / (lambda - sigma), and Lanczos crawls.  Each step takes
 * the estimate q of inverse_iteration(): when fewer than want eigenvalues
 * (besides the p rigid ones found) lie below sigma + 3 (q - sigma), they
 * spread over a factor of 3 or more once inverted, and sigma stays;
 * otherwise sigma moves 99 % of the way to q, or 90 % or 50 % when the
 * inertia of K - sigma M shows more than the p rigid modes below it (q is
 * an upper bound, and may lie inside the cluster).  At most 8 steps. */
static int raise_shift(lz *z, int want)
{
    static const double frac[3] = {0.99, 0.9, 0.5};
    long n = z->n;
    double *x = malloc((size_t)n * sizeof *x);
    if (!x)
        return -1;
    unsigned long long seed = 0x853c49e6748fea9bULL;
    for (long i = 0; i < n; i++) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        x[i] = (double)(seed >> 11) / 9007199254740992.0 - 0.5;
    }
    mrb_sym_mult(z->sys->M, x, z->w1);
    project(z, x, z->w1);
    int rc = 0;
    for (int step = 0; step < 8; step++) {
        double q = inverse_iteration(z, x), s0 = z->sigma, dist = q - s0;
        if (!(dist > 0))
            break;
        long c = count_below(z, s0 + 3 * dist);
        if (c < 0) {
            rc = -1;
            break;
        }
        if (c - z->p < want)
            break;
        int moved = 0;
        for (int t = 0; t < 3 && !moved; t++) {
            /* no rigid modes: the trial need only be positive definite, and
               a supernodal LL' is the faster factor to solve with */
            long neg = 0;
            cholmod_factor **trial = z->p ? &z->Lc : &z->Lp;
            int f = z->p ? factor_at(z, s0 + frac[t] * dist, trial, &neg) : factor_pd(z, s0 + frac[t] * dist, trial);
            if (f < 0) {
                rc = -1;
                break;
            }
            if (f == 0 && neg == z->p) {
                cholmod_factor *L = z->Ls;     /* the trial factor becomes the shift's */
                z->Ls = *trial;
                *trial = L;
                z->sigma = s0 + frac[t] * dist;
                moved = 1;
            }
        }
        if (!moved)
            break;
    }
    free(x);
    cholmod_l_free_factor(&z->Lp, z->cc);     /* a trial's, or the old shift's */
    return rc;
}

int mrb_modal_lanczos(const mrb_system *sys, int nmodes, double shift, mrb_modal *r, mrb_diag *d)
{
    memset(r, 0, sizeof *r);
    long n = sys->n;
    if (nmodes < 1 || nmodes >= n - 1) {
        mrb_error(d, mrb_noloc, "modal: the sparse eigensolver computes from 1 to %ld modes of this model of %ld "
                  "DOFs, not %d", n - 2, n, nmodes);
        return -1;
    }
    if (n > INT_MAX / (2 * (nmodes + EXTRA) + 1)) {
        mrb_error(d, mrb_noloc, "modal: %d modes of %ld DOFs are more than ARPACK's 32-bit indices can hold; "
                  "ask for fewer modes", nmodes, n);
        return -1;
    }
    double t0 = now();
    lz z = {0};
    cholmod_common *cc = sys->cc;
    int save_super = cc->supernodal, save_ll = cc->final_ll;
    cc->supernodal = CHOLMOD_SIMPLICIAL;   /* LDL', whose D gives the inertia */
    cc->final_ll = 0;
    int status = -1, rounds = 0, cut = 0;
    long below = 0, missed = 0;
    double s = 0;
    if (setup(&z, sys, shift, d))
        goto done;
    int want = nmodes + EXTRA;
    if (grow(&z, want)) {
        mrb_error(d, mrb_noloc, "modal: out of memory for %d modes of %ld DOFs", want, n);
        goto done;
    }
    /* the rigid-body modes first, when the model has any */
    long nrig = count_below_maybe_none(&z, MRB_RIGID_TOL_SPARSE * z.scale);
    cholmod_l_free_factor(&z.Lp, cc);
    if (nrig > 0 && rigid_block(&z, nrig < want ? (int)nrig : want) < 0) {
        mrb_error(d, mrb_noloc, "modal: out of memory for %ld rigid-body modes of %ld DOFs", nrig, n);
        goto done;
    }
    /* then, with the rigid-body modes all found (or none), the default
       shift moves up to just below the elastic ones */
    if (shift == 0 && z.p == (nrig > 0 ? nrig : 0) && raise_shift(&z, want)) {
        mrb_error(d, mrb_noloc, "modal: CHOLMOD could not factorise K - sigma M (status %d)", cc->status);
        goto done;
    }
    int boost = 0, maxit = MAXIT, ok = 0, checked = -1;
    for (;;) {
        if (z.p >= nmodes && z.p != checked) {
            checked = z.p;
            long rc = sturm_check(&z, nmodes, &below, &s, &cut, d);
            if (rc == -1)
                goto done;
            if (rc == -2) {
                mrb_error(d, mrb_noloc, "modal: the Sturm sequence count finds %ld eigenvalues below %g, fewer than "
                          "the %d modes computed there: the sparse eigensolver's modes are not trustworthy", below, s,
                          z.p);
                goto done;
            }
            if (rc == 0) {
                ok = 1;
                break;
            }
            missed = rc;
            want = z.p + (int)rc + EXTRA;
        }
        int nev = want - z.p;
        long room = n - z.p;                 /* the dimension left outside the modes found */
        if (nev > room - 2)
            nev = (int)(room - 2);
        if (nev < 1 || rounds == MAX_ROUNDS)
            break;
        /* ncv: ARPACK's advice of twice the modes wanted, and at least 16 more
           so that clusters as large as 6 fit with room to spare */
        long ncv = 2L * nev + 1 > nev + 16 ? 2L * nev + 1 : nev + 16;
        ncv <<= boost;
        if (ncv > room)
            ncv = room;
        rounds++;
        int added = arpack_round(&z, nev, (int)ncv, maxit, rounds == 1, d);
        if (added < 0)
            goto done;
        if (ritz(&z)) {
            mrb_error(d, mrb_noloc, "modal: the Rayleigh-Ritz step failed (LAPACK dsygvd)");
            goto done;
        }
        if (added < nev && boost < 2) {     /* not all converged: more room and more restarts next time */
            boost++;
            maxit *= 2;
        }
    }
    if (!ok) {
        if (z.p < nmodes)
            mrb_error(d, mrb_noloc, "modal: the sparse eigensolver found %d of the %d modes asked for after %d ARPACK "
                      "runs", z.p, nmodes, rounds);
        else
            mrb_error(d, mrb_noloc, "modal: the sparse eigensolver missed %ld eigenvalue%s below %g rad^2/s^2 (the "
                      "Sturm sequence count finds %ld) after %d ARPACK runs; the modes are not reported", missed,
                      missed == 1 ? "" : "s", s, below, rounds);
        goto done;
    }
    double worst = 0, *w3 = malloc((size_t)n * sizeof *w3), *w4 = malloc((size_t)n * sizeof *w4);
    int kworst = 0;
    if (!w3 || !w4) {
        free(w3);
        free(w4);
        mrb_error(d, mrb_noloc, "modal: out of memory for the residuals (%ld DOFs)", n);
        goto done;
    }
    for (int k = 0; k < nmodes; k++) {
        double e = residual(&z, k, w3, w4);
        if (!(e <= worst)) {
            worst = e;
            kworst = k;
        }
    }
    free(w3);
    free(w4);
    if (!(worst <= RESID_FAIL)) {
        mrb_error(d, mrb_noloc, "modal: mode %d of the sparse eigensolver has a backward error ||K phi - lambda M phi|| "
                  "/ || |K| |phi| + lambda |M| |phi| || of %.3g, above %g: it is not an eigenvector", kworst + 1, worst,
                  RESID_FAIL);
        goto done;
    }
    if (cut) {
        double top = z.lam[nmodes - 1] <= MRB_RIGID_TOL_SPARSE * z.scale ? 0 : z.lam[nmodes - 1];
        mrb_note(d, mrb_noloc, "modal: mode %d is one of %d modes at %.6g Hz; the %d reported stop inside that group",
                 nmodes, cut, sqrt(top) / (2 * M_PI), nmodes);
    }
    if (mrb_modal_alloc(r, n, nmodes)) {
        mrb_error(d, mrb_noloc, "modal: out of memory for %d modes of %ld DOFs", nmodes, n);
        goto done;
    }
    int leading = 1;
    for (int k = 0; k < nmodes; k++) {
        double lam = z.lam[k];
        if (leading && lam <= MRB_RIGID_TOL_SPARSE * z.scale && mrb_mode_rigid(sys, z.phi + (size_t)k * (size_t)n, z.w1, z.w2)) {
            lam = 0;
            r->nrigid++;
        } else
            leading = 0;
        if (lam < 0)
            lam = 0;
        mrb_modal_store(sys, r, k, lam, z.phi + (size_t)k * (size_t)n, z.w1);
    }
    r->sturm = (int)below;
    r->resid = worst;
    status = 0;
done:
    r->sparse = 1;
    r->rounds = rounds;
    r->shift = z.sigma;
    r->scale = z.scale;
    r->nsolve = z.nsolve;
    r->nfact = z.nfact;
    r->wall = now() - t0;
    cc->supernodal = save_super;
    cc->final_ll = save_ll;
    cholmod_l_free_sparse(&z.A, cc);
    free(z.mapK);
    free(z.mapM);
    free(z.perm);
    cholmod_l_free_factor(&z.Lsym, cc);
    cholmod_l_free_factor(&z.Lsup, cc);
    cholmod_l_free_factor(&z.Ls, cc);
    cholmod_l_free_factor(&z.Lc, cc);
    cholmod_l_free_factor(&z.Lp, cc);
    cholmod_l_free_dense(&z.B, cc);
    cholmod_l_free_dense(&z.X, cc);
    cholmod_l_free_dense(&z.Y, cc);
    cholmod_l_free_dense(&z.E, cc);
    free(z.phi);
    free(z.lam);
    free(z.c);
    free(z.w0);
    free(z.w1);
    free(z.w2);
    return status;
}
