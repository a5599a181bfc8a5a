/* transient.c -- the transient analysis as a user sees it: the solver's rows
 * streamed into the labelled CSV of the chosen outputs (body coordinates,
 * points, mount forces), peaks and their times, progress on a terminal, a
 * partial file when interrupted, the peaks of every body and the figures. */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "base/linalg.h"
#include "base/util.h"
#include "element/element.h"
#include "output/out.h"
#include "output/scene.h"
#include "model/model.h"
#include "base/sparse.h"
#include "solve/tbase.h"

#include <cholmod.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

int mrb_progress;
int mrb_plot = 1;

typedef struct tctx {
    const mrb_model *m;
    const mrb_analysis *a;
    mrb_out o;
    mrb_table *tab;          /* the rows go here instead of o when not NULL */
    int *body;               /* the bodies written */
    int nbody;
    int *mount;              /* the mounts whose forces are written */
    int nmount;
    const mrb_system *sys;
    int *joint;              /* the joints whose reactions are written */
    int njoint;
    mrb_reactions *re;
    double *g, *react;       /* 3 nfull: g and work; 6 per constraint */
    mrb_travel travel;       /* the first mount beyond its travel */
    double *bpeak;           /* per body and DOF: peak |q| and its time, all bodies */
    int bpeak_given;         /* the modal method computes bpeak itself */
    long blo, bhi;           /* the coordinates q can move in (the direct method's
                                window, mrb_tdirect): after the first row bpeak
                                visits only those */
    int brow;                /* the first row has been seen */
    int ncol;
    mrb_column *col;
    int *fcol[3], *pcol[2], *mcol;   /* the figures' columns (mrb_tplot), counted from 1 with the time */
    double *scale;           /* each column's unit in SI ('units'): the file holds value / scale */
    double *row, *peak, *tpeak;
    double t_end, last_print, t_start;
    int tty;
    mrb_stream_err err;
    /* the shock response spectra: the signals' histories, one row an output time */
    int nsig;
    char (*siglab)[160];
    int *sigkind, *sigi, *sigj;  /* 0: base axis sigj; 1: point sigi's sigj; 2: body sigi's sigj */
    double *hist, *htime;
    long nrows, caprows;
    void *so;                /* its part of summary.json, or NULL */
    mrb_vtk_series *vtk;     /* 'output vtk': the ParaView series, or NULL */
    int vtk_failed;
    mrb_diag *d;
} tctx;

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A column of SI unit si ("m", "rad/s", "N" ...), written in the unit the
 * analysis's 'units' gives its quantity. */
static void add_col(tctx *c, const char *a, const char *b, const char *si)
{
    static const char *const q[MRB_NQ] = {"m", "m/s", "m/s^2", "rad", "rad/s", "rad/s^2", "N", "N*m"};
    int k = 0;
    while (k < MRB_NQ && strcmp(q[k], si))
        k++;
    c->col = mrb_xrealloc(c->col, (size_t)(c->ncol + 1) * sizeof *c->col);
    c->scale = mrb_xrealloc(c->scale, (size_t)(c->ncol + 1) * sizeof *c->scale);
    snprintf(c->col[c->ncol].label, sizeof c->col[0].label, "%s%s [%s]", a, b, k < MRB_NQ ? c->a->uname[k] : si);
    c->col[c->ncol].digits = 10;
    c->scale[c->ncol] = k < MRB_NQ ? c->a->uscale[k] : 1;
    c->ncol++;
}

