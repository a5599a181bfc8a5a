/* expint.c -- the exponential integrator's core (see expint.h): the
 * response of x' = A x + b(t), x = (q, v), A = [0 I; -M^-1 K, -M^-1 C],
 * over each piece between two output times or breakpoints as one action
 * of the exponential of an augmented matrix (Al-Mohy and Higham, SIAM J.
 * Sci. Comput. 33 (2011) 488-511, section 2 and algorithm 3.2):
 *
 *   [x; z]' = [A  W; 0  J] [x; z],   b(t0 + tau) = W z(tau),
 *
 * with z_k = ((tau - h/2) / sigma)^k / k!, the load's polynomial on the
 * piece (J: z_k' = z_{k-1} / sigma).  A is applied matrix-free on scaled
 * coordinates (q~ = omega D q, v~ = D v, D = diag(M)^1/2), with M^-1 by
 * its 6 x 6 blocks when it has no others, else by its CHOLMOD factor.
 * doc/theory.md, "The exponential integrator", says why each choice. */
#include "config.h"
#include "solve/expint.h"
#include "base/sparse.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEGMAX 8                         /* the load's polynomials: degree 1, 2, 4 or 8 */
#define PMAX 8                           /* AMH: p_max for m_max = 55 */
#define MMAX 55                          /* AMH: m_max */
#define NTHETA 35

/* theta_m of AMH's table (their Table A.3, unit roundoff 2^-53): the
 * largest ||t A|| for which the Taylor polynomial of degree m has a
 * relative backward error of at most 2^-53. */
static const int theta_m[NTHETA] = {1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15, 16, 17, 18,
                                    19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 35, 40, 45, 50, 55};
static const double theta[NTHETA] = {
    2.29e-16, 2.58e-8, 1.39e-5, 3.40e-4, 2.40e-3, 9.07e-3, 2.38e-2, 5.00e-2, 8.96e-2, 1.44e-1, 2.14e-1, 3.00e-1,
    4.00e-1, 5.14e-1, 6.41e-1, 7.81e-1, 9.31e-1, 1.09, 1.26, 1.44, 1.62, 1.82, 2.01, 2.22, 2.43, 2.64, 2.86,
    3.08, 3.31, 3.54, 4.70, 6.00, 7.20, 8.50, 9.90};

struct mrb_expint {
    mrb_expint_sys s;
    long n;
    cholmod_sparse *P;                   /* the pattern of K + C */
    double *kx, *cx;                     /* K~ = D^-1 K D^-1 / omega, C~ = D^-1 C D^-1 on it */
    long *bp, *bi;                       /* the same by 6 x 6 blocks (NULL: too sparse for them): */
    double *bv;                          /*   block column J holds rows bi[bp[J]..bp[J+1]), K~ then C~, 72 each */
    double *d;                           /* D */
    double omega;
    double *binv;                        /* 36 a block: D M^-1 D, NULL: by the factor */
    cholmod_factor *Lown;
    cholmod_dense *B, *X, *Y, *E;
    double mu;                           /* the shift */
    double dp[PMAX + 2];                 /* ||(A - mu I)^p||_1^(1/p), 0: not yet estimated */
    double *r, *F, *b, *w1, *w2;         /* n; 2n + DEGMAX + 1 each */
    double *G;                           /* DEGMAX + 1 columns of n: the load's polynomial, D^-1 scaled */
    double *fs;                          /* DEGMAX + 1 columns of n: its samples */
    double vinv[4][(DEGMAX + 1) * (DEGMAX + 1)];  /* Vandermonde inverses of the nodes of degree 1, 2, 4, 8 */
    double hc[8];                        /* the last sub-step lengths selected, */
    int mc[8], sc[8], npc[8], nc;        /* their m and s (with a load or without) */
    mrb_expint_info info;
};

/* ---- the operator ----------------------------------------------------------- */

/* y = -(K~ q + C~ v) (n values): the product's inner loop, one pass over
 * the pattern for both matrices */
static void kc_mult(const mrb_expint *e, const double *q, const double *v, double *y)
{
    long n = e->n;
    const SuiteSparse_long *p = e->P->p, *ix = e->P->i;
    const double *kx = e->kx, *cx = e->cx;
    memset(y, 0, (size_t)n * sizeof *y);
    for (long j = 0; j < n; j++) {
        double qj = q[j], vj = v[j], s = 0;
        SuiteSparse_long k = p[j], end = p[j + 1];
        for (; k < end; k++) {
            long i = ix[k];
            y[i] -= kx[k] * qj + cx[k] * vj;
            s += kx[k] * q[i] + cx[k] * v[i];
        }
        if (end > p[j] && ix[end - 1] == j)   /* the diagonal, counted twice */
            s -= kx[end - 1] * qj + cx[end - 1] * vj;
        y[j] -= s;
    }
}

