/* flat.c -- the flat API for callers through a foreign-function interface
 * (Python's ctypes, src/python/mrb): a handle over a parsed and assembled
 * model that hands out its DOF labels, M, C, K as compressed columns, its
 * modes and the rows of a transient or frequency response, through plain
 * pointers, ints and strings, with every message kept as text. */
#include "config.h"
#include "mrb.h"
#include "mrb_handle.h"
#include "base/sparse.h"
#include "base/util.h"
#include "output/out.h"

#include <cholmod.h>
#include <stdlib.h>
#include <string.h>

/* A matrix handed out: compressed columns, both triangles, rows sorted. */
typedef struct flat_csc {
    long nrow, ncol;
    long *p, *i;
    double *x;
} flat_csc;

enum { FLAT_M, FLAT_C, FLAT_K, FLAT_L, FLAT_T, FLAT_NMAT };

struct mrb_handle {
    mrb_diag *d;
    mrb_model *m;
    mrb_system sys;
    int ok;                  /* parsed and assembled */
    char **dof[2];           /* labels: the solver's coordinates, the bodies' */
    flat_csc mat[FLAT_NMAT];
    int has_modal;
    mrb_modal modal;
    mrb_table tab;           /* the rows of the last transient or frequency response */
    char *report;            /* what that run printed */
};

mrb_handle *mrb_handle_open(const char *path, const char *text, const char *const *names,
                            const char *const *values, int ndefs, const char *param_file)
{
    mrb_handle *h = calloc(1, sizeof *h);
    if (!h || !(h->d = mrb_diag_new(NULL))) {
        free(h);
        return NULL;
    }
    if (!path || ndefs < 0 || (ndefs > 0 && (!names || !values))) {
        mrb_error(h->d, mrb_noloc, "mrb_handle_open: a model path (or a name for its text) and the overrides' "
                  "names and values are expected");
        return h;
    }
    /* the parameter file first, so that the single overrides win over it, as -P and -D do */
    int nd = ndefs + (param_file != NULL);
    mrb_define *defs = mrb_xcalloc((size_t)nd + 1, sizeof *defs);
    if (param_file)
        defs[0].file = param_file;
    for (int k = 0; k < ndefs; k++) {
        if (!names[k] || !names[k][0] || !values[k]) {
            mrb_error(h->d, mrb_noloc, "override %d: a name and a value are expected", k + 1);
            free(defs);
            return h;
        }
        defs[k + (param_file != NULL)] = (mrb_define){.name = names[k], .value = values[k]};
    }
    h->m = text ? mrb_parse_string(path, text, defs, nd, h->d) : mrb_parse_file(path, defs, nd, h->d);
    free(defs);
    if (!h->m || mrb_assemble(h->m, &h->sys, h->d))
        return h;
    h->ok = 1;
    char buf[300];
    long n[2] = {h->sys.n, h->sys.nfull};
    for (int f = 0; f < 2; f++) {
        h->dof[f] = mrb_xcalloc((size_t)n[f] + 1, sizeof *h->dof[f]);
        for (long i = 0; i < n[f]; i++)
            h->dof[f][i] = mrb_xstrdup(mrb_dof_label(h->m, f == 0 && h->sys.master ? h->sys.master[i] : i, buf,
                                                     sizeof buf));
    }
    return h;
}

int mrb_handle_ok(const mrb_handle *h)
{
    return h && h->ok;
}

const char *mrb_handle_messages(const mrb_handle *h)
{
    return h ? mrb_diag_text(h->d) : "";
}

const mrb_model *mrb_handle_model(const mrb_handle *h)
{
    return h && h->ok ? h->m : NULL;
}

const mrb_system *mrb_handle_system(const mrb_handle *h)
{
    return h && h->ok ? &h->sys : NULL;
}

