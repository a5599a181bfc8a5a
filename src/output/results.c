/* results.c -- the transient analysis as a user sees it: the labelled CSV
 * of the chosen outputs, peaks and their times, progress on a terminal, a
 * partial file when interrupted, and the gnuplot figures. */
#include "config.h"
#include "mrb.h"
#include "linalg.h"
#include "util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

int mrb_progress;
int mrb_plot = 1;

/* Write the figures' script; defined in plot.c. */
int mrb_plot_transient(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const int *bodies, int nbodies, const int *col, mrb_diag *d);

typedef struct column {
    char label[400];
} column;

typedef struct tctx {
    const mrb_model *m;
    const mrb_analysis *a;
    mrb_out o;
    int *body;               /* the bodies written */
    int nbody;
    int *mount;              /* the mounts whose forces are written */
    int nmount;
    double *bpeak;           /* per body and DOF: peak |q| and its time, all bodies */
    int bpeak_given;         /* the modal method computes bpeak itself */
    int ncol;
    column *col;
    double *row, *peak, *tpeak;
    double t_end, last_print, t_start;
    int tty;
} tctx;

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void add_col(tctx *c, const char *a, const char *b, const char *unit)
{
    c->col = mrb_xrealloc(c->col, (size_t)(c->ncol + 1) * sizeof *c->col);
    snprintf(c->col[c->ncol].label, sizeof c->col[0].label, "%s%s [%s]", a, b, unit);
    c->ncol++;
}

/* The bodies whose name matches the patterns; without patterns, all of a
 * model of up to MRB_OUTPUT_BODIES bodies and none of a larger one (its
 * histories would be one enormous table nobody asked for). */
static int *select_bodies(const mrb_model *m, const char *patterns, int *n)
{
    int *b = mrb_xmalloc((size_t)(m->nbody + 1) * sizeof *b);
    *n = 0;
    for (int i = 0; i < m->nbody; i++)
        if (patterns ? mrb_name_match(patterns, m->body[i].name) : m->nbody <= MRB_OUTPUT_BODIES)
            b[(*n)++] = i;
    return b;
}

static void say_selection(FILE *f, const mrb_model *m, const mrb_analysis *a, int n)
{
    if (!a->bodies && m->nbody > MRB_OUTPUT_BODIES)
        fprintf(f, "  the model has %d bodies: no body columns are written unless chosen with "
                   "'bodies \"PATTERN\"' (\"*\" for all)\n", m->nbody);
    else if (a->bodies)
        fprintf(f, "  %d of %d bodies written (bodies \"%s\")\n", n, m->nbody, a->bodies);
}

/* Open a result CSV and write its header: the first column, then labels. */
static int open_csv(mrb_out *o, const char *path, const char *first, const column *col, int ncol, mrb_diag *d)
{
    if (mrb_out_open(o, path, d))
        return -1;
    fprintf(o->f, "%s", first);
    for (int i = 0; i < ncol; i++) {
        fputc(',', o->f);
        mrb_csv_field(o->f, col[i].label);
    }
    fputc('\n', o->f);
    return 0;
}

