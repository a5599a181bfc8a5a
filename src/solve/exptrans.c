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
#include "base/util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct xrun {
    mrb_tbase b;
    const mrb_analysis *an;
    mrb_output_fn out;
    void *user;
    double *acc;
    mrb_transient_stats *st;
} xrun;

static void load_q(void *user, double t, int side, double *f)
{
    xrun *x = user;
    mrb_load_vector_q(x->b.m, x->b.sys, t, side, 1, f, x->b.ffull);
}

static int emit(xrun *x, double t, const double *y)
{
    if (mrb_tbase_accel(&x->b, t, y, y + x->b.n, x->acc))
        return -1;
    return mrb_tbase_emit(&x->b, x->out, x->user, t, y, x->acc);
}

static int on_output(void *user, long k, double t, const double *y)
{
    (void)k;
    xrun *x = user;
    if (emit(x, t, y))
        return -1;
    x->st->t_reached = t;
    if (mrb_interrupted()) {
        x->st->partial = 1;
        return 1;
    }
    return 0;
}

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

/* Everything both the run and the estimate need: the base, the operator,
 * the breakpoints and the output times. */
typedef struct xsetup {
    xrun x;
    mrb_expint *e;
    double *breaks, *tout;
    int nb;
    long nout;
} xsetup;

static void xsetup_free(xsetup *s)
{
    mrb_expint_free(s->e);
    free(s->breaks);
    free(s->tout);
    free(s->x.acc);
    mrb_tbase_free(&s->x.b);
}

static int xsetup_init(xsetup *s, const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_diag *d)
{
    memset(s, 0, sizeof *s);
    if (mrb_transient_base_ok(m, d) || mrb_tbase_init(&s->x.b, m, sys, an->loss_freq, d))
        return -1;
    s->x.an = an;
    s->nb = mrb_breakpoints(m, 0, an->t_end, &s->breaks);
    s->nout = output_count(an);
    s->tout = malloc(CHUNK * sizeof *s->tout);
    s->x.acc = malloc((size_t)sys->n * sizeof *s->x.acc + 1);
    mrb_expint_sys es = {.n = sys->n, .K = sys->K, .C = s->x.b.C, .M = sys->M, .LM = s->x.b.LM, .cc = sys->cc,
                         .load = load_q, .load_user = &s->x, .breaks = s->breaks, .nb = s->nb,
                         .tol = fmax(an->rtol / 100, 0x1p-53)};
    if (!s->tout || !s->x.acc || !(s->e = mrb_expint_new(&es))) {
        mrb_error(d, mrb_noloc, "transient: out of memory for the exponential integrator of %ld DOFs, or a mass "
                  "matrix that is not positive definite", sys->n);
        return -1;
    }
    return 0;
}

static void take_stats(const xsetup *s, mrb_transient_stats *st)
{
    const mrb_expint_info *in = mrb_expint_stats(s->e);
    st->method = MRB_TR_EXPONENTIAL;
    st->matvecs = in->matvecs;
    st->intervals = st->steps = in->intervals;
    st->substeps = in->substeps;
    st->terms = in->terms;
    st->mmax = in->mmax;
    st->degmax = in->degmax;
    st->anorm = in->anorm;
}

static int run(xsetup *s, const mrb_analysis *an, mrb_output_fn out, void *user, mrb_transient_stats *st,
               mrb_diag *d)
{
    long n = s->x.b.n;
    double t0 = mrb_tbase_clock();
    double *y = calloc((size_t)(2 * n), sizeof *y);
    int rc = -1;
    s->x.out = out;
    s->x.user = user;
    s->x.st = st;
    if (!y) {
        mrb_error(d, mrb_noloc, "transient: out of memory for %ld DOFs", n);
        return -1;
    }
    if (mrb_tbase_initial(&s->x.b, an, y, d) || emit(&s->x, 0, y))
        goto done;
    mrb_interrupt_begin();
    double t = 0;
    int ib = 0;
    rc = 0;
    for (long k0 = 0; k0 < s->nout && !rc; k0 += CHUNK) {
        long len = s->nout - k0 < CHUNK ? s->nout - k0 : CHUNK;
        output_times(an, s->nout, s->breaks, s->nb, k0, len, &ib, s->tout);
        rc = mrb_expint_run(s->e, t, y, s->tout, len, on_output, &s->x);
        t = s->tout[len - 1];
    }
    mrb_interrupt_end();
    if (rc < 0)
        mrb_error(d, mrb_noloc, "transient: the exponential integrator failed at t = %.6g s (CHOLMOD could not "
                  "solve with the mass matrix, or the output stopped it)", st->t_reached);
    rc = rc < 0 ? -1 : 0;
    double fe = mrb_expint_stats(s->e)->fit_err;
    if (!rc && fe > 0)
        mrb_warning(d, an->loc, "transient: the exponential integrator fitted the loads only to %.3g of their size on "
                    "some pieces, not to rtol / 100, because of the roundoff of their values (the sine of a large "
                    "argument); the response is exact to about that", fe);
done:
    take_stats(s, st);
    st->wall = mrb_tbase_clock() - t0;
    free(y);
    return rc;
}

