/* dense.c -- what the solvers share: the dense generalised eigenproblem
 * (LAPACK dsygvd) and K factorised once for many static solves, with the
 * report of a model the supports do not hold. */
#include "config.h"
#include "mrb.h"
#include "solve/dense.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

extern void dsygvd_(const int *itype, const char *jobz, const char *uplo, const int *n, double *a,
                    const int *lda, double *b, const int *ldb, double *w, double *work,
                    const int *lwork, int *iwork, const int *liwork, int *info);

extern void dsyev_(const char *jobz, const char *uplo, const int *n, double *a, const int *lda, double *w,
                   double *work, const int *lwork, int *info);

int mrb_stiffness_nullity(const mrb_system *sys)
{
    /* D^-1/2 K D^-1/2 (D = diag K, a DOF without stiffness left at 0) has a
       unit diagonal whatever the units and stiffnesses: its eigenvalues
       below roundoff (n eps of a norm near 1) count the rigid motions.  The
       masses do not enter, so a light link beside a heavy body cannot fake
       one, and a soft mount beside a stiff one is seen at its own scale. */
    long n = sys->n;
    double *A = mrb_dense_sym(sys->K, n), *w = malloc((size_t)n * sizeof *w), *s = malloc((size_t)n * sizeof *s);
    int nn = (int)n, lwork = -1, info = 0, r = -1;
    double wq;
    if (!A || !w || !s)
        goto done;
    for (long i = 0; i < n; i++) {
        double kii = A[(size_t)i * (size_t)n + (size_t)i];
        s[i] = kii > 0 ? 1 / sqrt(kii) : 0;
    }
    for (long j = 0; j < n; j++)
        for (long i = 0; i < n; i++)
            A[(size_t)j * (size_t)n + (size_t)i] *= s[i] * s[j];
    dsyev_("N", "U", &nn, A, &nn, w, &wq, &lwork, &info);
    lwork = (int)wq;
    double *work = malloc((size_t)(lwork > 1 ? lwork : 1) * sizeof *work);
    if (!work)
        goto done;
    dsyev_("N", "U", &nn, A, &nn, w, work, &lwork, &info);
    free(work);
    if (info)
        goto done;
    double top = n ? fmax(1, w[n - 1]) : 1;
    r = 0;
    while (r < n && w[r] <= MRB_NULLITY_TOL * top)
        r++;
done:
    free(A);
    free(w);
    free(s);
    return r;
}

int mrb_dense_geneig(long n, double *K, double *M, double *w)
{
    int itype = 1, nn = (int)n, info = 0, lwork = -1, liwork = -1, iw;
    double wq;
    dsygvd_(&itype, "V", "U", &nn, K, &nn, M, &nn, w, &wq, &lwork, &iw, &liwork, &info);
    if (info)
        return info;
    lwork = (int)wq + 1;
    liwork = iw;
    double *work = malloc((size_t)lwork * sizeof *work);
    int *iwork = malloc((size_t)liwork * sizeof *iwork);
    if (!work || !iwork) {
        free(work);
        free(iwork);
        return -1000;
    }
    dsygvd_(&itype, "V", "U", &nn, K, &nn, M, &nn, w, work, &lwork, iwork, &liwork, &info);
    free(work);
    free(iwork);
    return info;
}

/* Say which directions the supports leave free, or the DOF at which K is
 * singular. */
static void unrestrained(const mrb_model *m, const mrb_system *sys, long minor, mrb_diag *d)
{
    char *desc = NULL;
    int r = mrb_rigid_modes(m, sys, &desc);
    if (r > 0 && desc)
        mrb_error(d, mrb_noloc, "static: the model is not restrained, so K q = f has no unique solution: %s "
                  "(%d rigid-body motion%s; add mounts or stiffness in those directions)",
                  desc, r, r == 1 ? "" : "s");
    else {
        char lab[300];
        long i = minor < 0 ? 0 : minor;
        mrb_dof_label(m, sys->master ? sys->master[i] : i, lab, sizeof lab);
        mrb_error(d, mrb_noloc, "static: the model is not restrained: the stiffness matrix is singular at "
                  "DOF %s, which the mounts do not hold once the DOFs before it are fixed", lab);
    }
    free(desc);
}

