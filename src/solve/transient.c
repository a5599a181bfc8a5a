/* transient.c -- time response with SUNDIALS IDA on the residual
 *   F(t, y, y') = [ q' - v ; M v' + C v + K q - f(t) ],  y = (q, v),
 * with a linear solver of our own: the Newton system is reduced to the
 * symmetric positive definite K + cj C + cj^2 M, whose pattern is built and
 * analysed once and refactorised by CHOLMOD only when cj changes.  Every
 * discontinuity of a load is a stop time, after which IDA restarts. */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "model/model.h"
#include "solve/dense.h"
#include "solve/tbase.h"
#include "solve/sundials_compat.h"
#include "base/util.h"
#include "base/sparse.h"

#include <cholmod.h>
#include <ida/ida.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_linearsolver.h>
#include <time.h>
#include <unistd.h>

typedef struct tsolver {
    mrb_tbase b;                     /* M, C, the mass factor, the initial state, the output */
    void *ida;
    cholmod_sparse *P;               /* pattern of K + C + M, values of the reduced matrix */
    SuiteSparse_long *mapK, *mapC, *mapM;
    cholmod_factor *L;               /* the reduced matrix */
    double cj;                       /* cj of the current factorisation, 0 none */
    double *f;
    long nfact, nsolve;
    int lsfail;
    N_Vector resid;                  /* zero: the solve is exact */
} tsolver;

static int refactor(tsolver *s, double cj)
{
    double *px = s->P->x;
    const double *kx = s->b.sys->K->x, *cx = s->b.C->x, *mx = s->b.sys->M->x;
    long nk = ((SuiteSparse_long *)s->b.sys->K->p)[s->b.n], nc = ((SuiteSparse_long *)s->b.C->p)[s->b.n],
         nm = ((SuiteSparse_long *)s->b.sys->M->p)[s->b.n];
    memset(px, 0, (size_t)((SuiteSparse_long *)s->P->p)[s->b.n] * sizeof *px);
    for (long k = 0; k < nk; k++)
        px[s->mapK[k]] += kx[k];
    for (long k = 0; k < nc; k++)
        px[s->mapC[k]] += cj * cx[k];
    for (long k = 0; k < nm; k++)
        px[s->mapM[k]] += cj * cj * mx[k];
    if (!cholmod_l_factorize(s->P, s->L, s->b.cc) || s->b.cc->status != CHOLMOD_OK)
        return -1;
    s->cj = cj;
    s->nfact++;
    return 0;
}

/* ---- the SUNLinearSolver ------------------------------------------------ */

static SUNLinearSolver_Type ls_type(SUNLinearSolver LS)
{
    (void)LS;
    return SUNLINEARSOLVER_ITERATIVE;    /* matrix-free for IDA: it hands us no matrix */
}

static int ls_setatimes(SUNLinearSolver LS, void *data, SUNATimesFn f)
{
    (void)LS;
    (void)data;
    (void)f;
    return SUN_SUCCESS;
}

static int ls_setup(SUNLinearSolver LS, SUNMatrix A)
{
    (void)LS;
    (void)A;
    return SUN_SUCCESS;                  /* refactorisation happens when cj changes */
}

static int ls_numiters(SUNLinearSolver LS)
{
    (void)LS;
    return 1;
}

/* IDA asks an iterative solver for its residual; ours is a direct solve. */
static N_Vector ls_resid(SUNLinearSolver LS)
{
    tsolver *s = LS->content;
    return s->resid;
}

/* [cj I, -I ; K, C + cj M] (dq, dv) = (b1, b2):
 * (K + cj C + cj^2 M) dq = b2 + (C + cj M) b1,  dv = cj dq - b1 */
static int ls_solve(SUNLinearSolver LS, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)A;
    (void)tol;
    tsolver *s = LS->content;
    double cj;
    if (IDAGetCurrentCj(s->ida, &cj) != IDA_SUCCESS)
        return SUN_ERR_EXT_FAIL;
    if (cj != s->cj && refactor(s, cj)) {
        s->lsfail = 1;
        return SUN_ERR_EXT_FAIL;
    }
    long n = s->b.n;
    const double *bb = N_VGetArrayPointer(b);
    double *xx = N_VGetArrayPointer(x), *r = s->b.B->x;
    memcpy(r, bb + n, (size_t)n * sizeof *r);
    mrb_symv(s->b.C, 1, bb, r);
    mrb_symv(s->b.sys->M, cj, bb, r);
    if (!cholmod_l_solve2(CHOLMOD_A, s->L, s->b.B, NULL, &s->b.X, NULL, &s->b.Y, &s->b.E, s->b.cc))
        return SUN_ERR_EXT_FAIL;
    const double *dq = s->b.X->x;
    for (long i = 0; i < n; i++) {
        xx[i] = dq[i];
        xx[n + i] = cj * dq[i] - bb[i];
    }
    s->nsolve++;
    return SUN_SUCCESS;
}

