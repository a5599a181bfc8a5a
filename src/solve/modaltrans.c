/* modaltrans.c -- the transient response by modal superposition, for large
 * linear models whose direct integration (transient.c, 2n states) takes
 * minutes: x(t) = Phi q(t) + R h(t).
 *
 * - Phi: the lowest modes (mrb_modal_solve: dense or Lanczos).  Each modal
 *   equation q'' + 2 zeta w q' + w^2 q = p(t) is integrated exactly for a
 *   p that is linear between sample times (the "piecewise exact" method of
 *   Nigam and Jennings, 1969), through the exponential of the 4 x 4
 *   augmented matrix; rigid modes (w = 0) are integrated exactly too.
 * - The loads are a sum of fixed shapes F_s times time functions h_s(t):
 *   each load term, gravity, and each term of a base acceleration (-M r a).
 *   p_j(t) = sum_s (phi_j . F_s) h_s(t).  The samples are the output
 *   times, every break of a load (where its left and right limits are both
 *   taken) and, inside smooth pulses and sines, steps of at most 1/4000 of
 *   their period, so that the linear interpolation of p costs at most
 *   about 2e-7 of a sine's amplitude.
 * - R h(t): the static correction of the modes left out (the mode
 *   acceleration method): R_s = K^-1 F_s - sum_j phi_j (phi_j . F_s) / w_j^2.
 *   It makes the quasi-static response exact however few modes are kept;
 *   it enters the displacements (and the elastic mount forces), not the
 *   velocities and accelerations.  A model with rigid-body modes has no
 *   K^-1 and runs without it.
 * - Damping: Phi^T C Phi (with a loss factor made viscous at
 *   loss_frequency, as in the direct method).  When it is diagonal
 *   (Rayleigh, modal, proportional damping) each mode is stepped on its
 *   own; otherwise the 2k modal states are stepped together, exactly too,
 *   through the exponential of their (2k + 2 shapes)-square augmented
 *   matrix, for up to MRB_MODAL_COUPLED_MAX modes; beyond, the coupling is
 *   left out with a warning.
 */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "model/model.h"
#include "solve/dense.h"
#include "solve/modal.h"
#include "base/util.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

extern void dgemm_(const char *ta, const char *tb, const int *m, const int *n, const int *k, const double *alpha,
                   const double *a, const int *lda, const double *b, const int *ldb, const double *beta, double *c,
                   const int *ldc);

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- exact steps of one modal equation ----------------------------------- */

/* E = exp(A) for a 4 x 4 A (row-major): scaling and squaring with a
 * Taylor series of 18 terms, far below roundoff for ||A / 2^s|| <= 1/2. */
static void expm4(const double A[16], double E[16])
{
    double nrm = 0;
    for (int i = 0; i < 4; i++) {
        double r = 0;
        for (int j = 0; j < 4; j++)
            r += fabs(A[4 * i + j]);
        nrm = fmax(nrm, r);
    }
    int s = nrm > 0.5 ? (int)ceil(log2(nrm / 0.5)) : 0;
    double sc = ldexp(1.0, -s), B[16], T[16], P[16];
    for (int i = 0; i < 16; i++) {
        B[i] = A[i] * sc;
        E[i] = (i % 5 == 0);
        T[i] = E[i];
    }
    for (int k = 1; k <= 18; k++) {
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double x = 0;
                for (int l = 0; l < 4; l++)
                    x += T[4 * i + l] * B[4 * l + j];
                P[4 * i + j] = x / k;
            }
        memcpy(T, P, sizeof T);
        for (int i = 0; i < 16; i++)
            E[i] += T[i];
    }
    for (int r = 0; r < s; r++) {
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double x = 0;
                for (int l = 0; l < 4; l++)
                    x += E[4 * i + l] * E[4 * l + j];
                P[4 * i + j] = x;
            }
        memcpy(E, P, sizeof P);
    }
}

/* The step of length h of q'' + 2 z w q' + w^2 q = p, p linear from p0 to
 * p1: (q1, v1) = S (q0, v0, p0, (p1 - p0) / h), S the first two rows of
 * exp(h [[0 1 0 0], [-w^2 -c 1 0], [0 0 0 1], [0 0 0 0]]), c = 2 zeta w. */
typedef struct step { double h, S[8]; } step;

