/* constraint.c -- joints and multipoint constraints eliminated from the
 * bodies' matrices: each independent equation makes one body coordinate
 * (its slave) a combination of the others, u = T q, and the solvers work
 * on T' M T, T' C T, T' K T.
 *
 * The elimination is sparse Gaussian elimination on the equations in the
 * order of the model (master-slave elimination, as finite-element codes
 * do it for their multipoint constraints): each equation has the slaves
 * found before it substituted, and then its largest remaining coefficient
 * (rotations scaled by the model's size, so that m and rad compare)
 * chooses its slave, a translation of the joint's second body first.  An
 * equation left with nothing is dependent on those before it: it is
 * reported, with the joints it repeats, and dropped.  The slaves'
 * expressions are then back-substituted, so that each is in the masters
 * alone (doc/theory.md "Joints and constraints"). */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "base/sparse.h"
#include "element/element.h"
#include "model/model.h"

#include <cholmod.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEPENDENT_TOL 1e-10     /* an equation reduced below this x its size is dependent */
#define PIVOT_THRESHOLD 0.5     /* a slave within this of the largest coefficient may be chosen */

typedef struct {                /* a sparse combination of coordinates */
    int n;
    long *dof;
    double *c;
} svec;

typedef struct {
    long nf;
    double *acc;                /* the equation being reduced, dense */
    long *touched;              /* the coordinates it has held */
    int ntouched;
    unsigned char *mark;
    long *slave_of;             /* nf: index of the slave it is, -1 master */
    long *slave;                /* the coordinate of each slave */
    svec *expr;                 /* each slave = sum c_j u_j */
    int *owner;                 /* each slave's constraint (global numbering) */
    long nslave, capslave;
    long *heap;                 /* slaves present in acc, by index */
    long nheap;
    unsigned char *inheap;
    double lref;                /* m: the model's size */
} elim;

static void touch(elim *e, long j, double x)
{
    if (!e->mark[j]) {
        e->mark[j] = 1;
        e->touched[e->ntouched++] = j;
        long s = e->slave_of[j];
        if (s >= 0 && !e->inheap[s]) {
            /* push s onto the min-heap */
            long i = e->nheap++;
            e->heap[i] = s;
            while (i > 0 && e->heap[(i - 1) / 2] > e->heap[i]) {
                long t = e->heap[i];
                e->heap[i] = e->heap[(i - 1) / 2];
                e->heap[(i - 1) / 2] = t;
                i = (i - 1) / 2;
            }
            e->inheap[s] = 1;
        }
    }
    e->acc[j] += x;
}

static long heap_pop(elim *e)
{
    long top = e->heap[0];
    e->heap[0] = e->heap[--e->nheap];
    long i = 0;
    for (;;) {
        long l = 2 * i + 1, r = l + 1, s = i;
        if (l < e->nheap && e->heap[l] < e->heap[s])
            s = l;
        if (r < e->nheap && e->heap[r] < e->heap[s])
            s = r;
        if (s == i)
            break;
        long t = e->heap[i];
        e->heap[i] = e->heap[s];
        e->heap[s] = t;
        i = s;
    }
    e->inheap[top] = 0;
    return top;
}

static void clear(elim *e)
{
    for (int k = 0; k < e->ntouched; k++) {
        e->acc[e->touched[k]] = 0;
        e->mark[e->touched[k]] = 0;
    }
    e->ntouched = 0;
    while (e->nheap)
        heap_pop(e);
}

/* Substitute, in the order they were found, every slave acc holds; marks
 * in used[] the constraints whose slaves were substituted. */
static void substitute(elim *e, unsigned char *used)
{
    while (e->nheap) {
        long s = heap_pop(e), j = e->slave[s];
        double a = e->acc[j];
        if (a == 0)
            continue;
        e->acc[j] = 0;
        if (used)
            used[e->owner[s]] = 1;
        const svec *x = &e->expr[s];
        for (int k = 0; k < x->n; k++)
            touch(e, x->dof[k], a * x->c[k]);
    }
}

static double weight(const elim *e, long j, double c)
{
    return j % 6 < 3 ? fabs(c) : fabs(c) / e->lref;
}