/* ---- residual and accelerations --------------------------------------------- */

static int residual(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void *user)
{
    tsolver *s = user;
    long n = s->b.n;
    const double *y = N_VGetArrayPointer(yy), *p = N_VGetArrayPointer(yp);
    double *r = N_VGetArrayPointer(rr);
    /* between two breakpoints the loads take their value from the left, so
       a step that ends on a discontinuity integrates the side it came from */
    mrb_load_vector_q(s->b.m, s->b.sys, t, -1, 1, s->f, s->b.ffull);
    for (long i = 0; i < n; i++) {
        r[i] = p[i] - y[n + i];
        r[n + i] = -s->f[i];
    }
    mrb_symv(s->b.sys->M, 1, p + n, r + n);
    mrb_symv(s->b.C, 1, y + n, r + n);
    mrb_symv(s->b.sys->K, 1, y, r + n);
    for (long i = 0; i < 2 * n; i++)
        if (!isfinite(r[i]))
            return 1;                    /* recoverable: IDA cuts the step */
    return 0;
}


/* mrb reports IDA's failures itself: SUNDIALS prints none */
#if SUNDIALS_VERSION_MAJOR >= 7
static void ida_quiet(int line, const char *func, const char *file, const char *msg, SUNErrCode code,
                      void *user, SUNContext ctx)
{
    (void)line;
    (void)func;
    (void)file;
    (void)msg;
    (void)code;
    (void)user;
    (void)ctx;
}

/* SUNDIALS 7: the handlers are the context's, by default one that prints */
static int quiet_errors(SUNContext ctx, void *ida)
{
    (void)ida;
    return SUNContext_ClearErrHandlers(ctx) || SUNContext_PushErrHandler(ctx, ida_quiet, NULL);
}
#else
static void ida_quiet(int code, const char *module, const char *function, char *msg, void *user)
{
    (void)code;
    (void)module;
    (void)function;
    (void)msg;
    (void)user;
}

static int quiet_errors(SUNContext ctx, void *ida)
{
    (void)ctx;
    return IDASetErrHandlerFn(ida, ida_quiet, NULL);
}
#endif


static void free_solver(tsolver *s)
{
    cholmod_common *cc = s->b.cc;
    if (!cc)
        return;
    cholmod_l_free_sparse(&s->P, cc);
    cholmod_l_free_factor(&s->L, cc);
    free(s->mapK);
    free(s->mapC);
    free(s->mapM);
    free(s->f);
    mrb_tbase_free(&s->b);
}

static int init_solver(tsolver *s, const mrb_model *m, const mrb_system *sys, double loss_freq, mrb_diag *d)
{
    memset(s, 0, sizeof *s);
    if (mrb_tbase_init(&s->b, m, sys, loss_freq, d))
        return -1;
    cholmod_common *cc = s->b.cc;
    double one[2] = {1, 0};
    cholmod_sparse *KC = cholmod_l_add(sys->K, (cholmod_sparse *)s->b.C, one, one, 1, 1, cc);
    if (KC)
        s->P = cholmod_l_add(KC, sys->M, one, one, 1, 1, cc);
    cholmod_l_free_sparse(&KC, cc);
    s->f = malloc((size_t)s->b.n * sizeof *s->f);
    if (!s->P || !s->f) {
        mrb_error(d, mrb_noloc, "transient: out of memory for %ld DOFs", s->b.n);
        return -1;
    }
    s->mapK = mrb_pattern_map(sys->K, s->P);
    s->mapC = mrb_pattern_map(s->b.C, s->P);
    s->mapM = mrb_pattern_map(sys->M, s->P);
    if (!s->mapK || !s->mapC || !s->mapM) {
        mrb_error(d, mrb_noloc, "transient: cannot map K, C, M into the pattern of K + cj C + cj^2 M");
        return -1;
    }
    s->L = cholmod_l_analyze(s->P, cc);           /* the symbolic analysis, once */
    if (!s->L) {
        mrb_error(d, mrb_noloc, "transient: CHOLMOD cannot analyse K + cj C + cj^2 M");
        return -1;
    }
    return 0;
}

