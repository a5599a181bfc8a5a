/* exptrans.c -- the time response of a model by the exponential integrator
 * (expint.c) on the shared ground of tbase.c (damping, mass factor,
 * initial state, output), and the choice between it and IDA when the
 * analysis names no method (doc/theory.md, "The exponential integrator"). */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "model/model.h"
#include "solve/expint.h"
#include "solve/tbase.h"
#include "solve/window.h"
#include "base/sparse.h"
#include "base/util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Output times go to the core in chunks of CHUNK, so that 1e8 rows need
 * no 1e8 times at once. */
#define CHUNK 4096

static long output_count(const mrb_analysis *an)
{
    long nout = (long)floor(an->t_end / an->dt + 0.5 + 1e-9);
    return nout < 1 ? 1 : nout;
}

/* The output times k0 + 1 .. k0 + len of an (from 1 to nout), snapped to
 * its breakpoints, into t; *ib is the next breakpoint, kept from chunk to
 * chunk. */
static void output_times(const mrb_analysis *an, long nout, const double *breaks, int nb, long k0, long len,
                         int *ib, double *t)
{
    for (long k = k0 + 1; k <= k0 + len; k++) {
        t[k - k0 - 1] = mrb_tbase_tout(an, k, nout, breaks, nb, *ib);
        while (*ib < nb && breaks[*ib] <= t[k - k0 - 1])
            (*ib)++;
    }
}

/* The exponential on the moving window of window.c, as IDA runs on it
 * (transient.c): the sub-system of the DOFs the response has reached, its
 * own operator, and after each output time the test of the window's edge;
 * when the edge moves, the window grows and the run goes on from the state
 * of the output before, which the larger window redoes.  The estimates of
 * the automatic choice are made on the first window's operator, the one
 * the run starts on. */
typedef struct xsetup xsetup;
typedef struct xwin {
    mrb_window w;
    const cholmod_sparse *mat[3];      /* the system's K, C, M */
    mrb_wsys ws;                     /* K, C, M on the window, M's factor */
    cholmod_sparse *K, *C;           /* K and C on their own patterns, for the operator */
    mrb_expint *e;
    double *y, *keep, *acc;          /* the system's state (2 nsys) and accelerations; the window's kept state */
    double *aw;                      /* the window's accelerations (n) */
    double tkeep, qtol, vtol;
    long kkeep;                      /* outputs emitted */
    xsetup *s;
    mrb_expint_info sum;             /* of the windows closed */
} xwin;

/* Everything the run and the estimates need: the base, the window and its
 * operator, the breakpoints and the output times. */
struct xsetup {
    mrb_tbase b;
    const mrb_analysis *an;
    mrb_output_fn out;
    void *user;
    mrb_transient_stats *st;
    xwin w;
    double *breaks, *tout;
    int nb;
    long nout;
};

static void wload(void *user, double t, int side, double *f)
{
    xwin *x = user;
    mrb_window_loads(&x->w, t, side, 1, f);
}

static void add_info(mrb_expint_info *a, const mrb_expint_info *b)
{
    a->matvecs += b->matvecs;
    a->estimate_matvecs += b->estimate_matvecs;
    a->intervals += b->intervals;
    a->substeps += b->substeps;
    a->terms += b->terms;
    a->mmax = a->mmax > b->mmax ? a->mmax : b->mmax;
    a->degmax = a->degmax > b->degmax ? a->degmax : b->degmax;
    a->fit_err = fmax(a->fit_err, b->fit_err);
    a->anorm = fmax(a->anorm, b->anorm);
}

static void xwin_close(xwin *x)
{
    cholmod_common *cc = x->s->b.cc;
    if (x->e)
        add_info(&x->sum, mrb_expint_stats(x->e));
    mrb_expint_free(x->e);
    x->e = NULL;
    mrb_wsys_close(&x->ws);
    cholmod_l_free_sparse(&x->K, cc);
    cholmod_l_free_sparse(&x->C, cc);
    free(x->keep);
    free(x->aw);
    x->keep = x->aw = NULL;
}

