/* statespace.c -- the first-order form x' = A x + B u, y = C x + D u with
 * x = (q, q'), u = the load histories' time functions (and gravity), y =
 * the body coordinates and the transient's output points, with the labels
 * of states, inputs and outputs (written by output/statespace.c). */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "base/sparse.h"
#include "model/model.h"

#include <cholmod.h>
#include <stdlib.h>
#include <string.h>

static void label(mrb_labels *l, const char *fmt, const char *a, const char *b)
{
    l->s = mrb_xrealloc(l->s, (size_t)(l->n + 1) * sizeof *l->s);
    char buf[512];
    snprintf(buf, sizeof buf, fmt, a, b);
    l->s[l->n++] = mrb_xstrdup(buf);
}

static void free_labels(mrb_labels *l)
{
    for (int i = 0; i < l->n; i++)
        free(l->s[i]);
    free(l->s);
}

/* the inverse of body b's 6 x 6 mass block: diag(1/m) and J^-1 */
static void block_inverse(const mrb_body *b, double Mi[36])
{
    memset(Mi, 0, 36 * sizeof *Mi);
    for (int i = 0; i < 3; i++)
        Mi[7 * i] = 1 / b->mass;
    double w[3], V[9];
    mrb_sym3_eig(b->pr->J, w, V);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                s += V[3 * i + k] * V[3 * j + k] / w[k];
            Mi[6 * (3 + i) + 3 + j] = s;
        }
}

static void put(cholmod_triplet *T, long i, long j, double x)
{
    if (x == 0)
        return;
    long k = (long)T->nnz++;
    ((SuiteSparse_long *)T->i)[k] = i;
    ((SuiteSparse_long *)T->j)[k] = j;
    ((double *)T->x)[k] = x;
}

/* rows n.. of A: -M^-1 S (S = K or C, symmetric upper) into columns off.. */
static void minv_times(cholmod_triplet *T, const double *Mi, const cholmod_sparse *S, long n, long off)
{
    const SuiteSparse_long *p = S->p, *ix = S->i;
    const double *x = S->x;
    for (long c = 0; c < n; c++)
        for (SuiteSparse_long k = p[c]; k < p[c + 1]; k++) {
            long s = ix[k];
            for (int side = 0; side < 2; side++) {
                long row = side ? c : s, col = side ? s : c;
                if (side && s == c)
                    break;
                long b = row / 6, rl = row % 6;
                for (int r = 0; r < 6; r++)
                    put(T, n + 6 * b + r, off + col, -Mi[36 * b + 6 * r + rl] * x[k]);
            }
        }
}

static cholmod_sparse *to_sparse(cholmod_triplet **T, cholmod_common *cc);

/* The load vector (bodies' coordinates) of input column col: a load term,
 * gravity, or a unit base acceleration along an axis (relative to the
 * base: -m on each body's translation). */
static void input_vector(const mrb_model *m, int col, double *g)
{
    memset(g, 0, 6 * (size_t)m->nbody * sizeof *g);
    for (int l = 0; l < m->nload; l++)
        for (int k = 0; k < m->load[l].nterm; k++, col--)
            if (col == 0) {
                mrb_term_wrench(m, &m->load[l], &m->load[l].term[k], g + 6L * m->load[l].body);
                return;
            }
    if (m->has_gravity && col-- == 0) {
        for (int b = 0; b < m->nbody; b++)
            for (int i = 0; i < 3; i++)
                g[6L * b + i] = m->body[b].mass * m->gravity[i];
        return;
    }
    for (int b = 0; b < m->nbody; b++)
        g[6L * b + col] = -m->body[b].mass;
}

/* A, B, C of a model with joints or constraints, in the coordinates q
 * that stay free: M^-1 K and M^-1 C by sparse solves with the factor of
 * T' M T (no longer block-diagonal), B = M^-1 T' g of each input, and the
 * outputs u = T q and the points' motion P T q. */