static void layout(tctx *c)
{
    static const char *const dof[6] = {".x", ".y", ".z", ".alpha", ".beta", ".gamma"};
    static const char *const u0[6] = {"m", "m", "m", "rad", "rad", "rad"};
    static const char *const u1[6] = {"m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"};
    static const char *const u2[6] = {"m/s^2", "m/s^2", "m/s^2", "rad/s^2", "rad/s^2", "rad/s^2"};
    const mrb_model *m = c->m;
    const mrb_analysis *a = c->a;
    c->body = mrb_select_bodies(m, a->bodies, &c->nbody);
    for (int p = 0; p < 3; p++)
        c->fcol[p] = mrb_xcalloc((size_t)c->nbody + 1, sizeof *c->fcol[p]);
    for (int p = 0; p < 2; p++)
        c->pcol[p] = mrb_xcalloc((size_t)a->npoint + 1, sizeof *c->pcol[p]);
    char name[200];
    for (int i = 0; i < c->nbody; i++) {
        c->fcol[0][i] = c->ncol + 2;
        for (int k = 0; k < 6; k++)
            add_col(c, m->body[c->body[i]].name, dof[k], u0[k]);
    }
    for (int i = 0; a->out_velocity && i < c->nbody; i++) {
        c->fcol[1][i] = c->ncol + 2;
        for (int k = 0; k < 6; k++) {
            snprintf(name, sizeof name, "%s'", dof[k]);
            add_col(c, m->body[c->body[i]].name, name, u1[k]);
        }
    }
    for (int i = 0; a->out_acceleration && i < c->nbody; i++) {
        c->fcol[2][i] = c->ncol + 2;
        for (int k = 0; k < 6; k++) {
            snprintf(name, sizeof name, "%s''", dof[k]);
            add_col(c, m->body[c->body[i]].name, name, u2[k]);
        }
    }
    for (int i = 0; i < a->npoint; i++) {
        c->pcol[0][i] = c->ncol + 2;
        for (int k = 0; k < 3; k++)
            add_col(c, a->point[i].name, dof[k], "m");
        if (a->out_acceleration)
            c->pcol[1][i] = c->ncol + 2;
        for (int k = 0; a->out_acceleration && k < 3; k++) {
            snprintf(name, sizeof name, "%s''", dof[k]);
            add_col(c, a->point[i].name, name, "m/s^2");
        }
    }
    static const char *const fq[3] = {".FP", ".FQ", ".FR"};
    int ne = mrb_element_total(m);
    c->mount = mrb_xmalloc((size_t)(ne + 1) * sizeof *c->mount);
    c->mcol = mrb_xmalloc((size_t)(ne + 1) * sizeof *c->mcol);
    for (int k = 0; a->out_mounts && k < ne; k++) {
        int i;
        const mrb_element_ops *op = mrb_element_at(m, k, &i);
        if (!a->mounts || mrb_name_match(a->mounts, op->name(m, i))) {
            c->mcol[c->nmount] = c->ncol + 2;
            c->mount[c->nmount++] = k;
            for (int j = 0; j < op->ncomp; j++)
                add_col(c, op->name(m, i), op->ncomp == 1 ? ".F" : fq[j], "N");
        }
    }
    /* the joints' reactions, chosen by the same patterns */
    static const char *const rq[6] = {".Fx", ".Fy", ".Fz", ".Mx", ".My", ".Mz"};
    c->joint = mrb_xmalloc((size_t)(m->njoint + 1) * sizeof *c->joint);
    for (int k = 0; a->out_mounts && c->sys->T && k < m->njoint; k++)
        if (!a->mounts || mrb_name_match(a->mounts, m->joint[k].name)) {
            c->joint[c->njoint++] = k;
            for (int j = 0; j < 6; j++)
                add_col(c, m->joint[k].name, rq[j], j < 3 ? "N" : "N*m");
        }
}

/* The accelerations whose shock response spectra are asked for: the base's
 * along each axis it moves on, every output point's and every written
 * body's translations. */
/* One signal more: kind (see tctx), its index and axis, named name + what. */
static void add_sig(tctx *c, int kind, int i, int j, const char *name, const char *what)
{
    size_t n = (size_t)c->nsig + 1;
    c->siglab = mrb_xrealloc(c->siglab, n * sizeof *c->siglab);
    c->sigkind = mrb_xrealloc(c->sigkind, n * sizeof *c->sigkind);
    c->sigi = mrb_xrealloc(c->sigi, n * sizeof *c->sigi);
    c->sigj = mrb_xrealloc(c->sigj, n * sizeof *c->sigj);
    snprintf(c->siglab[c->nsig], sizeof c->siglab[0], "%s%s", name, what);
    c->sigkind[c->nsig] = kind;
    c->sigi[c->nsig] = i;
    c->sigj[c->nsig++] = j;
}

static void srs_signals(tctx *c)
{
    const mrb_model *m = c->m;
    const mrb_analysis *a = c->a;
    static const char *const ax[3] = {".x''", ".y''", ".z''"}, *const fq[3] = {".FP", ".FQ", ".FR"};
    if (!(a->srs_to > 0))
        return;
    for (int j = 0; m->base == MRB_BASE_ACCELERATION && j < 3; j++) {
        int moves = 0;
        for (int k = 0; k < m->nbase; k++)
            moves |= m->base_term[k].amp[j] != 0;
        if (moves)
            add_sig(c, 0, 0, j, "base", ax[j]);
    }
    for (int p = 0; p < a->npoint; p++)
        for (int j = 0; j < 3; j++)
            add_sig(c, 1, p, j, a->point[p].name, ax[j]);
    for (int i = 0; i < c->nbody; i++)
        for (int j = 0; j < 3; j++)
            add_sig(c, 2, c->body[i], j, m->body[c->body[i]].name, ax[j]);
    /* the forces of the mounts written (output mounts): their spectra in N */
    for (int e = 0; e < c->nmount; e++) {
        int i;
        const mrb_element_ops *op = mrb_element_at(m, c->mount[e], &i);
        for (int j = 0; j < op->ncomp; j++)
            add_sig(c, 3, c->mount[e], j, op->name(m, i), op->ncomp == 1 ? ".F" : fq[j]);
    }
}