/* kc_mult by 6 x 6 blocks: the diagonal block is stored whole, the others
 * above it once and applied with their transposes */
static void kc_mult_blocks(const mrb_expint *e, const double *q, const double *v, double *y)
{
    long nb = e->n / 6;
    memset(y, 0, (size_t)e->n * sizeof *y);
    for (long J = 0; J < nb; J++) {
        const double *qJ = q + 6 * J, *vJ = v + 6 * J;
        double *yJ = y + 6 * J;
        for (long k = e->bp[J]; k < e->bp[J + 1]; k++) {
            long I = e->bi[k];
            const double *Kb = e->bv + 72 * k, *Cb = Kb + 36, *qI = q + 6 * I, *vI = v + 6 * I;
            double *yI = y + 6 * I;
            for (int r = 0; r < 6; r++) {
                double s = 0;
                for (int c = 0; c < 6; c++)
                    s += Kb[6 * r + c] * qJ[c] + Cb[6 * r + c] * vJ[c];
                yI[r] -= s;
            }
            if (I != J)
                for (int c = 0; c < 6; c++) {
                    double s = 0;
                    for (int r = 0; r < 6; r++)
                        s += Kb[6 * r + c] * qI[r] + Cb[6 * r + c] * vI[r];
                    yJ[c] -= s;
                }
        }
    }
}

/* The blocks of kc_mult_blocks from the pattern, when n is a multiple of 6
 * and the stored entries fill at least half the blocks; 0, or -1 out of
 * memory. */
static int make_blocks(mrb_expint *e)
{
    long n = e->n, nb = n / 6, nblk = 0, *mark;
    const SuiteSparse_long *p = e->P->p, *ix = e->P->i;
    if (n % 6 || !(mark = malloc((size_t)nb * sizeof *mark)))
        return n % 6 ? 0 : -1;
    for (long I = 0; I < nb; I++)
        mark[I] = -1;
    if (!(e->bp = calloc((size_t)nb + 1, sizeof *e->bp))) {
        free(mark);
        return -1;
    }
    for (long J = 0; J < nb; J++) {      /* count the blocks of each block column */
        for (long j = 6 * J; j < 6 * J + 6; j++)
            for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++)
                if (mark[ix[k] / 6] != J) {
                    mark[ix[k] / 6] = J;
                    nblk++;
                }
        e->bp[J + 1] = nblk;
    }
    if ((double)p[n] < 0.5 * 36 * (double)nblk) {
        free(mark);
        free(e->bp);
        e->bp = NULL;
        return 0;
    }
    e->bi = malloc((size_t)nblk * sizeof *e->bi + 1);
    e->bv = calloc((size_t)nblk * 72 + 1, sizeof *e->bv);
    if (!e->bi || !e->bv) {
        free(mark);
        return -1;
    }
    for (long I = 0; I < nb; I++)
        mark[I] = -1;
    for (long J = 0; J < nb; J++) {
        long next = e->bp[J];
        for (long j = 6 * J; j < 6 * J + 6; j++)
            for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
                long i = ix[k], I = i / 6;
                if (mark[I] < e->bp[J]) {
                    mark[I] = next;
                    e->bi[next++] = I;
                }
                double *Kb = e->bv + 72 * mark[I], *Cb = Kb + 36;
                Kb[6 * (i % 6) + j % 6] = e->kx[k];
                Cb[6 * (i % 6) + j % 6] = e->cx[k];
                if (I == J) {            /* the diagonal block whole */
                    Kb[6 * (j % 6) + i % 6] = e->kx[k];
                    Cb[6 * (j % 6) + i % 6] = e->cx[k];
                }
            }
    }
    free(mark);
    return 0;
}

/* y = a K~ x1 + c C~ x2 (n values; a or c may be 0, its x then unread). */
static void pair_mult(const mrb_expint *e, double a, const double *x1, double c, const double *x2, double *y)
{
    long n = e->n;
    const SuiteSparse_long *p = e->P->p, *ix = e->P->i;
    memset(y, 0, (size_t)n * sizeof *y);
    for (long j = 0; j < n; j++) {
        double qj = a ? a * x1[j] : 0, vj = c ? c * x2[j] : 0, s = 0;
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            long i = ix[k];
            double kv = e->kx[k], cv = e->cx[k];
            y[i] += kv * qj + cv * vj;
            if (i != j)
                s += (a ? a * kv * x1[i] : 0) + (c ? c * cv * x2[i] : 0);
        }
        y[j] += s;
    }
}