static void layout(tctx *c)
{
    static const char *const dof[6] = {".x", ".y", ".z", ".alpha", ".beta", ".gamma"};
    static const char *const u0[6] = {"m", "m", "m", "rad", "rad", "rad"};
    static const char *const u1[6] = {"m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"};
    static const char *const u2[6] = {"m/s^2", "m/s^2", "m/s^2", "rad/s^2", "rad/s^2", "rad/s^2"};
    const mrb_model *m = c->m;
    const mrb_analysis *a = c->a;
    c->body = select_bodies(m, a->bodies, &c->nbody);
    char name[200];
    for (int i = 0; i < c->nbody; i++)
        for (int k = 0; k < 6; k++)
            add_col(c, m->body[c->body[i]].name, dof[k], u0[k]);
    for (int i = 0; a->out_velocity && i < c->nbody; i++)
        for (int k = 0; k < 6; k++) {
            snprintf(name, sizeof name, "%s'", dof[k]);
            add_col(c, m->body[c->body[i]].name, name, u1[k]);
        }
    for (int i = 0; a->out_acceleration && i < c->nbody; i++)
        for (int k = 0; k < 6; k++) {
            snprintf(name, sizeof name, "%s''", dof[k]);
            add_col(c, m->body[c->body[i]].name, name, u2[k]);
        }
    for (int i = 0; i < a->npoint; i++) {
        for (int k = 0; k < 3; k++)
            add_col(c, a->point[i].name, dof[k], "m");
        for (int k = 0; a->out_acceleration && k < 3; k++) {
            snprintf(name, sizeof name, "%s''", dof[k]);
            add_col(c, a->point[i].name, name, "m/s^2");
        }
    }
    static const char *const fq[3] = {".FP", ".FQ", ".FR"};
    c->mount = mrb_xmalloc((size_t)(m->nmount + 1) * sizeof *c->mount);
    for (int i = 0; a->out_mounts && i < m->nmount; i++)
        if (!a->mounts || mrb_name_match(a->mounts, m->mount[i].name)) {
            c->mount[c->nmount++] = i;
            for (int k = 0; k < 3; k++)
                add_col(c, m->mount[i].name, fq[k], "N");
        }
}

/* Small-motion kinematics of a point r from the centre: u + w x r. */
static void point_motion(const double *q6, const double r[3], double out[3])
{
    double th[3] = {q6[3], q6[4], q6[5]}, x[3];
    mrb_cross(th, r, x);
    for (int i = 0; i < 3; i++)
        out[i] = q6[i] + x[i];
}

static int on_output(void *user, double t, const double *q, const double *v, const double *acc)
{
    tctx *c = user;
    const mrb_model *m = c->m;
    const mrb_analysis *a = c->a;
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
        point_motion(q + 6L * p->body, r, u);
        for (int j = 0; j < 3; j++)
            c->row[k++] = u[j];
        if (a->out_acceleration) {
            point_motion(acc + 6L * p->body, r, u);
            for (int j = 0; j < 3; j++)
                c->row[k++] = u[j];
        }
    }
    for (int i = 0; i < c->nmount; i++) {
        const mrb_mount *mt = &m->mount[c->mount[i]];
        double dd[3] = {0, 0, 0}, dv[3] = {0, 0, 0};
        for (int e = 0; e < 2; e++) {
            int b = mt->body[e];
            if (b == MRB_GROUND)
                continue;
            double r[3], u[3], w[3];
            for (int j = 0; j < 3; j++)
                r[j] = mt->p[e][j] - m->body[b].c[j];
            point_motion(q + 6L * b, r, u);
            point_motion(v + 6L * b, r, w);
            for (int j = 0; j < 3; j++) {
                dd[j] += (e ? 1 : -1) * u[j];
                dv[j] += (e ? 1 : -1) * w[j];
            }
        }
        for (int j = 0; j < 3; j++) {            /* force on end j, mount axes */
            double dl = mt->T[j] * dd[0] + mt->T[3 + j] * dd[1] + mt->T[6 + j] * dd[2];
            double vl = mt->T[j] * dv[0] + mt->T[3 + j] * dv[1] + mt->T[6 + j] * dv[2];
            double cj = mt->c[j];
            if (mt->loss > 0 && a->loss_freq > 0)  /* the viscous form of the loss factor */
                cj += mt->loss * mt->k[j] / (2 * M_PI * a->loss_freq);
            c->row[k++] = -(mt->k[j] * dl + cj * vl);
        }
    }
    for (long i = 0; !c->bpeak_given && i < 6L * m->nbody; i++)
        if (fabs(q[i]) > c->bpeak[2 * i]) {
            c->bpeak[2 * i] = fabs(q[i]);
            c->bpeak[2 * i + 1] = t;
        }
    fprintf(c->o.f, "%.10g", t);
    for (int i = 0; i < c->ncol; i++) {
        double x = c->row[i];
        fprintf(c->o.f, ",%.10g", x == 0 ? 0 : x);
        if (fabs(x) > c->peak[i]) {
            c->peak[i] = fabs(x);
            c->tpeak[i] = t;
        }
    }
    fputc('\n', c->o.f);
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
    return ferror(c->o.f) ? -1 : 0;
}