static const char *ida_advice(int flag)
{
    switch (flag) {
    case IDA_TOO_MUCH_WORK:
        return "IDA took its maximum number of steps between two outputs: make the output step smaller, "
               "or loosen rtol/atol; a very stiff mount on a light body also needs many steps";
    case IDA_TOO_MUCH_ACC:
        return "the accuracy asked for cannot be reached in floating point: loosen rtol or atol";
    case IDA_ERR_FAIL:
        return "the error test failed repeatedly: look for a load that jumps without a breakpoint, or "
               "loosen rtol/atol";
    case IDA_CONV_FAIL:
    case IDA_LSOLVE_FAIL:
    case IDA_LSETUP_FAIL:
        return "the Newton iteration failed: the reduced matrix K + cj C + cj^2 M could not be factorised "
               "(check for negative or enormous stiffness or tiny masses)";
    case IDA_RES_FAIL:
    case IDA_REP_RES_ERR:
        return "the residual is not finite: a load or a state overflowed";
    case IDA_ILL_INPUT:
        return "IDA rejected its input: the tolerances or the state are out of range";
    default:
        return "IDA failed";
    }
}

int mrb_transient_base_ok(const mrb_model *m, mrb_diag *d)
{
    if (!m->base || m->base == MRB_BASE_ACCELERATION)
        return 0;
    mrb_error(d, mrb_noloc, "transient: give the base motion as an acceleration: the transient is solved relative to "
              "the base, whose load is -M R a_g, and the acceleration of a displacement or velocity history is its "
              "derivative, which has impulses at the corners of a pulse or a table that no integrator can take (a "
              "displacement or velocity history is for analysis frequency)");
    return -1;
}