/* The model's size: the largest distance of a body's centre or a joint's
 * point from the first body's centre, at least 1 mm. */
static double model_size(const mrb_model *m)
{
    double l = 1e-3;
    const double *o = m->body[0].c;
    for (int b = 0; b < m->nbody; b++)
        for (int i = 0; i < 3; i++)
            l = fmax(l, fabs(m->body[b].c[i] - o[i]));
    for (int k = 0; k < m->njoint; k++)
        for (int i = 0; i < 3; i++)
            l = fmax(l, fabs(m->joint[k].p[i] - o[i]));
    return l;
}

static void free_elim(elim *e)
{
    for (long s = 0; s < e->nslave; s++) {
        free(e->expr[s].dof);
        free(e->expr[s].c);
    }
    free(e->expr);
    free(e->slave);
    free(e->owner);
    free(e->acc);
    free(e->touched);
    free(e->mark);
    free(e->slave_of);
    free(e->heap);
    free(e->inheap);
}

/* acc (without the slave j) as the new slave's expression j = -acc / acc[j] */
static void new_slave(elim *e, long j, int owner)
{
    if (e->nslave == e->capslave) {
        e->capslave = e->capslave ? 2 * e->capslave : 64;
        e->slave = mrb_xrealloc(e->slave, (size_t)e->capslave * sizeof *e->slave);
        e->owner = mrb_xrealloc(e->owner, (size_t)e->capslave * sizeof *e->owner);
        e->expr = mrb_xrealloc(e->expr, (size_t)e->capslave * sizeof *e->expr);
    }
    long s = e->nslave++;
    svec *x = &e->expr[s];
    x->n = 0;
    x->dof = mrb_xmalloc((size_t)e->ntouched * sizeof *x->dof + 1);
    x->c = mrb_xmalloc((size_t)e->ntouched * sizeof *x->c + 1);
    double p = e->acc[j];
    for (int k = 0; k < e->ntouched; k++) {
        long i = e->touched[k];
        if (i == j || e->acc[i] == 0)
            continue;
        x->dof[x->n] = i;
        x->c[x->n++] = -e->acc[i] / p;
    }
    e->slave[s] = j;
    e->owner[s] = owner;
    e->slave_of[j] = s;
}

/* "joint 'a' and constraint 'b'": the constraints marked in used. */
static void name_list(const mrb_model *m, const unsigned char *used, int nc, mrb_buf *b)
{
    int cnt = 0, total = 0;
    for (int k = 0; k < nc; k++)
        total += used[k];
    for (int k = 0, i; k < nc; k++)
        if (used[k]) {
            const mrb_constraint_ops *op = mrb_constraint_at(m, k, &i);
            cnt++;
            mrb_buf_printf(b, "%s%s '%s'", cnt == 1 ? "" : cnt == total ? " and " : ", ", op->kind, op->name(m, i));
        }
}