/* One row of the signals' histories at t. */
static void srs_record(tctx *c, double t, const double *q, const double *v, const double *acc)
{
    /* the filter takes samples a step apart: the last row, at the end time
       when that is not a whole number of steps, is left out */
    if (!c->nsig || fabs(t - (double)c->nrows * c->a->dt) > 1e-6 * c->a->dt)
        return;
    if (c->nrows == c->caprows) {
        c->caprows = c->caprows ? 2 * c->caprows : 4096;
        c->hist = mrb_xrealloc(c->hist, (size_t)c->caprows * (size_t)c->nsig * sizeof *c->hist);
        c->htime = mrb_xrealloc(c->htime, (size_t)c->caprows * sizeof *c->htime);
    }
    double ag[3] = {0, 0, 0}, *row = c->hist + (size_t)c->nrows * (size_t)c->nsig;
    mrb_base_accel(c->m, t, 1, ag);
    for (int s = 0; s < c->nsig; s++) {
        int j = c->sigj[s];
        if (c->sigkind[s] == 0)
            row[s] = ag[j];
        else if (c->sigkind[s] == 2)
            row[s] = acc[6L * c->sigi[s] + j];
        else if (c->sigkind[s] == 3) {
            int i;
            double defl[3], force[3];
            mrb_element_at(c->m, c->sigi[s], &i)->response(c->m, i, q, v, c->a->loss_freq, defl, force);
            row[s] = force[j];
        } else {
            const mrb_opoint *p = &c->a->point[c->sigi[s]];
            double r[3], u[3];
            for (int k = 0; k < 3; k++)
                r[k] = p->p[k] - c->m->body[p->body].c[k];
            mrb_point_motion(acc + 6L * p->body, r, u);
            row[s] = u[j];
        }
    }
    c->htime[c->nrows++] = t;
}

/* The spectra of the recorded signals: srs.csv, the summary, the margins
 * to the fragility curve and the figure.  Returns the run status. */