/* y = D M^-1 D r (n values; y may be r). */
static int minv(mrb_expint *e, const double *r, double *y)
{
    long n = e->n;
    if (e->binv) {
        double t[6];
        for (long b = 0; b < n / 6; b++) {
            const double *Bb = e->binv + 36 * b;
            for (int i = 0; i < 6; i++) {
                double s = 0;
                for (int j = 0; j < 6; j++)
                    s += Bb[6 * i + j] * r[6 * b + j];
                t[i] = s;
            }
            memcpy(y + 6 * b, t, sizeof t);
        }
        return 0;
    }
    double *bx = e->B->x;
    for (long i = 0; i < n; i++)
        bx[i] = e->d[i] * r[i];
    cholmod_factor *L = e->s.LM ? e->s.LM : e->Lown;
    if (!cholmod_l_solve2(CHOLMOD_A, L, e->B, NULL, &e->X, NULL, &e->Y, &e->E, e->s.cc))
        return -1;
    const double *xx = e->X->x;
    for (long i = 0; i < n; i++)
        y[i] = e->d[i] * xx[i];
    return 0;
}

/* The load's polynomial in an augmented vector: np coefficients, sigma. */
typedef struct aug {
    int np;
    double sigma;
} aug;

/* y = (A^ - mu I) x for the augmented x = (q~, v~, z) of 2n + np values. */
static int apply(mrb_expint *e, const aug *g, const double *x, double *y)
{
    long n = e->n;
    const double *q = x, *v = x + n, *z = x + 2 * n;
    if (e->bp)
        kc_mult_blocks(e, q, v, e->r);
    else
        kc_mult(e, q, v, e->r);
    for (int k = 0; k < g->np; k++)
        if (z[k] != 0) {
            const double *G = e->G + (size_t)k * (size_t)n;
            for (long i = 0; i < n; i++)
                e->r[i] += z[k] * G[i];
        }
    if (minv(e, e->r, y + n))
        return -1;
    for (long i = 0; i < n; i++)
        y[i] = e->omega * v[i];
    for (int k = 0; k < g->np; k++)
        y[2 * n + k] = k ? z[k - 1] / g->sigma : 0;
    if (e->mu != 0)
        for (long i = 0; i < 2 * n + g->np; i++)
            y[i] -= e->mu * x[i];
    e->info.matvecs++;
    return 0;
}

/* y = (A - mu I)' x (2n values): A' = [0, -K~ B; omega I, -C~ B], B = D M^-1 D. */
static int apply_t(mrb_expint *e, const double *x, double *y)
{
    long n = e->n;
    if (minv(e, x + n, e->r))
        return -1;
    pair_mult(e, -1, e->r, 0, NULL, y);
    pair_mult(e, 0, NULL, -1, e->r, y + n);
    for (long i = 0; i < n; i++)
        y[n + i] += e->omega * x[i] - e->mu * x[n + i];
    for (long i = 0; e->mu != 0 && i < n; i++)
        y[i] -= e->mu * x[i];
    e->info.matvecs++;
    return 0;
}

/* ---- norm estimates ------------------------------------------------------------ */

/* y = ((A - mu I)^p)(') x, through w1 */
static int apply_pow(mrb_expint *e, int p, int trans, const double *x, double *y)
{
    aug none = {0, 1};
    long n2 = 2 * e->n;
    memcpy(y, x, (size_t)n2 * sizeof *y);
    for (int i = 0; i < p; i++) {
        memcpy(e->w1, y, (size_t)n2 * sizeof *y);
        if (trans ? apply_t(e, e->w1, y) : apply(e, &none, e->w1, y))
            return -1;
    }
    return 0;
}

static double norm1(const double *x, long n)
{
    double s = 0;
    for (long i = 0; i < n; i++)
        s += fabs(x[i]);
    return s;
}

static double norminf(const double *x, long n)
{
    double s = 0;
    for (long i = 0; i < n; i++)
        s = fabs(x[i]) > s ? fabs(x[i]) : s;   /* not fmax, a call in the hot loops */
    return s;
}

/* ||(A - mu I)^p||_1 by Hager's and Higham's estimator (LAPACK's dlacon,
 * Higham, ACM TOMS 14 (1988) 381-396): a lower bound, most often exact. */
static double estimate(mrb_expint *e, int p)
{
    long N = 2 * e->n;
    double *x = e->F, *y = e->b, est = 0;
    long before = e->info.matvecs;
    for (long i = 0; i < N; i++)
        x[i] = 1.0 / (double)N;
    for (int it = 0; it < 5; it++) {
        if (apply_pow(e, p, 0, x, y))
            return NAN;
        double en = norm1(y, N);
        if (it > 0 && en <= est)
            break;
        est = en;
        for (long i = 0; i < N; i++)
            x[i] = y[i] >= 0 ? 1 : -1;
        if (apply_pow(e, p, 1, x, y))
            return NAN;
        long jm = 0;
        double zx = 0;
        for (long i = 0; i < N; i++) {
            if (fabs(y[i]) > fabs(y[jm]))
                jm = i;
            zx += y[i] * (it == 0 ? 1.0 / (double)N : x[i]);
        }
        if (it > 0 && fabs(y[jm]) <= zx)
            break;
        memset(x, 0, (size_t)N * sizeof *x);
        x[jm] = 1;
    }
    /* Higham's extra test vector, against the estimator's blind spots */
    for (long i = 0; i < N; i++)
        x[i] = (i % 2 ? -1 : 1) * (1 + (double)i / (double)(N > 1 ? N - 1 : 1));
    if (apply_pow(e, p, 0, x, y))
        return NAN;
    est = fmax(est, 2 * norm1(y, N) / (3 * (double)N));
    e->info.estimate_matvecs += e->info.matvecs - before;
    return est;
}

