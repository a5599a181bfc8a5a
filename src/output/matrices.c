/* matrices.c -- M, C and K in Matrix Market (written by CHOLMOD) with the DOF
 * labels, for mrb matrices. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/sparse.h"
#include "base/util.h"
#include "output/out.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int write_mtx(const mrb_system *sys, const char *dir, const char *name, cholmod_sparse *A,
                     const char *comment, mrb_diag *d)
{
    char *path = mrb_path_join(dir, name);
    mrb_out o;
    int rc = mrb_out_open(&o, path, d);
    if (!rc) {
        /* CHOLMOD writes the file and copies its comments (the DOF order)
           from a file: a temporary one of our own, never a name planted */
        mrb_out c;
        char *cname = mrb_result_name(name, NULL, ".comment");
        int crc = mrb_out_open_in(&c, dir, cname, d);
        free(cname);
        if (!crc) {
            fprintf(c.f, "%s\n", comment);
            if (fflush(c.f)) {
                mrb_out_abort(&c);
                crc = -1;
            }
        }
        cholmod_sparse *W = mrb_sparse_export(A, 0, sys->cc);
        if (!W || cholmod_l_write_sparse(o.f, W, NULL, crc ? NULL : c.tmp, sys->cc) < 0) {
            mrb_error(d, mrb_noloc, "cannot write '%s': CHOLMOD status %d", path, sys->cc->status);
            mrb_out_abort(&o);
            rc = -1;
        } else
            rc = mrb_out_commit(&o, d);
        cholmod_l_free_sparse(&W, sys->cc);
        if (!crc)
            mrb_out_abort(&c);
    }
    free(path);
    return rc;
}

/* The labels of n coordinates: the bodies' own (map NULL) or those that
 * map[] names. */
static int write_labels(const mrb_model *m, const char *path, long n, const long *map, mrb_diag *d)
{
    mrb_out o;
    if (mrb_out_open(&o, path, d))
        return -1;
    char lab[300];
    for (long i = 0; i < n; i++)
        fprintf(o.f, "%s\n", mrb_dof_label(m, map ? map[i] : i, lab, sizeof lab));
    return mrb_out_commit(&o, d);
}

int mrb_write_matrices(const mrb_model *m, const mrb_system *sys, const char *dir, mrb_diag *d)
{
    mrb_warn_tables(m, "mrb matrices", mrb_noloc, d);
    if (sys->Kl)
        mrb_warning(d, mrb_noloc, "the loss factors of the mounts are not in these real matrices: they are the "
                    "imaginary part eta k of the stiffness, used by analysis frequency");
    if (mrb_mkdir_p(dir, d))
        return -1;
    char *lab = mrb_path_join(dir, "dofs.txt");
    int rc = write_labels(m, lab, sys->n, sys->master, d);
    free(lab);
    if (!rc && sys->T) {
        /* the coordinates left free are some of the bodies' own; T gives all of them */
        lab = mrb_path_join(dir, "body_dofs.txt");
        rc = write_labels(m, lab, sys->nfull, NULL, d);
        free(lab);
        if (!rc)
            rc = write_mtx(sys, dir, "T.mtx", sys->T, "mrb constraint elimination u = T q: rows the bodies' "
                           "coordinates (body_dofs.txt), columns the free ones (dofs.txt)", d);
    }
    if (!rc)
        rc = write_mtx(sys, dir, "M.mtx", sys->M, "mrb mass matrix (kg, kg*m^2); DOF order in dofs.txt", d);
    if (!rc)
        rc = write_mtx(sys, dir, "C.mtx", sys->C, "mrb damping matrix (SI); DOF order in dofs.txt", d);
    if (!rc)
        rc = write_mtx(sys, dir, "K.mtx", sys->K, "mrb stiffness matrix (SI); DOF order in dofs.txt", d);
    /* matrices.mat for Octave and MATLAB, which read no Matrix Market: M, C,
       K with both triangles (and T), the DOF labels as cell arrays */
    if (!rc) {
        cholmod_sparse *A[4] = {NULL, NULL, NULL, NULL};
        const cholmod_sparse *src[4] = {sys->M, sys->C, sys->K, sys->T};
        const char *const names[4] = {"M", "C", "K", "T"};
        int na = sys->T ? 4 : 3;
        for (int k = 0; k < na; k++)
            A[k] = mrb_sparse_export(src[k], 1, sys->cc);
        mrb_labels lab[2] = {{(int)sys->n, NULL}, {(int)sys->nfull, NULL}};
        char buf[300];
        for (int j = 0; j < (sys->T ? 2 : 1); j++) {
            lab[j].s = mrb_xcalloc((size_t)lab[j].n + 1, sizeof *lab[j].s);
            for (long i = 0; i < lab[j].n; i++)
                lab[j].s[i] = mrb_xstrdup(mrb_dof_label(m, j == 0 && sys->master ? sys->master[i] : i, buf, sizeof buf));
        }
        static const char *const lnames[2] = {"dofs", "body_dofs"};
        int ok = A[0] && A[1] && A[2] && (!sys->T || A[3]);
        rc = ok ? mrb_write_mat(dir, "matrices.mat", "mrb mass, damping and stiffness matrices", na, names, A,
                                sys->T ? 2 : 1, lnames, lab, d)
                : -1;
        if (!ok)
            mrb_error(d, mrb_noloc, "matrices.mat: out of memory");
        for (int k = 0; k < 4; k++)
            if (A[k])
                cholmod_l_free_sparse(&A[k], sys->cc);
        for (int j = 0; j < 2; j++) {
            for (long i = 0; lab[j].s && i < lab[j].n; i++)
                free(lab[j].s[i]);
            free(lab[j].s);
        }
    }
    return rc;
}