static int write_srs(FILE *f, tctx *c, const char *dir, mrb_diag *d)
{
    const mrb_model *m = c->m;
    const mrb_analysis *a = c->a;
    if (!c->nsig || c->nrows < 2)
        return 0;
    double q = a->srs_q > 0 ? a->srs_q : 10, dt = a->dt;
    int nf = a->srs_n ? a->srs_n : (int)fmax(2, floor(12 * log2(a->srs_to / a->srs_from) + 0.5) + 1);
    double *fr = mrb_xmalloc((size_t)nf * sizeof *fr), *out = mrb_xmalloc(5 * (size_t)nf * (size_t)c->nsig * sizeof *out);
    for (int k = 0; k < nf; k++)
        fr[k] = a->srs_from * pow(a->srs_to / a->srs_from, (double)k / (nf - 1));
    /* the pulses' end: primary before it, residual after */
    double tend = -1;
    int nw = mrb_pulse_windows(m, NULL, NULL, NULL, 0);
    double *w0 = mrb_xmalloc(((size_t)nw + 1) * sizeof *w0), *w1 = mrb_xmalloc(((size_t)nw + 1) * sizeof *w1);
    mrb_pulse_windows(m, w0, w1, NULL, nw);
    for (int k = 0; k < nw; k++)
        tend = fmax(tend, w1[k]);
    free(w0);
    free(w1);
    long nsplit = c->nrows;
    for (long i = 0; tend >= 0 && i < c->nrows; i++)
        if (c->htime[i] >= tend * (1 - 1e-12)) {
            nsplit = i;
            break;
        }
    for (int s = 0; s < c->nsig; s++)
        mrb_srs(c->hist + s, c->nrows, c->nsig, dt, nsplit, q, fr, nf, out + 5L * (size_t)nf * (size_t)s);
    /* a peak between two samples is missed by up to 1 - cos(pi f dt) */
    double miss = 1 - cos(M_PI * a->srs_to * dt);
    if (miss > 0.01)
        mrb_warning(d, a->loc, "the output step %g s samples the %g Hz oscillator %.3g times a period, so the spectra "
                    "near %g Hz may miss up to %.1f %% of a peak between samples: give 'step' at most %.3g s",
                    dt, a->srs_to, 1 / (a->srs_to * dt), a->srs_to, 100 * miss, 0.045 / a->srs_to);
    fprintf(f, "  shock response spectra, Q = %g, %d frequencies from %g to %g Hz (Smallwood's filter on the %g s "
               "output step); primary until %s, residual after\n", q, nf, a->srs_from, a->srs_to, dt,
            nsplit < c->nrows ? "the pulses end" : "the end (no pulse ends)");
    if (nsplit < c->nrows)
        fprintf(f, "  the pulses end at t = %.6g s\n", c->htime[nsplit]);
    fprintf(f, "  %-28s %14s %12s %14s\n", "signal", "peak SRS [gn]", "at f [Hz]", a->nfrag ? "margin [1]" : "");
    int rc = 0, worst = -1;
    double wmargin = INFINITY, wf = 0;
    for (int s = 0; s < c->nsig; s++) {
        const double *o = out + 5L * (size_t)nf * (size_t)s;
        int kmax = 0;
        double margin = INFINITY, fm = 0;
        for (int k = 0; k < nf; k++) {
            if (o[5L * k] > o[5L * kmax])
                kmax = k;
            if (a->nfrag && (c->sigkind[s] == 1 || c->sigkind[s] == 2) && o[5L * k] > 0) {
                double mg = mrb_loglog(a->frag_f, a->frag_a, a->nfrag, fr[k]) / o[5L * k];
                if (mg < margin) {
                    margin = mg;
                    fm = fr[k];
                }
            }
        }
        if (!(o[5L * kmax] > 0))
            continue;                        /* it does not move */
        static const char *const skey[2] = {"peak", "f"};
        double sval[2] = {o[5L * kmax], fr[kmax]};
        mrb_summary_row(c->so, "srs", c->siglab[s], c->sigkind[s] == 3 ? "N" : "m/s^2", 2, skey, sval);
        if (c->sigkind[s] == 3) {            /* a force: its spectrum in N */
            fprintf(f, "  %-28s %14.6g %12.6g  (N, a force's spectrum)\n", c->siglab[s], o[5L * kmax], fr[kmax]);
            continue;
        }
        if (a->nfrag && c->sigkind[s] != 0 && isfinite(margin))
            fprintf(f, "  %-28s %14.6g %12.6g %14.4g  (least at %.4g Hz)\n", c->siglab[s], o[5L * kmax] / MRB_GN,
                    fr[kmax], margin, fm);
        else
            fprintf(f, "  %-28s %14.6g %12.6g\n", c->siglab[s], o[5L * kmax] / MRB_GN, fr[kmax]);
        if (margin < wmargin) {
            wmargin = margin;
            worst = s;
            wf = fm;
        }
    }
    if (a->nfrag && worst >= 0 && wmargin < 1)
        mrb_warning(d, a->loc, "the shock response spectrum of %s passes the fragility curve: at %.4g Hz it is %.3g "
                    "times the fragility", c->siglab[worst], wf, 1 / wmargin);
    if (dir) {
        char *path = mrb_result_path(dir, "srs", c->a, ".csv");
        mrb_out o;
        if (mrb_out_open(&o, path, d))
            rc = MRB_EOUTPUT;
        else {
            static const char *const part[5] = {"maximax", "primary+", "primary-", "residual+", "residual-"};
            fputs("f [Hz]", o.f);
            for (int s = 0; s < c->nsig; s++)
                for (int p = 0; p < 5; p++) {
                    char lab[240];
                    snprintf(lab, sizeof lab, "%s %s [%s]", c->siglab[s], part[p], c->sigkind[s] == 3 ? "N" : "m/s^2");
                    fputc(',', o.f);
                    mrb_csv_field(o.f, lab);
                }
            if (a->nfrag)
                fputs(",fragility [m/s^2]", o.f);
            fputc('\n', o.f);
            for (int k = 0; k < nf; k++) {
                fprintf(o.f, "%.10g", fr[k]);
                for (int s = 0; s < c->nsig; s++)
                    for (int p = 0; p < 5; p++)
                        fprintf(o.f, ",%.10g", out[5L * (size_t)nf * (size_t)s + 5L * k + p]);
                if (a->nfrag)
                    fprintf(o.f, ",%.10g", mrb_loglog(a->frag_f, a->frag_a, a->nfrag, fr[k]));
                fputc('\n', o.f);
            }
            rc = mrb_out_commit(&o, d) ? MRB_EOUTPUT : 0;
        }
        free(path);
        if (!rc) {
            char *csv = mrb_result_name("srs", a, ".csv"), *gp = mrb_result_name("srs", a, ".gp");
            const char **labs = mrb_xmalloc((size_t)c->nsig * sizeof *labs);
            double *peak = mrb_xmalloc((size_t)c->nsig * sizeof *peak);
            for (int s = 0; s < c->nsig; s++) {
                labs[s] = c->siglab[s];
                peak[s] = 0;                 /* a force's spectrum is not drawn with the accelerations */
                for (int k = 0; k < nf && c->sigkind[s] != 3; k++)
                    peak[s] = fmax(peak[s], out[5L * (size_t)nf * (size_t)s + 5L * k]);
            }
            rc = mrb_draw_script(f, dir, gp, mrb_plot_srs(dir, csv, gp, m, a, c->nsig, labs, c->sigkind, peak, q, d), d);
            free(labs);
            free(peak);
            free(csv);
            free(gp);
        }
    }
    free(fr);
    free(out);
    return rc;
}

/* The joints' reactions at t from g = M a + C v + K u - f, the
 * accelerations relative to the base; into c->react. */
static int reactions_at(tctx *c, double t, const double *q, const double *v, const double *acc)
{
    const mrb_model *m = c->m;
    const mrb_system *sys = c->sys;
    long nf = sys->nfull;
    double *g = c->g, *w = g + nf, *ar = w + nf, ag[3] = {0, 0, 0};
    memcpy(ar, acc, (size_t)nf * sizeof *ar);
    if (mrb_base_accel(m, t, 1, ag))
        for (long i = 0; i < nf; i++)
            if (i % 6 < 3)
                ar[i] -= ag[i % 6];
    mrb_load_vector(m, t, 1, g);
    for (long i = 0; i < nf; i++)
        g[i] = -g[i];
    const cholmod_sparse *A[3] = {sys->Mf, sys->Cf, sys->Kf};
    const double *x[3] = {ar, v, q};
    for (int k = 0; k < 3; k++) {
        mrb_sym_mult(A[k], x[k], w);
        for (long i = 0; i < nf; i++)
            g[i] += w[i];
    }
    if (sys->Klf && c->a->loss_freq > 0) {          /* the loss factors as the solver's viscous damping */
        mrb_sym_mult(sys->Klf, v, w);
        for (long i = 0; i < nf; i++)
            g[i] += w[i] / (2 * M_PI * c->a->loss_freq);
    }
    return mrb_reactions_eval(c->re, g, c->react);
}