static void make_step(double w2, double c, double h, step *st)
{
    st->h = h;
    double w = sqrt(w2);
    if (w2 > 0 && w * h > 1) {
        /* A mode that turns through more than a radian in a step: the
           exponential of its unbalanced matrix (norm w^2 h) loses everything
           to roundoff in its squarings (a 1e28 N/m mount gave 1e236 m), so the
           step is written in closed form, every term bounded: the
           homogeneous propagator a (y, y') plus the particular solution of
           the linear load, q_p = (p0 + r t) / w^2 - c r / w^4. */
        double a11, a12, a21, a22, z = c / (2 * w);
        if (z < 1 - 1e-6) {
            double wd = w * sqrt(1 - z * z), e = exp(-z * w * h), cs = cos(wd * h), sn = sin(wd * h);
            a11 = e * (cs + z * w / wd * sn);
            a12 = e * sn / wd;
            a21 = -e * w2 / wd * sn;
            a22 = e * (cs - z * w / wd * sn);
        } else if (z > 1 + 1e-6) {
            /* r1 r2 = w^2: r1 from the quotient, where -z w + wh would cancel */
            double wh = w * sqrt(z * z - 1), r2 = -z * w - wh, r1 = w2 / r2;
            double e1 = exp(r1 * h), e2 = exp(r2 * h), dr = r1 - r2;
            a11 = (r1 * e2 - r2 * e1) / dr;      /* y = A e^{r1 t} + B e^{r2 t} */
            a12 = (e1 - e2) / dr;
            a21 = r1 * r2 * (e2 - e1) / dr;
            a22 = (r1 * e1 - r2 * e2) / dr;
        } else {                                 /* critical damping */
            double e = exp(-w * h);
            a11 = e * (1 + w * h);
            a12 = e * h;
            a21 = -e * w2 * h;
            a22 = e * (1 - w * h);
        }
        double iw2 = 1 / w2, cw4 = c / (w2 * w2);
        st->S[0] = a11;
        st->S[1] = a12;
        st->S[2] = (1 - a11) * iw2;
        st->S[3] = h * iw2 - cw4 + a11 * cw4 - a12 * iw2;
        st->S[4] = a21;
        st->S[5] = a22;
        st->S[6] = -a21 * iw2;
        st->S[7] = iw2 + a21 * cw4 - a22 * iw2;
        return;
    }
    double A[16] = {0, 1, 0, 0, -w2, -c, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0}, E[16];
    for (int i = 0; i < 16; i++)
        A[i] *= h;
    expm4(A, E);
    for (int i = 0; i < 4; i++) {
        st->S[i] = E[i];
        st->S[4 + i] = E[4 + i];
    }
}

/* E = exp(A), A n x n column-major: scaling and squaring with 18 Taylor
 * terms (BLAS dgemm). */
static int dense_expm(int n, const double *A, double *E)
{
    double nrm = 0;
    for (int j = 0; j < n; j++) {
        double c = 0;
        for (int i = 0; i < n; i++)
            c += fabs(A[(size_t)j * n + i]);
        nrm = fmax(nrm, c);
    }
    int sq = nrm > 0.5 ? (int)ceil(log2(nrm / 0.5)) : 0;
    size_t nn = (size_t)n * (size_t)n;
    double *B = malloc(nn * sizeof *B), *T = malloc(nn * sizeof *T), *P = malloc(nn * sizeof *P);
    if (!B || !T || !P) {
        free(B);
        free(T);
        free(P);
        return -1;
    }
    double sc = ldexp(1.0, -sq), zero = 0;
    for (size_t i = 0; i < nn; i++) {
        B[i] = A[i] * sc;
        E[i] = T[i] = (i % (size_t)(n + 1) == 0);
    }
    for (int k = 1; k <= 18; k++) {
        double f = 1.0 / k;
        dgemm_("N", "N", &n, &n, &n, &f, T, &n, B, &n, &zero, P, &n);
        memcpy(T, P, nn * sizeof *T);
        for (size_t i = 0; i < nn; i++)
            E[i] += T[i];
    }
    double one = 1;
    for (int r = 0; r < sq; r++) {
        dgemm_("N", "N", &n, &n, &n, &one, E, &n, E, &n, &zero, P, &n);
        memcpy(E, P, nn * sizeof *E);
    }
    free(B);
    free(T);
    free(P);
    return 0;
}

/* The step of length h of the coupled modal system (damping that is not
 * diagonal in the modes): z = (q, v), z' = [[0 I], [-L -Cm]] z + [0; G] u,
 * u the load functions, linear over the step.  S = the first 2k rows of
 * exp(h [[A B 0], [0 0 I], [0 0 0]]), acting on (z0, u0, (u1 - u0) / h). */
typedef struct cstep {
    double h;
    double *S;               /* N x 2k... stored column-major 2k x N */
} cstep;

