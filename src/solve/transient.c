/* transient.c -- time response with SUNDIALS IDA on the residual
 *   F(t, y, y') = [ q' - v ; M v' + C v + K q - f(t) ],  y = (q, v),
 * with a linear solver of our own: the Newton system is reduced to the
 * symmetric positive definite K + cj C + cj^2 M, whose pattern is built and
 * analysed once and refactorised by CHOLMOD only when cj changes.  Every
 * discontinuity of a load is a stop time, after which IDA restarts.  IDA
 * integrates the DOFs of a moving window (window.c): the sub-system of the
 * DOFs the response has reached, grown and the output interval redone when
 * the window's edge moves. */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "model/model.h"
#include "solve/dense.h"
#include "solve/tbase.h"
#include "solve/window.h"
#include "solve/nvector.h"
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
    mrb_tbase b;                     /* C, the mass factor, the initial state, the output */
    mrb_window w;                    /* the DOFs integrated */
    const cholmod_sparse *mat[3];    /* the system's K, C, M */
    /* the sub-system on the window, n DOFs */
    long n;
    mrb_wsys ws;                     /* K, C, M on it; its P's x holds the reduced matrix */
    cholmod_factor *L;               /* the reduced matrix's */
    double cj;                       /* cj of the current factorisation, 0 none */
    double *f;
    long nfact, nsolve;
    int lsfail;
    void *ida;
    SUNContext ctx;
    SUNLinearSolver LS;
    N_Vector yy, yp, av, resid;      /* resid zero: the solve is exact */
    long steps, nres;                /* of the IDA instances freed */
    double *yfull, *afull;           /* (q, v) and a of the system, zero outside the window */
    double *ykeep;                   /* (q, v) on the window at the start of the output interval */
} tsolver;