void mrb_kfactor_free(mrb_kfactor *f)
{
    if (!f->sys)
        return;
    cholmod_common *cc = f->sys->cc;
    cholmod_l_free_dense(&f->S, cc);
    cholmod_l_free_factor(&f->L, cc);
    f->sys = NULL;
}

int mrb_kfactor_make(const mrb_model *m, const mrb_system *sys, mrb_kfactor *f, mrb_diag *d)
{
    cholmod_common *cc = sys->cc;
    long n = sys->n;
    memset(f, 0, sizeof *f);
    f->sys = sys;
    cholmod_sparse *Ks = cholmod_l_copy_sparse(sys->K, cc);
    f->S = cholmod_l_zeros((size_t)n, 1, CHOLMOD_REAL, cc);
    if (!f->S || !Ks) {
        mrb_error(d, mrb_noloc, "static: out of memory");
        goto fail;
    }
    const SuiteSparse_long *Kp = Ks->p, *Ki = Ks->i;
    const double *Kx = Ks->x;
    double *s = f->S->x;
    for (long j = 0; j < n; j++) {
        for (SuiteSparse_long k = Kp[j]; k < Kp[j + 1]; k++)
            if (Ki[k] == j)
                s[j] = Kx[k];
        if (!(s[j] > 0)) {                    /* no stiffness at all on this DOF */
            unrestrained(m, sys, j, d);
            goto fail;
        }
        s[j] = 1 / sqrt(s[j]);
    }
    cholmod_l_scale(f->S, CHOLMOD_SYM, Ks, cc);
    cc->quick_return_if_not_posdef = 1;
    f->L = cholmod_l_analyze(Ks, cc);
    if (!f->L) {
        mrb_error(d, mrb_noloc, "static: CHOLMOD analysis failed (status %d)", cc->status);
        goto fail;
    }
    cholmod_l_factorize(Ks, f->L, cc);
    if (cc->status == CHOLMOD_NOT_POSDEF) {
        long minor = (long)f->L->minor;
        /* L->minor indexes the permuted matrix */
        if (f->L->Perm && minor < n)
            minor = ((SuiteSparse_long *)f->L->Perm)[minor];
        unrestrained(m, sys, minor, d);
        goto fail;
    }
    if (cc->status < 0) {
        mrb_error(d, mrb_noloc, "static: CHOLMOD factorisation failed (status %d)", cc->status);
        goto fail;
    }
    /* a pivot at roundoff level is a singular matrix that escaped the test */
    if (cholmod_l_rcond(f->L, cc) < 1e-12) {
        unrestrained(m, sys, -1, d);
        goto fail;
    }
    cholmod_l_free_sparse(&Ks, cc);
    return 0;
fail:
    cholmod_l_free_sparse(&Ks, cc);
    mrb_kfactor_free(f);
    return -1;
}

int mrb_kfactor_solve(mrb_kfactor *f, double *Q, int nrhs, mrb_diag *d)
{
    cholmod_common *cc = f->sys->cc;
    long n = f->sys->n;
    const double *s = f->S->x;
    cholmod_dense *b = cholmod_l_zeros((size_t)n, (size_t)nrhs, CHOLMOD_REAL, cc), *x = NULL;
    int status = -1;
    if (!b) {
        mrb_error(d, mrb_noloc, "static: out of memory");
        return -1;
    }
    double *fb = b->x;
    for (long i = 0; i < n * nrhs; i++)
        fb[i] = Q[i] * s[i % n];
    x = cholmod_l_solve(CHOLMOD_A, f->L, b, cc);
    if (!x) {
        mrb_error(d, mrb_noloc, "static: CHOLMOD solve failed (status %d)", cc->status);
        goto done;
    }
    const double *y = x->x;
    status = 0;
    for (long i = 0; i < n * nrhs; i++) {
        Q[i] = s[i % n] * y[i];
        if (!isfinite(Q[i])) {
            mrb_error(d, mrb_noloc, "static: the solution is not finite");
            status = -1;
            break;
        }
    }
done:
    cholmod_l_free_dense(&b, cc);
    cholmod_l_free_dense(&x, cc);
    return status;
}
