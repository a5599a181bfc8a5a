/* window.c -- the moving window of a direct transient: the load shapes and
 * the seeds, the BFS layers from them through the graph of K + C + M, the
 * window's growth and its edge test, the principal submatrices and the
 * loads on it, gather and scatter (see window.h, doc/theory.md). */
#include "config.h"
#include "solve/window.h"
#include "model/model.h"
#include "base/sparse.h"
#include "base/util.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define FIRST_DEPTH 4    /* BFS layers of the first window */

void mrb_window_free(mrb_window *w)
{
    for (int k = 0; k < w->nshape; k++) {
        free(w->shape[k].i);
        free(w->shape[k].x);
        free(w->shape[k].wi);
        free(w->shape[k].wx);
    }
    free(w->shape);
    free(w->idx);
    free(w->pos);
    free(w->level);
    free(w->qref);
    memset(w, 0, sizeof *w);
}

/* Keep the nonzeros of the dense fq (nsys) as shape sh; 0 or -1. */
static int keep_shape(mrb_window *w, const double *fq, const mrb_term *tm, int axis)
{
    mrb_wshape *sh = &w->shape[w->nshape++];
    memset(sh, 0, sizeof *sh);
    sh->tm = tm;
    sh->axis = axis;
    long nz = 0;
    for (long j = 0; j < w->nsys; j++)
        nz += fq[j] != 0;
    sh->i = malloc((size_t)(nz ? nz : 1) * sizeof *sh->i);
    sh->x = malloc((size_t)(nz ? nz : 1) * sizeof *sh->x);
    sh->wi = malloc((size_t)(nz ? nz : 1) * sizeof *sh->wi);
    sh->wx = malloc((size_t)(nz ? nz : 1) * sizeof *sh->wx);
    if (!sh->i || !sh->x || !sh->wi || !sh->wx)
        return -1;
    for (long j = 0; j < w->nsys; j++)
        if (fq[j] != 0) {
            sh->i[sh->nnz] = j;
            sh->x[sh->nnz++] = fq[j];
        }
    return 0;
}

/* The shapes of the loads in the solver's coordinates, g_q = T' g.  A load
 * term's g has six entries on its body; its T' g is gathered from the rows
 * of T (the columns of Tt) into fq, which is zero on entry and on return. */
static int build_shapes(mrb_window *w, const mrb_model *m, const mrb_system *sys, double *fq, double *ffull)
{
    int nterm = 0;
    for (int l = 0; l < m->nload; l++)
        nterm += m->load[l].nterm;
    w->shape = calloc((size_t)nterm + 4, sizeof *w->shape);
    if (!w->shape)
        return -1;
    cholmod_sparse *Tt = sys->T ? cholmod_l_transpose(sys->T, 1, sys->cc) : NULL;
    if (sys->T && !Tt)
        return -1;
    int rc = 0;
    for (int l = 0; l < m->nload && !rc; l++) {
        const mrb_load *ld = &m->load[l];
        for (int k = 0; k < ld->nterm && !rc; k++) {
            double g[6];
            mrb_term_wrench(m, ld, &ld->term[k], g);
            long b0 = 6L * ld->body;
            for (int r = 0; r < 6; r++) {
                if (!Tt) {
                    fq[b0 + r] += g[r];
                    continue;
                }
                const SuiteSparse_long *p = Tt->p, *ix = Tt->i;
                const double *x = Tt->x;
                for (SuiteSparse_long e = p[b0 + r]; e < p[b0 + r + 1]; e++)
                    fq[ix[e]] += x[e] * g[r];
            }
            rc = keep_shape(w, fq, &ld->term[k], 0);
            /* back to zero: a touched entry is either kept or exactly 0 */
            for (long e = 0; !rc && e < w->shape[w->nshape - 1].nnz; e++)
                fq[w->shape[w->nshape - 1].i[e]] = 0;
        }
    }
    cholmod_l_free_sparse(&Tt, sys->cc);
    /* gravity (axis -1) and the base's three axes: m g, -m e_i on every body */
    for (int a = -1; a < 3 && !rc; a++) {
        if (a < 0 ? !m->has_gravity : m->base != MRB_BASE_ACCELERATION)
            continue;
        memset(ffull, 0, (size_t)sys->nfull * sizeof *ffull);
        for (int b = 0; b < m->nbody; b++)
            for (int i = 0; i < 3; i++)
                ffull[6L * b + i] = a < 0 ? m->body[b].mass * m->gravity[i] : i == a ? -m->body[b].mass : 0;
        mrb_system_reduce(sys, ffull, fq);
        rc = keep_shape(w, fq, NULL, a);
        memset(fq, 0, (size_t)w->nsys * sizeof *fq);
    }
    return rc;
}