static double dpow(mrb_expint *e, int p)
{
    if (!(e->dp[p] > 0))
        e->dp[p] = pow(estimate(e, p), 1.0 / p);
    return e->dp[p];
}

/* AMH's code fragment 3.1: the degree m and the sub-steps s of the series
 * for a piece of length h, the least m s from theta_m and the estimates of
 * ||A^p||^(1/p) (their (3.11)), or ||A|| alone when it is small enough for
 * those not to pay (their (3.13), with l = 2 columns and p_max = 8). */
static void select_ms(mrb_expint *e, double h, int np, int *mo, int *so)
{
    np = np > 0;
    for (int i = 0; i < e->nc; i++)
        if (e->hc[i] == h && e->npc[i] == np) {
            *mo = e->mc[i];
            *so = e->sc[i];
            return;
        }
    double a1 = h * e->info.anorm;
    if (np && a1 == 0)
        a1 = 2;                           /* J's norm h / sigma when A is 0 */
    int m = 0, s = 1;
    if (a1 > 0 && a1 <= 2.0 * 2 * PMAX * (PMAX + 3) * theta[NTHETA - 1] / 55) {
        long best = -1;
        for (int i = 0; i < NTHETA; i++) {
            long si = (long)ceil(a1 / theta[i]);
            if (best < 0 || theta_m[i] * si < best) {
                best = theta_m[i] * si;
                m = theta_m[i];
                s = (int)si;
            }
        }
    } else if (a1 > 0) {
        double best = -1;
        for (int p = 2; p <= PMAX; p++) {
            double alpha = h * fmax(dpow(e, p), dpow(e, p + 1));
            e->info.rho = dpow(e, p + 1);
            for (int i = 0; i < NTHETA; i++) {
                if (theta_m[i] < p * (p - 1) - 1)
                    continue;
                double si = ceil(alpha / theta[i]);
                if (best < 0 || theta_m[i] * si < best) {
                    best = theta_m[i] * si;
                    m = theta_m[i];
                    s = (int)fmax(si, 1);
                }
            }
        }
    }
    int k = e->nc < 8 ? e->nc++ : 7;
    e->hc[k] = h;
    e->mc[k] = m;
    e->sc[k] = s;
    e->npc[k] = np;
    *mo = m;
    *so = s;
}

/* ---- the load's polynomial ---------------------------------------------------- */

/* node i of 0..DEGMAX: -cos(pi i / 8), increasing from -1 to 1; degree p
 * uses every (8 / p)-th, so each degree's nodes hold the lower ones' */
static double node(int i)
{
    return -cos(M_PI * i / DEGMAX);
}

/* the inverse of a k x k matrix (row-major) in place by Gauss-Jordan
 * with partial pivoting; -1 when singular */
static int invert(double *a, int k)
{
    int piv[DEGMAX + 1];
    for (int c = 0; c < k; c++) {
        int r = c;
        for (int i = c + 1; i < k; i++)
            if (fabs(a[i * k + c]) > fabs(a[r * k + c]))
                r = i;
        if (a[r * k + c] == 0)
            return -1;
        piv[c] = r;
        for (int j = 0; j < k; j++) {
            double t = a[c * k + j];
            a[c * k + j] = a[r * k + j];
            a[r * k + j] = t;
        }
        double pv = a[c * k + c];
        a[c * k + c] = 1;
        for (int j = 0; j < k; j++)
            a[c * k + j] /= pv;
        for (int i = 0; i < k; i++)
            if (i != c) {
                double f = a[i * k + c];
                a[i * k + c] = 0;
                for (int j = 0; j < k; j++)
                    a[i * k + j] -= f * a[c * k + j];
            }
    }
    for (int c = k - 1; c >= 0; c--)     /* undo the row swaps as column swaps */
        if (piv[c] != c)
            for (int i = 0; i < k; i++) {
                double t = a[i * k + c];
                a[i * k + c] = a[i * k + piv[c]];
                a[i * k + piv[c]] = t;
            }
    return 0;
}

static double *sample(mrb_expint *e, int i)
{
    return e->fs + (size_t)i * (size_t)e->n;
}