/* The direct method's window changed: the coordinates outside [lo, hi)
 * stay as in the first row (zero, or the static state) until it changes
 * again. */
static void moved_range(void *user, long lo, long hi)
{
    tctx *c = user;
    c->blo = lo;
    c->bhi = hi;
}

static int on_output(void *user, double t, const double *q, const double *v, const double *acc)
{
    tctx *c = user;
    const mrb_model *m = c->m;
    const mrb_analysis *a = c->a;
    if (c->vtk && mrb_vtk_step(c->vtk, t, q, "time", t, c->d)) {
        c->vtk_failed = 1;
        return 1;
    }
    int k = 0;
    for (int i = 0; i < c->nbody; i++)
        for (int j = 0; j < 6; j++)
            c->row[k++] = q[6L * c->body[i] + j];
    for (int i = 0; a->out_velocity && i < c->nbody; i++)
        for (int j = 0; j < 6; j++)
            c->row[k++] = v[6L * c->body[i] + j];
    for (int i = 0; a->out_acceleration && i < c->nbody; i++)
        for (int j = 0; j < 6; j++)
            c->row[k++] = acc[6L * c->body[i] + j];
    for (int i = 0; i < a->npoint; i++) {
        const mrb_opoint *p = &a->point[i];
        const mrb_body *b = &m->body[p->body];
        double r[3], u[3];
        for (int j = 0; j < 3; j++)
            r[j] = p->p[j] - b->c[j];
        mrb_point_motion(q + 6L * p->body, r, u);
        for (int j = 0; j < 3; j++)
            c->row[k++] = u[j];
        if (a->out_acceleration) {
            mrb_point_motion(acc + 6L * p->body, r, u);
            for (int j = 0; j < 3; j++)
                c->row[k++] = u[j];
        }
    }
    for (int e = 0; e < c->nmount; e++) {
        double defl[3], force[3];
        int i;
        const mrb_element_ops *op = mrb_element_at(m, c->mount[e], &i);
        op->response(m, i, q, v, a->loss_freq, defl, force);
        for (int j = 0; j < op->ncomp; j++)
            c->row[k++] = force[j];
    }
    if (c->njoint && reactions_at(c, t, q, v, acc))
        return 1;
    for (int e = 0; e < c->njoint; e++)
        for (int j = 0; j < 6; j++)
            c->row[k++] = c->react[6L * c->joint[e] + j];
    mrb_travel_check(&c->travel, m, t, q, NULL);
    srs_record(c, t, q, v, acc);
    for (long i = c->brow ? c->blo : 0, hi = c->brow ? c->bhi : 6L * m->nbody; !c->bpeak_given && i < hi; i++)
        if (fabs(q[i]) > c->bpeak[2 * i]) {
            c->bpeak[2 * i] = fabs(q[i]);
            c->bpeak[2 * i + 1] = t;
        }
    c->brow = 1;
    for (int i = 0; i < c->ncol; i++) {
        double x = c->row[i] /= c->scale[i];
        if (fabs(x) > c->peak[i]) {
            c->peak[i] = fabs(x);
            c->tpeak[i] = t;
        }
    }
    int rc = mrb_stream_put(&c->o, c->tab, &c->err, t, c->row, c->col, c->ncol);
    if (c->tty) {
        double w = wall();
        if (w - c->last_print > 0.2 || t >= c->t_end) {
            double done = c->t_end > 0 ? t / c->t_end : 1;
            double eta = done > 0 ? (w - c->t_start) * (1 - done) / done : 0;
            fprintf(stderr, "\r  transient: t = %.4g s of %.4g s  %3.0f %%  ETA %.0f s   ", t, c->t_end, 100 * done,
                    eta);
            c->last_print = w;
        }
    }
    return rc;
}

/* NAME_peaks.csv: the peak of every DOF of every body, one row a body, and
 * the largest translation and rotation of the model. */