/* level[] = BFS layers from the seeds (level 0) through the graph of the
 * union of the patterns of A[0..na) (each one triangle, so both directions
 * of each entry; a matrix whose pattern A[0]'s holds adds nothing). */
static int bfs_levels(mrb_window *w, const cholmod_sparse *const *A, int na)
{
    long n = w->nsys;
    int use[MRB_WINDOW_MAX];
    size_t nz = 0;
    for (int k = 0; k < na; k++) {
        use[k] = k == 0 || !mrb_pattern_holds(A[0], A[k]);
        nz += use[k] ? 2 * (size_t)((const SuiteSparse_long *)A[k]->p)[A[k]->ncol] : 0;
    }
    /* the neighbours as 4-byte DOF numbers (mrb_window_init makes a window
       of more than INT_MAX DOFs whole), half the memory of a million
       bodies' 4 x 10^7 entries */
    long *start = calloc((size_t)n + 1, sizeof *start);
    int *adj = malloc((nz ? nz : 1) * sizeof *adj), *queue = malloc((size_t)(n ? n : 1) * sizeof *queue);
    int rc = -1;
    if (!start || !adj || !queue)
        goto done;
    for (int pass = 0; pass < 2; pass++) {     /* count the neighbours of each DOF, then list them */
        for (int k = 0; k < na; k++) {
            const SuiteSparse_long *p = A[k]->p, *ix = A[k]->i;
            for (long j = 0; use[k] && j < n; j++)
                for (SuiteSparse_long e = p[j]; e < p[j + 1]; e++) {
                    long r = ix[e];
                    if (r == j)
                        continue;
                    if (pass == 0) {
                        start[r + 1]++;
                        start[j + 1]++;
                    } else {
                        adj[start[r]++] = (int)j;
                        adj[start[j]++] = (int)r;
                    }
                }
        }
        if (pass == 0)
            for (long j = 0; j < n; j++)
                start[j + 1] += start[j];
        else
            for (long j = n; j > 0; j--)    /* each start[j] has moved to the end of its list */
                start[j] = start[j - 1];
        if (pass == 1)
            start[0] = 0;
    }
    long head = 0, tail = 0;
    for (long j = 0; j < n; j++)
        if (w->level[j] == 0)
            queue[tail++] = (int)j;
    w->maxlevel = 0;
    while (head < tail) {
        long j = queue[head++];
        for (long e = start[j]; e < start[j + 1]; e++) {
            long r = adj[e];
            if (w->level[r] == INT_MAX) {
                w->level[r] = w->level[j] + 1;
                w->maxlevel = w->level[r];
                queue[tail++] = (int)r;
            }
        }
    }
    rc = 0;
done:
    free(start);
    free(adj);
    free(queue);
    return rc;
}

/* The window of the current depth: every DOF within depth layers, or the
 * whole system when that is more than half of it. */
static void set_window(mrb_window *w)
{
    long count = 0;
    if (!w->whole) {
        for (long j = 0; j < w->nsys; j++)
            count += w->level[j] <= w->depth;
        if (2 * count > w->nsys)
            w->whole = 1;
    }
    w->n = 0;
    for (long j = 0; j < w->nsys; j++) {
        w->pos[j] = -1;
        if (w->whole || w->level[j] <= w->depth) {
            w->pos[j] = w->n;
            w->idx[w->n++] = j;
        }
    }
    for (int k = 0; k < w->nshape; k++) {
        mrb_wshape *sh = &w->shape[k];
        sh->wnnz = 0;
        for (long e = 0; e < sh->nnz; e++)
            if (w->pos[sh->i[e]] >= 0) {
                sh->wi[sh->wnnz] = w->pos[sh->i[e]];
                sh->wx[sh->wnnz++] = sh->x[e];
            }
    }
}

/* Does f keep its value at t = 0 (from the right) for every t > 0? */
static int tfunc_steady(const mrb_tfunc *f)
{
    return f->kind == MRB_TF_CONST || (f->kind == MRB_TF_STEP && f->start <= 0);
}

/* The static state qs that the window's motion is measured from: a copy,
 * and each shape's scalar at t = 0 (the loads mrb_tbase_initial's static
 * solve balanced, from the right of 0 with gravity), and which shapes
 * never change.  0 or -1. */