/* base.ext, or base_N.ext for the N-th analysis of its kind */
static char *file_name(const char *base, const mrb_analysis *a, const char *ext)
{
    char *p = mrb_xmalloc(strlen(base) + strlen(ext) + 24);
    if (a->ordinal > 1)
        sprintf(p, "%s_%d%s", base, a->ordinal, ext);
    else
        sprintf(p, "%s%s", base, ext);
    return p;
}

static char *path_in(const char *dir, const char *base, const mrb_analysis *a, const char *ext)
{
    char *name = file_name(base, a, ext);
    char *p = mrb_xmalloc(strlen(dir) + strlen(name) + 2);
    sprintf(p, "%s/%s", dir, name);
    free(name);
    return p;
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
    char *path = path_in(dir, "transient", a, "_peaks.csv");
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
    for (int b = 0; b < m->nbody; b++) {
        mrb_csv_field(o.f, m->body[b].name);
        for (int k = 0; k < 6; k++)
            fprintf(o.f, ",%.10g,%.10g", bp[12L * b + 2 * k], bp[12L * b + 2 * k + 1]);
        fputc('\n', o.f);
    }
    if (mrb_out_commit(&o, d))
        rc = MRB_EOUTPUT;
    else
        fprintf(f, "  peaks of every body: %s\n", path);
    free(path);
    return rc;
}

