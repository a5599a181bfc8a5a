/* statespace.c -- the first-order form x' = A x + B u, y = C x + D u with
 * x = (q, q'), u = the load histories' time functions (and gravity), y =
 * the body coordinates and the transient's output points, with the labels
 * of states, inputs and outputs (written by output/statespace.c). */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "base/sparse.h"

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
    mrb_sym3_eig(b->J, w, V);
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
        label(&lab[0], i < n ? "%s%s" : "%s'%s", mrb_dof_label(m, i % n, buf, sizeof buf), "");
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
    for (long i = 0; i < n; i++)
        label(&lab[2], "%s%s", mrb_dof_label(m, i, buf, sizeof buf), "");
    static const char *const ax[3] = {".x", ".y", ".z"};
    for (int p = 0; p < npt; p++)
        for (int k = 0; k < 3; k++)
            label(&lab[2], "%s%s", tr->point[p].name, ax[k]);
    long nout = n + 3L * npt;

    double *Mi = mrb_xmalloc((size_t)m->nbody * 36 * sizeof *Mi);
    for (int b = 0; b < m->nbody; b++)
        block_inverse(&m->body[b], Mi + 36L * b);
    size_t nzA = (size_t)n + 12 * (size_t)(((SuiteSparse_long *)sys->K->p)[n] + ((SuiteSparse_long *)sys->C->p)[n]);
    cholmod_triplet *TA = cholmod_l_allocate_triplet((size_t)N, (size_t)N, nzA, 0, CHOLMOD_REAL, cc);
    cholmod_triplet *TB = cholmod_l_allocate_triplet((size_t)N, (size_t)nin, 6 * (size_t)nin + 6 * (size_t)m->nbody + 1,
                                                     0, CHOLMOD_REAL, cc);
    cholmod_triplet *TC = cholmod_l_allocate_triplet((size_t)nout, (size_t)N, (size_t)n + 12 * (size_t)npt + 1, 0,
                                                     CHOLMOD_REAL, cc);
    cholmod_triplet *TD = cholmod_l_allocate_triplet((size_t)nout, (size_t)nin, 1, 0, CHOLMOD_REAL, cc);
    int rc = -1;
    cholmod_sparse *S[4] = {NULL, NULL, NULL, NULL};   /* A, B, C, D */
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