static int build_reduced(const mrb_model *m, const mrb_system *sys, const mrb_analysis *tr, int npt, int nin,
                         cholmod_sparse *S[4], mrb_diag *d)
{
    cholmod_common *cc = sys->cc;
    long n = sys->n, N = 2 * n, nf = sys->nfull, nout = nf + 3L * npt;
    int rc = -1;
    cholmod_factor *L = cholmod_l_analyze(sys->M, cc);
    cholmod_sparse *Ku = NULL, *Cu = NULL, *X = NULL, *Y = NULL;
    cholmod_triplet *TA = NULL, *TB = NULL, *TC = NULL, *TD = NULL;
    cholmod_dense *b = NULL, *x = NULL;
    double *g = NULL;
    if (!L || !cholmod_l_factorize(sys->M, L, cc) || cc->status != CHOLMOD_OK) {
        mrb_error(d, mrb_noloc, "statespace: the mass matrix of the free coordinates is not positive definite");
        goto done;
    }
    Ku = cholmod_l_copy(sys->K, 0, 1, cc);
    Cu = cholmod_l_copy(sys->C, 0, 1, cc);
    X = Ku ? cholmod_l_spsolve(CHOLMOD_A, L, Ku, cc) : NULL;
    Y = Cu ? cholmod_l_spsolve(CHOLMOD_A, L, Cu, cc) : NULL;
    if (!X || !Y)
        goto oom;
    long nzx = ((SuiteSparse_long *)X->p)[n], nzy = ((SuiteSparse_long *)Y->p)[n];
    long nzt = ((SuiteSparse_long *)sys->T->p)[n];
    TA = cholmod_l_allocate_triplet((size_t)N, (size_t)N, (size_t)(n + nzx + nzy) + 1, 0, CHOLMOD_REAL, cc);
    TB = cholmod_l_allocate_triplet((size_t)N, (size_t)nin, (size_t)n * (size_t)nin + 1, 0, CHOLMOD_REAL, cc);
    TC = cholmod_l_allocate_triplet((size_t)nout, (size_t)N, (size_t)nzt * (1 + 9 * (size_t)npt) + 1, 0,
                                    CHOLMOD_REAL, cc);
    TD = cholmod_l_allocate_triplet((size_t)nout, (size_t)nin, 1, 0, CHOLMOD_REAL, cc);
    b = cholmod_l_zeros((size_t)n, 1, CHOLMOD_REAL, cc);
    g = malloc((size_t)nf * sizeof *g);
    if (!TA || !TB || !TC || !TD || !b || !g)
        goto oom;
    for (long i = 0; i < n; i++)
        put(TA, i, n + i, 1);
    for (int w = 0; w < 2; w++) {
        const cholmod_sparse *Z = w ? Y : X;
        const SuiteSparse_long *zp = Z->p, *zi = Z->i;
        const double *zx = Z->x;
        for (long j = 0; j < n; j++)
            for (SuiteSparse_long k = zp[j]; k < zp[j + 1]; k++)
                put(TA, n + zi[k], (w ? n : 0) + j, -zx[k]);
    }
    for (int col = 0; col < nin; col++) {
        input_vector(m, col, g);
        mrb_system_reduce(sys, g, b->x);
        x = cholmod_l_solve(CHOLMOD_A, L, b, cc);
        if (!x)
            goto oom;
        for (long i = 0; i < n; i++)
            put(TB, n + i, col, ((double *)x->x)[i]);
        cholmod_l_free_dense(&x, cc);
    }
    const SuiteSparse_long *tp = sys->T->p, *ti = sys->T->i;
    const double *tx = sys->T->x;
    for (long c = 0; c < n; c++)
        for (SuiteSparse_long k = tp[c]; k < tp[c + 1]; k++) {
            long row = ti[k], body = row / 6, loc = row % 6;
            put(TC, row, c, tx[k]);
            for (int p = 0; p < npt; p++) {      /* u + theta x r = u - [r]x theta */
                const mrb_opoint *op = &tr->point[p];
                if (op->body != body)
                    continue;
                long o = nf + 3L * p;
                if (loc < 3) {
                    put(TC, o + loc, c, tx[k]);
                    continue;
                }
                double r[3], G[9];
                for (int i = 0; i < 3; i++)
                    r[i] = op->p[i] - m->body[body].c[i];
                mrb_skew(r, G);
                for (int i = 0; i < 3; i++)
                    put(TC, o + i, c, -G[3 * i + loc - 3] * tx[k]);
            }
        }
    S[0] = to_sparse(&TA, cc);
    S[1] = to_sparse(&TB, cc);
    S[2] = to_sparse(&TC, cc);
    S[3] = to_sparse(&TD, cc);
    if (!S[0] || !S[1] || !S[2] || !S[3])
        goto oom;
    rc = 0;
    goto done;
oom:
    mrb_error(d, mrb_noloc, "statespace: out of memory");
done:
    cholmod_l_free_factor(&L, cc);
    cholmod_l_free_sparse(&Ku, cc);
    cholmod_l_free_sparse(&Cu, cc);
    cholmod_l_free_sparse(&X, cc);
    cholmod_l_free_sparse(&Y, cc);
    cholmod_l_free_triplet(&TA, cc);
    cholmod_l_free_triplet(&TB, cc);
    cholmod_l_free_triplet(&TC, cc);
    cholmod_l_free_triplet(&TD, cc);
    cholmod_l_free_dense(&b, cc);
    cholmod_l_free_dense(&x, cc);
    free(g);
    return rc;
}