int mrb_transient(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_output_fn out,
                  void *user, mrb_transient_stats *st, mrb_diag *d)
{
    long n = sys->n;
    int status = -1;
    tsolver s;
    SUNContext ctx = NULL;
    N_Vector yy = NULL, yp = NULL, av = NULL;
    SUNLinearSolver LS = NULL;
    void *ida = NULL;
    double *breaks = NULL, *acc = NULL;
    memset(st, 0, sizeof *st);
    memset(&s, 0, sizeof s);             /* every exit frees it */
    double t0 = mrb_tbase_clock();
    if (mrb_transient_base_ok(m, d))
        goto done;
    if (init_solver(&s, m, sys, an->loss_freq, d))
        goto done;
    if (SUNContext_Create(SUN_COMM_NULL, &ctx)) {
        mrb_error(d, mrb_noloc, "transient: cannot create a SUNDIALS context");
        goto done;
    }
    yy = N_VNew_Serial(2 * n, ctx);
    yp = N_VNew_Serial(2 * n, ctx);
    av = N_VNew_Serial(2 * n, ctx);
    acc = malloc((size_t)n * sizeof *acc);
    if (!yy || !yp || !av || !acc) {
        mrb_error(d, mrb_noloc, "transient: out of memory for %ld DOFs", n);
        goto done;
    }
    double *y = N_VGetArrayPointer(yy), *p = N_VGetArrayPointer(yp);
    memset(y, 0, (size_t)(2 * n) * sizeof *y);
    if (mrb_tbase_initial(&s.b, an, y, d))
        goto done;
    /* consistent y'(0) = (v, a) */
    memcpy(p, y + n, (size_t)n * sizeof *p);
    if (mrb_tbase_accel(&s.b, 0, y, y + n, p + n))
        goto done;
    double *atol = N_VGetArrayPointer(av);
    for (long i = 0; i < 2 * n; i++)
        atol[i] = i < n ? an->atol : 100 * an->atol;  /* velocities: per 10 ms of motion */
    ida = IDACreate(ctx);
    if (!ida || IDAInit(ida, residual, 0, yy, yp) || IDASVtolerances(ida, an->rtol, av) ||
        IDASetUserData(ida, &s) || IDASetMaxNumSteps(ida, 50000) ||
        quiet_errors(ctx, ida)) {
        mrb_error(d, mrb_noloc, "transient: cannot set up IDA");
        goto done;
    }
    s.ida = ida;
    LS = SUNLinSolNewEmpty(ctx);
    if (!LS) {
        mrb_error(d, mrb_noloc, "transient: out of memory");
        goto done;
    }
    LS->content = &s;
    LS->ops->gettype = ls_type;
    LS->ops->setatimes = ls_setatimes;
    LS->ops->setup = ls_setup;
    LS->ops->solve = ls_solve;
    LS->ops->numiters = ls_numiters;
    LS->ops->resid = ls_resid;
    s.resid = N_VNew_Serial(2 * n, ctx);
    if (!s.resid) {
        mrb_error(d, mrb_noloc, "transient: out of memory");
        goto done;
    }
    N_VConst(0, s.resid);
    if (IDASetLinearSolver(ida, LS, NULL)) {
        mrb_error(d, mrb_noloc, "transient: IDA does not accept the linear solver");
        goto done;
    }
    int nb = mrb_breakpoints(m, 0, an->t_end, &breaks), ib = 0;
    IDASetStopTime(ida, nb ? breaks[0] : an->t_end);
    long nout = (long)floor(an->t_end / an->dt + 0.5 + 1e-9);
    if (nout < 1)
        nout = 1;
    if (mrb_tbase_accel(&s.b, 0, y, y + n, acc) || mrb_tbase_emit(&s.b, out, user, 0, y, acc))
        goto done;
    mrb_interrupt_begin();
    double t = 0;
    int failed = 0;
    for (long k = 1; k <= nout && !failed; k++) {
        double tout = mrb_tbase_tout(an, k, nout, breaks, nb, ib);
        while (t < tout - 1e-13 * (fabs(tout) + an->dt)) {
            sunrealtype tret;
            int flag = IDASolve(ida, tout, &tret, yy, yp, IDA_NORMAL);
            if (flag == IDA_TSTOP_RETURN) {
                t = tret;
                if (ib < nb && fabs(t - breaks[ib]) <= 1e-12 * (fabs(t) + 1)) {
                    /* a discontinuity: restart from the state, with the
                       accelerations of the loads after it */
                    t = breaks[ib++];
                    long ns = 0, nr = 0;
                    IDAGetNumSteps(ida, &ns);      /* IDAReInit zeroes the counters */
                    IDAGetNumResEvals(ida, &nr);
                    st->steps += ns;
                    st->nres += nr;
                    memcpy(p, y + n, (size_t)n * sizeof *p);
                    if (mrb_tbase_accel(&s.b, t, y, y + n, p + n) || IDAReInit(ida, t, yy, yp)) {
                        failed = 1;
                        break;
                    }
                    st->restarts++;
                    IDASetStopTime(ida, ib < nb ? breaks[ib] : an->t_end);
                }
                if (t >= an->t_end * (1 - 1e-15))
                    t = tout;
            } else if (flag >= 0) {
                t = tret;
            } else if (tout - t <= 1e-9 * an->dt) {
                t = tout;                    /* a sliver left over from rounding */
            } else {
                char *fname = IDAGetReturnFlagName(flag);
                mrb_error(d, mrb_noloc, "transient: IDA failed at t = %.6g s: %s (%s)", (double)tret,
                          ida_advice(flag), fname ? fname : "?");
                free(fname);
                failed = 1;
                break;
            }
        }
        if (failed)
            break;
        t = tout;
        if (mrb_tbase_accel(&s.b, t, y, y + n, acc) || mrb_tbase_emit(&s.b, out, user, t, y, acc)) {
            failed = 1;
            break;
        }
        st->t_reached = t;
        if (mrb_interrupted()) {
            st->partial = 1;
            break;
        }
    }
    mrb_interrupt_end();
    long steps = 0, nres = 0;
    IDAGetNumSteps(ida, &steps);
    IDAGetNumResEvals(ida, &nres);
    st->steps += steps;
    st->nres += nres;
    st->nfact = s.nfact + 1;             /* and the mass matrix, once */
    st->nsolve = s.nsolve;
    st->wall = mrb_tbase_clock() - t0;
    status = failed ? -1 : 0;
done:
    IDAFree(&ida);
    if (LS) {
        LS->content = NULL;
        SUNLinSolFreeEmpty(LS);
    }
    N_VDestroy(yy);
    N_VDestroy(yp);
    N_VDestroy(av);
    N_VDestroy(s.resid);
    SUNContext_Free(&ctx);
    free(breaks);
    free(acc);
    free_solver(&s);
    return status;
}