static int eliminate(const mrb_model *m, elim *e, mrb_system *sys, mrb_diag *d)
{
    int nc = mrb_constraint_count(m), maxt = 1;
    for (int k = 0, i; k < nc; k++) {
        const mrb_constraint_ops *op = mrb_constraint_at(m, k, &i);
        if (op->nterms(m, i) > maxt)
            maxt = op->nterms(m, i);
    }
    long *dof = mrb_xmalloc((size_t)maxt * sizeof *dof);
    double *c = mrb_xmalloc((size_t)maxt * sizeof *c);
    unsigned char *used = mrb_xcalloc((size_t)nc + 1, 1);
    int rc = 0;
    int cap = 0;
    for (int k = 0, i; k < nc; k++) {
        const mrb_constraint_ops *op = mrb_constraint_at(m, k, &i);
        cap += op->nrows(m, i);
    }
    sys->dropped = mrb_xcalloc((size_t)cap + 1, 1);
    for (int k = 0, i; k < nc; k++) {
        const mrb_constraint_ops *op = mrb_constraint_at(m, k, &i);
        int prefer = op->prefer(m, i);
        for (int r = 0, nr = op->nrows(m, i); r < nr; r++) {
            char what[128];
            int nt = op->row(m, i, r, dof, c, what, sizeof what);
            sys->nrows++;
            double size = 0;
            for (int t = 0; t < nt; t++) {
                touch(e, dof[t], c[t]);
                size = fmax(size, weight(e, dof[t], c[t]));
            }
            memset(used, 0, (size_t)nc);
            substitute(e, used);
            /* the slave: the largest coefficient left, within the threshold
               a translation before a rotation and the preferred body first */
            double wmax = 0;
            for (int t = 0; t < e->ntouched; t++)
                wmax = fmax(wmax, weight(e, e->touched[t], e->acc[e->touched[t]]));
            if (!(wmax > DEPENDENT_TOL * size)) {
                mrb_buf b = {0};
                used[k] = 0;
                name_list(m, used, nc, &b);
                sys->nredundant++;
                sys->dropped[sys->nrows - 1] = 1;
                mrb_warning(d, op->loc(m, i), "%s '%s': its %s is already held by %s; the equation is dependent "
                            "and is dropped (its reaction is carried by the others)", op->kind, op->name(m, i),
                            what, b.len ? b.s : "its own other equations");
                free(b.s);
                clear(e);
                continue;
            }
            long best = -1;
            int bestkey = -1;
            double bestw = 0;
            for (int t = 0; t < e->ntouched; t++) {
                long j = e->touched[t];
                double w = weight(e, j, e->acc[j]);
                if (w < PIVOT_THRESHOLD * wmax)
                    continue;
                int key = 2 * (j % 6 < 3) + (prefer >= 0 && j / 6 == prefer);
                if (key > bestkey || (key == bestkey && w > bestw)) {
                    best = j;
                    bestkey = key;
                    bestw = w;
                }
            }
            new_slave(e, best, k);
            clear(e);
        }
    }
    free(used);
    free(dof);
    free(c);
    if (e->nslave >= sys->nfull) {
        int i;
        const mrb_constraint_ops *op = mrb_constraint_at(m, e->owner[e->nslave - 1], &i);
        mrb_error(d, op->loc(m, i), "the joints and constraints hold every coordinate of the model, the last one "
                  "with %s '%s': nothing is left to move (%ld independent equations on %ld coordinates)", op->kind,
                  op->name(m, i), e->nslave, sys->nfull);
        rc = -1;
    }
    return rc;
}

/* Each slave in the masters alone: back-substitute, the last found first. */
static void back_substitute(elim *e)
{
    for (long s = e->nslave - 1; s >= 0; s--) {
        svec *x = &e->expr[s];
        for (int k = 0; k < x->n; k++)
            touch(e, x->dof[k], x->c[k]);
        /* the slaves in it were found after s and are final */
        for (int k = 0; k < e->ntouched; k++) {
            long j = e->touched[k], t = e->slave_of[j];
            double a = e->acc[j];
            if (t < 0 || a == 0)
                continue;
            e->acc[j] = 0;
            const svec *y = &e->expr[t];
            for (int l = 0; l < y->n; l++)
                touch(e, y->dof[l], a * y->c[l]);
        }
        x->n = 0;
        x->dof = mrb_xrealloc(x->dof, ((size_t)e->ntouched + 1) * sizeof *x->dof);
        x->c = mrb_xrealloc(x->c, ((size_t)e->ntouched + 1) * sizeof *x->c);
        for (int k = 0; k < e->ntouched; k++) {
            long j = e->touched[k];
            if (e->slave_of[j] < 0 && e->acc[j] != 0) {
                x->dof[x->n] = j;
                x->c[x->n++] = e->acc[j];
            }
        }
        clear(e);
    }
}

/* T' A T of a symmetric A (upper part stored), upper part stored. */
static cholmod_sparse *project(cholmod_sparse *A, cholmod_sparse *T, cholmod_sparse *Tt, cholmod_common *cc)
{
    if (!A)
        return NULL;
    cholmod_sparse *Au = cholmod_l_copy(A, 0, 1, cc);
    cholmod_sparse *AT = Au ? cholmod_l_ssmult(Au, T, 0, 1, 1, cc) : NULL;
    cholmod_sparse *R = AT ? cholmod_l_ssmult(Tt, AT, 1, 1, 1, cc) : NULL;
    cholmod_l_free_sparse(&Au, cc);
    cholmod_l_free_sparse(&AT, cc);
    return R;
}