/* the largest |f_i - p(x_i)| over the nodes i that are multiples of cst
 * but not of fst, for the polynomial through the nodes that are multiples
 * of fst (degree 8 / fst), by Lagrange's formula */
static double misfit(mrb_expint *e, int fst, int cst)
{
    long n = e->n;
    double worst = 0;
    for (int i = cst; i < DEGMAX; i += cst) {
        if (i % fst == 0)
            continue;
        double l[DEGMAX + 1];
        const double *fj[DEGMAX + 1];
        int nj = 0;
        for (int j = 0; j <= DEGMAX; j += fst) {
            double c = 1;
            for (int k = 0; k <= DEGMAX; k += fst)
                if (k != j)
                    c *= (node(i) - node(k)) / (node(j) - node(k));
            fj[nj] = sample(e, j);
            l[nj++] = c;
        }
        const double *fi = sample(e, i);
        for (long r = 0; r < n; r++) {
            double pv = 0;
            for (int j = 0; j < nj; j++)
                pv += l[j] * fj[j][r];
            worst = fmax(worst, fabs(fi[r] - pv));
        }
    }
    return worst;
}

/* Fit the load on [t0, t1]: the polynomial of the least degree of 1, 2, 4
 * and 8 whose misfit at the next finer nodes is within tol of the load's
 * size (degree 8: its last two Chebyshev coefficients), in G (monomials of
 * x = (t - mid) / (h / 2), D^-1 scaled).  Returns its degree, -1 for a
 * zero load, -2 when degree 8 is not enough and its tail, relative to the
 * load, is below 1/4 of *tail (the parent piece's, halved; 0: none): then
 * halving pays.  Otherwise degree 8 is taken as it is, the tail is left
 * in *tail, and info.fit_err keeps the worst. */
static int fit_load(mrb_expint *e, double t0, double t1, double *tailp)
{
    if (!e->s.load)
        return -1;
    long n = e->n;
    double h = t1 - t0;
    unsigned have = 0;
#define SAMPLE(i)                                                                                     \
    do {                                                                                              \
        if (!(have & (1u << (i)))) {                                                                  \
            e->s.load(e->s.load_user, (i) == DEGMAX ? t1 : t0 + h * (1 + node(i)) / 2,                  \
                      (i) == DEGMAX ? -1 : 1, sample(e, i));                                          \
            have |= 1u << (i);                                                                        \
        }                                                                                             \
    } while (0)
    for (int i = 0; i <= DEGMAX; i += 2)
        SAMPLE(i);
    double scale = 0;
    for (int i = 0; i <= DEGMAX; i += 2)
        scale = fmax(scale, norminf(sample(e, i), n));
    if (scale == 0)
        return -1;
    double tol = fmax(e->s.tol, 1e-14) * scale;
    int deg;
    if (misfit(e, 8, 2) <= tol)
        deg = 1;                          /* linear through the ends: checked at three inside */
    else if (misfit(e, 4, 2) <= tol)
        deg = 2;
    else {
        for (int i = 1; i < DEGMAX; i += 2)
            SAMPLE(i);
        if (misfit(e, 2, 1) <= tol)
            deg = 4;
        else {
            /* degree 8: the Chebyshev coefficients c_7, c_8 of the
               interpolant at the Lobatto nodes (node(i) = cos(pi (8 - i) / 8)) */
            double tail = 0;
            for (long r = 0; r < n; r++) {
                double c7 = 0, c8 = 0;
                for (int i = 0; i <= DEGMAX; i++) {
                    double w = (i == 0 || i == DEGMAX) ? 0.5 : 1, f = sample(e, i)[r];
                    c7 += w * f * cos(M_PI * (DEGMAX - i) * 7 / DEGMAX);
                    c8 += w * f * cos(M_PI * (DEGMAX - i));
                }
                tail = fmax(tail, 2.0 / DEGMAX * (fabs(c7) + 0.5 * fabs(c8)));
            }
            if (tail > tol) {
                /* the roundoff of the load's own values (sin of a large
                   argument) bounds what halving can reach */
                double rel = tail / scale, parent = *tailp;
                *tailp = rel;
                if (!(parent > 0) || rel < parent / 4)
                    return -2;
                if (rel > e->info.fit_err)
                    e->info.fit_err = rel;
            }
            deg = 8;
        }
    }
#undef SAMPLE
    int lev = deg == 1 ? 0 : deg == 2 ? 1 : deg == 4 ? 2 : 3, st = DEGMAX / deg;
    const double *V = e->vinv[lev];
    for (int k = 0; k <= deg; k++) {
        double *Gk = e->G + (size_t)k * (size_t)n;
        memset(Gk, 0, (size_t)n * sizeof *Gk);
        for (int j = 0; j <= deg; j++) {
            double c = V[k * (deg + 1) + j];
            const double *fj = sample(e, j * st);
            for (long r = 0; r < n; r++)
                Gk[r] += c * fj[r];
        }
        for (long r = 0; r < n; r++)
            Gk[r] /= e->d[r];
    }
    if (deg > e->info.degmax)
        e->info.degmax = deg;
    return deg;
}