/* The window's sub-system and operator; its state (q, v) from the system's. */
static int xwin_open(xwin *x, const mrb_analysis *an)
{
    cholmod_common *cc = x->s->b.cc;
    long n = x->w.n;
    xwin_close(x);
    mrb_tbase_range(&x->s->b, &x->w);
    if (mrb_wsys_open(&x->ws, &x->w, x->mat, cc))
        return -1;
    x->K = mrb_window_split(x->ws.P, x->ws.kcm, 3, 0, cc);
    x->C = mrb_window_split(x->ws.P, x->ws.kcm, 3, 1, cc);
    x->keep = malloc(2 * (size_t)(n ? n : 1) * sizeof *x->keep);
    x->aw = malloc((size_t)(n ? n : 1) * sizeof *x->aw);
    if (!x->K || !x->C || !x->keep || !x->aw)
        return -1;
    mrb_expint_sys es = {.n = n, .K = x->K, .C = x->C, .M = x->ws.M, .LM = x->ws.LM, .cc = cc, .load = wload,
                         .load_user = x, .breaks = x->s->breaks, .nb = x->s->nb,
                         .tol = fmax(an->rtol / 100, 0x1p-53)};
    if (!(x->e = mrb_expint_new(&es)))
        return -1;
    mrb_window_gather_state(&x->w, x->y, x->keep);
    return 0;
}

static void xsetup_free(xsetup *s)
{
    xwin *x = &s->w;
    if (s->b.cc)
        xwin_close(x);
    mrb_window_free(&x->w);
    free(x->y);
    free(x->acc);
    free(s->breaks);
    free(s->tout);
    mrb_tbase_free(&s->b);
}

/* The base, the initial state, the first window and its operator. */
static int xsetup_init(xsetup *s, const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_diag *d,
                       const mrb_tdirect *opt)
{
    memset(s, 0, sizeof *s);
    xwin *x = &s->w;
    x->s = s;
    if (mrb_transient_base_ok(m, d) || mrb_tbase_init(&s->b, m, sys, an->loss_freq, d))
        return -1;
    if (opt) {
        s->b.range = opt->range;
        s->b.range_user = opt->range_user;
    }
    s->an = an;
    s->nb = mrb_breakpoints(m, 0, an->t_end, &s->breaks);
    s->nout = output_count(an);
    s->tout = malloc(CHUNK * sizeof *s->tout);
    x->mat[0] = sys->K;
    x->mat[1] = s->b.C;
    x->mat[2] = s->b.Mu;
    int need_acc = mrb_transient_needs_accel(m, an);
    x->y = calloc((size_t)(2 * sys->n) + 1, sizeof *x->y);
    x->acc = need_acc ? calloc((size_t)sys->n + 1, sizeof *x->acc) : NULL;
    if (!s->tout || !x->y || (need_acc && !x->acc)) {
        mrb_error(d, mrb_noloc, "transient: out of memory for %ld DOFs", sys->n);
        return -1;
    }
    if (mrb_tbase_initial(&s->b, an, x->y, d))
        return -1;
    if (mrb_window_init(&x->w, m, sys, x->mat, 3, x->y, s->b.qs, !an->no_window)) {
        mrb_error(d, mrb_noloc, "transient: out of memory for the window of %ld DOFs", sys->n);
        return -1;
    }
    /* the edge's tolerance of the direct method (transient.c, doc/theory.md) */
    x->qtol = 1e-3 * an->atol;
    x->vtol = 1e-3 * 100 * an->atol;
    if (xwin_open(x, an)) {
        mrb_error(d, mrb_noloc, "transient: out of memory for the exponential integrator of %ld DOFs, or a mass "
                  "matrix that is not positive definite", x->w.n);
        return -1;
    }
    return 0;
}

static void take_stats(const mrb_expint_info *in, mrb_transient_stats *st)
{
    st->method = MRB_TR_EXPONENTIAL;
    st->matvecs = in->matvecs;
    st->intervals = st->steps = in->intervals;
    st->substeps = in->substeps;
    st->terms = in->terms;
    st->mmax = in->mmax;
    st->degmax = in->degmax;
    st->anorm = in->anorm;
}

/* The output at t of the window's state xw = (q, v), with the system's
 * state y already holding it: the accelerations, when wanted, from the
 * window's sub-system, a = M^-1 (f(t+) - C v - K q) there and zero outside,
 * as IDA takes them (transient.c). */
static int xwin_emit(xwin *x, double t, const double *xw)
{
    xsetup *s = x->s;
    if (x->acc) {
        if (mrb_wsys_accel(&x->ws, &x->w, t, xw, xw + x->w.n, x->aw))
            return -1;
        mrb_window_scatter(&x->w, x->aw, x->acc);
    }
    return mrb_tbase_emit(&s->b, s->out, s->user, t, x->y, x->acc);
}

/* After each output time: the edge's test (2: the window must grow), then
 * the output in the system's coordinates. */