int mrb_run_transient(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                      const char *dir, mrb_diag *d)
{
    tctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.a = a;
    c.t_end = a->t_end;
    layout(&c);
    c.row = mrb_xcalloc((size_t)c.ncol + 1, sizeof *c.row);
    c.peak = mrb_xcalloc((size_t)c.ncol + 1, sizeof *c.peak);
    c.tpeak = mrb_xcalloc((size_t)c.ncol + 1, sizeof *c.tpeak);
    c.bpeak = mrb_xcalloc(12 * (size_t)m->nbody + 1, sizeof *c.bpeak);
    c.tty = mrb_progress && isatty(STDERR_FILENO);
    c.t_start = wall();
    char *csv = path_in(dir ? dir : ".", "transient", a, ".csv");
    int rc = -1;
    mrb_transient_stats st;
    if (open_csv(&c.o, csv, "time [s]", c.col, c.ncol, d)) {
        rc = MRB_EOUTPUT;
        goto done;
    }
    mrb_modal_transient_info mi;
    int trc;
    if (a->method != MRB_TR_DIRECT) {
        /* the DOFs the columns read: the bodies written, the points' and the mounts' bodies */
        unsigned char *need = mrb_xcalloc((size_t)sys->n + 1, 1);
        for (int i = 0; i < c.nbody; i++)
            memset(need + 6L * c.body[i], 1, 6);
        for (int i = 0; i < a->npoint; i++)
            memset(need + 6L * a->point[i].body, 1, 6);
        for (int i = 0; i < c.nmount; i++)
            for (int e = 0; e < 2; e++)
                if (m->mount[c.mount[i]].body[e] != MRB_GROUND)
                    memset(need + 6L * m->mount[c.mount[i]].body[e], 1, 6);
        c.bpeak_given = 1;
        trc = mrb_transient_modal(m, sys, a, need, on_output, &c, c.bpeak, &mi, &st, d);
        free(need);
    } else
        trc = mrb_transient(m, sys, a, on_output, &c, &st, d);
    if (c.tty)
        fprintf(stderr, "\r%70s\r", "");
    if (trc) {
        mrb_out_abort(&c.o);
        goto done;
    }
    if (st.partial) {
        /* keep earlier complete results: the partial ones go beside them */
        char *part = path_in(dir ? dir : ".", "transient", a, ".partial.csv");
        free(c.o.path);
        c.o.path = mrb_xstrdup(part);         /* the commit frees its own copy */
        if (mrb_out_commit(&c.o, d))
            rc = MRB_EOUTPUT;
        else {
            mrb_error(d, mrb_noloc, "transient: interrupted at t = %.6g s; the results so far are in %s",
                      st.t_reached, part);
            rc = -1;
        }
        free(part);
        goto done;
    }
    if (mrb_out_commit(&c.o, d)) {
        rc = MRB_EOUTPUT;
        goto done;
    }
    fprintf(f, "\ntransient response, 0 to %g s, output every %g s (%s start)\n", a->t_end, a->dt,
            a->initial == MRB_IC_STATIC ? "static equilibrium" : "zero");
    if (a->method != MRB_TR_DIRECT) {
        fprintf(f, "  %s superposition: %d %s, %.6g to %.6g Hz, %ld samples, %.3g s\n",
                a->method == MRB_TR_RITZ ? "Ritz vector" : "modal", mi.nmodes,
                a->method == MRB_TR_RITZ ? "load-dependent Ritz vectors" : "modes", mi.fmin, mi.fmax, st.steps,
                st.wall);
        if (mi.corrected)
            fprintf(f, "  the modes left out enter as the static correction of the %d load shapes; the kept modes "
                       "carry at least %.1f %% of the static response of each\n", mi.corrected, 100 * mi.share);
        else if (mi.nshapes && mi.nmodes < 6L * m->nbody)
            fprintf(f, "  no static correction for the modes left out: the model has rigid-body modes\n");
    } else
        fprintf(f, "  IDA: %ld steps, %ld restarts at load discontinuities, %ld residuals, %ld factorisations, "
                   "%ld solves, %.3g s\n", st.steps, st.restarts, st.nres, st.nfact, st.nsolve, st.wall);
    say_selection(f, m, a, c.nbody);
    if (c.ncol <= 120) {
        fprintf(f, "  %-28s %14s %12s\n", "output", "peak |value|", "at t [s]");
        for (int i = 0; i < c.ncol; i++)
            fprintf(f, "  %-28s %14.6g %12.6g\n", c.col[i].label, c.peak[i], c.tpeak[i]);
    } else
        fprintf(f, "  (%d outputs: their peaks are not listed; select bodies with 'bodies \"pattern\"')\n", c.ncol);
    rc = write_peaks(f, m, a, dir, c.bpeak, d);
    if (dir && c.nbody > 0) {
        int nplot = c.nbody < 12 ? c.nbody : 12;
        int *colof = mrb_xmalloc((size_t)nplot * sizeof *colof);
        for (int i = 0; i < nplot; i++)
            colof[i] = 2 + 6 * i;                  /* gnuplot columns count from 1; time is 1 */
        char *script = file_name("transient", a, ".gp");
        char *csvname = strrchr(csv, '/') + 1;
        if (mrb_plot_transient(dir, csvname, script, m, c.body, nplot, colof, d) == 0) {
            mrb_draw(f, dir, script, d);
        } else
            rc = MRB_EOUTPUT;
        free(script);
        free(colof);
    }
done:
    free(csv);
    free(c.body);
    free(c.mount);
    free(c.bpeak);
    free(c.col);
    free(c.row);
    free(c.peak);
    free(c.tpeak);
    return rc;
}

/* ---- frequency response ------------------------------------------------- */

typedef struct fctx {
    const mrb_model *m;
    const mrb_analysis *a;
    mrb_out o;
    int *body, nbody, ncol;
    column *col;
    double *peak, *fpeak;
} fctx;

static void fcol(fctx *c, const char *name, const char *dof, const char *what, const char *unit)
{
    c->col = mrb_xrealloc(c->col, (size_t)(c->ncol + 1) * sizeof *c->col);
    snprintf(c->col[c->ncol].label, sizeof c->col[0].label, "%s%s %s [%s]", name, dof, what, unit);
    c->ncol++;
}