static int write_peaks(FILE *f, const mrb_model *m, const mrb_analysis *a, const char *dir, const double *bp,
                       mrb_diag *d)
{
    static const char *const dof[6] = {"x", "y", "z", "alpha", "beta", "gamma"};
    static const char *const unit[6] = {"m", "m", "m", "rad", "rad", "rad"};
    long big[2] = {-1, -1};
    for (long i = 0; i < 6L * m->nbody; i++) {
        int r = i % 6 >= 3;
        if (big[r] < 0 || bp[2 * i] > bp[2 * big[r]])
            big[r] = i;
    }
    for (int r = 0; r < 2; r++)
        if (big[r] >= 0 && bp[2 * big[r]] > 0)
            fprintf(f, "  largest %s: %s.%s = %.6g %s at t = %.6g s\n", r ? "rotation" : "translation",
                    m->body[big[r] / 6].name, dof[big[r] % 6], bp[2 * big[r]], unit[big[r] % 6], bp[2 * big[r] + 1]);
    if (!dir)
        return 0;
    char *path = mrb_result_path(dir, "transient", a, "_peaks.csv");
    mrb_out o;
    int rc = 0;
    if (mrb_out_open(&o, path, d)) {
        free(path);
        return MRB_EOUTPUT;
    }
    fputs("body", o.f);
    for (int k = 0; k < 6; k++)
        fprintf(o.f, ",|%s| [%s],t(%s) [s]", dof[k], unit[k], dof[k]);
    fputc('\n', o.f);
    if (mrb_out_rows(&o, m->nbody, mrb_body_row, &(mrb_body_rows){m, bp, 12, 10}, d))
        rc = MRB_EOUTPUT;
    else
        fprintf(f, "  peaks of every body: %s\n", path);
    free(path);
    return rc;
}

/* The model is linear in the rotations (sin theta = theta): say once when
 * a body turns beyond MRB_LINEAR_ROTATION, naming the body that turns most. */
static void warn_large_rotation(const mrb_model *m, const mrb_analysis *a, const double *bpeak, mrb_diag *d)
{
    long worst = -1;
    for (long i = 0; i < 6L * m->nbody; i++)
        if (i % 6 >= 3 && bpeak[2 * i] > MRB_LINEAR_ROTATION && (worst < 0 || bpeak[2 * i] > bpeak[2 * worst]))
            worst = i;
    if (worst < 0)
        return;
    char lab[300];
    mrb_warning(d, a->loc, "%s reaches %.3g rad (%.3g deg) at t = %.6g s: beyond %g rad a small-rotation model "
                "(sin theta = theta) is no longer accurate", mrb_dof_label(m, worst, lab, sizeof lab),
                bpeak[2 * worst], bpeak[2 * worst] * 180 / M_PI, bpeak[2 * worst + 1], MRB_LINEAR_ROTATION);
}

/* The direct method's line: which one ran, its work, and why it was chosen. */
static void say_direct(FILE *f, const mrb_transient_stats *st, long n)
{
    if (st->method == MRB_TR_EXPONENTIAL)
        fprintf(f, "  exponential (Taylor, up to %d terms, %ld sub-steps over %ld pieces, %ld products with A, "
                   "||A|| t = %.3g, loads of degree up to %d), %.3g s\n", st->mmax, st->substeps, st->intervals,
                st->matvecs, st->anorm * st->t_reached, st->degmax, st->wall);
    else
        fprintf(f, "  IDA: %ld steps, %ld restarts at load discontinuities, %ld residuals, %ld factorisations, "
                   "%ld solves, %.3g s\n", st->steps, st->restarts, st->nres, st->nfact, st->nsolve, st->wall);
    if (st->chosen)
        fprintf(f, "  chosen because its estimated work is the smaller, with the response up to about %.3g Hz: "
                   "%.3g products with A by the exponential against %.3g by IDA ('method direct' or 'method "
                   "exponential' picks one)\n", st->f_excited, st->cost_exp, st->cost_ida);
    const char *from = st->from_static ? ", the motion measured from the static state" : "";
    if (st->window < n)
        fprintf(f, "  moving window: %ld of %ld DOFs integrated, grown %d times%s%s\n", st->window, n, st->growths,
                from, st->from_static ? " (the others at their static deflection)" : "");
    else if (st->growths)
        fprintf(f, "  moving window: grown %d times, then every DOF%s\n", st->growths, from);
}