static int xwin_out(void *user, long k, double t, const double *xw)
{
    (void)k;
    xwin *x = user;
    xsetup *s = x->s;
    long n = x->w.n;
    if (mrb_window_edge_moves(&x->w, xw, x->qtol, x->vtol))
        return 2;
    memcpy(x->keep, xw, 2 * (size_t)n * sizeof *xw);
    x->tkeep = t;
    x->kkeep++;
    mrb_window_scatter_state(&x->w, xw, x->y);
    if (xwin_emit(x, t, xw))
        return -1;
    s->st->t_reached = t;
    if (mrb_interrupted()) {
        s->st->partial = 1;
        return 1;
    }
    return 0;
}

static int run(xsetup *s, const mrb_analysis *an, mrb_output_fn out, void *user, mrb_transient_stats *st,
               mrb_diag *d)
{
    xwin *x = &s->w;
    double t0 = mrb_tbase_clock();
    int rc = -1;
    s->out = out;
    s->user = user;
    s->st = st;
    if (xwin_emit(x, 0, x->keep))       /* keep: the initial state on the first window */
        goto done;
    mrb_interrupt_begin();
    rc = 0;
    while (x->kkeep < s->nout && !rc) {
        long k0 = x->kkeep, len = s->nout - k0 < CHUNK ? s->nout - k0 : CHUNK;
        int ib = 0;
        while (ib < s->nb && s->breaks[ib] <= x->tkeep + 1e-12 * (fabs(x->tkeep) + 1))
            ib++;
        output_times(an, s->nout, s->breaks, s->nb, k0, len, &ib, s->tout);
        double *xw = malloc(2 * (size_t)(x->w.n ? x->w.n : 1) * sizeof *xw);
        if (!xw) {
            rc = -1;
            break;
        }
        memcpy(xw, x->keep, 2 * (size_t)x->w.n * sizeof *xw);
        rc = mrb_expint_run(x->e, x->tkeep, xw, s->tout, len, xwin_out, x);
        free(xw);
        if (rc == 2) {
            /* the response reached the edge: a larger window from the last
               output's state */
            mrb_window_scatter_state(&x->w, x->keep, x->y);
            if (mrb_window_grow(&x->w) || xwin_open(x, an)) {
                mrb_error(d, mrb_noloc, "transient: out of memory for the exponential integrator's window of %ld "
                          "DOFs", x->w.n);
                rc = -1;
                break;
            }
            rc = 0;
        }
    }
    mrb_interrupt_end();
    if (rc < 0)
        mrb_error(d, mrb_noloc, "transient: the exponential integrator failed at t = %.6g s (CHOLMOD could not "
                  "solve with the mass matrix, or the output stopped it)", st->t_reached);
    rc = rc < 0 ? -1 : 0;
done:
    xwin_close(x);
    if (!rc && x->sum.fit_err > 0)
        mrb_warning(d, an->loc, "transient: the exponential integrator fitted the loads only to %.3g of their size on "
                    "some pieces, not to rtol / 100, because of the roundoff of their values (the sine of a large "
                    "argument); the response is exact to about that", x->sum.fit_err);
    take_stats(&x->sum, st);
    st->window = x->w.n;
    st->growths = x->w.growths;
    st->from_static = x->w.qref != NULL;
    st->wall = mrb_tbase_clock() - t0;
    return rc;
}

int mrb_transient_exponential(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_output_fn out,
                              void *user, mrb_transient_stats *st, mrb_diag *d)
{
    return mrb_transient_exponential_with(m, sys, an, out, user, st, d, NULL);
}

int mrb_transient_exponential_with(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an,
                                   mrb_output_fn out, void *user, mrb_transient_stats *st, mrb_diag *d,
                                   const mrb_tdirect *opt)
{
    xsetup s;
    memset(st, 0, sizeof *st);
    int rc = xsetup_init(&s, m, sys, an, d, opt) ? -1 : run(&s, an, out, user, st, d);
    xsetup_free(&s);
    return rc;
}

/* The frequency the analysis sets moving (rad/s): the largest of the
 * Rayleigh frequencies of the impulse shapes M^-1 g of the loads' fixed
 * shapes g on the first window (each load term's, gravity's, each base
 * axis's: the load is a sum of them times functions of time, window.c;
 * not those the static state balances), and of the initial displacements
 * and velocities.  One product a shape,
 * whatever the number of output times. */