/* The complex motion (ur + i ui) of an output point. */
static void point_phasor(const mrb_model *m, const mrb_opoint *pt, const double *Xr, const double *Xi,
                         double ur[3], double ui[3])
{
    const mrb_body *b = &m->body[pt->body];
    double r[3];
    for (int j = 0; j < 3; j++)
        r[j] = pt->p[j] - b->c[j];
    point_motion(Xr + 6L * pt->body, r, ur);
    point_motion(Xi + 6L * pt->body, r, ui);
}

/* amplitude and phase (deg) of (i w)^p (xr + i xi), with its peak */
static int amp_phase(fctx *c, int k, double hz, int p, double xr, double xi)
{
    double amp = pow(2 * M_PI * hz, p) * hypot(xr, xi);
    double ph = remainder(atan2(xi, xr) + p * M_PI / 2, 2 * M_PI) * 180 / M_PI;
    fprintf(c->o.f, ",%.10g,%.6g", amp, amp > 0 ? ph : 0);
    if (amp > c->peak[k]) {
        c->peak[k] = amp;
        c->fpeak[k] = hz;
    }
    return k + 1;
}

static int on_freq(void *user, double hz, const double *Xr, const double *Xi, double base)
{
    fctx *c = user;
    const mrb_analysis *a = c->a;
    const mrb_model *m = c->m;
    int k = 0;
    fprintf(c->o.f, "%.10g", hz);
    /* order p: 0 displacement, 1 velocity, 2 acceleration */
    for (int p = 0; p < 3; p++) {
        if ((p == 1 && !a->out_velocity) || (p == 2 && !a->out_acceleration))
            continue;
        for (int i = 0; i < c->nbody; i++)
            for (int j = 0; j < 6; j++) {
                long dof = 6L * c->body[i] + j;
                k = amp_phase(c, k, hz, p, Xr[dof], Xi[dof]);
            }
    }
    for (int i = 0; i < a->npoint; i++) {
        double ur[3], ui[3];
        point_phasor(m, &a->point[i], Xr, Xi, ur, ui);
        for (int p = 0; p < 3; p++) {
            if ((p == 1 && !a->out_velocity) || (p == 2 && !a->out_acceleration))
                continue;
            for (int j = 0; j < 3; j++)
                k = amp_phase(c, k, hz, p, ur[j], ui[j]);
        }
    }
    if (c->m->base) {                        /* transmissibility |X| / |D| of translations */
        for (int i = 0; i < c->nbody; i++)
            for (int j = 0; j < 3; j++) {
                long dof = 6L * c->body[i] + j;
                fprintf(c->o.f, ",%.10g", base > 0 ? hypot(Xr[dof], Xi[dof]) / base : 0);
            }
        for (int i = 0; i < a->npoint; i++) {
            double ur[3], ui[3];
            point_phasor(m, &a->point[i], Xr, Xi, ur, ui);
            for (int j = 0; j < 3; j++)
                fprintf(c->o.f, ",%.10g", base > 0 ? hypot(ur[j], ui[j]) / base : 0);
        }
    }
    fputc('\n', c->o.f);
    return ferror(c->o.f) ? -1 : 0;
}

int mrb_plot_frequency(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const int *bodies, int nbodies, const mrb_analysis *a, const double *peak, int tcol,
                       mrb_diag *d);