/* ---- one piece ------------------------------------------------------------------ */

/* x~ (2n, scaled) from t0 to t1, between which the load is smooth */
static int advance(mrb_expint *e, double *x, double t0, double t1, double parent_tail)
{
    long n = e->n;
    double h = t1 - t0;
    double tail = parent_tail;
    int deg = fit_load(e, t0, t1, &tail);
    if (deg == -2) {
        double mid = t0 + h / 2;
        return advance(e, x, t0, mid, tail) || advance(e, x, mid, t1, tail);
    }
    e->info.intervals++;
    aug g = {deg + 1, h / 2};
    double alpha = e->info.anorm;
    if (alpha * g.sigma < 1 && alpha > 0)
        g.sigma = 1 / alpha;              /* J's norm 1/sigma no larger than A's */
    long N = 2 * n + g.np;
    double *F = e->F, *b = e->b;
    memcpy(F, x, (size_t)(2 * n) * sizeof *F);
    if (g.np) {
        /* the coefficients of the z_k, k! (2 sigma / h)^k a_k, and eta, a
           power of 2 that brings the columns of W to A's norm */
        double wmax = 0, fk = 1;
        for (int k = 0; k < g.np; k++) {
            if (k)
                fk *= k * 2 * g.sigma / h;
            double *Gk = e->G + (size_t)k * (size_t)n;
            for (long r = 0; r < n; r++)
                Gk[r] *= fk;
            wmax = fmax(wmax, norm1(Gk, n));
        }
        double eta = wmax > 0 && alpha > 0 ? exp2(round(log2(alpha / wmax))) : 1, zk = 1 / eta;
        for (int k = 0; k < g.np; k++) {
            double *Gk = e->G + (size_t)k * (size_t)n;
            for (long r = 0; r < n; r++)
                Gk[r] *= eta;
            F[2 * n + k] = zk;            /* z_k(0) / eta = (-h / (2 sigma))^k / k! / eta */
            zk *= -h / (2 * g.sigma) / (k + 1);
        }
    }
    int m, s;
    select_ms(e, h, g.np, &m, &s);
    double tol = e->s.tol, em = exp(h * e->mu / s);
    memcpy(b, F, (size_t)N * sizeof *b);
    for (int i = 0; i < s; i++) {
        /* AMH's early stop, on the state and on the load's polynomial
           apart: each to tol of its own size, so that a small response to
           a large load is as exact as the load; for the same reason the
           series goes on past m (up to MMAX terms) while the state's last
           terms are above tol of it */
        double c1 = norminf(b, 2 * n), d1 = norminf(b + 2 * n, g.np);
        int j;
        for (j = 1; j <= (m > MMAX ? m : MMAX); j++) {
            if (apply(e, &g, b, e->w2))
                return -1;
            double c = h / ((double)s * j), c2 = 0, fn = 0, d2 = 0, gn = 0;
            for (long r = 0; r < 2 * n; r++) {
                double br = c * e->w2[r], fr = F[r] + br;
                b[r] = br;
                F[r] = fr;
                c2 = fabs(br) > c2 ? fabs(br) : c2;
                fn = fabs(fr) > fn ? fabs(fr) : fn;
            }
            for (long r = 2 * n; r < N; r++) {
                b[r] = c * e->w2[r];
                F[r] += b[r];
                d2 = fmax(d2, fabs(b[r]));
                gn = fmax(gn, fabs(F[r]));
            }
            if (c1 + c2 <= tol * fn && d1 + d2 <= tol * gn)
                break;
            c1 = c2;
            d1 = d2;
        }
        if (j > (m > MMAX ? m : MMAX))
            j--;
        e->info.terms += j;
        if (j > e->info.mmax)
            e->info.mmax = j;
        for (long r = 0; r < N; r++)
            b[r] = F[r] *= em;
    }
    e->info.substeps += s;
    memcpy(x, F, (size_t)(2 * n) * sizeof *x);
    return 0;
}

/* The next stop after t: the first breakpoint in (t, tout), else tout. */
static double next_stop(const mrb_expint *e, double t, double tout, int *ib)
{
    double eps = 1e-12 * (fabs(tout) + fabs(tout - t));
    while (*ib < e->s.nb && e->s.breaks[*ib] <= t + eps)
        (*ib)++;
    if (*ib < e->s.nb && e->s.breaks[*ib] < tout - eps)
        return e->s.breaks[*ib];
    return tout;
}