static double excited(xsetup *s)
{
    xwin *x = &s->w;
    long n = x->w.n;
    double *f = malloc((size_t)(3 * n + 1) * sizeof *f), *y = f + n, w = 0;
    if (!f)
        return 0;
    for (int k = 0; k < x->w.nshape; k++) {
        const mrb_wshape *sh = &x->w.shape[k];
        if (sh->steady)
            continue;                /* balanced by the static state: it sets nothing moving */
        memset(f, 0, (size_t)n * sizeof *f);
        for (long e = 0; e < sh->wnnz; e++)
            f[sh->wi[e]] = sh->wx[e];
        w = fmax(w, mrb_expint_rayleigh(x->e, f));
    }
    memcpy(y, x->keep, 2 * (size_t)n * sizeof *y);   /* the initial state on the window */
    for (int v = 0; v < 2; v++) {
        memset(f, 0, (size_t)n * sizeof *f);
        mrb_symv(x->ws.M, 1, y + v * n, f);
        w = fmax(w, mrb_expint_rayleigh(x->e, f));
    }
    free(f);
    return isfinite(w) ? w : 0;
}

/* The exponential's estimate, chunk by chunk: a chunk without a breakpoint
 * is CHUNK pieces of one output step. */
static double exp_cost(xsetup *s, const mrb_analysis *an)
{
    double t = 0, cost = 0;
    int ib = 0;
    for (long k0 = 0; k0 < s->nout; k0 += CHUNK) {
        long len = s->nout - k0 < CHUNK ? s->nout - k0 : CHUNK;
        double t1 = k0 + len == s->nout ? an->t_end : (double)(k0 + len) * an->dt;
        while (ib < s->nb && s->breaks[ib] <= t)
            ib++;
        if (k0 > 0 && len == CHUNK && k0 + len < s->nout && !(ib < s->nb && s->breaks[ib] <= t1 + an->dt)) {
            double one[1] = {t + an->dt};
            cost += (double)len * mrb_expint_cost(s->w.e, t, one, 1);
        } else {
            output_times(an, s->nout, s->breaks, s->nb, k0, len, &ib, s->tout);
            cost += mrb_expint_cost(s->w.e, t, s->tout, len);
        }
        t = t1;
    }
    return cost;
}

/* IDA's work in products with A: IDA_STEP_COST a step (a residual, a solve
 * with the factor of K + cj C + cj^2 M, a share of its refactorisations),
 * IDA_STEPS_PER_RAD (rtol / 1e-8)^(-1/6) steps a radian of the excited
 * frequency (BDF of order 5: the local error goes as (h w)^6), and
 * IDA_STEPS_PER_BREAK a restart; calibrated on the models of models/ and
 * bench/prism_chain.mrb (bench/README.md, "Exponential integrator"). */
#define IDA_STEP_COST 12.0
#define IDA_STEPS_PER_RAD 25.0
#define IDA_STEPS_PER_BREAK 20.0

int mrb_transient_direct(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_output_fn out,
                         void *user, mrb_transient_stats *st, mrb_diag *d)
{
    return mrb_transient_direct_with(m, sys, an, out, user, st, d, NULL);
}

int mrb_transient_direct_with(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_output_fn out,
                              void *user, mrb_transient_stats *st, mrb_diag *d, const mrb_tdirect *opt)
{
    if (an->method == MRB_TR_EXPONENTIAL)
        return mrb_transient_exponential_with(m, sys, an, out, user, st, d, opt);
    if (an->method != MRB_TR_AUTO) {
        int rc = mrb_transient_ida(m, sys, an, out, user, st, d, opt);
        st->method = MRB_TR_DIRECT;
        return rc;
    }
    xsetup s;
    memset(st, 0, sizeof *st);
    if (xsetup_init(&s, m, sys, an, d, opt)) {
        xsetup_free(&s);
        return -1;
    }
    double we = excited(&s);
    double ce = exp_cost(&s, an) + (double)mrb_expint_stats(s.w.e)->estimate_matvecs;
    double ci = IDA_STEP_COST * (IDA_STEPS_PER_RAD * pow(an->rtol / 1e-8, -1.0 / 6) * we * an->t_end +
                                 IDA_STEPS_PER_BREAK * (s.nb + 1));
    int rc;
    if (ce <= ci) {
        rc = run(&s, an, out, user, st, d);
        xsetup_free(&s);
    } else {
        double *y0 = s.w.y, *qs = s.b.qs;   /* the initial state, made and warned about once */
        s.w.y = s.b.qs = NULL;
        xsetup_free(&s);             /* IDA sets up its own window */
        mrb_tdirect ida = {y0, qs, opt ? opt->range : NULL, opt ? opt->range_user : NULL};
        rc = mrb_transient_ida(m, sys, an, out, user, st, d, &ida);
        free(y0);
        free(qs);
        st->method = MRB_TR_DIRECT;
    }
    st->chosen = 1;
    st->f_excited = we / (2 * M_PI);
    st->cost_exp = ce;
    st->cost_ida = ci;
    return rc;
}