int mrb_transient_exponential(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_output_fn out,
                              void *user, mrb_transient_stats *st, mrb_diag *d)
{
    xsetup s;
    memset(st, 0, sizeof *st);
    int rc = xsetup_init(&s, m, sys, an, d) ? -1 : run(&s, an, out, user, st, d);
    xsetup_free(&s);
    return rc;
}

/* The frequency the analysis sets moving (rad/s): the largest of the
 * Rayleigh frequencies of the impulse shapes M^-1 f of the load at its
 * breakpoints and output times (either side), and of the initial
 * displacements and velocities. */
static double excited(xsetup *s, const mrb_analysis *an, mrb_diag *d)
{
    long n = s->x.b.n;
    double *f = malloc((size_t)(4 * n) * sizeof *f), *y = f + n, *last = y + 2 * n, w = 0, lnorm = 0;
    if (!f)
        return 0;
    /* the breakpoints, and up to 4096 times evenly spread */
    long ns = s->nout < CHUNK ? s->nout : CHUNK;
    for (long k = 0; k < ns + s->nb; k++)
        for (int side = -1; side <= 1; side += 2) {
            load_q(&s->x, k < ns ? an->t_end * (double)(k + 1) / (double)ns : s->breaks[k - ns], side, f);
            /* a shape only once: most loads are one shape times a function */
            double fn = 0, dot = 0;
            for (long i = 0; i < n; i++) {
                fn += f[i] * f[i];
                dot += f[i] * last[i];
            }
            if (fn == 0 || (lnorm > 0 && dot * dot >= (1 - 1e-12) * fn * lnorm))
                continue;
            memcpy(last, f, (size_t)n * sizeof *f);
            lnorm = fn;
            w = fmax(w, mrb_expint_rayleigh(s->e, f));
        }
    memset(y, 0, (size_t)(2 * n) * sizeof *y);
    if (an->nic && !mrb_tbase_initial(&s->x.b, an, y, d))
        for (int v = 0; v < 2; v++) {
            memset(f, 0, (size_t)n * sizeof *f);
            mrb_symv(s->x.b.sys->M, 1, y + v * n, f);
            w = fmax(w, mrb_expint_rayleigh(s->e, f));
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
            cost += (double)len * mrb_expint_cost(s->e, t, one, 1);
        } else {
            output_times(an, s->nout, s->breaks, s->nb, k0, len, &ib, s->tout);
            cost += mrb_expint_cost(s->e, t, s->tout, len);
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
    if (an->method == MRB_TR_EXPONENTIAL)
        return mrb_transient_exponential(m, sys, an, out, user, st, d);
    if (an->method != MRB_TR_AUTO) {
        int rc = mrb_transient(m, sys, an, out, user, st, d);
        st->method = MRB_TR_DIRECT;
        return rc;
    }
    xsetup s;
    memset(st, 0, sizeof *st);
    if (xsetup_init(&s, m, sys, an, d)) {
        xsetup_free(&s);
        return -1;
    }
    double we = excited(&s, an, d);
    double ce = exp_cost(&s, an) + (double)mrb_expint_stats(s.e)->estimate_matvecs;
    double ci = IDA_STEP_COST * (IDA_STEPS_PER_RAD * pow(an->rtol / 1e-8, -1.0 / 6) * we * an->t_end +
                                 IDA_STEPS_PER_BREAK * (s.nb + 1));
    int rc;
    if (ce <= ci)
        rc = run(&s, an, out, user, st, d);
    else {
        rc = mrb_transient(m, sys, an, out, user, st, d);
        st->method = MRB_TR_DIRECT;
    }
    xsetup_free(&s);
    st->chosen = 1;
    st->f_excited = we / (2 * M_PI);
    st->cost_exp = ce;
    st->cost_ida = ci;
    return rc;
}
