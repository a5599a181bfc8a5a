/* frequency.c -- the frequency response as a user sees it: amplitude and
 * phase of the chosen body coordinates and points streamed into the CSV,
 * transmissibility under a moving base, peaks, and the figures. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "element/element.h"
#include "output/out.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

typedef struct fctx {
    const mrb_model *m;
    const mrb_analysis *a;
    mrb_out o;
    int *body, nbody, ncol;
    mrb_column *col;
    double *peak, *fpeak;
    mrb_stream_err err;
    double *row;             /* the values of one row, for their check */
    int nrow;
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
    mrb_point_motion(Xr + 6L * pt->body, r, ur);
    mrb_point_motion(Xi + 6L * pt->body, r, ui);
}

/* amplitude and phase (deg) of (i w)^p (xr + i xi), with its peak */
static int amp_phase(fctx *c, int k, double hz, int p, double xr, double xi)
{
    double amp = pow(2 * M_PI * hz, p) * hypot(xr, xi);
    double ph = remainder(atan2(xi, xr) + p * M_PI / 2, 2 * M_PI) * 180 / M_PI;
    fprintf(c->o.f, ",%.10g,%.6g", amp, amp > 0 ? ph : 0);
    c->row[c->nrow++] = amp;
    c->row[c->nrow++] = ph;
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
    c->nrow = 0;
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
                double tr = base > 0 ? hypot(Xr[dof], Xi[dof]) / base : 0;
                fprintf(c->o.f, ",%.10g", tr);
                c->row[c->nrow++] = tr;
            }
        for (int i = 0; i < a->npoint; i++) {
            double ur[3], ui[3];
            point_phasor(m, &a->point[i], Xr, Xi, ur, ui);
            for (int j = 0; j < 3; j++) {
                double tr = base > 0 ? hypot(ur[j], ui[j]) / base : 0;
                fprintf(c->o.f, ",%.10g", tr);
                c->row[c->nrow++] = tr;
            }
        }
    }
    fputc('\n', c->o.f);
    return mrb_stream_row(&c->err, c->o.f, c->row, c->nrow, hz);
}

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
    c.body = mrb_select_bodies(m, a->bodies, &c.nbody);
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
    int tcol = 0;                            /* gnuplot mrb_column of the first transmissibility */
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
    c.row = mrb_xcalloc((size_t)c.ncol + 1, sizeof *c.row);
    c.peak = mrb_xcalloc((size_t)npeak + 1, sizeof *c.peak);
    c.fpeak = mrb_xcalloc((size_t)npeak + 1, sizeof *c.fpeak);
    char *csv = mrb_result_path(dir ? dir : ".", "frequency", a, ".csv");
    int rc = -1;
    if (!mrb_output_fits("frequency", a->npoints, c.ncol, d, a->loc))
        goto done;
    if (mrb_open_csv(&c.o, csv, "f [Hz]", c.col, c.ncol, d)) {
        rc = MRB_EOUTPUT;
        goto done;
    }
    int frc = mrb_frequency(m, sys, a, on_freq, &c, d);
    if (frc > 0) {                           /* interrupted */
        rc = mrb_stream_partial(&c.o, dir, "frequency", a, "", d);
        goto done;
    }
    if (frc) {
        rc = mrb_stream_fail(&c.o, csv, &c.err, "frequency", "Hz", c.col, d);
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
    mrb_say_selection(f, m, a, c.nbody);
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
        char *script = mrb_result_name("frequency", a, ".gp");
        int nplot = c.nbody < 12 ? c.nbody : 12;
        rc = mrb_draw_script(f, dir, script,
                             mrb_plot_frequency(dir, strrchr(csv, '/') + 1, script, m, c.body, nplot, a, c.peak,
                                                tcol, d), d);
        free(script);
    }
done:
    free(csv);
    free(c.body);
    free(c.col);
    free(c.peak);
    free(c.fpeak);
    free(c.row);
    return rc;
}