static int set_reference(mrb_window *w, const double *qs)
{
    w->qref = malloc((size_t)(w->nsys ? w->nsys : 1) * sizeof *w->qref);
    if (!w->qref)
        return -1;
    memcpy(w->qref, qs, (size_t)w->nsys * sizeof *qs);
    double ag[3];
    int base = mrb_base_accel(w->m, 0, 1, ag), base_steady = 1;
    for (int k = 0; k < w->m->nbase; k++)
        base_steady &= tfunc_steady(&w->m->base_term[k].f);
    for (int k = 0; k < w->nshape; k++) {
        mrb_wshape *sh = &w->shape[k];
        if (sh->tm) {
            sh->sref = mrb_tfunc_eval(&sh->tm->f, 0);
            sh->steady = tfunc_steady(&sh->tm->f);
        } else if (sh->axis < 0) {
            sh->sref = 1;
            sh->steady = 1;
        } else {
            sh->sref = base ? ag[sh->axis] : 0;
            sh->steady = base_steady;
        }
    }
    return 0;
}

int mrb_window_init(mrb_window *w, const mrb_model *m, const mrb_system *sys, const cholmod_sparse *const *A,
                    int na, const double *y0, const double *qs, int enabled)
{
    memset(w, 0, sizeof *w);
    long n = sys->n;
    w->m = m;
    w->nsys = n;
    w->idx = malloc((size_t)(n ? n : 1) * sizeof *w->idx);
    w->pos = malloc((size_t)(n ? n : 1) * sizeof *w->pos);
    w->level = malloc((size_t)(n ? n : 1) * sizeof *w->level);
    double *fq = calloc((size_t)(n ? n : 1), sizeof *fq), *ffull = malloc((size_t)sys->nfull * sizeof *ffull);
    int rc = -1;
    if (!w->idx || !w->pos || !w->level || !fq || !ffull || build_shapes(w, m, sys, fq, ffull) ||
        (enabled && qs && set_reference(w, qs)))
        goto done;
    long nseed = 0;
    for (long j = 0; j < n; j++)
        w->level[j] = y0[j] != (w->qref ? w->qref[j] : 0) || y0[n + j] != 0 ? 0 : INT_MAX;
    for (int k = 0; k < w->nshape; k++)
        for (long e = 0; e < w->shape[k].nnz && !w->shape[k].steady; e++)
            w->level[w->shape[k].i[e]] = 0;
    for (long j = 0; j < n; j++)
        nseed += w->level[j] == 0;
    w->whole = !enabled || nseed == 0 || 2 * nseed > n || n > INT_MAX;   /* a load on most DOFs: no BFS */
    w->depth = FIRST_DEPTH;
    if (!w->whole && (na > MRB_WINDOW_MAX || bfs_levels(w, A, na)))
        goto done;
    if (w->depth >= w->maxlevel)
        w->depth = w->maxlevel;
    set_window(w);
    rc = 0;
done:
    free(fq);
    free(ffull);
    return rc;
}

int mrb_window_grow(mrb_window *w)
{
    if (w->whole)
        return 0;
    w->depth = w->depth > w->maxlevel / 2 ? w->maxlevel : 2 * w->depth;
    w->growths++;
    set_window(w);
    return 0;
}

int mrb_window_edge_moves(const mrb_window *w, const double *y, double qtol, double vtol)
{
    if (w->whole || w->depth >= w->maxlevel)
        return 0;                        /* nothing outside is coupled to it */
    /* the BFS layers differ by at most one across an entry, so the DOFs with
       a neighbour outside are those of the last layer */
    for (long i = 0; i < w->n; i++)
        if (w->level[w->idx[i]] == w->depth && (fabs(y[i]) > qtol || fabs(y[w->n + i]) > vtol))
            return 1;
    return 0;
}

cholmod_sparse *mrb_window_submatrix(const mrb_window *w, const cholmod_sparse *const *A, int na, double **vals,
                                     cholmod_common *cc)
{
    return mrb_pattern_union_sub(A, na, w->n, w->whole ? NULL : w->idx, w->pos, vals, cc);
}

void mrb_window_gather(const mrb_window *w, const double *full, double *sub)
{
    for (long i = 0; i < w->n; i++)
        sub[i] = full[w->idx[i]];
}

void mrb_window_scatter(const mrb_window *w, const double *sub, double *full)
{
    for (long i = 0; i < w->n; i++)
        full[w->idx[i]] = sub[i];
}

void mrb_window_gather_state(const mrb_window *w, const double *y, double *sub)
{
    mrb_window_gather(w, y, sub);
    mrb_window_gather(w, y + w->nsys, sub + w->n);
    for (long i = 0; w->qref && i < w->n; i++)
        sub[i] -= w->qref[w->idx[i]];
}

void mrb_window_scatter_state(const mrb_window *w, const double *sub, double *y)
{
    for (long i = 0; i < w->n; i++)
        y[w->idx[i]] = w->qref ? w->qref[w->idx[i]] + sub[i] : sub[i];
    mrb_window_scatter(w, sub + w->n, y + w->nsys);
}