int mrb_run_frequency(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                      const char *dir, mrb_diag *d)
{
    static const char *const dof[6] = {".x", ".y", ".z", ".alpha", ".beta", ".gamma"};
    static const char *const u[3][2] = {{"m", "rad"}, {"m/s", "rad/s"}, {"m/s^2", "rad/s^2"}};
    static const char *const tick[3] = {"", "'", "''"};
    fctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.a = a;
    c.body = select_bodies(m, a->bodies, &c.nbody);
    char name[300];
    int npeak = 0;
    for (int p = 0; p < 3; p++) {
        if ((p == 1 && !a->out_velocity) || (p == 2 && !a->out_acceleration))
            continue;
        for (int i = 0; i < c.nbody; i++)
            for (int j = 0; j < 6; j++) {
                snprintf(name, sizeof name, "%s%s", dof[j], tick[p]);
                fcol(&c, m->body[c.body[i]].name, name, "amplitude", u[p][j >= 3]);
                fcol(&c, m->body[c.body[i]].name, name, "phase", "deg");
                npeak++;
            }
    }
    for (int i = 0; i < a->npoint; i++)
        for (int p = 0; p < 3; p++) {
            if ((p == 1 && !a->out_velocity) || (p == 2 && !a->out_acceleration))
                continue;
            for (int j = 0; j < 3; j++) {
                snprintf(name, sizeof name, "%s%s", dof[j], tick[p]);
                fcol(&c, a->point[i].name, name, "amplitude", u[p][0]);
                fcol(&c, a->point[i].name, name, "phase", "deg");
                npeak++;
            }
        }
    int tcol = 0;                            /* gnuplot column of the first transmissibility */
    if (m->base) {
        tcol = c.ncol + 2;
        static const char *const ax[3] = {".x", ".y", ".z"};
        for (int i = 0; i < c.nbody; i++)
            for (int j = 0; j < 3; j++)
                fcol(&c, m->body[c.body[i]].name, ax[j], "transmissibility", "1");
        for (int i = 0; i < a->npoint; i++)
            for (int j = 0; j < 3; j++)
                fcol(&c, a->point[i].name, ax[j], "transmissibility", "1");
    }
    c.peak = mrb_xcalloc((size_t)npeak + 1, sizeof *c.peak);
    c.fpeak = mrb_xcalloc((size_t)npeak + 1, sizeof *c.fpeak);
    char *csv = path_in(dir ? dir : ".", "frequency", a, ".csv");
    int rc = -1;
    if (open_csv(&c.o, csv, "f [Hz]", c.col, c.ncol, d)) {
        rc = MRB_EOUTPUT;
        goto done;
    }
    if (mrb_frequency(m, sys, a, on_freq, &c, d)) {
        mrb_out_abort(&c.o);
        goto done;
    }
    if (mrb_out_commit(&c.o, d)) {
        rc = MRB_EOUTPUT;
        goto done;
    }
    fprintf(f, "\nfrequency response, %g to %g Hz, %d %s points (x(t) = Im(X exp(i w t)) for sin(w t + phase) "
               "loads)\n", a->f_from, a->f_to, a->npoints, a->logspace ? "logarithmic" : "linear");
    if (m->base)
        fprintf(f, "  the base moves: amplitudes are absolute; transmissibility = |X| / |base displacement|\n");
    say_selection(f, m, a, c.nbody);
    if (npeak > 0 && npeak <= 60) {
        fprintf(f, "  %-36s %14s %12s\n", "output", "peak amplitude", "at f [Hz]");
        for (int i = 0; i < npeak; i++) {
            char lab[400];
            snprintf(lab, sizeof lab, "%s", c.col[2 * i].label);
            char *amp = strstr(lab, " amplitude");
            if (amp)
                memmove(amp, amp + 10, strlen(amp + 10) + 1);
            fprintf(f, "  %-36s %14.6g %12.6g\n", lab, c.peak[i], c.fpeak[i]);
        }
    }
    rc = 0;
    if (dir && c.nbody > 0) {
        char *script = file_name("frequency", a, ".gp");
        int nplot = c.nbody < 12 ? c.nbody : 12;
        if (mrb_plot_frequency(dir, strrchr(csv, '/') + 1, script, m, c.body, nplot, a, c.peak, tcol, d) == 0) {
            mrb_draw(f, dir, script, d);
        } else
            rc = MRB_EOUTPUT;
        free(script);
    }
done:
    free(csv);
    free(c.body);
    free(c.col);
    free(c.peak);
    free(c.fpeak);
    return rc;
}
