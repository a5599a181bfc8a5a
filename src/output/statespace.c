/* statespace.c -- the state-space model written: A, B, C, D as Matrix Market
 * (by CHOLMOD) with label files, and as a MATLAB .mat file (libmatio) with
 * the labels as cell arrays. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "output/out.h"

#include <cholmod.h>
#include <errno.h>
#include <matio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int write_labels(const char *dir, const char *name, const mrb_labels *l, mrb_diag *d)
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

static matvar_t *mat_cell(const char *name, const mrb_labels *l)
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

int mrb_write_mat(const char *dir, const char *file, const char *header, int nmat, const char *const *names,
                  cholmod_sparse *const *mats, int nlab, const char *const *lnames, const mrb_labels *lab, mrb_diag *d)
{
    char *path = mrb_path_join(dir, file);
    size_t n = strlen(path) + 40;
    char *tmp = mrb_xmalloc(n);
    snprintf(tmp, n, "%s.tmp.%ld.XXXXXX", path, (long)getpid());
    int fd = mkstemp(tmp), rc = -1;
    if (fd >= 0) {
        fchmod(fd, 0644);
        close(fd);
        mrb_tmp_register(tmp);
    }
    mat_t *mf = fd >= 0 ? Mat_CreateVer(tmp, header, MAT_FT_MAT5) : NULL;
    if (!mf) {
        mrb_error(d, mrb_noloc, "cannot write '%s': %s", path, strerror(errno));
        goto done;
    }
    rc = 0;
    for (int i = 0; i < nmat && !rc; i++) {
        matvar_t *v = mat_sparse(names[i], mats[i]);
        if (!v || Mat_VarWrite(mf, v, MAT_COMPRESSION_NONE))
            rc = -1;
        Mat_VarFree(v);
    }
    for (int i = 0; i < nlab && !rc; i++) {
        matvar_t *v = mat_cell(lnames[i], &lab[i]);
        if (!v || Mat_VarWrite(mf, v, MAT_COMPRESSION_NONE))
            rc = -1;
        Mat_VarFree(v);
    }
    if (Mat_Close(mf))
        rc = -1;
    /* libmatio does not report every failed write (a full disk cuts the
       file short): read the file back, every variable */
    mat_t *chk = rc ? NULL : Mat_Open(tmp, MAT_ACC_RDONLY);
    int nvar = 0;
    if (chk) {
        matvar_t *v;
        while ((v = Mat_VarReadNextInfo(chk)) != NULL) {
            nvar++;
            Mat_VarFree(v);
        }
        Mat_Close(chk);
    }
    if (rc || nvar != nmat + nlab || rename(tmp, path)) {
        mrb_error(d, mrb_noloc, "cannot write '%s'%s", path, nvar != nmat + nlab && !rc ? ": it could not be read "
                  "back complete (is the disk full?)" : "");
        rc = -1;
    }
done:
    if (rc && fd >= 0)
        unlink(tmp);
    if (fd >= 0)
        mrb_tmp_unregister(tmp);
    free(path);
    free(tmp);
    return rc;
}

static int write_mat(const char *dir, cholmod_sparse *const *mats, const mrb_labels *lab, mrb_diag *d)
{
    static const char *const names[4] = {"A", "B", "C", "D"};
    static const char *const lnames[3] = {"states", "inputs", "outputs"};
    return mrb_write_mat(dir, "statespace.mat", "mrb state-space model", 4, names, mats, 3, lnames, lab, d);
}

int mrb_write_statespace(const mrb_model *m, const mrb_system *sys, const char *dir, mrb_diag *d)
{
    mrb_warn_tables(m, "the state-space model", mrb_noloc, d);
    mrb_statespace ss;
    if (mrb_statespace_build(m, sys, &ss, d))
        return -1;
    cholmod_common *cc = sys->cc;
    cholmod_sparse *S[4] = {ss.A, ss.B, ss.C, ss.D};
    int rc = 0;
    if (mrb_mkdir_p(dir, d) || write_mm(dir, "A.mtx", S[0], cc, d) || write_mm(dir, "B.mtx", S[1], cc, d) ||
        write_mm(dir, "C.mtx", S[2], cc, d) || write_mm(dir, "D.mtx", S[3], cc, d) ||
        write_labels(dir, "states.txt", &ss.label[0], d) || write_labels(dir, "inputs.txt", &ss.label[1], d) ||
        write_labels(dir, "outputs.txt", &ss.label[2], d) || write_mat(dir, S, ss.label, d))
        rc = MRB_EOUTPUT;
    mrb_statespace_free(&ss);
    return rc;
}
