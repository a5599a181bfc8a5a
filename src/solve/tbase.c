/* tbase.c -- what every direct integrator of M q'' + C q' + K q = f(t)
 * shares: the damping it uses (the viscous equivalent of loss factors),
 * the mass matrix factorised once, consistent accelerations, the initial
 * state and the output in the bodies' coordinates (see tbase.h). */
#include "config.h"
#include "solve/tbase.h"
#include "model/model.h"
#include "base/util.h"
#include "base/sparse.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

double mrb_tbase_clock(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void mrb_tbase_free(mrb_tbase *b)
{
    if (!b->cc)
        return;
    cholmod_l_free_sparse(&b->Cown, b->cc);
    cholmod_l_free_sparse(&b->Muown, b->cc);
    cholmod_l_free_factor(&b->LM, b->cc);
    cholmod_l_free_dense(&b->B, b->cc);
    cholmod_l_free_dense(&b->X, b->cc);
    cholmod_l_free_dense(&b->Y, b->cc);
    cholmod_l_free_dense(&b->E, b->cc);
    free(b->ffull);
    free(b->qs);
    free(b->ufull);
    memset(b, 0, sizeof *b);
}

int mrb_tbase_init(mrb_tbase *b, const mrb_model *m, const mrb_system *sys, double loss_freq, mrb_diag *d)
{
    memset(b, 0, sizeof *b);
    b->m = m;
    b->sys = sys;
    b->cc = sys->cc;
    b->n = sys->n;
    cholmod_common *cc = b->cc;
    b->C = sys->C;
    if (sys->Kl) {
        /* hysteretic loss eta k as the viscous damping that dissipates the
           same energy per cycle at the reference frequency: c = eta k / w */
        if (!(loss_freq > 0)) {
            mrb_error(d, mrb_noloc, "transient: the model has mounts with a loss factor; give 'loss_frequency F' "
                      "(their damping in the time domain is eta k / (2 pi F))");
            return -1;
        }
        double one[2] = {1, 0}, w[2] = {1 / (2 * M_PI * loss_freq), 0};
        b->Cown = cholmod_l_add(sys->C, sys->Kl, one, w, 1, 1, cc);
        if (!b->Cown) {
            mrb_error(d, mrb_noloc, "transient: out of memory");
            return -1;
        }
        b->C = b->Cown;
    }
    b->Mu = sys->M;
    if (sys->M->stype < 0) {
        if (!(b->Muown = cholmod_l_transpose((cholmod_sparse *)sys->M, 1, cc))) {
            mrb_error(d, mrb_noloc, "transient: out of memory");
            return -1;
        }
        b->Mu = b->Muown;
    }
    b->B = cholmod_l_zeros((size_t)b->n, 1, CHOLMOD_REAL, cc);
    b->ffull = malloc((size_t)sys->nfull * sizeof *b->ffull);
    b->ufull = malloc(3 * (size_t)sys->nfull * sizeof *b->ufull);
    if (!b->B || !b->ffull || !b->ufull) {
        mrb_error(d, mrb_noloc, "transient: out of memory for %ld DOFs", b->n);
        return -1;
    }
    cc->quick_return_if_not_posdef = 0;
    return 0;
}

cholmod_factor *mrb_tbase_mass(mrb_tbase *b, mrb_diag *d)
{
    if (b->LM)
        return b->LM;
    b->LM = cholmod_l_analyze(b->sys->M, b->cc);
    if (!b->LM || !cholmod_l_factorize(b->sys->M, b->LM, b->cc) || b->cc->status != CHOLMOD_OK) {
        if (d)
            mrb_error(d, mrb_noloc, "transient: the mass matrix is not positive definite");
        cholmod_l_free_factor(&b->LM, b->cc);
        return NULL;
    }
    return b->LM;
}


int mrb_transient_needs_accel(const mrb_model *m, const mrb_analysis *a)
{
    return a->out_acceleration || a->srs_to > 0 || (a->out_mounts && (m->njoint > 0 || m->nmpc > 0));
}

/* The output callback sees the bodies' coordinates, u = T q, and
 * absolute accelerations (none when acc is NULL). */
int mrb_tbase_emit(mrb_tbase *s, mrb_output_fn out, void *user, double t, const double *y, double *acc)
{
    long n = s->n;
    if (!s->sys->T)
        return out(user, t, y, y + n, acc ? mrb_absolute_accel(s->m, t, acc) : NULL);
    long nf = s->sys->nfull;
    double *u = s->ufull, *v = u + nf, *a = v + nf;
    mrb_system_expand(s->sys, y, u);
    mrb_system_expand(s->sys, y + n, v);
    if (acc)
        mrb_system_expand(s->sys, acc, a);
    return out(user, t, u, v, acc ? mrb_absolute_accel(s->m, t, a) : NULL);
}

/* Add the analysis' initial displacements and velocities, given for the
 * bodies, to y.  With constraints they are projected onto the motions the
 * joints allow, q = (T' M T)^-1 T' M u (the nearest in kinetic-energy
 * measure), with a warning when that changes them. */
static int initial_conditions(mrb_tbase *s, const mrb_analysis *an, double *y, mrb_diag *d)
{
    long n = s->n;
    const mrb_system *sys = s->sys;
    if (!sys->T) {
        for (int i = 0; i < an->nic; i++)
            for (int k = 0; k < 6; k++)
                y[(an->ic[i].velocity ? n : 0) + 6L * an->ic[i].body + k] += an->ic[i].v[k];
        return 0;
    }
    if (an->nic == 0)
        return 0;
    long nf = sys->nfull;
    double *u = s->ufull, *mu = u + nf, *back = mu + nf;
    for (int vel = 0; vel < 2; vel++) {
        memset(u, 0, (size_t)nf * sizeof *u);
        int any = 0;
        for (int i = 0; i < an->nic; i++)
            if (an->ic[i].velocity == vel) {
                any = 1;
                for (int k = 0; k < 6; k++)
                    u[6L * an->ic[i].body + k] += an->ic[i].v[k];
            }
        if (!any)
            continue;
        mrb_sym_mult(sys->Mf, u, mu);
        mrb_system_reduce(sys, mu, s->B->x);
        if (!mrb_tbase_mass(s, d))
            return -1;
        if (!cholmod_l_solve2(CHOLMOD_A, s->LM, s->B, NULL, &s->X, NULL, &s->Y, &s->E, s->cc)) {
            mrb_error(d, mrb_noloc, "transient: CHOLMOD failed projecting the initial state onto the joints");
            return -1;
        }
        const double *q = s->X->x;
        for (long i = 0; i < n; i++)
            y[(vel ? n : 0) + i] += q[i];
        mrb_system_expand(sys, q, back);
        double du = 0, un = 0;
        for (long i = 0; i < nf; i++) {
            du = fmax(du, fabs(back[i] - u[i]));
            un = fmax(un, fabs(u[i]));
        }
        if (du > 1e-9 * un)
            mrb_warning(d, an->loc, "transient: the initial %s breaks the joints or constraints; mrb starts from "
                        "the nearest motion they allow (it differs by up to %.3g %s)",
                        vel ? "velocity" : "displacement", du, vel ? "m/s or rad/s" : "m or rad");
    }
    return 0;
}

int mrb_tbase_initial(mrb_tbase *b, const mrb_analysis *an, double *y, mrb_diag *d)
{
    if (an->initial == MRB_IC_STATIC) {
        mrb_load_vector_q(b->m, b->sys, 0, 1, 1, y, b->ffull);
        if (mrb_static_solve(b->m, b->sys, y, 1, d))
            return -1;
        free(b->qs);
        if (!(b->qs = malloc((size_t)(b->n ? b->n : 1) * sizeof *b->qs))) {
            mrb_error(d, mrb_noloc, "transient: out of memory for %ld DOFs", b->n);
            return -1;
        }
        memcpy(b->qs, y, (size_t)b->n * sizeof *y);
    }
    return initial_conditions(b, an, y, d);
}

double mrb_tbase_tout(const mrb_analysis *an, long k, long nout, const double *breaks, int nb, int ib)
{
    double tout = k == nout ? an->t_end : (double)k * an->dt;
    /* k * dt may miss a breakpoint by a rounding error: snap to it */
    for (int j = ib > 0 ? ib - 1 : 0; j < nb && j <= ib + 1; j++)
        if (fabs(tout - breaks[j]) <= 1e-9 * an->dt)
            tout = breaks[j];
    return tout;
}

void mrb_tbase_range(const mrb_tbase *b, const mrb_window *w)
{
    if (!b->range)
        return;
    const mrb_system *sys = b->sys;
    long lo = sys->nfull, hi = 0;
    if (w->whole || w->n == 0) {
        lo = 0;
        hi = sys->nfull;
    } else if (!sys->T) {
        lo = w->idx[0];
        hi = w->idx[w->n - 1] + 1;
    } else {
        const SuiteSparse_long *p = sys->T->p, *ix = sys->T->i;
        for (long c = 0; c < w->n; c++)
            for (SuiteSparse_long k = p[w->idx[c]]; k < p[w->idx[c] + 1]; k++) {
                lo = ix[k] < lo ? ix[k] : lo;
                hi = ix[k] + 1 > hi ? ix[k] + 1 : hi;
            }
        if (hi <= lo)
            lo = hi = 0;
    }
    b->range(b->range_user, lo, hi);
}