int mrb_expint_run(mrb_expint *e, double t0, double *x, const double *tout, long nout, mrb_expint_out_fn out,
                   void *user)
{
    long n = e->n;
    double *xs = malloc((size_t)(4 * n) * sizeof *xs), *xo = xs + 2 * n;
    if (!xs)
        return -1;
    for (long i = 0; i < n; i++) {
        xs[i] = e->omega * e->d[i] * x[i];
        xs[n + i] = e->d[i] * x[n + i];
    }
    double t = t0;
    int ib = 0, rc = 0;
    for (long k = 0; k < nout && !rc; k++) {
        while (t < tout[k] && !rc) {
            double t1 = next_stop(e, t, tout[k], &ib);
            rc = advance(e, xs, t, t1, 0);
            t = t1;
        }
        for (long i = 0; i < n && !rc; i++) {
            xo[i] = xs[i] / (e->omega * e->d[i]);
            xo[n + i] = xs[n + i] / e->d[i];
        }
        if (!rc)
            memcpy(x, xo, (size_t)(2 * n) * sizeof *x);
        if (!rc && out)
            rc = out(user, k, t, x);
    }
    free(xs);
    return rc;
}

double mrb_expint_cost(mrb_expint *e, double t0, const double *tout, long nout)
{
    double t = t0, cost = 0;
    int ib = 0;
    for (long k = 0; k < nout; k++)
        while (t < tout[k]) {
            double t1 = next_stop(e, t, tout[k], &ib);
            int m, s;
            select_ms(e, t1 - t, e->s.load != NULL, &m, &s);
            cost += (double)m * s;
            t = t1;
        }
    return cost;
}

double mrb_expint_rayleigh(mrb_expint *e, const double *f)
{
    long n = e->n;
    double *u = e->w1, *ku = e->w2, uu = 0, uku = 0;
    for (long i = 0; i < n; i++)
        u[i] = f[i] / e->d[i];
    if (minv(e, u, u))
        return NAN;
    pair_mult(e, 1, u, 0, NULL, ku);
    for (long i = 0; i < n; i++) {
        uu += u[i] * u[i];
        uku += u[i] * ku[i];
    }
    return uu > 0 ? sqrt(fmax(uku, 0) * e->omega / uu) : 0;
}

const mrb_expint_info *mrb_expint_stats(const mrb_expint *e)
{
    return &e->info;
}


/* ---- setting up ------------------------------------------------------------------ */

void mrb_expint_free(mrb_expint *e)
{
    if (!e)
        return;
    cholmod_common *cc = e->s.cc;
    cholmod_l_free_sparse(&e->P, cc);
    cholmod_l_free_factor(&e->Lown, cc);
    cholmod_l_free_dense(&e->B, cc);
    cholmod_l_free_dense(&e->X, cc);
    cholmod_l_free_dense(&e->Y, cc);
    cholmod_l_free_dense(&e->E, cc);
    free(e->kx);
    free(e->cx);
    free(e->bp);
    free(e->bi);
    free(e->bv);
    free(e->d);
    free(e->binv);
    free(e->r);
    free(e->F);
    free(e->b);
    free(e->w1);
    free(e->w2);
    free(e->G);
    free(e->fs);
    free(e);
}

/* M's diagonal into d (sqrt), its 6 x 6 blocks inverted into binv when it
 * has no entries outside them; -1 when it is not positive definite */
static int mass_blocks(mrb_expint *e)
{
    const cholmod_sparse *M = e->s.M;
    const SuiteSparse_long *p = M->p, *ix = M->i;
    const double *mx = M->x;
    long n = e->n;
    int block = n % 6 == 0;
    for (long j = 0; j < n; j++) {
        e->d[j] = 0;
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            if (ix[k] == j)
                e->d[j] = mx[k];
            if (ix[k] / 6 != j / 6)
                block = 0;
        }
        if (!(e->d[j] > 0))
            return -1;
        e->d[j] = sqrt(e->d[j]);
    }
    if (!block)
        return 0;
    if (!(e->binv = calloc((size_t)n * 6, sizeof *e->binv)))
        return -1;
    for (long j = 0; j < n; j++)        /* D^-1 M D^-1, both triangles */
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            long i = ix[k], b = j / 6;
            double v = mx[k] / (e->d[i] * e->d[j]);
            e->binv[36 * b + 6 * (i % 6) + j % 6] = e->binv[36 * b + 6 * (j % 6) + i % 6] = v;
        }
    for (long b = 0; b < n / 6; b++)
        if (invert(e->binv + 36 * b, 6))
            return -1;
    return 0;
}

/* trace(A) / 2n = -trace(D M^-1 D C~) / 2n, from the blocks (0 without) */
static double shift(const mrb_expint *e)
{
    if (!e->binv)
        return 0;
    const SuiteSparse_long *p = e->P->p, *ix = e->P->i;
    double tr = 0;
    for (long j = 0; j < e->n; j++)
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            long i = ix[k];
            if (i / 6 == j / 6)
                tr += (i == j ? 1 : 2) * e->binv[36 * (j / 6) + 6 * (i % 6) + j % 6] * e->cx[k];
        }
    return -tr / (2.0 * (double)e->n);
}