static int make_cstep(int k, int ns, const double *lambda, const double *Cm, const double *G, double h, cstep *c)
{
    int N = 2 * k + 2 * ns;
    size_t NN = (size_t)N * (size_t)N;
    double *A = calloc(NN, sizeof *A), *E = malloc(NN * sizeof *E);
    if (!A || !E) {
        free(A);
        free(E);
        return -1;
    }
#define AT(i, j) A[(size_t)(j) * (size_t)N + (size_t)(i)]
    /* in the balanced coordinates (w q, q'), so that a stiff mode's block is
       w h [[0 1] [-1 0]] and not [[0 h] [-w^2 h 0]], whose squarings lose
       everything to roundoff (a 1e24 N/m mount gave 1e142 m) */
    double *wq = malloc((size_t)k * sizeof *wq + 1);
    if (!wq) {
        free(A);
        free(E);
        return -1;
    }
    for (int i = 0; i < k; i++)
        wq[i] = lambda[i] > 0 ? sqrt(lambda[i]) : 1;
    for (int i = 0; i < k; i++) {
        AT(i, k + i) = wq[i] * h;
        AT(k + i, i) = -lambda[i] / wq[i] * h;
        for (int j = 0; j < k; j++)
            AT(k + i, k + j) = -Cm[(size_t)j * (size_t)k + (size_t)i] * h;
        for (int s = 0; s < ns; s++)
            AT(k + i, 2 * k + s) = G[(size_t)s * (size_t)k + (size_t)i] * h;
    }
    for (int s = 0; s < ns; s++)
        AT(2 * k + s, 2 * k + ns + s) = h;
#undef AT
    int rc = dense_expm(N, A, E);
    free(A);
    if (rc) {
        free(E);
        free(wq);
        return -1;
    }
    free(c->S);
    c->S = malloc((size_t)(2 * k) * (size_t)N * sizeof *c->S);
    if (!c->S) {
        free(E);
        free(wq);
        return -1;
    }
    for (int j = 0; j < N; j++)
        for (int i = 0; i < 2 * k; i++) {           /* back from the balanced coordinates */
            double sc = (j < k ? wq[j] : 1) / (i < k ? wq[i] : 1);
            c->S[(size_t)j * (size_t)(2 * k) + (size_t)i] = E[(size_t)j * (size_t)N + (size_t)i] * sc;
        }
    c->h = h;
    free(E);
    free(wq);
    return 0;
}

/* ---- load shapes ----------------------------------------------------------- */

typedef struct lshape {
    double *F;               /* n: the shape */
    const mrb_tfunc *f;      /* its time function, NULL: constant 1 */
} lshape;

static double hval(const lshape *s, double t, int side)
{
    if (!s->f)
        return 1;
    return side < 0 ? mrb_tfunc_eval_left(s->f, t) : mrb_tfunc_eval(s->f, t);
}

/* The shapes of the model's loads; returns their count (-1 out of memory). */
static int load_shapes(const mrb_model *m, const mrb_system *sys, lshape **out)
{
    long n = sys->nfull;
    int ns = 0, cap = 8;
    lshape *s = malloc((size_t)cap * sizeof *s);
    if (!s)
        return -1;
#define NEW_SHAPE(fn)                                                                   \
    do {                                                                                \
        if (ns == cap) {                                                                \
            lshape *g = realloc(s, (size_t)(cap *= 2) * sizeof *s);                     \
            if (!g)                                                                     \
                goto oom;                                                               \
            s = g;                                                                      \
        }                                                                               \
        s[ns].f = (fn);                                                                 \
        if (!(s[ns].F = calloc((size_t)n, sizeof(double))))                             \
            goto oom;                                                                   \
        ns++;                                                                           \
    } while (0)
    for (int l = 0; l < m->nload; l++) {
        const mrb_load *ld = &m->load[l];
        for (int k = 0; k < ld->nterm; k++) {
            NEW_SHAPE(&ld->term[k].f);
            mrb_term_wrench(m, ld, &ld->term[k], s[ns - 1].F + 6L * ld->body);
        }
    }
    if (m->has_gravity) {
        NEW_SHAPE(NULL);
        for (int b = 0; b < m->nbody; b++)
            for (int i = 0; i < 3; i++)
                s[ns - 1].F[6L * b + i] = m->body[b].mass * m->gravity[i];
    }
    if (m->base == MRB_BASE_ACCELERATION)
        for (int k = 0; k < m->nbase; k++) {
            NEW_SHAPE(&m->base_term[k].f);
            for (int b = 0; b < m->nbody; b++)
                for (int i = 0; i < 3; i++)
                    s[ns - 1].F[6L * b + i] = -m->body[b].mass * m->base_term[k].amp[i];
        }
#undef NEW_SHAPE
    for (int i = 0; sys->T && i < ns; i++)       /* T' F: in place, n <= nfull */
        mrb_system_reduce(sys, s[i].F, s[i].F);
    *out = s;
    return ns;
oom:
    for (int i = 0; i < ns; i++)
        free(s[i].F);
    free(s);
    return -1;
}

/* The longest sample step in [t0, t1] that follows the smooth time
 * functions active there (a half sine only inside its window; the breaks
 * split the intervals at its ends). */