static cholmod_sparse *to_sparse(cholmod_triplet **T, cholmod_common *cc)
{
    cholmod_sparse *A = cholmod_l_triplet_to_sparse(*T, (size_t)(*T)->nnz, cc);
    cholmod_l_free_triplet(T, cc);
    return A;
}

void mrb_statespace_free(mrb_statespace *ss)
{
    if (ss->sys) {
        cholmod_common *cc = ss->sys->cc;
        cholmod_l_free_sparse(&ss->A, cc);
        cholmod_l_free_sparse(&ss->B, cc);
        cholmod_l_free_sparse(&ss->C, cc);
        cholmod_l_free_sparse(&ss->D, cc);
    }
    for (int i = 0; i < 3; i++)
        free_labels(&ss->label[i]);
    memset(ss, 0, sizeof *ss);
}

int mrb_statespace_build(const mrb_model *m, const mrb_system *sys, mrb_statespace *ss, mrb_diag *d)
{
    memset(ss, 0, sizeof *ss);
    ss->sys = sys;
    if (sys->Kl)
        mrb_warning(d, mrb_noloc, "the loss factors of the mounts have no place in a real state-space model and "
                    "are left out (give the mounts viscous 'damping' for it)");
    cholmod_common *cc = sys->cc;
    long n = sys->n, N = 2 * n;
    mrb_labels *lab = ss->label;
    char buf[300];
    for (long i = 0; i < N; i++)
        label(&lab[0], i < n ? "%s%s" : "%s'%s",
              mrb_dof_label(m, sys->master ? sys->master[i % n] : i % n, buf, sizeof buf), "");
    /* inputs: one per load term, and gravity */
    int nin = 0;
    for (int l = 0; l < m->nload; l++)
        nin += m->load[l].nterm;
    nin += m->has_gravity;
    int base = m->base == MRB_BASE_ACCELERATION;   /* the base acceleration: three inputs */
    nin += 3 * base;
    for (int l = 0; l < m->nload; l++)
        for (int k = 0; k < m->load[l].nterm; k++) {
            char t[64];
            snprintf(t, sizeof t, ".%s%d", m->load[l].term[k].what == MRB_LOAD_FORCE ? "force" : "moment", k + 1);
            label(&lab[1], "%s%s", m->load[l].name, t);
        }
    if (m->has_gravity)
        label(&lab[1], "%s%s", "gravity", "");
    static const char *const bax[3] = {"base.ax", "base.ay", "base.az"};
    for (int i = 0; base && i < 3; i++)
        label(&lab[1], "%s%s", bax[i], "");
    if (m->base && !base)
        mrb_warning(d, mrb_noloc, "the base motion enters the state-space model as an acceleration; this model "
                    "gives it as a displacement or velocity, so it is left out");
    /* outputs: every body coordinate, then the transient's points */
    const mrb_analysis *tr = NULL;
    for (int i = 0; i < m->nanalysis; i++)
        if (m->analysis[i].kind == MRB_AN_TRANSIENT && !tr)
            tr = &m->analysis[i];
    int npt = tr ? tr->npoint : 0;
    for (long i = 0; i < sys->nfull; i++)
        label(&lab[2], "%s%s", mrb_dof_label(m, i, buf, sizeof buf), "");
    static const char *const ax[3] = {".x", ".y", ".z"};
    for (int p = 0; p < npt; p++)
        for (int k = 0; k < 3; k++)
            label(&lab[2], "%s%s", tr->point[p].name, ax[k]);
    long nout = n + 3L * npt;
    int rc = -1;
    cholmod_sparse *S[4] = {NULL, NULL, NULL, NULL};   /* A, B, C, D */
    double *Mi = NULL;
    cholmod_triplet *TA = NULL, *TB = NULL, *TC = NULL, *TD = NULL;
    if (sys->T) {
        if (build_reduced(m, sys, tr, npt, nin, S, d))
            goto done;
        goto check;
    }

    Mi = mrb_xmalloc((size_t)m->nbody * 36 * sizeof *Mi);
    for (int b = 0; b < m->nbody; b++)
        block_inverse(&m->body[b], Mi + 36L * b);
    size_t nzA = (size_t)n + 12 * (size_t)(((SuiteSparse_long *)sys->K->p)[n] + ((SuiteSparse_long *)sys->C->p)[n]);
    TA = cholmod_l_allocate_triplet((size_t)N, (size_t)N, nzA, 0, CHOLMOD_REAL, cc);
    TB = cholmod_l_allocate_triplet((size_t)N, (size_t)nin, 6 * (size_t)nin + 6 * (size_t)m->nbody + 1,
                                                     0, CHOLMOD_REAL, cc);
    TC = cholmod_l_allocate_triplet((size_t)nout, (size_t)N, (size_t)n + 12 * (size_t)npt + 1, 0,
                                                     CHOLMOD_REAL, cc);
    TD = cholmod_l_allocate_triplet((size_t)nout, (size_t)nin, 1, 0, CHOLMOD_REAL, cc);
    if (!TA || !TB || !TC || !TD) {
        mrb_error(d, mrb_noloc, "statespace: out of memory");
        goto done;
    }
    for (long i = 0; i < n; i++)
        put(TA, i, n + i, 1);
    minv_times(TA, Mi, sys->K, n, 0);
    minv_times(TA, Mi, sys->C, n, n);
    /* B: M^-1 G(r)^T amp per load term; gravity: g on each translation */
    int col = 0;
    for (int l = 0; l < m->nload; l++) {
        const mrb_load *ld = &m->load[l];
        const mrb_body *b = &m->body[ld->body];
        for (int k = 0; k < ld->nterm; k++, col++) {
            double g6[6] = {0}, r[3], mom[3];
            const mrb_term *t = &ld->term[k];
            for (int i = 0; i < 3; i++)
                r[i] = ld->p[i] - b->c[i];
            if (t->what == MRB_LOAD_FORCE) {
                mrb_cross(r, t->amp, mom);
                for (int i = 0; i < 3; i++) {
                    g6[i] = t->amp[i];
                    g6[3 + i] = mom[i];
                }
            } else
                for (int i = 0; i < 3; i++)
                    g6[3 + i] = t->amp[i];
            const double *Mb = Mi + 36L * ld->body;
            for (int i = 0; i < 6; i++) {
                double s = 0;
                for (int j = 0; j < 6; j++)
                    s += Mb[6 * i + j] * g6[j];
                put(TB, n + 6L * ld->body + i, col, s);
            }
        }
    }
    if (m->has_gravity) {
        for (int b = 0; b < m->nbody; b++)
            for (int i = 0; i < 3; i++)
                put(TB, n + 6L * b + i, col, m->gravity[i]);
        col++;
    }
    /* relative to the base: q_rel'' = ... - R a_g */
    for (int i = 0; base && i < 3; i++, col++)
        for (int b = 0; b < m->nbody; b++)
            put(TB, n + 6L * b + i, col, -1);
    for (long i = 0; i < n; i++)
        put(TC, i, i, 1);
    for (int p = 0; p < npt; p++) {          /* u + theta x r */
        const mrb_opoint *op = &tr->point[p];
        double r[3];
        for (int i = 0; i < 3; i++)
            r[i] = op->p[i] - m->body[op->body].c[i];
        long o = 6L * op->body, row = n + 3L * p;
        for (int i = 0; i < 3; i++)
            put(TC, row + i, o + i, 1);
        double G[9];
        mrb_skew(r, G);                      /* theta x r = -[r]x theta */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                put(TC, row + i, o + 3 + j, -G[3 * i + j]);
    }
    S[0] = to_sparse(&TA, cc);
    S[1] = to_sparse(&TB, cc);
    S[2] = to_sparse(&TC, cc);
    S[3] = to_sparse(&TD, cc);
    if (!S[0] || !S[1] || !S[2] || !S[3]) {
        mrb_error(d, mrb_noloc, "statespace: out of memory");
        goto done;
    }
check:
    for (int i = 0; i < 4; i++)
        if (!mrb_sparse_finite(S[i])) {
            mrb_error(d, mrb_noloc, "statespace: %c has entries that are not finite numbers: M^-1 K or M^-1 C "
                      "overflows (a mass or inertia too small for its stiffness)", "ABCD"[i]);
            goto done;
        }
    ss->A = S[0];
    ss->B = S[1];
    ss->C = S[2];
    ss->D = S[3];
    S[0] = S[1] = S[2] = S[3] = NULL;
    rc = 0;
done:
    cholmod_l_free_triplet(&TA, cc);
    cholmod_l_free_triplet(&TB, cc);
    cholmod_l_free_triplet(&TC, cc);
    cholmod_l_free_triplet(&TD, cc);
    for (int i = 0; i < 4; i++)
        cholmod_l_free_sparse(&S[i], cc);
    free(Mi);
    if (rc)
        mrb_statespace_free(ss);
    return rc;
}