mrb_expint *mrb_expint_new(const mrb_expint_sys *s)
{
    mrb_expint *e = calloc(1, sizeof *e);
    if (!e)
        return NULL;
    e->s = *s;
    long n = e->n = s->n;
    cholmod_common *cc = s->cc;
    double one[2] = {1, 0};
    size_t nw = (size_t)(2 * n + DEGMAX + 1);
    e->P = cholmod_l_add((cholmod_sparse *)s->K, (cholmod_sparse *)s->C, one, one, 1, 1, cc);
    e->d = malloc((size_t)n * sizeof *e->d);
    e->r = malloc((size_t)n * sizeof *e->r);
    e->F = malloc(nw * sizeof *e->F);
    e->b = malloc(nw * sizeof *e->b);
    e->w1 = malloc(nw * sizeof *e->w1);
    e->w2 = malloc(nw * sizeof *e->w2);
    e->G = malloc((size_t)n * (DEGMAX + 1) * sizeof *e->G);
    e->fs = malloc((size_t)n * (DEGMAX + 1) * sizeof *e->fs);
    if (!e->P || !e->d || !e->r || !e->F || !e->b || !e->w1 || !e->w2 || !e->G || !e->fs || mass_blocks(e))
        goto fail;
    SuiteSparse_long *mk = mrb_pattern_map(s->K, e->P), *mc = mrb_pattern_map(s->C, e->P);
    long nnz = ((SuiteSparse_long *)e->P->p)[n];
    e->kx = calloc((size_t)nnz + 1, sizeof *e->kx);
    e->cx = calloc((size_t)nnz + 1, sizeof *e->cx);
    if (!mk || !mc || !e->kx || !e->cx) {
        free(mk);
        free(mc);
        goto fail;
    }
    /* omega: q against v, the largest sqrt(K_jj / M_jj) */
    const SuiteSparse_long *kp = s->K->p, *ki = s->K->i, *cp = s->C->p, *ci = s->C->i;
    const double *kv = s->K->x, *cv = s->C->x;
    double w2 = 0;
    for (long j = 0; j < n; j++)
        for (SuiteSparse_long k = kp[j]; k < kp[j + 1]; k++)
            if (ki[k] == j)
                w2 = fmax(w2, kv[k] / (e->d[j] * e->d[j]));
    e->omega = w2 > 0 ? sqrt(w2) : 1;
    for (long j = 0; j < n; j++) {
        for (SuiteSparse_long k = kp[j]; k < kp[j + 1]; k++)
            e->kx[mk[k]] += kv[k] / (e->d[ki[k]] * e->d[j] * e->omega);
        for (SuiteSparse_long k = cp[j]; k < cp[j + 1]; k++)
            e->cx[mc[k]] += cv[k] / (e->d[ci[k]] * e->d[j]);
    }
    free(mk);
    free(mc);
    if (make_blocks(e))
        goto fail;
    if (!e->binv) {
        if (!e->s.LM) {
            cc->quick_return_if_not_posdef = 0;
            e->Lown = cholmod_l_analyze((cholmod_sparse *)s->M, cc);
            if (!e->Lown || !cholmod_l_factorize((cholmod_sparse *)s->M, e->Lown, cc) || cc->status != CHOLMOD_OK)
                goto fail;
        }
        if (!(e->B = cholmod_l_zeros((size_t)n, 1, CHOLMOD_REAL, cc)))
            goto fail;
    }
    for (int lev = 0; lev < 4; lev++) {  /* Vandermonde of the nodes of degree 1, 2, 4, 8 */
        int deg = 1 << lev, st = DEGMAX / deg;
        double *V = e->vinv[lev];
        for (int j = 0; j <= deg; j++)
            for (int k = 0; k <= deg; k++)
                V[j * (deg + 1) + k] = pow(node(j * st), k);
        if (invert(V, deg + 1))
            goto fail;
    }
    /* ||A||_1, and with the shift when it makes it smaller (AMH section 3.1) */
    double a0 = estimate(e, 1), mu = shift(e);
    e->info.anorm = a0;
    if (mu != 0) {
        e->mu = mu;
        double a1 = estimate(e, 1);
        if (a1 < a0)
            e->info.anorm = a1;
        else
            e->mu = 0;
    }
    if (!isfinite(e->info.anorm))
        goto fail;
    e->dp[1] = e->info.anorm;
    e->info.rho = e->info.anorm;
    e->info.omega = e->omega;
    e->info.mu = e->mu;
    e->info.block = e->binv != NULL;
    return e;
fail:
    mrb_expint_free(e);
    return NULL;
}