static double smooth_step(const lshape *s, int ns, double t0, double t1)
{
    double h = INFINITY;
    for (int i = 0; i < ns; i++) {
        const mrb_tfunc *f = s[i].f;
        if (!f)
            continue;
        if (f->kind == MRB_TF_SINE && f->freq > 0 && !(isfinite(f->start) && t1 <= f->start))
            h = fmin(h, 1 / f->freq / 4000);
        if ((f->kind == MRB_TF_HALFSINE || f->kind == MRB_TF_HAVERSINE) && f->width > 0 && t1 > f->start &&
            t0 < f->start + f->width)
            h = fmin(h, (f->kind == MRB_TF_HALFSINE ? 2 : 1) * f->width / 4000);
    }
    return h;
}

/* The break within roundoff of t (0.01 + 0.05 is not 60 * 0.001), or t:
 * the limits of the loads there are taken at the break itself. */
static double at_break(const double *bk, int nbk, double t, double eps)
{
    for (int i = 0; i < nbk; i++)
        if (fabs(bk[i] - t) <= eps)
            return bk[i];
    return t;
}

/* P = V' A V (k x k, column-major) for symmetric A and the k columns of V;
 * tmp holds n values. */
static void project(const cholmod_sparse *A, const double *V, long n, int k, double *P, double *tmp)
{
    for (int j = 0; j < k; j++) {
        mrb_sym_mult(A, V + (size_t)j * (size_t)n, tmp);
        for (int i = 0; i <= j; i++) {
            const double *v = V + (size_t)i * (size_t)n;
            double c = 0;
            for (long l = 0; l < n; l++)
                c += v[l] * tmp[l];
            P[(size_t)j * (size_t)k + (size_t)i] = P[(size_t)i * (size_t)k + (size_t)j] = c;
        }
    }
}

/* The k columns of *X (sys->n each) replaced by T X (nfull each). */
static int expand_columns(const mrb_system *sys, double **X, int k)
{
    double *U = malloc((size_t)sys->nfull * (size_t)k * sizeof *U + 1);
    if (!U)
        return -1;
    for (int j = 0; j < k; j++)
        mrb_system_expand(sys, *X + (size_t)j * (size_t)sys->n, U + (size_t)j * (size_t)sys->nfull);
    free(*X);
    *X = U;
    return 0;
}

/* ---- load-dependent Ritz vectors ------------------------------------------- */

/* k vectors that span the response to the load shapes (Wilson, Yuan and
 * Dickens 1982): the block K^-1 F, then K^-1 M times the block before,
 * each M-orthonormalised against all before it (twice, for roundoff) and
 * dropped when nothing new is left; then the k x k eigenproblem of K in
 * their span, so that r holds M-orthonormal, K-orthogonal vectors and their
 * Ritz values, ascending, as a modal solution would. */
static int ritz_vectors(const mrb_system *sys, mrb_kfactor *kf, const lshape *sh, int ns, int want, mrb_modal *r,
                        mrb_diag *d)
{
    long n = sys->n;
    int rc = -1, k = 0;
    double *X = malloc((size_t)n * (size_t)want * sizeof *X), *Mv = malloc((size_t)n * sizeof *Mv);
    double *blk = malloc((size_t)n * (size_t)(ns + 1) * sizeof *blk), *Kr = NULL, *I = NULL, *w = NULL;
    if (!X || !Mv || !blk)
        goto oom;
    for (int s = 0; s < ns; s++)
        memcpy(blk + (size_t)s * (size_t)n, sh[s].F, (size_t)n * sizeof *blk);
    int nb = ns, first = k;
    if (mrb_kfactor_solve(kf, blk, nb, d))
        goto done;
    while (k < want && nb > 0) {
        first = k;
        for (int b = 0; b < nb && k < want; b++) {
            double *v = X + (size_t)k * (size_t)n;
            memcpy(v, blk + (size_t)b * (size_t)n, (size_t)n * sizeof *v);
            mrb_sym_mult(sys->M, v, Mv);
            double before = 0;
            for (long i = 0; i < n; i++)
                before += v[i] * Mv[i];
            for (int pass = 0; pass < 2; pass++) {
                for (int j = 0; j < k; j++) {
                    const double *x = X + (size_t)j * (size_t)n;
                    double c = 0;
                    for (long i = 0; i < n; i++)
                        c += x[i] * Mv[i];
                    for (long i = 0; i < n; i++)
                        v[i] -= c * x[i];
                }
                mrb_sym_mult(sys->M, v, Mv);
            }
            double nrm = 0;
            for (long i = 0; i < n; i++)
                nrm += v[i] * Mv[i];
            if (!(nrm > 1e-20 * before) || !(nrm > 0))
                continue;                /* nothing new in this direction */
            nrm = 1 / sqrt(nrm);
            for (long i = 0; i < n; i++)
                v[i] *= nrm;
            k++;
        }
        /* the next block: K^-1 M of the vectors just added */
        nb = k - first;
        for (int b = 0; b < nb; b++)
            mrb_sym_mult(sys->M, X + (size_t)(first + b) * (size_t)n, blk + (size_t)b * (size_t)n);
        if (nb > 0 && k < want && mrb_kfactor_solve(kf, blk, nb, d))
            goto done;
    }
    if (k == 0) {
        mrb_error(d, mrb_noloc, "transient: 'method ritz' needs a load or a base motion to start its vectors from");
        goto done;
    }
    /* K in the span: Kr = X' K X, eigenvectors Z, then Phi = X Z */
    Kr = malloc((size_t)k * (size_t)k * sizeof *Kr);
    I = calloc((size_t)k * (size_t)k, sizeof *I);
    w = malloc((size_t)k * sizeof *w);
    if (!Kr || !I || !w)
        goto oom;
    project(sys->K, X, n, k, Kr, Mv);
    for (int j = 0; j < k; j++)
        I[(size_t)j * (size_t)k + (size_t)j] = 1;
    if (mrb_dense_geneig(k, Kr, I, w)) {
        mrb_error(d, mrb_noloc, "transient: the eigenproblem of the Ritz vectors failed");
        goto done;
    }
    if (mrb_modal_alloc(r, n, k))
        goto oom;
    free(r->energy);                 /* not needed for a transient */
    r->energy = NULL;
    int nn = (int)n, kk = k;
    double one = 1, zero = 0;
    dgemm_("N", "N", &nn, &kk, &kk, &one, X, &nn, Kr, &kk, &zero, r->phi, &nn);
    for (int j = 0; j < k; j++) {
        r->lambda[j] = w[j] > 0 ? w[j] : 0;
        r->freq[j] = sqrt(r->lambda[j]) / (2 * M_PI);
    }
    rc = 0;
    goto done;
oom:
    mrb_error(d, mrb_noloc, "transient: out of memory for %d Ritz vectors of %ld DOFs", want, n);
done:
    free(X);
    free(Mv);
    free(blk);
    free(Kr);
    free(I);
    free(w);
    return rc;
}

