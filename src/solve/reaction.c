/* reaction.c -- the forces joints and constraints pass: the multipliers
 * lambda of G' lambda = g, g = M a + C v + K u - f the generalised force the
 * elements, inertia and loads leave on the bodies, found from the normal
 * equations (G G') lambda = G g of the independent equations (CHOLMOD),
 * and turned into each joint's force and moment at its point. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "element/element.h"

#include <cholmod.h>
#include <stdlib.h>
#include <string.h>

struct mrb_reactions {
    const mrb_model *m;
    const mrb_system *sys;
    long nrow;                   /* independent equations */
    cholmod_sparse *G;           /* nrow x nfull */
    cholmod_factor *L;           /* of G G' */
    cholmod_dense *b, *x;
    int *owner, *row;            /* each equation's constraint and its row in it */
};

void mrb_reactions_free(mrb_reactions **rp)
{
    mrb_reactions *r = *rp;
    if (!r)
        return;
    cholmod_common *cc = r->sys->cc;
    cholmod_l_free_sparse(&r->G, cc);
    cholmod_l_free_factor(&r->L, cc);
    cholmod_l_free_dense(&r->b, cc);
    cholmod_l_free_dense(&r->x, cc);
    free(r->owner);
    free(r->row);
    free(r);
    *rp = NULL;
}

mrb_reactions *mrb_reactions_new(const mrb_model *m, const mrb_system *sys, mrb_diag *d)
{
    if (!sys->T)
        return NULL;
    cholmod_common *cc = sys->cc;
    mrb_reactions *r = mrb_xcalloc(1, sizeof *r);
    r->m = m;
    r->sys = sys;
    int nc = mrb_constraint_count(m), maxt = 1;
    size_t nz = 0;
    for (int k = 0, i; k < nc; k++) {
        const mrb_constraint_ops *op = mrb_constraint_at(m, k, &i);
        int t = op->nterms(m, i);
        maxt = t > maxt ? t : maxt;
        nz += (size_t)t * (size_t)op->nrows(m, i);
    }
    long nrows = sys->nrows - sys->nredundant;
    r->nrow = nrows;
    r->owner = mrb_xmalloc(((size_t)nrows + 1) * sizeof *r->owner);
    r->row = mrb_xmalloc(((size_t)nrows + 1) * sizeof *r->row);
    long *dof = mrb_xmalloc((size_t)maxt * sizeof *dof);
    double *c = mrb_xmalloc((size_t)maxt * sizeof *c);
    cholmod_triplet *T = cholmod_l_allocate_triplet((size_t)nrows, (size_t)sys->nfull, nz + 1, 0, CHOLMOD_REAL, cc);
    cholmod_sparse *A = NULL, *As = NULL;
    if (!T)
        goto oom;
    long e = 0, all = 0;
    for (int k = 0, i; k < nc; k++) {
        const mrb_constraint_ops *op = mrb_constraint_at(m, k, &i);
        for (int q = 0, nr = op->nrows(m, i); q < nr; q++, all++) {
            char what[128];
            int nt = op->row(m, i, q, dof, c, what, sizeof what);
            if (sys->dropped[all])
                continue;
            for (int t = 0; t < nt; t++) {
                size_t z = T->nnz++;
                ((SuiteSparse_long *)T->i)[z] = e;
                ((SuiteSparse_long *)T->j)[z] = dof[t];
                ((double *)T->x)[z] = c[t];
            }
            r->owner[e] = k;
            r->row[e++] = q;
        }
    }
    r->G = cholmod_l_triplet_to_sparse(T, T->nnz, cc);
    cholmod_l_free_triplet(&T, cc);
    A = r->G ? cholmod_l_aat(r->G, NULL, 0, 1, cc) : NULL;
    As = A ? cholmod_l_copy(A, 1, 1, cc) : NULL;
    r->L = As ? cholmod_l_analyze(As, cc) : NULL;
    if (!r->L || !cholmod_l_factorize(As, r->L, cc) || cc->status != CHOLMOD_OK) {
        mrb_error(d, mrb_noloc, "reactions: the independent constraint equations could not be factorised");
        goto fail;
    }
    r->b = cholmod_l_zeros((size_t)nrows, 1, CHOLMOD_REAL, cc);
    if (!r->b)
        goto oom;
    cholmod_l_free_sparse(&A, cc);
    cholmod_l_free_sparse(&As, cc);
    free(dof);
    free(c);
    return r;
oom:
    mrb_error(d, mrb_noloc, "reactions: out of memory");
fail:
    cholmod_l_free_triplet(&T, cc);
    cholmod_l_free_sparse(&A, cc);
    cholmod_l_free_sparse(&As, cc);
    free(dof);
    free(c);
    mrb_reactions_free(&r);
    return NULL;
}

int mrb_reactions_eval(mrb_reactions *r, const double *g, double *out)
{
    const mrb_model *m = r->m;
    cholmod_common *cc = r->sys->cc;
    memset(out, 0, 6 * (size_t)mrb_constraint_count(m) * sizeof *out);
    /* b = G g */
    double *b = r->b->x;
    memset(b, 0, (size_t)r->nrow * sizeof *b);
    const SuiteSparse_long *p = r->G->p, *ix = r->G->i;
    const double *gx = r->G->x;
    for (long j = 0; j < r->sys->nfull; j++)
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++)
            b[ix[k]] += gx[k] * g[j];
    cholmod_l_free_dense(&r->x, cc);
    r->x = cholmod_l_solve(CHOLMOD_A, r->L, r->b, cc);
    if (!r->x)
        return -1;
    const double *lam = r->x->x;
    for (long e = 0; e < r->nrow; e++) {
        int k = r->owner[e], i;
        const mrb_constraint_ops *op = mrb_constraint_at(m, k, &i);
        double *o = out + 6L * k;
        if (op != &mrb_joint_ops) {
            o[0] += lam[e];
            continue;
        }
        double dir[3];
        int trans = mrb_joint_direction(m, i, r->row[e], dir);
        for (int a = 0; a < 3; a++)
            o[(trans ? 0 : 3) + a] += lam[e] * dir[a];
    }
    return 0;
}
