/* statespace.c -- the first-order form x' = A x + B u, y = C x + D u with
 * x = (q, q'), u = the load histories' time functions (and gravity), y =
 * the body coordinates and the transient's output points; written as
 * Matrix Market (by CHOLMOD) with label files, and as a MATLAB .mat file
 * (libmatio) with the labels as cell arrays. */
#include "config.h"
#include "mrb.h"
#include "linalg.h"
#include "util.h"

#include <cholmod.h>
#include <errno.h>
#include <matio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct labels {
    int n;
    char **s;
} labels;

static void label(labels *l, const char *fmt, const char *a, const char *b)
{
    l->s = mrb_xrealloc(l->s, (size_t)(l->n + 1) * sizeof *l->s);
    char buf[512];
    snprintf(buf, sizeof buf, fmt, a, b);
    l->s[l->n++] = mrb_xstrdup(buf);
}

static void free_labels(labels *l)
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

static int write_labels(const char *dir, const char *name, const labels *l, mrb_diag *d)
{
    mrb_out o;
    if (mrb_out_open_in(&o, dir, name, d))
        return -1;
    for (int i = 0; i < l->n; i++)
        fprintf(o.f, "%s\n", l->s[i]);
    return mrb_out_commit(&o, d);
}

static int write_mm(const char *dir, const char *name, cholmod_sparse *A, cholmod_common *cc, mrb_diag *d)
{
    mrb_out o;
    if (mrb_out_open_in(&o, dir, name, d))
        return -1;
    if (cholmod_l_write_sparse(o.f, A, NULL, NULL, cc) < 0) {
        mrb_error(d, mrb_noloc, "cannot write '%s'", o.path);
        mrb_out_abort(&o);
        return -1;
    }
    return mrb_out_commit(&o, d);
}

static matvar_t *mat_sparse(const char *name, const cholmod_sparse *A)
{
    size_t dims[2] = {A->nrow, A->ncol};
    long nz = ((SuiteSparse_long *)A->p)[A->ncol];
    mat_sparse_t sp;
    memset(&sp, 0, sizeof sp);
    sp.nzmax = (mat_uint32_t)nz;
    sp.nir = (mat_uint32_t)nz;
    sp.njc = (mat_uint32_t)(A->ncol + 1);
    sp.ndata = (mat_uint32_t)nz;
    sp.ir = malloc(((size_t)nz + 1) * sizeof *sp.ir);
    sp.jc = malloc((A->ncol + 1) * sizeof *sp.jc);
    if (!sp.ir || !sp.jc) {
        free(sp.ir);
        free(sp.jc);
        return NULL;
    }
    for (long k = 0; k < nz; k++)
        sp.ir[k] = (mat_uint32_t)((SuiteSparse_long *)A->i)[k];
    for (size_t j = 0; j <= A->ncol; j++)
        sp.jc[j] = (mat_uint32_t)((SuiteSparse_long *)A->p)[j];
    sp.data = A->x;
    matvar_t *v = Mat_VarCreate(name, MAT_C_SPARSE, MAT_T_DOUBLE, 2, dims, &sp, 0);  /* copies */
    free(sp.ir);
    free(sp.jc);
    return v;
}

static matvar_t *mat_cell(const char *name, const labels *l)
{
    size_t dims[2] = {(size_t)l->n, 1};
    matvar_t *cell = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, NULL, 0);
    if (!cell)
        return NULL;
    for (int i = 0; i < l->n; i++) {
        size_t cd[2] = {1, strlen(l->s[i])};
        matvar_t *s = Mat_VarCreate(NULL, MAT_C_CHAR, MAT_T_UINT8, 2, cd, l->s[i], 0);
        Mat_VarSetCell(cell, i, s);
    }
    return cell;
}

static int write_mat(const char *dir, cholmod_sparse *const *mats, const labels *lab, mrb_diag *d)
{
    static const char *const names[4] = {"A", "B", "C", "D"};
    static const char *const lnames[3] = {"states", "inputs", "outputs"};
    char *path = mrb_xmalloc(strlen(dir) + 40), *tmp = mrb_xmalloc(strlen(dir) + 60);
    sprintf(path, "%s/statespace.mat", dir);
    sprintf(tmp, "%s/statespace.mat.tmp.XXXXXX", dir);
    int fd = mkstemp(tmp), rc = -1;
    if (fd >= 0)
        close(fd);
    mat_t *mf = fd >= 0 ? Mat_CreateVer(tmp, "mrb state-space model", MAT_FT_MAT5) : NULL;
    if (!mf) {
        mrb_error(d, mrb_noloc, "cannot write '%s': %s", path, strerror(errno));
        goto done;
    }
    rc = 0;
    for (int i = 0; i < 4 && !rc; i++) {
        matvar_t *v = mat_sparse(names[i], mats[i]);
        if (!v || Mat_VarWrite(mf, v, MAT_COMPRESSION_NONE))
            rc = -1;
        Mat_VarFree(v);
    }
    for (int i = 0; i < 3 && !rc; i++) {
        matvar_t *v = mat_cell(lnames[i], &lab[i]);
        if (!v || Mat_VarWrite(mf, v, MAT_COMPRESSION_NONE))
            rc = -1;
        Mat_VarFree(v);
    }
    Mat_Close(mf);
    if (rc || rename(tmp, path)) {
        mrb_error(d, mrb_noloc, "cannot write '%s'", path);
        rc = -1;
    }
done:
    if (rc && fd >= 0)
        unlink(tmp);
    free(path);
    free(tmp);
    return rc;
}

int mrb_write_statespace(const mrb_model *m, const mrb_system *sys, const char *dir, mrb_diag *d)
{
    if (sys->Kl)
        mrb_warning(d, mrb_noloc, "the loss factors of the mounts have no place in a real state-space model and "
                    "are left out (give the mounts viscous 'damping' for it)");
    cholmod_common *cc = sys->cc;
    long n = sys->n, N = 2 * n;
    labels lab[3] = {{0, NULL}, {0, NULL}, {0, NULL}};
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
    cholmod_sparse *S[4] = {NULL, NULL, NULL, NULL};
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
    if (mrb_mkdir_p(dir, d) || write_mm(dir, "A.mtx", S[0], cc, d) || write_mm(dir, "B.mtx", S[1], cc, d) ||
        write_mm(dir, "C.mtx", S[2], cc, d) || write_mm(dir, "D.mtx", S[3], cc, d) ||
        write_labels(dir, "states.txt", &lab[0], d) || write_labels(dir, "inputs.txt", &lab[1], d) ||
        write_labels(dir, "outputs.txt", &lab[2], d) || write_mat(dir, S, lab, d))
        goto done;
    rc = 0;
done:
    cholmod_l_free_triplet(&TA, cc);
    cholmod_l_free_triplet(&TB, cc);
    cholmod_l_free_triplet(&TC, cc);
    cholmod_l_free_triplet(&TD, cc);
    for (int i = 0; i < 4; i++)
        cholmod_l_free_sparse(&S[i], cc);
    for (int i = 0; i < 3; i++)
        free_labels(&lab[i]);
    free(Mi);
    return rc;
}