static int run_transient(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                         const char *dir, mrb_table *tab, mrb_diag *d)
{
    mrb_warn_tables(m, "analysis transient", a->loc, d);
    mrb_warn_unbalance(m, "analysis transient", a->loc, d);
    tctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.a = a;
    c.t_end = a->t_end;
    c.sys = sys;
    c.tab = tab;
    layout(&c);
    srs_signals(&c);
    c.row = mrb_xcalloc((size_t)c.ncol + 1, sizeof *c.row);
    c.peak = mrb_xcalloc((size_t)c.ncol + 1, sizeof *c.peak);
    c.tpeak = mrb_xcalloc((size_t)c.ncol + 1, sizeof *c.tpeak);
    c.bpeak = mrb_xcalloc(12 * (size_t)m->nbody + 1, sizeof *c.bpeak);
    c.blo = 0;
    c.bhi = 6L * m->nbody;
    c.tty = mrb_progress && isatty(STDERR_FILENO);
    c.t_start = wall();
    char *csv = mrb_result_path(dir ? dir : ".", "transient", a, ".csv");
    int rc = -1;
    mrb_transient_stats st;
    if (c.njoint) {
        c.re = mrb_reactions_new(m, sys, d);
        c.g = mrb_xmalloc(3 * (size_t)sys->nfull * sizeof *c.g);
        c.react = mrb_xmalloc(6 * (size_t)mrb_constraint_count(m) * sizeof *c.react);
        if (!c.re)
            goto done;
    }
    if (!mrb_output_fits("transient", floor(a->t_end / a->dt + 0.5) + 1, c.ncol, d, a->loc))
        goto done;
    if (mrb_stream_open(&c.o, tab, csv, "time [s]", c.col, c.ncol, d)) {
        rc = MRB_EOUTPUT;
        goto done;
    }
    c.d = d;
    char *vstem = a->out_vtk && dir ? mrb_result_name("transient", a, "") : NULL;
    if (vstem) {
        int why;
        c.vtk = mrb_vtk_begin(dir, vstem, m, floor(a->t_end / a->dt + 0.5) + 1, a->loc, &why, d);
        free(vstem);
        if (!c.vtk) {
            mrb_out_abort(&c.o);
            rc = why;
            goto done;
        }
    }
    if (m->has_gravity && a->initial == MRB_IC_ZERO)
        mrb_warning(d, a->loc, "the model has gravity and the transient starts from 'initial zero': the bodies "
                    "start away from their equilibrium and drop onto their mounts; 'initial static' starts them "
                    "at rest on it");
    mrb_modal_transient_info mi;
    int trc;
    int modal = a->method == MRB_TR_MODAL || a->method == MRB_TR_RITZ;
    if (modal) {
        /* the DOFs the columns read: the bodies written, the points' and the mounts' bodies */
        unsigned char *need = mrb_xcalloc((size_t)sys->nfull + 1, 1);
        for (int i = 0; i < c.nbody; i++)
            memset(need + 6L * c.body[i], 1, 6);
        for (int i = 0; i < a->npoint; i++)
            memset(need + 6L * a->point[i].body, 1, 6);
        if (c.njoint || c.vtk)               /* a reaction or the ParaView series reads every body */
            memset(need, 1, (size_t)sys->nfull);
        for (int i = 0; i < m->nmount; i++)  /* and a travel both ends of its mount */
            for (int e = 0; e < 2 && m->mount[i].pr->travel[0] > 0; e++)
                if (m->mount[i].body[e] != MRB_GROUND)
                    memset(need + 6L * m->mount[i].body[e], 1, 6);
        for (int k = 0; k < c.nmount; k++) {
            int i, body[2];
            mrb_element_at(m, c.mount[k], &i)->ends(m, i, body);
            for (int e = 0; e < 2; e++)
                if (body[e] != MRB_GROUND)
                    memset(need + 6L * body[e], 1, 6);
        }
        c.bpeak_given = 1;
        trc = mrb_transient_modal(m, sys, a, need, on_output, &c, c.bpeak, &mi, &st, d);
        free(need);
    } else {
        mrb_tdirect opt = {.range = moved_range, .range_user = &c};
        trc = mrb_transient_direct_with(m, sys, a, on_output, &c, &st, d, &opt);
    }
    if (c.tty)
        fprintf(stderr, "\r%70s\r", "");
    if (trc && c.vtk_failed) {
        mrb_out_abort(&c.o);
        rc = MRB_EOUTPUT;
        goto done;
    }
    if (trc) {
        rc = mrb_stream_fail(&c.o, csv, &c.err, "transient", "s", c.col, d);
        goto done;
    }
    if (st.partial) {                         /* keep earlier complete results: these go beside them */
        if (c.vtk) {                          /* the steps so far, beside the earlier whole series */
            char *pvd = mrb_result_name("transient", a, ".partial.pvd");
            mrb_note(d, mrb_noloc, "the ParaView series up to then is %s/%s", dir, pvd);
            free(pvd);
        }
        mrb_vtk_end(c.vtk, 2, d);
        c.vtk = NULL;
        char at[64];
        snprintf(at, sizeof at, " at t = %.6g s", st.t_reached);
        rc = mrb_stream_partial(&c.o, dir, "transient", a, at, d);
        goto done;
    }
    if (mrb_stream_commit(&c.o, tab, d)) {
        rc = MRB_EOUTPUT;
        goto done;
    }
    if (c.vtk) {
        int n = mrb_vtk_count(c.vtk);
        rc = mrb_vtk_end(c.vtk, 1, d);
        c.vtk = NULL;
        if (rc)
            goto done;
        char *pvd = mrb_result_name("transient", a, ".pvd");
        fprintf(f, "  ParaView: %s/%s (%d steps; the motion as the point data 'displacement')\n", dir, pvd, n);
        free(pvd);
    }
    warn_large_rotation(m, a, c.bpeak, d);
    fprintf(f, "\ntransient response, 0 to %g s, output every %g s (%s start)\n", a->t_end, a->dt,
            a->initial == MRB_IC_STATIC ? "static equilibrium" : "zero");
    if (m->base != MRB_BASE_NONE)
        fprintf(f, "  the base moves: displacements and velocities are relative to it, accelerations absolute\n");
    if (modal) {
        fprintf(f, "  %s superposition: %d %s, %.6g to %.6g Hz, %ld samples, %.3g s\n",
                a->method == MRB_TR_RITZ ? "Ritz vector" : "modal", mi.nmodes,
                a->method == MRB_TR_RITZ ? "load-dependent Ritz vectors" : "modes", mi.fmin, mi.fmax, st.steps,
                st.wall);
        if (mi.corrected)
            fprintf(f, "  the modes left out enter as the static correction of the %d load shapes; the kept modes "
                       "carry at least %.1f %% of the static response of each\n", mi.corrected, 100 * mi.share);
        else if (mi.nshapes && mi.nmodes < sys->n)
            fprintf(f, "  no static correction for the modes left out: the model has rigid-body modes\n");
    } else
        say_direct(f, &st, sys->n);
    mrb_say_selection(f, m, a, c.nbody);
    if (c.ncol <= 120) {
        fprintf(f, "  %-28s %14s %12s\n", "output", "peak |value|", "at t [s]");
        for (int i = 0; i < c.ncol; i++) {
            fprintf(f, "  %-28s %14.6g %12.6g", c.col[i].label, c.peak[i], c.tpeak[i]);
            if (strstr(c.col[i].label, "'' [m/s^2]"))       /* an acceleration: in gn too */
                fprintf(f, "  (%.4g gn)", c.peak[i] / MRB_GN);
            else if (strstr(c.col[i].label, " [m]") && c.peak[i] < 1)
                fprintf(f, "  (%.4g mm)", 1e3 * c.peak[i]);
            fputc('\n', f);
        }
    } else
        fprintf(f, "  (%d outputs: their peaks are not listed; select bodies with 'bodies \"pattern\"')\n", c.ncol);
    c.so = mrb_summary_analysis("transient", a);
    for (int i = 0; c.so && i < c.ncol; i++) {
        static const char *const key[2] = {"peak", "t"};
        double val[2] = {c.peak[i], c.tpeak[i]};
        mrb_summary_row(c.so, "peaks", c.col[i].label, NULL, 2, key, val);
    }
    mrb_travel_report(f, &c.travel, m);
    mrb_travel_warn(&c.travel, m, "analysis transient", a->loc, d);
    rc = write_peaks(f, m, a, dir, c.bpeak, d);
    int src = write_srs(f, &c, dir, d);
    if (src && !rc)
        rc = src;
    if (dir && (c.nbody > 0 || a->npoint > 0 || c.nmount > 0)) {
        /* the first 12 bodies, 8 points and 12 mounts: a figure of more says little */
        mrb_tplot t = {c.nbody < 12 ? c.nbody : 12, c.body, {c.fcol[0], c.fcol[1], c.fcol[2]},
                       a->npoint < 8 ? a->npoint : 8, NULL, {c.pcol[0], c.pcol[1]},
                       c.nmount < 12 ? c.nmount : 12, NULL, c.mcol, NULL, c.peak};
        const char **pname = mrb_xmalloc(((size_t)t.npoint + 1) * sizeof *pname);
        const char **mname = mrb_xmalloc(((size_t)t.nmount + 1) * sizeof *mname);
        int *mncomp = mrb_xmalloc(((size_t)t.nmount + 1) * sizeof *mncomp);
        for (int i = 0; i < t.npoint; i++)
            pname[i] = a->point[i].name;
        for (int k = 0; k < t.nmount; k++) {
            int i;
            const mrb_element_ops *op = mrb_element_at(m, c.mount[k], &i);
            mname[k] = op->name(m, i);
            mncomp[k] = op->ncomp;
        }
        t.pname = pname;
        t.mname = mname;
        t.mncomp = mncomp;
        char *script = mrb_result_name("transient", a, ".gp");
        char *csvname = strrchr(csv, '/') + 1;
        int drc = mrb_draw_script(f, dir, script, mrb_plot_transient(dir, csvname, script, m, a, &t, d), d);
        if (drc)
            rc = drc;
        free(script);
        free(pname);
        free(mname);
        free(mncomp);
    }
done:
    mrb_vtk_end(c.vtk, 0, d);
    free(csv);
    free(c.body);
    free(c.mount);
    free(c.mcol);
    for (int p = 0; p < 3; p++)
        free(c.fcol[p]);
    for (int p = 0; p < 2; p++)
        free(c.pcol[p]);
    free(c.bpeak);
    free(c.col);
    free(c.scale);
    free(c.row);
    free(c.peak);
    free(c.tpeak);
    free(c.joint);
    free(c.g);
    free(c.react);
    free(c.travel.beyond);
    free(c.travel.peak);
    free(c.travel.with);
    free(c.siglab);
    free(c.sigkind);
    free(c.sigi);
    free(c.sigj);
    free(c.hist);
    free(c.htime);
    mrb_reactions_free(&c.re);
    return rc;
}

int mrb_run_transient(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                      const char *dir, mrb_diag *d)
{
    return mrb_run_case(run_transient, f, m, sys, a, dir, NULL, d);
}

int mrb_transient_table(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_table *tab,
                        mrb_diag *d)
{
    return mrb_run_case(run_transient, f, m, sys, a, NULL, tab, d);
}