void mrb_window_loads(const mrb_window *w, double t, int side, int with_gravity, double *f)
{
    memset(f, 0, (size_t)w->n * sizeof *f);
    double ag[3];
    int base = mrb_base_accel(w->m, t, side, ag);
    for (int k = 0; k < w->nshape; k++) {
        const mrb_wshape *sh = &w->shape[k];
        double s;
        if (sh->steady)
            continue;
        if (sh->tm)
            s = side < 0 ? mrb_tfunc_eval_left(&sh->tm->f, t) : mrb_tfunc_eval(&sh->tm->f, t);
        else if (sh->axis < 0)
            s = with_gravity;
        else
            s = base ? ag[sh->axis] : 0;
        s -= sh->sref;
        if (s == 0)
            continue;
        for (long e = 0; e < sh->wnnz; e++)
            f[sh->wi[e]] += s * sh->wx[e];
    }
}

cholmod_sparse *mrb_window_split(const cholmod_sparse *P, const double *vals, int nv, int which, cholmod_common *cc)
{
    cholmod_sparse *A = cholmod_l_copy_sparse((cholmod_sparse *)P, cc);
    if (!A)
        return NULL;
    double *x = A->x;
    for (SuiteSparse_long k = 0; k < ((SuiteSparse_long *)P->p)[P->ncol]; k++)
        x[k] = vals[(SuiteSparse_long)nv * k + which];
    if (!cholmod_l_drop(0, A, cc))
        cholmod_l_free_sparse(&A, cc);
    return A;
}

int mrb_wsys_open(mrb_wsys *ws, const mrb_window *w, const cholmod_sparse *const mat[3], cholmod_common *cc)
{
    memset(ws, 0, sizeof *ws);
    ws->cc = cc;
    ws->n = w->n;
    ws->P = mrb_window_submatrix(w, mat, 3, &ws->kcm, cc);
    ws->M = ws->P ? mrb_window_split(ws->P, ws->kcm, 3, 2, cc) : NULL;
    ws->B = cholmod_l_zeros((size_t)w->n, 1, CHOLMOD_REAL, cc);
    if (!ws->M || !ws->B)
        return -1;
    ws->LM = cholmod_l_analyze(ws->M, cc);
    if (!ws->LM)
        return -1;
    if (!cholmod_l_factorize(ws->M, ws->LM, cc) || cc->status != CHOLMOD_OK)
        return -2;
    return 0;
}

void mrb_wsys_close(mrb_wsys *ws)
{
    cholmod_common *cc = ws->cc;
    if (!cc)
        return;
    cholmod_l_free_sparse(&ws->P, cc);
    cholmod_l_free_sparse(&ws->M, cc);
    cholmod_l_free_factor(&ws->LM, cc);
    cholmod_l_free_dense(&ws->B, cc);
    cholmod_l_free_dense(&ws->X, cc);
    cholmod_l_free_dense(&ws->Y, cc);
    cholmod_l_free_dense(&ws->E, cc);
    free(ws->kcm);
    memset(ws, 0, sizeof *ws);
}

void mrb_wsys_apply(const mrb_wsys *ws, double ck, double cc, double cm, const double *q, const double *v,
                    const double *a, double *r)
{
    long n = ws->n;
    const SuiteSparse_long *p = ws->P->p, *ix = ws->P->i;
    const double *kcm = ws->kcm;
    for (long j = 0; j < n; j++) {
        double qj = ck * q[j], vj = cc * v[j], aj = cm * a[j], sq = 0, sv = 0, sa = 0;
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            long i = ix[k];
            const double *e = kcm + 3 * k;
            r[i] += e[0] * qj + e[1] * vj + e[2] * aj;
            if (i != j) {
                sq += e[0] * q[i];
                sv += e[1] * v[i];
                sa += e[2] * a[i];
            }
        }
        r[j] += ck * sq + cc * sv + cm * sa;
    }
}

int mrb_wsys_accel(mrb_wsys *ws, const mrb_window *w, double t, const double *q, const double *v, double *a)
{
    double *r = ws->B->x;
    mrb_window_loads(w, t, 1, 1, r);
    mrb_wsys_apply(ws, -1, -1, 0, q, v, v, r);
    if (!cholmod_l_solve2(CHOLMOD_A, ws->LM, ws->B, NULL, &ws->X, NULL, &ws->Y, &ws->E, ws->cc))
        return -1;
    memcpy(a, ws->X->x, (size_t)ws->n * sizeof *a);
    return 0;
}