/* T' A T with the entries that cancel to roundoff set to zero: a
 * coordinate no element holds (a free motion of jointed bodies) must keep
 * an exact zero, or the rigid-body count takes roundoff for stiffness.  An
 * entry is roundoff when it is below CANCEL_TOL of |T|' |A| |T|. */
#define CANCEL_TOL (64 * DBL_EPSILON)
static cholmod_sparse *project_clean(cholmod_sparse *A, cholmod_sparse *T, cholmod_sparse *Tt, cholmod_common *cc)
{
    cholmod_sparse *R = project(A, T, Tt, cc);
    if (!R)
        return NULL;
    cholmod_sparse *Aa = cholmod_l_copy_sparse(A, cc), *Ta = cholmod_l_copy_sparse(T, cc);
    cholmod_sparse *Tta = cholmod_l_copy_sparse(Tt, cc);
    cholmod_sparse *Ra = NULL;
    if (Aa && Ta && Tta) {
        cholmod_sparse *S[3] = {Aa, Ta, Tta};
        for (int k = 0; k < 3; k++) {
            double *x = S[k]->x;
            for (SuiteSparse_long e = 0, nz = ((SuiteSparse_long *)S[k]->p)[S[k]->ncol]; e < nz; e++)
                x[e] = fabs(x[e]);
        }
        Ra = project(Aa, Ta, Tta, cc);
    }
    if (Ra && Ra->ncol == R->ncol &&
        !memcmp(Ra->p, R->p, (R->ncol + 1) * sizeof(SuiteSparse_long)) &&
        !memcmp(Ra->i, R->i, (size_t)((SuiteSparse_long *)R->p)[R->ncol] * sizeof(SuiteSparse_long))) {
        double *x = R->x;
        const double *xa = Ra->x;
        for (SuiteSparse_long e = 0, nz = ((SuiteSparse_long *)R->p)[R->ncol]; e < nz; e++)
            if (fabs(x[e]) <= CANCEL_TOL * xa[e])
                x[e] = 0;
    }
    cholmod_l_free_sparse(&Aa, cc);
    cholmod_l_free_sparse(&Ta, cc);
    cholmod_l_free_sparse(&Tta, cc);
    cholmod_l_free_sparse(&Ra, cc);
    return R;
}

