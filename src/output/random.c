/* random.c -- the random vibration analysis: stationary base accelerations
 * given as PSDs along the global axes, uncorrelated; the response PSD of
 * the chosen bodies' absolute accelerations and of the output points, their
 * RMS (1 and 3 sigma) and their rate of zero crossings, written to
 * random_psd.csv and random_rms.csv.
 *
 * At every frequency of the grid (logarithmic points over the band and 59
 * more across every damped natural frequency in it, mrb_frequency_list)
 * the frequency response gives the transmissibility T_ij from base axis j
 * to output i, and S_i(f) = sum_j |T_ij|^2 S_j(f); the moments
 * m_k = integral of f^k S_i df are integrated on the grid by Simpson's
 * rule for unequal steps.
 * doc/theory.md "Random vibration". */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "element/element.h"
#include "output/out.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct rctx {
    const mrb_model *m;
    const mrb_system *sys;
    const mrb_analysis *a;
    int *body, nbody, ncol;
    int nrow, cap;
    double *f;               /* the grid */
    double *S;               /* nrow x ncol response PSDs */
    double *row;             /* the row being summed */
    double hz;               /* its frequency, -1 none yet */
} rctx;

static void flush(rctx *c)
{
    if (c->hz < 0)
        return;
    if (c->nrow == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 512;
        c->f = mrb_xrealloc(c->f, (size_t)c->cap * sizeof *c->f);
        c->S = mrb_xrealloc(c->S, (size_t)c->cap * (size_t)c->ncol * sizeof *c->S);
    }
    c->f[c->nrow] = c->hz;
    memcpy(c->S + (size_t)c->nrow * (size_t)c->ncol, c->row, (size_t)c->ncol * sizeof *c->row);
    c->nrow++;
    memset(c->row, 0, (size_t)c->ncol * sizeof *c->row);
    c->hz = -1;
}

/* one base axis at one frequency: add |T|^2 S_j to each output */
static int on_axis(void *user, double hz, int axis, const double *Tr, const double *Ti)
{
    rctx *c = user;
    if (c->hz >= 0 && hz != c->hz)
        flush(c);
    c->hz = hz;
    const mrb_model *m = c->m;
    const mrb_analysis *a = c->a;
    double s = mrb_psd_at(a, axis, hz);
    int k = 0;
    for (int i = 0; i < c->nbody; i++)
        for (int j = 0; j < 6; j++) {
            long dof = 6L * c->body[i] + j;
            c->row[k++] += (Tr[dof] * Tr[dof] + Ti[dof] * Ti[dof]) * s;
        }
    for (int p = 0; p < a->npoint; p++) {
        const mrb_opoint *pt = &a->point[p];
        double r[3], ur[3], ui[3];
        for (int j = 0; j < 3; j++)
            r[j] = pt->p[j] - m->body[pt->body].c[j];
        mrb_point_motion(Tr + 6L * pt->body, r, ur);
        mrb_point_motion(Ti + 6L * pt->body, r, ui);
        for (int j = 0; j < 3; j++)
            c->row[k++] += (ur[j] * ur[j] + ui[j] * ui[j]) * s;
    }
    return 0;
}

/* integral of f^k y df over the grid: Simpson's rule on each pair of
 * intervals (the parabola through three points, for unequal steps), the
 * trapezoid where the steps differ by more than 4 times or one is left */
static double moment(const double *f, const double *y, int n, int stride, int k)
{
    double s = 0;
    int i = 0;
    while (i + 1 < n) {
        double x0 = f[i], x1 = f[i + 1], g0 = pow(x0, k) * y[(size_t)i * (size_t)stride];
        double g1 = pow(x1, k) * y[(size_t)(i + 1) * (size_t)stride];
        if (i + 2 < n) {
            double x2 = f[i + 2], g2 = pow(x2, k) * y[(size_t)(i + 2) * (size_t)stride];
            double h0 = x1 - x0, h1 = x2 - x1;
            if (h0 > 0 && h1 > 0 && h0 < 4 * h1 && h1 < 4 * h0) {
                s += (h0 + h1) / 6 * ((2 - h1 / h0) * g0 + (h0 + h1) * (h0 + h1) / (h0 * h1) * g1 + (2 - h0 / h1) * g2);
                i += 2;
                continue;
            }
        }
        s += 0.5 * (g0 + g1) * (x1 - x0);
        i++;
    }
    return s;
}