void mrb_handle_close(mrb_handle **hp)
{
    mrb_handle *h = *hp;
    if (!h)
        return;
    long n[2] = {h->sys.n, h->sys.nfull};
    for (int f = 0; f < 2; f++) {
        for (long i = 0; h->dof[f] && i < n[f]; i++)
            free(h->dof[f][i]);
        free(h->dof[f]);
    }
    for (int k = 0; k < FLAT_NMAT; k++) {
        free(h->mat[k].p);
        free(h->mat[k].i);
        free(h->mat[k].x);
    }
    if (h->has_modal)
        mrb_modal_free(&h->modal);
    mrb_table_free(&h->tab);
    free(h->report);
    mrb_system_free(&h->sys);
    mrb_model_free(&h->m);
    mrb_diag_free(&h->d);
    free(h);
    *hp = NULL;
}

/* Is h ready for what (an error in its messages when not)? */
static int ready(mrb_handle *h, const char *what)
{
    if (!h)
        return 0;
    if (!h->ok)
        mrb_error(h->d, mrb_noloc, "%s: the model did not read or assemble", what);
    return h->ok;
}

long mrb_handle_ndof(const mrb_handle *h, int full)
{
    return h && h->ok ? (full ? h->sys.nfull : h->sys.n) : 0;
}

const char *mrb_handle_dof(const mrb_handle *h, int full, long i)
{
    return i >= 0 && i < mrb_handle_ndof(h, full) ? h->dof[full != 0][i] : NULL;
}

/* The matrix of kind k with both triangles (symmetric ones are stored by
 * their upper part), copied into h->mat[k]. */
static int fill_matrix(mrb_handle *h, int k)
{
    cholmod_common *cc = h->sys.cc;
    const cholmod_sparse *src[FLAT_NMAT] = {h->sys.M, h->sys.C, h->sys.K, h->sys.Kl, h->sys.T};
    cholmod_sparse *A;
    if (src[k])
        A = mrb_sparse_export(src[k], 1, cc);
    else if (k == FLAT_T)                    /* no constraints: u = q */
        A = cholmod_l_speye((size_t)h->sys.nfull, (size_t)h->sys.n, CHOLMOD_REAL, cc);
    else                                     /* no loss factors */
        A = cholmod_l_spzeros((size_t)h->sys.n, (size_t)h->sys.n, 0, CHOLMOD_REAL, cc);
    if (!A || !cholmod_l_sort(A, cc)) {
        cholmod_l_free_sparse(&A, cc);
        mrb_error(h->d, mrb_noloc, "matrices: out of memory");
        return -1;
    }
    flat_csc *o = &h->mat[k];
    const SuiteSparse_long *Ap = A->p, *Ai = A->i;
    const double *Ax = A->x;
    long nnz = (long)Ap[A->ncol];
    o->nrow = (long)A->nrow;
    o->ncol = (long)A->ncol;
    o->p = mrb_xmalloc(((size_t)o->ncol + 1) * sizeof *o->p);
    o->i = mrb_xmalloc(((size_t)nnz + 1) * sizeof *o->i);
    o->x = mrb_xmalloc(((size_t)nnz + 1) * sizeof *o->x);
    for (long j = 0; j <= o->ncol; j++)
        o->p[j] = (long)Ap[j];
    for (long e = 0; e < nnz; e++) {
        o->i[e] = (long)Ai[e];
        o->x[e] = Ax[e];
    }
    cholmod_l_free_sparse(&A, cc);
    return 0;
}

int mrb_handle_matrix(mrb_handle *h, char which, long *nrow, long *ncol, const long **colptr, const long **rowind,
                      const double **val)
{
    static const char kinds[] = "MCKLT";
    const char *w = which ? strchr(kinds, which) : NULL;
    if (!ready(h, "matrices"))
        return -1;
    if (!w) {
        mrb_error(h->d, mrb_noloc, "matrices: no matrix '%c' (M, C, K, L or T)", which ? which : '?');
        return -1;
    }
    int k = (int)(w - kinds);
    if (!h->mat[k].p && fill_matrix(h, k))
        return -1;
    const flat_csc *o = &h->mat[k];
    *nrow = o->nrow;
    *ncol = o->ncol;
    *colptr = o->p;
    *rowind = o->i;
    *val = o->x;
    return 0;
}