static int refactor(tsolver *s, double cj)
{
    double *px = s->ws.P->x;
    const double *kcm = s->ws.kcm;
    long nz = ((SuiteSparse_long *)s->ws.P->p)[s->n];
    for (long k = 0; k < nz; k++)
        px[k] = kcm[3 * k] + cj * kcm[3 * k + 1] + cj * cj * kcm[3 * k + 2];
    if (!cholmod_l_factorize(s->ws.P, s->L, s->b.cc) || s->b.cc->status != CHOLMOD_OK)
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
    long n = s->n;
    const double *bb = N_VGetArrayPointer(b);
    mrb_wsys *ws = &s->ws;
    double *xx = N_VGetArrayPointer(x), *r = ws->B->x;
    memcpy(r, bb + n, (size_t)n * sizeof *r);
    mrb_wsys_apply(ws, 0, 1, cj, bb, bb, bb, r);
    if (!cholmod_l_solve2(CHOLMOD_A, s->L, ws->B, NULL, &ws->X, NULL, &ws->Y, &ws->E, s->b.cc))
        return SUN_ERR_EXT_FAIL;
    const double *dq = ws->X->x;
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
    long n = s->n;
    const double *y = N_VGetArrayPointer(yy), *p = N_VGetArrayPointer(yp);
    double *r = N_VGetArrayPointer(rr);
    /* between two breakpoints the loads take their value from the left, so
       a step that ends on a discontinuity integrates the side it came from */
    mrb_window_loads(&s->w, t, -1, 1, s->f);
    for (long i = 0; i < n; i++) {
        r[i] = p[i] - y[n + i];
        r[n + i] = -s->f[i];
    }
    mrb_wsys_apply(&s->ws, 1, 1, 1, y, y + n, p + n, r + n);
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


/* Free the sub-system and its IDA, adding IDA's counters to the totals. */
static void close_window(tsolver *s)
{
    cholmod_common *cc = s->b.cc;
    if (s->ida) {
        long ns = 0, nr = 0;
        IDAGetNumSteps(s->ida, &ns);
        IDAGetNumResEvals(s->ida, &nr);
        s->steps += ns;
        s->nres += nr;
    }
    IDAFree(&s->ida);
    if (s->LS) {
        s->LS->content = NULL;
        SUNLinSolFreeEmpty(s->LS);
        s->LS = NULL;
    }
    N_VDestroy(s->yy);
    N_VDestroy(s->yp);
    N_VDestroy(s->av);
    N_VDestroy(s->resid);
    s->yy = s->yp = s->av = s->resid = NULL;
    mrb_wsys_close(&s->ws);
    cholmod_l_free_factor(&s->L, cc);
    free(s->f);
    s->f = NULL;
    s->cj = 0;
}

static void free_solver(tsolver *s)
{
    cholmod_common *cc = s->b.cc;
    if (!cc)
        return;
    close_window(s);
    SUNContext_Free(&s->ctx);
    free(s->yfull);
    free(s->afull);
    free(s->ykeep);
    mrb_window_free(&s->w);
    mrb_tbase_free(&s->b);
}

/* The base (K, C, M of the system) and the state vectors of the system. */
static int init_solver(tsolver *s, const mrb_model *m, const mrb_system *sys, double loss_freq, mrb_diag *d)
{
    memset(s, 0, sizeof *s);
    if (mrb_tbase_init(&s->b, m, sys, loss_freq, d))
        return -1;
    long n = sys->n;
    s->mat[0] = sys->K;
    s->mat[1] = s->b.C;
    s->mat[2] = s->b.Mu;
    s->yfull = calloc(2 * (size_t)n, sizeof *s->yfull);
    s->afull = calloc((size_t)(n ? n : 1), sizeof *s->afull);
    s->ykeep = malloc(2 * (size_t)(n ? n : 1) * sizeof *s->ykeep);
    if (!s->yfull || !s->afull || !s->ykeep) {
        mrb_error(d, mrb_noloc, "transient: out of memory for %ld DOFs", n);
        return -1;
    }
    return 0;
}

/* The sub-system on the window and an IDA on it, from the system's state
 * yfull at t (consistent: the accelerations from the right of t), with the
 * next stop time tstop. */
static int open_window(tsolver *s, const mrb_analysis *an, double t, double tstop, mrb_diag *d)
{
    cholmod_common *cc = s->b.cc;
    long n = s->w.n;
    close_window(s);
    s->n = n;
    mrb_tbase_range(&s->b, &s->w);
    int rc = mrb_wsys_open(&s->ws, &s->w, s->mat, cc);
    s->f = malloc((size_t)(n ? n : 1) * sizeof *s->f);
    if (rc == -2) {
        mrb_error(d, mrb_noloc, "transient: the mass matrix is not positive definite");
        return -1;
    }
    if (rc || !s->f) {
        mrb_error(d, mrb_noloc, "transient: out of memory for %ld DOFs (or K, C, M not sorted)", n);
        return -1;
    }
    s->nfact++;
    s->L = cholmod_l_analyze(s->ws.P, cc);         /* the symbolic analysis, once a window */
    if (!s->L) {
        mrb_error(d, mrb_noloc, "transient: CHOLMOD cannot analyse K + cj C + cj^2 M");
        return -1;
    }
    s->yy = mrb_nvector_new(2 * n, s->ctx);
    s->yp = mrb_nvector_new(2 * n, s->ctx);
    s->av = mrb_nvector_new(2 * n, s->ctx);
    s->resid = mrb_nvector_new(2 * n, s->ctx);
    s->LS = SUNLinSolNewEmpty(s->ctx);
    if (!s->yy || !s->yp || !s->av || !s->resid || !s->LS) {
        mrb_error(d, mrb_noloc, "transient: out of memory for %ld DOFs", n);
        return -1;
    }
    double *y = N_VGetArrayPointer(s->yy), *p = N_VGetArrayPointer(s->yp), *atol = N_VGetArrayPointer(s->av);
    mrb_window_gather_state(&s->w, s->yfull, y);
    memcpy(p, y + n, (size_t)n * sizeof *p);          /* consistent y'(t) = (v, a) */
    if (mrb_wsys_accel(&s->ws, &s->w, t, y, y + n, p + n))
        return -1;
    for (long i = 0; i < 2 * n; i++)
        atol[i] = i < n ? an->atol : 100 * an->atol;  /* velocities: per 10 ms of motion */
    N_VConst(0, s->resid);
    s->LS->content = s;
    s->LS->ops->gettype = ls_type;
    s->LS->ops->setatimes = ls_setatimes;
    s->LS->ops->setup = ls_setup;
    s->LS->ops->solve = ls_solve;
    s->LS->ops->numiters = ls_numiters;
    s->LS->ops->resid = ls_resid;
    s->ida = IDACreate(s->ctx);
    if (!s->ida || IDAInit(s->ida, residual, t, s->yy, s->yp) || IDASVtolerances(s->ida, an->rtol, s->av) ||
        IDASetUserData(s->ida, s) || IDASetMaxNumSteps(s->ida, 50000) || quiet_errors(s->ctx, s->ida) ||
        IDASetLinearSolver(s->ida, s->LS, NULL) || IDASetStopTime(s->ida, tstop)) {
        mrb_error(d, mrb_noloc, "transient: cannot set up IDA");
        return -1;
    }
    return 0;
}

/* The window's state to the system's, with its accelerations when a is
 * not NULL. */
static int to_system(tsolver *s, double t, double *a)
{
    const double *y = N_VGetArrayPointer(s->yy);
    mrb_window_scatter_state(&s->w, y, s->yfull);
    if (!a)
        return 0;
    if (mrb_wsys_accel(&s->ws, &s->w, t, y, y + s->n, s->f))
        return -1;
    mrb_window_scatter(&s->w, s->f, a);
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

/* Integrate from *t to tout, restarting IDA at the breakpoints on the way
 * (breaks[*ib] the next one).  0, or -1 (reported). */
static int integrate(tsolver *s, const mrb_analysis *an, double tout, double *t, const double *breaks, int nb,
                     int *ib, mrb_transient_stats *st, mrb_diag *d)
{
    double *y = N_VGetArrayPointer(s->yy), *p = N_VGetArrayPointer(s->yp);
    long n = s->n;
    while (*t < tout - 1e-13 * (fabs(tout) + an->dt)) {
        sunrealtype tret;
        int flag = IDASolve(s->ida, tout, &tret, s->yy, s->yp, IDA_NORMAL);
        if (flag == IDA_TSTOP_RETURN) {
            *t = tret;
            if (*ib < nb && fabs(*t - breaks[*ib]) <= 1e-12 * (fabs(*t) + 1)) {
                /* a discontinuity: restart from the state, with the
                   accelerations of the loads after it */
                *t = breaks[(*ib)++];
                long ns = 0, nr = 0;
                IDAGetNumSteps(s->ida, &ns);      /* IDAReInit zeroes the counters */
                IDAGetNumResEvals(s->ida, &nr);
                s->steps += ns;
                s->nres += nr;
                memcpy(p, y + n, (size_t)n * sizeof *p);
                if (mrb_wsys_accel(&s->ws, &s->w, *t, y, y + n, p + n) || IDAReInit(s->ida, *t, s->yy, s->yp))
                    return -1;
                st->restarts++;
                IDASetStopTime(s->ida, *ib < nb ? breaks[*ib] : an->t_end);
            }
            if (*t >= an->t_end * (1 - 1e-15))
                *t = tout;
        } else if (flag >= 0) {
            *t = tret;
        } else if (tout - *t <= 1e-9 * an->dt) {
            *t = tout;                       /* a sliver left over from rounding */
        } else {
            char *fname = IDAGetReturnFlagName(flag);
            mrb_error(d, mrb_noloc, "transient: IDA failed at t = %.6g s: %s (%s)", (double)tret,
                      ida_advice(flag), fname ? fname : "?");
            free(fname);
            return -1;
        }
    }
    *t = tout;
    return 0;
}

int mrb_transient(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_output_fn out,
                  void *user, mrb_transient_stats *st, mrb_diag *d)
{
    return mrb_transient_ida(m, sys, an, out, user, st, d, NULL);
}

int mrb_transient_ida(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_output_fn out,
                      void *user, mrb_transient_stats *st, mrb_diag *d, const mrb_tdirect *opt)
{
    const double *y0 = opt ? opt->y0 : NULL;
    int status = -1;
    tsolver s;
    double *breaks = NULL;
    memset(st, 0, sizeof *st);
    memset(&s, 0, sizeof s);             /* every exit frees it */
    double t0 = mrb_tbase_clock();
    if (mrb_transient_base_ok(m, d))
        goto done;
    if (init_solver(&s, m, sys, an->loss_freq, d))
        goto done;
    if (opt) {
        s.b.range = opt->range;
        s.b.range_user = opt->range_user;
    }
    if (SUNContext_Create(SUN_COMM_NULL, &s.ctx)) {
        mrb_error(d, mrb_noloc, "transient: cannot create a SUNDIALS context");
        goto done;
    }
    if (y0)
        memcpy(s.yfull, y0, 2 * (size_t)sys->n * sizeof *y0);
    else if (mrb_tbase_initial(&s.b, an, s.yfull, d))
        goto done;
    if (mrb_window_init(&s.w, m, sys, s.mat, 3, s.yfull, y0 ? opt->qs : s.b.qs, !an->no_window)) {
        mrb_error(d, mrb_noloc, "transient: out of memory for the window of %ld DOFs", sys->n);
        goto done;
    }
    int nb = mrb_breakpoints(m, 0, an->t_end, &breaks), ib = 0;
    long nout = (long)floor(an->t_end / an->dt + 0.5 + 1e-9);
    if (nout < 1)
        nout = 1;
    double *acc = mrb_transient_needs_accel(m, an) ? s.afull : NULL;   /* else none are computed */
    if (open_window(&s, an, 0, nb ? breaks[0] : an->t_end, d) || to_system(&s, 0, acc) ||
        mrb_tbase_emit(&s.b, out, user, 0, s.yfull, acc))
        goto done;
    /* the window's edge may move by this much: the force it would put on
       the DOFs outside, K_edge q_edge, moves them by less than 1e-3 atol */
    double qtol = 1e-3 * an->atol, vtol = 1e-3 * 100 * an->atol;
    mrb_interrupt_begin();
    double t = 0;
    int failed = 0;
    for (long k = 1; k <= nout && !failed; k++) {
        double tout = mrb_tbase_tout(an, k, nout, breaks, nb, ib), tkeep = t;
        int ibkeep = ib;
        memcpy(s.ykeep, N_VGetArrayPointer(s.yy), 2 * (size_t)s.n * sizeof *s.ykeep);
        for (;;) {
            if (integrate(&s, an, tout, &t, breaks, nb, &ib, st, d)) {
                failed = 1;
                break;
            }
            if (!mrb_window_edge_moves(&s.w, N_VGetArrayPointer(s.yy), qtol, vtol))
                break;
            /* the response reached the edge: a larger window from the state
               kept at the start of the interval, which is redone */
            mrb_window_scatter_state(&s.w, s.ykeep, s.yfull);
            t = tkeep;
            ib = ibkeep;
            while (ib < nb && breaks[ib] <= t + 1e-12 * (fabs(t) + 1))
                ib++;                        /* one at tkeep: IDA starts after it */
            if (mrb_window_grow(&s.w) || open_window(&s, an, t, ib < nb ? breaks[ib] : an->t_end, d)) {
                failed = 1;
                break;
            }
            memcpy(s.ykeep, N_VGetArrayPointer(s.yy), 2 * (size_t)s.n * sizeof *s.ykeep);
        }
        if (failed)
            break;
        if (to_system(&s, t, acc) || mrb_tbase_emit(&s.b, out, user, t, s.yfull, acc)) {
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
    close_window(&s);
    st->steps = s.steps;
    st->nres = s.nres;
    st->nfact = s.nfact + 1;             /* and the system's mass matrix, once */
    st->nsolve = s.nsolve;
    st->window = s.w.n;
    st->growths = s.w.growths;
    st->from_static = s.w.qref != NULL;
    st->wall = mrb_tbase_clock() - t0;
    status = failed ? -1 : 0;
done:
    free(breaks);
    free_solver(&s);
    return status;
}