int mrb_run_random(FILE *out, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, const char *dir,
                   mrb_diag *d)
{
    static const char *const dof[6] = {".x''", ".y''", ".z''", ".alpha''", ".beta''", ".gamma''"};
    static const char *const ax[3] = {"x", "y", "z"};
    mrb_warn_tables(m, "analysis random", a->loc, d);
    rctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.sys = sys;
    c.a = a;
    c.hz = -1;
    c.body = mrb_select_bodies(m, a->bodies, &c.nbody);
    c.ncol = 6 * c.nbody + 3 * a->npoint;
    c.row = mrb_xcalloc((size_t)c.ncol + 1, sizeof *c.row);
    mrb_column *col = mrb_xcalloc((size_t)c.ncol + 4, sizeof *col);
    int k = 0, rc = -1;
    for (int j = 0; j < 3; j++)
        if (a->npsd[j])
            snprintf(col[k++].label, sizeof col[0].label, "input %s PSD [(m/s^2)^2/Hz]", ax[j]);
    int nin = k;
    for (int i = 0; i < c.nbody; i++)
        for (int j = 0; j < 6; j++)
            snprintf(col[k++].label, sizeof col[0].label, "%s%s PSD [%s]", m->body[c.body[i]].name, dof[j],
                     j < 3 ? "(m/s^2)^2/Hz" : "(rad/s^2)^2/Hz");
    for (int p = 0; p < a->npoint; p++)
        for (int j = 0; j < 3; j++)
            snprintf(col[k++].label, sizeof col[0].label, "%s%s PSD [(m/s^2)^2/Hz]", a->point[p].name, dof[j]);
    if (mrb_frequency_base(m, sys, a, NULL, on_axis, &c, d))
        goto done;
    flush(&c);
    /* the input's own RMS: exact from its breakpoints, and on the grid */
    fprintf(out, "\nrandom vibration, %g to %g Hz: base acceleration PSDs, uncorrelated; %d frequencies "
                 "(%d logarithmic points and 59 across each damped natural frequency in the band)\n", a->f_from, a->f_to,
            c.nrow, a->npoints);
    for (int j = 0; j < 3; j++) {
        if (!a->npsd[j])
            continue;
        double *s = mrb_xmalloc((size_t)c.nrow * sizeof *s);
        for (int i = 0; i < c.nrow; i++)
            s[i] = mrb_psd_at(a, j, c.f[i]);
        double exact = sqrt(mrb_psd_area(a, j, a->f_from, a->f_to)), grid = sqrt(moment(c.f, s, c.nrow, 1, 0));
        fprintf(out, "  input along %s: %.6g m/s^2 RMS (%.6g gn) from its breakpoints; %.6g m/s^2 on the grid\n",
                ax[j], exact, exact / 9.80665, grid);
        free(s);
    }
    mrb_say_selection(out, m, a, c.nbody);
    fprintf(out, "  %-28s %14s %14s %14s\n", "output", "RMS (1 sigma)", "3 sigma", "nu0+ [1/s]");
    char *path = dir ? mrb_result_path(dir, "random_rms", a, ".csv") : NULL;
    mrb_out o;
    int frc = path ? mrb_out_open(&o, path, d) : 0, file = path != NULL;
    free(path);
    if (file && !frc)
        fprintf(o.f, "output,unit,rms,3 sigma,zero crossings [1/s]\n");
    for (int i = 0; i < c.ncol; i++) {
        double m0 = moment(c.f, c.S + i, c.nrow, c.ncol, 0), m2 = moment(c.f, c.S + i, c.nrow, c.ncol, 2);
        double r = sqrt(m0), nu = m0 > 0 ? sqrt(m2 / m0) : 0;
        char lab[400];
        snprintf(lab, sizeof lab, "%s", col[nin + i].label);
        char *ps = strstr(lab, " PSD");
        if (ps)
            *ps = 0;
        int rot = i < 6 * c.nbody && i % 6 >= 3;
        const char *unit = rot ? "rad/s^2" : "m/s^2";
        fprintf(out, "  %-28s %14.6g %14.6g %14.6g  %s\n", lab, r, 3 * r, nu, unit);
        if (file && !frc) {
            mrb_csv_field(o.f, lab);
            fprintf(o.f, ",%s,%.10g,%.10g,%.10g\n", unit, r, 3 * r, nu);
        }
    }
    if (file && !frc)
        frc = mrb_out_commit(&o, d);
    rc = frc ? MRB_EOUTPUT : 0;
    if (dir && !rc) {
        char *pp = mrb_result_path(dir, "random_psd", a, ".csv");
        if (mrb_open_csv(&o, pp, "f [Hz]", col, nin + c.ncol, d))
            rc = MRB_EOUTPUT;
        else {
            for (int i = 0; i < c.nrow; i++) {
                fprintf(o.f, "%.10g", c.f[i]);
                for (int j = 0; j < 3; j++)
                    if (a->npsd[j])
                        fprintf(o.f, ",%.10g", mrb_psd_at(a, j, c.f[i]));
                for (int q = 0; q < c.ncol; q++)
                    fprintf(o.f, ",%.10g", c.S[(size_t)i * (size_t)c.ncol + (size_t)q]);
                fputc('\n', o.f);
            }
            rc = mrb_out_commit(&o, d) ? MRB_EOUTPUT : 0;
        }
        free(pp);
    }
done:
    free(col);
    free(c.body);
    free(c.row);
    free(c.f);
    free(c.S);
    return rc;
}