int mrb_constraints_reduce(const mrb_model *m, mrb_system *sys, mrb_diag *d)
{
    long nf = sys->n;
    sys->nfull = nf;
    if (mrb_constraint_count(m) == 0)
        return 0;
    cholmod_common *cc = sys->cc;
    elim e;
    memset(&e, 0, sizeof e);
    e.nf = nf;
    e.acc = mrb_xcalloc((size_t)nf, sizeof *e.acc);
    e.touched = mrb_xmalloc((size_t)nf * sizeof *e.touched);
    e.mark = mrb_xcalloc((size_t)nf, 1);
    e.slave_of = mrb_xmalloc((size_t)nf * sizeof *e.slave_of);
    e.heap = mrb_xmalloc((size_t)nf * sizeof *e.heap);
    e.inheap = mrb_xcalloc((size_t)nf, 1);
    for (long j = 0; j < nf; j++)
        e.slave_of[j] = -1;
    e.lref = model_size(m);
    int rc = eliminate(m, &e, sys, d);
    if (rc) {
        free_elim(&e);
        return -1;
    }
    back_substitute(&e);
    long n = nf - e.nslave, *col = mrb_xmalloc((size_t)nf * sizeof *col);
    sys->master = mrb_xmalloc((size_t)n * sizeof *sys->master);
    size_t nz = (size_t)n;
    for (long j = 0, k = 0; j < nf; j++) {
        col[j] = e.slave_of[j] < 0 ? k : -1;
        if (e.slave_of[j] < 0)
            sys->master[k++] = j;
    }
    for (long s = 0; s < e.nslave; s++)
        nz += (size_t)e.expr[s].n;
    cholmod_triplet *TT = cholmod_l_allocate_triplet((size_t)nf, (size_t)n, nz + 1, 0, CHOLMOD_REAL, cc);
    if (TT) {
        SuiteSparse_long *ti = TT->i, *tj = TT->j;
        double *tx = TT->x;
        size_t z = 0;
        for (long k = 0; k < n; k++, z++) {
            ti[z] = sys->master[k];
            tj[z] = k;
            tx[z] = 1;
        }
        for (long s = 0; s < e.nslave; s++)
            for (int k = 0; k < e.expr[s].n; k++, z++) {
                ti[z] = e.slave[s];
                tj[z] = col[e.expr[s].dof[k]];
                tx[z] = e.expr[s].c[k];
            }
        TT->nnz = z;
        sys->T = cholmod_l_triplet_to_sparse(TT, z, cc);
        cholmod_l_free_triplet(&TT, cc);
    }
    free(col);
    free_elim(&e);
    cholmod_sparse *Tt = sys->T ? cholmod_l_transpose(sys->T, 1, cc) : NULL;
    if (!Tt) {
        mrb_error(d, mrb_noloc, "out of memory eliminating the joints");
        return -1;
    }
    sys->Mf = sys->M;
    sys->Cf = sys->C;
    sys->Kf = sys->K;
    sys->Klf = sys->Kl;
    sys->M = project(sys->Mf, sys->T, Tt, cc);
    sys->C = project_clean(sys->Cf, sys->T, Tt, cc);
    sys->K = project_clean(sys->Kf, sys->T, Tt, cc);
    sys->Kl = sys->Klf ? project_clean(sys->Klf, sys->T, Tt, cc) : NULL;
    int sok = 1;
    for (int k = 0; k < sys->nvar; k++) {          /* the mounts' unit stamps, reduced as K */
        cholmod_sparse *R = project_clean(sys->S[k], sys->T, Tt, cc);
        cholmod_l_free_sparse(&sys->S[k], cc);
        sys->S[k] = R;
        sok &= R != NULL;
    }
    cholmod_l_free_sparse(&Tt, cc);
    sys->n = n;
    if (!sys->M || !sys->C || !sys->K || (sys->Klf && !sys->Kl) || !sok) {
        mrb_error(d, mrb_noloc, "out of memory eliminating the joints");
        return -1;
    }
    return 0;
}

/* Only C changes after the elimination (modal damping): T' Cf T again. */
int mrb_constraints_update_c(mrb_system *sys)
{
    if (!sys->T)
        return 0;
    cholmod_common *cc = sys->cc;
    cholmod_sparse *Tt = cholmod_l_transpose(sys->T, 1, cc);
    cholmod_sparse *C = Tt ? project_clean(sys->Cf, sys->T, Tt, cc) : NULL;
    cholmod_l_free_sparse(&Tt, cc);
    if (!C)
        return -1;
    mrb_sparse_free_sharing(&sys->C, sys->K, cc);
    sys->C = C;
    return 0;
}

void mrb_system_expand(const mrb_system *sys, const double *q, double *u)
{
    if (!sys->T) {
        if (u != q)
            memcpy(u, q, (size_t)sys->n * sizeof *u);
        return;
    }
    const SuiteSparse_long *p = sys->T->p, *ix = sys->T->i;
    const double *x = sys->T->x;
    memset(u, 0, (size_t)sys->nfull * sizeof *u);
    for (long j = 0; j < sys->n; j++)
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++)
            u[ix[k]] += x[k] * q[j];
}

void mrb_system_reduce(const mrb_system *sys, const double *f, double *fq)
{
    if (!sys->T) {
        if (fq != f)
            memcpy(fq, f, (size_t)sys->n * sizeof *fq);
        return;
    }
    const SuiteSparse_long *p = sys->T->p, *ix = sys->T->i;
    const double *x = sys->T->x;
    for (long j = 0; j < sys->n; j++) {
        double s = 0;
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++)
            s += x[k] * f[ix[k]];
        fq[j] = s;
    }
}

const cholmod_sparse *mrb_system_full(const mrb_system *sys, char which)
{
    int t = sys->T != NULL;
    switch (which) {
    case 'M': return t ? sys->Mf : sys->M;
    case 'C': return t ? sys->Cf : sys->C;
    case 'K': return t ? sys->Kf : sys->K;
    default: return t ? sys->Klf : sys->Kl;
    }
}