int mrb_handle_nanalysis(const mrb_handle *h)
{
    return h && h->ok ? h->m->nanalysis : 0;
}

int mrb_handle_analysis(const mrb_handle *h, int i, int *ordinal)
{
    if (i < 0 || i >= mrb_handle_nanalysis(h))
        return -1;
    if (ordinal)
        *ordinal = h->m->analysis[i].ordinal;
    return h->m->analysis[i].kind;
}

/* Analysis i of h when it is of kind (or, i < 0, the first of that kind;
 * NULL when the model has none and none is needed). */
static int analysis_of(mrb_handle *h, int i, int kind, const char *what, const mrb_analysis **a)
{
    *a = NULL;
    if (i < 0) {
        for (int k = 0; k < h->m->nanalysis && !*a; k++)
            if (h->m->analysis[k].kind == kind)
                *a = &h->m->analysis[k];
        if (*a || kind == MRB_AN_MODAL)
            return 0;
        mrb_error(h->d, mrb_noloc, "%s: the model declares no 'analysis %s'", what, what);
        return -1;
    }
    if (i >= h->m->nanalysis || h->m->analysis[i].kind != kind) {
        mrb_error(h->d, mrb_noloc, "%s: analysis %d of the model is not an 'analysis %s'", what, i + 1, what);
        return -1;
    }
    *a = &h->m->analysis[i];
    return 0;
}

int mrb_handle_modes(mrb_handle *h, int analysis, int nmodes, int *nout, int *nrigid, long *ndof,
                     const double **freq, const double **phi, const double **energy)
{
    const mrb_analysis *a;
    if (!ready(h, "modal") || analysis_of(h, analysis, MRB_AN_MODAL, "modal", &a))
        return -1;
    if (h->has_modal)
        mrb_modal_free(&h->modal);
    h->has_modal = 0;
    mrb_warn_tables(h->m, "analysis modal", a ? a->loc : mrb_noloc, h->d);
    if (mrb_modal_solve(&h->sys, nmodes > 0 ? nmodes : a ? a->nmodes : 0, &h->modal, h->d))
        return -1;
    h->has_modal = 1;
    *nout = h->modal.nmodes;
    *nrigid = h->modal.nrigid;
    *ndof = h->modal.n;
    *freq = h->modal.freq;
    *phi = h->modal.phi;
    *energy = h->modal.energy;
    return 0;
}

int mrb_handle_run(mrb_handle *h, int analysis, int kind, long *nrow, int *ncol, const double **data)
{
    const char *what = kind == MRB_AN_TRANSIENT ? "transient" : kind == MRB_AN_FREQUENCY ? "frequency" : NULL;
    const mrb_analysis *a;
    if (!ready(h, what ? what : "run"))
        return -1;
    if (!what) {
        mrb_error(h->d, mrb_noloc, "run: only a transient or a frequency response gives rows");
        return -1;
    }
    if (analysis_of(h, analysis, kind, what, &a))
        return -1;
    mrb_table_free(&h->tab);
    free(h->report);
    h->report = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&h->report, &len);
    if (!f) {
        mrb_error(h->d, mrb_noloc, "%s: out of memory", what);
        return -1;
    }
    int rc = kind == MRB_AN_TRANSIENT ? mrb_transient_table(f, h->m, &h->sys, a, &h->tab, h->d)
                                      : mrb_frequency_table(f, h->m, &h->sys, a, &h->tab, h->d);
    fclose(f);
    if (rc) {
        mrb_table_free(&h->tab);
        return -1;
    }
    *nrow = h->tab.nrow;
    *ncol = h->tab.ncol;
    *data = h->tab.v;
    return 0;
}

const char *mrb_handle_column(const mrb_handle *h, int j)
{
    return h && j >= 0 && j < h->tab.ncol ? h->tab.label[j] : NULL;
}

const char *mrb_handle_report(const mrb_handle *h)
{
    return h && h->report ? h->report : "";
}