/* ---- the driver ------------------------------------------------------------- */

int mrb_transient_modal(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, const unsigned char *need,
                        mrb_output_fn out, void *user, double *bpeak, mrb_modal_transient_info *info,
                        mrb_transient_stats *st, mrb_diag *d)
{
    double t0 = now();
    long n = sys->n;
    memset(st, 0, sizeof *st);
    memset(info, 0, sizeof *info);
    int rc = -1, ns = 0, k = 0, polling = 0;
    mrb_modal r;
    memset(&r, 0, sizeof r);
    lshape *sh = NULL;
    double *G = NULL, *R = NULL, *Cm = NULL, *h0 = NULL, *zbuf = NULL;
    cstep cs = {0, NULL};
    mrb_kfactor kf = {0};
    double *bk = NULL;
    double *tmp = NULL, *Q = NULL, *bp = NULL;
    double *x = NULL, *v = NULL, *a = NULL, *qm = NULL, *vm = NULL, *pm0 = NULL, *pm1 = NULL, *hs = NULL;
    long *dofs = NULL;
    step *steps = NULL;
    int want = an->nmodes > 0 ? an->nmodes : 50;
    if (want > n)
        want = (int)n;
    if (an->nic > 0) {
        mrb_error(d, an->loc, "transient: 'method modal' starts from rest or from the static state; give the "
                  "initial displacements and velocities to the direct method");
        return -1;
    }
    if (mrb_transient_base_ok(m, d))
        return -1;
    ns = load_shapes(m, sys, &sh);
    if (ns < 0)
        goto oom;
    if (an->method == MRB_TR_RITZ) {
        if (ns == 0) {
            mrb_error(d, an->loc, "transient: 'method ritz' starts its vectors from the loads, and the model has "
                      "no load, gravity or base acceleration");
            goto done;
        }
        if (mrb_kfactor_make(m, sys, &kf, d)) {
            mrb_note(d, an->loc, "'method ritz' solves with K, so the model must be held by its mounts; "
                     "'method modal' or 'method direct' take a free model");
            goto done;
        }
        if (ritz_vectors(sys, &kf, sh, ns, want, &r, d))
            goto done;
    } else if (mrb_modal_solve_q(sys, want, &r, d))
        goto done;
    k = r.nmodes;
    info->nmodes = k;
    info->fmin = r.freq[0];
    info->fmax = r.freq[k - 1];
    tmp = malloc((size_t)n * sizeof *tmp);
    G = calloc((size_t)k * (size_t)(ns + 1), sizeof *G);
    if (ns < 0 || !tmp || !G)
        goto oom;
    /* modal damping and the participation of each shape */
    const cholmod_sparse *C = sys->C;
    cholmod_sparse *Cown = NULL;
    if (sys->Kl) {
        if (!(an->loss_freq > 0)) {
            mrb_error(d, mrb_noloc, "transient: the model has mounts with a loss factor; give 'loss_frequency F' "
                      "(Hz) to turn them into viscous damping at F");
            goto done;
        }
        double one[2] = {1, 0}, w[2] = {1 / (2 * M_PI * an->loss_freq), 0};
        Cown = cholmod_l_add(sys->C, sys->Kl, one, w, 1, 1, sys->cc);
        C = Cown;
    }
    /* the modal damping matrix Phi' C Phi: diagonal for Rayleigh, modal and
       proportional damping; otherwise the modes are integrated coupled */
    Cm = calloc((size_t)k * (size_t)k, sizeof *Cm);
    if (!Cm) {
        if (Cown)
            cholmod_l_free_sparse(&Cown, sys->cc);
        goto oom;
    }
    double coupling = 0;
    if (C)
        project(C, r.phi, n, k, Cm, tmp);
    for (int j = 0; j < k; j++)
        for (int i = 0; i < j; i++) {
            double dj = Cm[(size_t)j * (size_t)k + (size_t)j], di = Cm[(size_t)i * (size_t)k + (size_t)i];
            double c = fabs(Cm[(size_t)j * (size_t)k + (size_t)i]);
            if (c > 0)
                coupling = fmax(coupling, di > 0 && dj > 0 ? c / sqrt(di * dj) : 1);
        }
    int coupled = coupling > 1e-9 && k <= MRB_MODAL_COUPLED_MAX;
    if (coupling > 1e-3 && !coupled)
        mrb_warning(d, mrb_noloc, "transient: the damping couples the modes (off-diagonal terms up to %.2g of the "
                    "diagonal) and %d modes are too many to integrate coupled (at most %d): the coupling is "
                    "left out; keep fewer modes or use the direct method", coupling, k, MRB_MODAL_COUPLED_MAX);
    info->coupled = coupled;
    info->coupling = coupling;
    for (int j = 0; j < k; j++) {
        const double *phi = r.phi + (size_t)j * (size_t)n;
        for (int s = 0; s < ns; s++) {
            double g = 0;
            for (long i = 0; i < n; i++)
                g += phi[i] * sh[s].F[i];
            G[(size_t)s * (size_t)k + (size_t)j] = g;
        }
    }
    if (Cown)
        cholmod_l_free_sparse(&Cown, sys->cc);
    /* the static correction of the modes left out */
    if (ns > 0 && r.nrigid == 0 && k < n) {
        R = malloc((size_t)n * (size_t)ns * sizeof *R);
        if (!R)
            goto oom;
        for (int s = 0; s < ns; s++)
            memcpy(R + (size_t)s * (size_t)n, sh[s].F, (size_t)n * sizeof *R);
        if ((!kf.sys && mrb_kfactor_make(m, sys, &kf, d)) || mrb_kfactor_solve(&kf, R, ns, d))
            goto done;
        /* how much of each shape's static response the kept modes carry:
           sum_j (phi_j . F)^2 / w_j^2 against F . K^-1 F */
        info->share = 1;
        for (int s = 0; s < ns; s++) {
            double full = 0, kept = 0;
            for (long i = 0; i < n; i++)
                full += sh[s].F[i] * R[(size_t)s * (size_t)n + (size_t)i];
            for (int j = 0; j < k; j++)
                kept += G[(size_t)s * (size_t)k + (size_t)j] * G[(size_t)s * (size_t)k + (size_t)j] / r.lambda[j];
            if (full > 0 && kept / full < info->share) {
                info->share = kept / full;
            }
        }
        if (info->share < 0.9)
            mrb_warning(d, mrb_noloc, "transient: the %d kept modes (%.6g to %.6g Hz) carry only %.1f %% of the "
                        "static response to one of the loads; the rest enters quasi-statically, without its "
                        "dynamics: keep more modes (the load excites modes above %.6g Hz) or use the direct method",
                        k, r.freq[0], r.freq[k - 1], 100 * info->share, r.freq[k - 1]);
        mrb_modal_residual(&r, k, G, R, ns);
        info->corrected = ns;
    } else
        info->corrected = 0;
    info->nshapes = ns;
    if (sys->T) {
        /* from here on, the bodies' coordinates: Phi and R become T Phi, T R */
        if (expand_columns(sys, &r.phi, k) || (R && expand_columns(sys, &R, ns)))
            goto oom;
        n = sys->nfull;
        r.n = n;
    }

    /* the DOFs the output reads */
    long nd = 0;
    dofs = malloc((size_t)n * sizeof *dofs);
    x = calloc((size_t)n, sizeof *x);
    v = calloc((size_t)n, sizeof *v);
    a = calloc((size_t)n, sizeof *a);
    qm = calloc((size_t)k, sizeof *qm);
    vm = calloc((size_t)k, sizeof *vm);
    pm0 = calloc((size_t)k, sizeof *pm0);
    pm1 = calloc((size_t)k, sizeof *pm1);
    hs = calloc((size_t)ns + 1, sizeof *hs);
    h0 = calloc((size_t)ns + 1, sizeof *h0);
    zbuf = calloc(2 * (size_t)k + 2 * (size_t)ns + 1, sizeof *zbuf);
    steps = calloc((size_t)k, sizeof *steps);
    long nout = (long)floor(an->t_end / an->dt + 0.5 + 1e-9);
    int nrow = k + (R ? ns : 0);
    Q = malloc((size_t)nrow * (size_t)(nout + 1) * sizeof *Q);
    if (!dofs || !x || !v || !a || !qm || !vm || !pm0 || !pm1 || !hs || !h0 || !zbuf || !steps || !Q)
        goto oom;
    for (long i = 0; i < n; i++)
        if (need[i])
            dofs[nd++] = i;

    /* p(t) from the shapes */
#define MODAL_P(t, side, p)                                                     \
    do {                                                                        \
        for (int s_ = 0; s_ < ns; s_++)                                         \
            hs[s_] = hval(&sh[s_], (t), (side));                                \
        for (int j_ = 0; j_ < k; j_++) {                                        \
            double x_ = 0;                                                      \
            for (int s_ = 0; s_ < ns; s_++)                                     \
                x_ += G[(size_t)s_ * (size_t)k + (size_t)j_] * hs[s_];          \
            (p)[j_] = x_;                                                       \
        }                                                                       \
    } while (0)

    /* initial state */
    MODAL_P(0, 1, pm0);
    if (an->initial == MRB_IC_STATIC) {
        if (r.nrigid > 0) {
            mrb_error(d, an->loc, "transient: 'initial static' needs a restrained model, and this one has %d "
                      "rigid-body modes", r.nrigid);
            goto done;
        }
        for (int j = 0; j < k; j++)
            qm[j] = pm0[j] / r.lambda[j];
    }
    int nbk = mrb_breakpoints(m, 0, an->t_end, &bk), ib = 0;
    double eps = 1e-12 * an->t_end;
    double t = 0;
    int failed = 0;
    mrb_interrupt_begin();
    polling = 1;
    for (long io = 0; io <= nout; io++) {
        double to = io == nout ? an->t_end : io * an->dt;
        /* advance from t to the output time to, through the breaks */
        while (t < to - 1e-12 * an->t_end) {
            double tb = to;
            while (ib < nbk && bk[ib] <= t + 1e-12 * an->t_end)
                ib++;
            if (ib < nbk && bk[ib] < to - 1e-12 * an->t_end)
                tb = bk[ib];
            double hmax = fmin(an->dt, smooth_step(sh, ns, t, tb));
            int sub = (int)ceil((tb - t) / hmax - 1e-9);
            if (sub < 1)
                sub = 1;
            double h = (tb - t) / sub;
            if (coupled) {
                if (fabs(cs.h - h) > 1e-14 * h && make_cstep(k, ns, r.lambda, Cm, G, h, &cs))
                    goto oom;
            } else
                for (int j = 0; j < k; j++)
                    if (fabs(steps[j].h - h) > 1e-14 * h)
                        make_step(r.lambda[j], Cm[(size_t)j * (size_t)k + (size_t)j], h, &steps[j]);
            for (int u = 0; u < sub; u++) {
                double t1 = u == sub - 1 ? tb : t + h;
                memcpy(h0, hs, (size_t)ns * sizeof *h0);      /* the load functions at t */
                if (u == sub - 1)
                    MODAL_P(at_break(bk, nbk, t1, eps), -1, pm1);   /* the left limit at the end */
                else
                    MODAL_P(t1, 1, pm1);
                if (coupled) {
                    /* (q, v) <- S (q, v, u0, (u1 - u0) / h) */
                    int N = 2 * k + 2 * ns;
                    memcpy(zbuf, qm, (size_t)k * sizeof *zbuf);
                    memcpy(zbuf + k, vm, (size_t)k * sizeof *zbuf);
                    for (int q = 0; q < ns; q++) {
                        zbuf[2 * k + q] = h0[q];
                        zbuf[2 * k + ns + q] = (hs[q] - h0[q]) / h;
                    }
                    for (int i = 0; i < 2 * k; i++) {
                        double y = 0;
                        for (int j = 0; j < N; j++)
                            y += cs.S[(size_t)j * (size_t)(2 * k) + (size_t)i] * zbuf[j];
                        (i < k ? qm : vm)[i < k ? i : i - k] = y;
                    }
                }
                for (int j = 0; !coupled && j < k; j++) {
                    const double *S = steps[j].S;
                    double sl = (pm1[j] - pm0[j]) / h;
                    double q1 = S[0] * qm[j] + S[1] * vm[j] + S[2] * pm0[j] + S[3] * sl;
                    double v1 = S[4] * qm[j] + S[5] * vm[j] + S[6] * pm0[j] + S[7] * sl;
                    qm[j] = q1;
                    vm[j] = v1;
                }
                t = t1;
                st->steps++;
                memcpy(pm0, pm1, (size_t)k * sizeof *pm0);
            }
            MODAL_P(at_break(bk, nbk, t, eps), 1, pm0);     /* after a break: the value from the right */
        }
        t = to;
        /* the outputs: the DOFs read, and the history for the peaks */
        MODAL_P(at_break(bk, nbk, t, eps), 1, pm0);
        for (int j = 0; j < k; j++)
            Q[(size_t)io * (size_t)nrow + (size_t)j] = qm[j];
        if (R)
            for (int s = 0; s < ns; s++)
                Q[(size_t)io * (size_t)nrow + (size_t)(k + s)] = hs[s];
        for (long e = 0; e < nd; e++) {
            long i = dofs[e];
            double xi = 0, vi = 0, ai = 0;
            for (int j = 0; j < k; j++) {
                double ph = r.phi[(size_t)j * (size_t)n + (size_t)i];
                xi += ph * qm[j];
                vi += ph * vm[j];
                double cv = 0;
                if (coupled)
                    for (int l = 0; l < k; l++)
                        cv += Cm[(size_t)l * (size_t)k + (size_t)j] * vm[l];
                else
                    cv = Cm[(size_t)j * (size_t)k + (size_t)j] * vm[j];
                ai += ph * (pm0[j] - cv - r.lambda[j] * qm[j]);
            }
            for (int s = 0; R && s < ns; s++)
                xi += R[(size_t)s * (size_t)n + (size_t)i] * hs[s];
            x[i] = xi;
            v[i] = vi;
            a[i] = ai;
        }
        st->t_reached = t;
        double ag[3];
        if (mrb_base_accel(m, t, 1, ag))
            for (long e = 0; e < nd; e++)
                if (dofs[e] % 6 < 3)
                    a[dofs[e]] += ag[dofs[e] % 6];     /* accelerations absolute, as the direct method */
        if (out(user, t, x, v, a)) {
            failed = 1;                      /* the writer says why */
            break;
        }
        if (mrb_interrupted()) {
            st->partial = 1;
            break;
        }
    }
    mrb_interrupt_end();
    polling = 0;
    if (failed)
        goto done;
    long nrows = st->partial ? (long)floor(st->t_reached / an->dt + 0.5) + 1 : nout + 1;
    /* the peak of every DOF: X = [Phi R] [Q; H], a block of DOFs at a time */
    if (bpeak) {
        /* blocks of DOFs small enough that blk x nrows stays near 64 MB */
        long blk = (long)((64u << 20) / sizeof *bp / (size_t)nrows);
        blk = blk < 1 ? 1 : blk > 4096 ? 4096 : blk;
        blk = blk > n ? n : blk;
        bp = malloc((size_t)blk * (size_t)nrows * sizeof *bp);
        double *B = malloc((size_t)blk * (size_t)nrow * sizeof *B);
        if (!bp || !B) {
            free(B);
            goto oom;
        }
        for (long i0 = 0; i0 < n; i0 += blk) {
            int mb = (int)(i0 + blk <= n ? blk : n - i0), kk = nrow, nc = (int)nrows;
            for (int j = 0; j < k; j++)
                memcpy(B + (size_t)j * (size_t)mb, r.phi + (size_t)j * (size_t)n + (size_t)i0,
                       (size_t)mb * sizeof *B);
            for (int s = 0; R && s < ns; s++)
                memcpy(B + (size_t)(k + s) * (size_t)mb, R + (size_t)s * (size_t)n + (size_t)i0,
                       (size_t)mb * sizeof *B);
            double one = 1, zero = 0;
            dgemm_("N", "N", &mb, &nc, &kk, &one, B, &mb, Q, &kk, &zero, bp, &mb);
            for (long c = 0; c < nrows; c++) {
                double tc = c == nout ? an->t_end : c * an->dt;
                for (int i = 0; i < mb; i++) {
                    double y = fabs(bp[(size_t)c * (size_t)mb + (size_t)i]);
                    double *pk = bpeak + 2 * (i0 + i);
                    if (y > pk[0]) {
                        pk[0] = y;
                        pk[1] = tc;
                    }
                }
            }
        }
        free(B);
    }
    rc = 0;
    goto done;
oom:
    mrb_error(d, mrb_noloc, "transient: out of memory for the modal superposition (%ld DOFs, %d modes)", n, k);
done:
    if (polling)
        mrb_interrupt_end();
    st->wall = now() - t0;
    for (int i = 0; sh && i < ns; i++)
        free(sh[i].F);
    free(sh);
    free(G);
    free(R);
    free(tmp);
    free(Q);
    free(bp);
    free(x);
    free(v);
    free(a);
    free(qm);
    free(vm);
    free(pm0);
    free(pm1);
    free(hs);
    free(h0);
    free(zbuf);
    free(Cm);
    free(cs.S);
    free(dofs);
    free(steps);
    mrb_modal_free(&r);
    mrb_kfactor_free(&kf);
    free(bk);
    return rc;
}
