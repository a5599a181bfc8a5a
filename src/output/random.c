/* random.c -- the random vibration analysis: stationary inputs given as
 * PSDs (base accelerations along the global axes, forces or moments of
 * loads), uncorrelated or with given correlations; the response PSDs of
 * the chosen bodies' absolute accelerations, of the output points'
 * absolute accelerations and displacements relative to the base, and of
 * the chosen mounts' forces and deflections and the force on the ground;
 * their RMS (1 and 3 sigma) and rates of zero crossings, written to
 * random_psd.csv, random_rms.csv and the figure random.gp.
 *
 * At every frequency of the grid (a logarithmic step, made finer near
 * every damped natural frequency, mrb_frequency_list)
 * the frequency response gives H_ok, output o per unit of input k, and
 *   S_o(f) = sum_k sum_l H_ok S_kl conj(H_ol),  S_kl = rho_kl sqrt(S_k S_l);
 * the moments m_n = integral of f^n S_o df are integrated on the grid by
 * Simpson's rule for unequal steps.  doc/theory.md "Random vibration". */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "element/element.h"
#include "model/model.h"
#include "output/out.h"
#include "solve/frequency.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>


typedef struct rctx {
    const mrb_model *m;
    const mrb_system *sys;
    const mrb_analysis *a;
    int *body, nbody;
    int *elem, nelem;        /* the elements whose forces and deflections are written */
    int ground;              /* write the force on the ground */
    int ncol;
    char **label;            /* each output's */
    const char **unit;
    int *kind;               /* MRB_RO_* of each */
    int *mount, *axis;       /* MRB_RO_DEFL: the mount and its axis, for its travel */
    int nrow, cap;
    double *f;               /* the grid */
    double *S;               /* nrow x ncol response PSDs */
    double *Hr, *Hi;         /* nrin x ncol: the outputs per unit of each input, at hz */
    double *xa, *xr;         /* 2 nfull: absolute and relative motion per unit input */
    double hz;
} rctx;

static void add_row(rctx *c)
{
    const mrb_analysis *a = c->a;
    int nin = a->nrin, nc = c->ncol;
    if (c->nrow == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 512;
        c->f = mrb_xrealloc(c->f, (size_t)c->cap * sizeof *c->f);
        c->S = mrb_xrealloc(c->S, (size_t)c->cap * (size_t)nc * sizeof *c->S);
    }
    double *row = c->S + (size_t)c->nrow * (size_t)nc, s[64], *sk = nin <= 64 ? s : mrb_xmalloc((size_t)nin * sizeof *sk);
    for (int k = 0; k < nin; k++)
        sk[k] = mrb_psd_at(a, k, c->hz);
    for (int o = 0; o < nc; o++) {
        double v = 0;
        for (int k = 0; k < nin; k++) {
            double hr = c->Hr[(size_t)k * nc + o], hi = c->Hi[(size_t)k * nc + o];
            v += (hr * hr + hi * hi) * sk[k];
        }
        for (int q = 0; q < a->nrcorr; q++) {
            int i = a->rcorr[q].i, j = a->rcorr[q].j;
            double re = c->Hr[(size_t)i * nc + o] * c->Hr[(size_t)j * nc + o] +
                        c->Hi[(size_t)i * nc + o] * c->Hi[(size_t)j * nc + o];     /* Re(H_i conj(H_j)) */
            v += 2 * a->rcorr[q].rho * sqrt(sk[i] * sk[j]) * re;
        }
        row[o] = v > 0 ? v : 0;              /* roundoff of a correlated sum */
    }
    if (sk != s)
        free(sk);
    c->f[c->nrow++] = c->hz;
}

/* The motion of a point of body b at p under motion X (2 nfull: real, then
 * imaginary), into u[2][3]. */
static void point_at(const mrb_model *m, long nf, const double *X, int b, const double p[3], double u[2][3])
{
    double r[3];
    for (int j = 0; j < 3; j++)
        r[j] = p[j] - m->body[b].c[j];
    mrb_point_motion(X + 6L * b, r, u[0]);
    mrb_point_motion(X + nf + 6L * b, r, u[1]);
}

/* Input k alone at hz: the outputs per unit of it into column k of H. */
static int on_input(void *user, double hz, int k, const double *Tr, const double *Ti)
{
    rctx *c = user;
    const mrb_model *m = c->m;
    const mrb_analysis *a = c->a;
    long nf = c->sys->nfull;
    double w = 2 * M_PI * hz;
    c->hz = hz;
    /* per unit input: a base acceleration A = 1 along j moves the base by
       D = -1 / w^2, and T is the motion per metre of it */
    int axis = a->rin[k].axis;
    double sc = axis >= 0 ? -1 / (w * w) : 1;
    for (long i = 0; i < nf; i++) {
        c->xa[i] = c->xr[i] = sc * Tr[i];
        c->xa[nf + i] = c->xr[nf + i] = sc * Ti[i];
    }
    for (int b = 0; axis >= 0 && b < m->nbody; b++)
        c->xr[6L * b + axis] -= sc;
    double *hr = c->Hr + (size_t)k * (size_t)c->ncol, *hi = c->Hi + (size_t)k * (size_t)c->ncol;
    int o = 0;
    for (int i = 0; i < c->nbody; i++)
        for (int j = 0; j < 6; j++, o++) {
            long dof = 6L * c->body[i] + j;
            hr[o] = -w * w * c->xa[dof];
            hi[o] = -w * w * c->xa[nf + dof];
        }
    for (int p = 0; p < a->npoint; p++) {
        double u[2][3], v[2][3];
        point_at(m, nf, c->xa, a->point[p].body, a->point[p].p, u);
        point_at(m, nf, c->xr, a->point[p].body, a->point[p].p, v);
        for (int j = 0; j < 3; j++, o++) {
            hr[o] = -w * w * u[0][j];
            hi[o] = -w * w * u[1][j];
        }
        for (int j = 0; j < 3; j++, o++) {
            hr[o] = v[0][j];
            hi[o] = v[1][j];
        }
    }
    double g[2][3] = {{0, 0, 0}, {0, 0, 0}};
    for (int e = 0, ne = mrb_element_total(m); e < ne && (c->nelem || c->ground); e++) {
        int i, sel;
        double F[2][3], Mo[2][3], fg[2][3], dr[3], di[3], dummy[3];
        const mrb_element_ops *op = mrb_harmonic_element(m, e, c->elem, c->nelem, hz, c->xr, c->xr + nf, &sel, &i, F,
                                                         Mo, fg, g);
        if (!op || !sel)
            continue;
        op->response(m, i, c->xr, NULL, 0, dr, dummy);
        op->response(m, i, c->xr + nf, NULL, 0, di, dummy);
        for (int j = 0; j < op->ncomp; j++, o++) {
            hr[o] = F[0][j];
            hi[o] = F[1][j];
        }
        for (int j = 0; j < 3 && mrb_element_has_moment(m, e); j++, o++) {
            hr[o] = Mo[0][j];
            hi[o] = Mo[1][j];
        }
        for (int j = 0; j < op->ncomp; j++, o++) {
            hr[o] = dr[j];
            hi[o] = di[j];
        }
    }
    for (int j = 0; c->ground && j < 3; j++, o++) {
        hr[o] = g[0][j];
        hi[o] = g[1][j];
    }
    if (k == a->nrin - 1)
        add_row(c);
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

/* A new output column. */
static void col(rctx *c, int kind, const char *name, const char *what, const char *unit)
{
    mrb_outcol_add(&c->ncol, &c->label, &c->unit, &c->kind, &c->mount, &c->axis, kind, name, what, unit);
}

void mrb_random_free(mrb_random_result *r)
{
    mrb_outcol_free(r->ncol, r->label, r->unit, r->kind, r->mount, r->axis);
    free(r->f);
    free(r->S);
    free(r->rms);
    free(r->nu0);
    free(r->input_rms);
    memset(r, 0, sizeof *r);
}

int mrb_random(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_random_result *r, mrb_diag *d)
{
    static const char *const dof[6] = {".x''", ".y''", ".z''", ".alpha''", ".beta''", ".gamma''"};
    static const char *const pd[3] = {".x", ".y", ".z"};
    static const char *const fl[3] = {".FP", ".FQ", ".FR"}, *const ml[3] = {".MP", ".MQ", ".MR"},
                             *const dl[3] = {".dP", ".dQ", ".dR"}, *const gl[3] = {".Fx", ".Fy", ".Fz"};
    memset(r, 0, sizeof *r);
    rctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.sys = sys;
    c.a = a;
    c.body = mrb_select_bodies(m, a->bodies, &c.nbody);
    int nin = a->nrin, base = 0;
    for (int k = 0; k < nin; k++)
        base |= a->rin[k].axis >= 0;
    for (int i = 0; i < c.nbody; i++)
        for (int j = 0; j < 6; j++)
            col(&c, j < 3 ? MRB_RO_ACCEL : MRB_RO_RACCEL, m->body[c.body[i]].name, dof[j], j < 3 ? "m/s^2" : "rad/s^2");
    for (int p = 0; p < a->npoint; p++) {
        for (int j = 0; j < 3; j++)
            col(&c, MRB_RO_ACCEL, a->point[p].name, dof[j], "m/s^2");
        for (int j = 0; j < 3; j++) {
            char w[40];
            snprintf(w, sizeof w, "%s%s", pd[j], base ? " relative" : "");
            col(&c, MRB_RO_REL, a->point[p].name, w, "m");
        }
    }
    int ne = mrb_element_total(m), jground = 0;
    c.elem = mrb_xmalloc((size_t)(ne + 1) * sizeof *c.elem);
    for (int k = 0; k < ne; k++) {
        int i, body[2];
        const mrb_element_ops *op = mrb_element_at(m, k, &i);
        op->ends(m, i, body);
        c.ground |= body[0] == MRB_GROUND && a->out_mounts;
        if (!a->out_mounts || (a->mounts && !mrb_name_match(a->mounts, op->name(m, i))))
            continue;
        c.elem[c.nelem++] = k;
        const char *nm = op->name(m, i);
        for (int j = 0; j < op->ncomp; j++)
            col(&c, MRB_RO_FORCE, nm, op->ncomp == 1 ? ".F" : fl[j], "N");
        for (int j = 0; j < 3 && mrb_element_has_moment(m, k); j++)
            col(&c, MRB_RO_MOMENT, nm, ml[j], "N*m");
        for (int j = 0; j < op->ncomp; j++) {
            col(&c, MRB_RO_DEFL, nm, op->ncomp == 1 ? ".d" : dl[j], "m");
            if (op == &mrb_mount_ops) {
                c.mount[c.ncol - 1] = i;
                c.axis[c.ncol - 1] = j;
            }
        }
    }
    for (int k = 0; k < m->njoint; k++)
        jground |= m->joint[k].body[0] == MRB_GROUND;
    if (jground)
        c.ground = 0;                        /* its joints' share is not in the mounts' sum */
    for (int j = 0; c.ground && j < 3; j++)
        col(&c, MRB_RO_GROUND, "ground", gl[j], "N");
    long nf = sys->nfull;
    c.Hr = mrb_xcalloc((size_t)nin * (size_t)c.ncol + 1, sizeof *c.Hr);
    c.Hi = mrb_xcalloc((size_t)nin * (size_t)c.ncol + 1, sizeof *c.Hi);
    c.xa = mrb_xmalloc(2 * (size_t)nf * sizeof *c.xa);
    c.xr = mrb_xmalloc(2 * (size_t)nf * sizeof *c.xr);
    /* direct up to the size of a dense modal solve, modal beyond, or as asked */
    r->method = a->rmethod != MRB_RANDOM_AUTO ? a->rmethod : sys->n > MRB_DENSE_LIMIT ? MRB_RANDOM_MODAL
                                                                                   : MRB_RANDOM_DIRECT;
    int rc;
    if (r->method == MRB_RANDOM_MODAL) {
        mrb_modal_freq_info info;
        rc = mrb_frequency_modal(m, sys, a, on_input, &c, &info, d) ? -1 : 0;
        r->nmodes = info.nmodes;
        r->mode_top = info.fmax;
        r->residual = info.residual;
    } else
        rc = mrb_frequency_base(m, sys, a, NULL, on_input, &c, d) ? -1 : 0;
    r->nrow = c.nrow;
    r->ncol = c.ncol;
    r->f = c.f;
    r->S = c.S;
    r->label = c.label;
    r->unit = c.unit;
    r->kind = c.kind;
    r->mount = c.mount;
    r->axis = c.axis;
    r->rms = mrb_xcalloc((size_t)c.ncol + 1, sizeof *r->rms);
    r->nu0 = mrb_xcalloc((size_t)c.ncol + 1, sizeof *r->nu0);
    r->input_rms = mrb_xcalloc((size_t)nin + 1, sizeof *r->input_rms);
    for (int k = 0; k < nin; k++)
        r->input_rms[k] = sqrt(mrb_psd_area(a, k, a->f_from, a->f_to));
    for (int i = 0; !rc && i < c.ncol; i++) {
        double m0 = moment(c.f, c.S + i, c.nrow, c.ncol, 0), m2 = moment(c.f, c.S + i, c.nrow, c.ncol, 2);
        r->rms[i] = sqrt(m0);
        r->nu0[i] = m0 > 0 ? sqrt(m2 / m0) : 0;
    }
    free(c.body);
    free(c.elem);
    free(c.Hr);
    free(c.Hi);
    free(c.xa);
    free(c.xr);
    if (rc)
        mrb_random_free(r);
    return rc;
}

int mrb_run_random(FILE *out, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, const char *dir,
                   mrb_diag *d)
{
    mrb_random_result r;
    if (mrb_random(m, sys, a, &r, d))
        return -1;
    if (r.method == MRB_RANDOM_MODAL)            /* the direct method follows the tables */
        mrb_warn_tables(m, "analysis random by the modal method", a->loc, d);
    int nin = a->nrin, nb;
    free(mrb_select_bodies(m, a->bodies, &nb));
    if (r.method == MRB_RANDOM_MODAL)
        fprintf(out, "\nrandom vibration, %g to %g Hz: %d input%s, %s; %d frequencies (a logarithmic grid of %d points, "
                     "closer near each damped natural frequency); modal: the %d modes up to %.6g Hz%s\n",
                a->f_from, a->f_to, nin, nin == 1 ? "" : "s",
                a->nrcorr ? "correlated as given" : nin > 1 ? "uncorrelated" : "alone", r.nrow, a->npoints, r.nmodes,
                r.mode_top, r.residual > 0 ? " and the static response of the others"
                            : r.residual == 0 ? " (every mode of the model)"
                                              : " (no static residual: the model has rigid-body modes)");
    else
        fprintf(out, "\nrandom vibration, %g to %g Hz: %d input%s, %s; %d frequencies (a logarithmic grid of %d points, "
                     "closer near each damped natural frequency); direct: the complex frequency response of "
                     "every DOF\n", a->f_from, a->f_to, nin, nin == 1 ? "" : "s",
                a->nrcorr ? "correlated as given" : nin > 1 ? "uncorrelated" : "alone", r.nrow, a->npoints);
    /* the inputs' own RMS: exact from their breakpoints, and on the grid */
    double *s = mrb_xmalloc(((size_t)r.nrow + 1) * sizeof *s);
    for (int k = 0; k < nin; k++) {
        const mrb_rinput *in = &a->rin[k];
        for (int i = 0; i < r.nrow; i++)
            s[i] = mrb_psd_at(a, k, r.f[i]);
        double exact = r.input_rms[k], grid = sqrt(moment(r.f, s, r.nrow, 1, 0));
        if (in->axis >= 0)
            fprintf(out, "  input: base acceleration along %s, %.6g m/s^2 RMS (%.6g gn) from its breakpoints; %.6g "
                         "on the grid\n", in->name, exact, exact / MRB_GN, grid);
        else
            fprintf(out, "  input: %s of load %s along (%.4g, %.4g, %.4g), %.6g %s RMS from its breakpoints; %.6g on "
                         "the grid\n", in->moment ? "moment" : "force", in->name, in->dir[0], in->dir[1], in->dir[2],
                    exact, in->moment ? "N*m" : "N", grid);
    }
    free(s);
    for (int q = 0; q < a->nrcorr; q++)
        fprintf(out, "  correlation of %s and %s: %g\n", a->rin[a->rcorr[q].i].name, a->rin[a->rcorr[q].j].name,
                a->rcorr[q].rho);
    mrb_say_selection(out, m, a, nb);
    fprintf(out, "  %-28s %14s %14s %14s\n", "output", "RMS (1 sigma)", "3 sigma", "nu0+ [1/s]");
    char *path = dir ? mrb_result_path(dir, "random_rms", a, ".csv") : NULL;
    mrb_out o;
    int frc = path ? mrb_out_open(&o, path, d) : 0, file = path != NULL, rc;
    free(path);
    if (file && !frc)
        fprintf(o.f, "output,unit,rms,3 sigma,zero crossings [1/s]\n");
    int worst = -1;
    double over = 1;
    void *so = mrb_summary_analysis("random", a);
    for (int k = 0; so && k < nin; k++) {
        static const char *const ikey[1] = {"rms"};
        mrb_summary_row(so, "inputs", a->rin[k].name, a->rin[k].axis >= 0 ? "m/s^2" : a->rin[k].moment ? "N*m" : "N",
                        1, ikey, &r.input_rms[k]);
    }
    for (int i = 0; i < r.ncol; i++) {
        static const char *const key[3] = {"rms", "3 sigma", "nu0+"};
        double val[3] = {r.rms[i], 3 * r.rms[i], r.nu0[i]};
        mrb_summary_row(so, "rms", r.label[i], r.unit[i], 3, key, val);
        fprintf(out, "  %-28s %14.6g %14.6g %14.6g  %s\n", r.label[i], r.rms[i], 3 * r.rms[i], r.nu0[i], r.unit[i]);
        if (file && !frc) {
            mrb_csv_field(o.f, r.label[i]);
            fprintf(o.f, ",%s,%.10g,%.10g,%.10g\n", r.unit[i], r.rms[i], 3 * r.rms[i], r.nu0[i]);
        }
        /* a mount's 3 sigma deflection against its travel */
        if (r.kind[i] == MRB_RO_DEFL && r.mount[i] >= 0) {
            double t = m->mount[r.mount[i]].pr->travel[r.axis[i]];
            if (t > 0 && 3 * r.rms[i] / t > over) {
                over = 3 * r.rms[i] / t;
                worst = i;
            }
        }
    }
    if (worst >= 0) {
        static const char ax[3] = {'P', 'Q', 'R'};
        const mrb_mount *mt = &m->mount[r.mount[worst]];
        mrb_warning(d, a->loc, "analysis random: mount '%s' deflects %.4g mm along %c at 3 sigma, beyond its travel "
                    "of %.4g mm: it would strike its stops (a Gaussian response passes 3 sigma 0.27 %% of the "
                    "time), which this linear model does not represent", mt->name, 3 * r.rms[worst] * 1e3,
                    ax[r.axis[worst]], mt->pr->travel[r.axis[worst]] * 1e3);
    }
    if (file && !frc)
        frc = mrb_out_commit(&o, d);
    rc = frc ? MRB_EOUTPUT : 0;
    if (dir && !rc) {
        char *pp = mrb_result_path(dir, "random_psd", a, ".csv");
        mrb_column *cols = mrb_xcalloc((size_t)(nin + r.ncol) + 1, sizeof *cols);
        for (int k = 0; k < nin; k++) {
            const mrb_rinput *in = &a->rin[k];
            snprintf(cols[k].label, sizeof cols[0].label, "input %s%s PSD [%s]", in->axis >= 0 ? "base " : "",
                     in->name, in->axis >= 0 ? "(m/s^2)^2/Hz" : in->moment ? "(N*m)^2/Hz" : "N^2/Hz");
        }
        for (int i = 0; i < r.ncol; i++)
            snprintf(cols[nin + i].label, sizeof cols[0].label, "%s PSD [%s%s%s^2/Hz]", r.label[i],
                     strchr(r.unit[i], '/') || strchr(r.unit[i], '*') ? "(" : "", r.unit[i],
                     strchr(r.unit[i], '/') || strchr(r.unit[i], '*') ? ")" : "");
        if (mrb_open_csv(&o, pp, "f [Hz]", cols, nin + r.ncol, d))
            rc = MRB_EOUTPUT;
        else {
            for (int i = 0; i < r.nrow; i++) {
                fprintf(o.f, "%.10g", r.f[i]);
                for (int k = 0; k < nin; k++)
                    fprintf(o.f, ",%.10g", mrb_psd_at(a, k, r.f[i]));
                for (int q = 0; q < r.ncol; q++)
                    fprintf(o.f, ",%.10g", r.S[(size_t)i * (size_t)r.ncol + (size_t)q]);
                fputc('\n', o.f);
            }
            rc = mrb_out_commit(&o, d) ? MRB_EOUTPUT : 0;
        }
        if (!rc) {
            char *csv = mrb_result_name("random_psd", a, ".csv"), *gp = mrb_result_name("random", a, ".gp");
            double *peak = mrb_xcalloc((size_t)r.ncol + 1, sizeof *peak);
            for (int i = 0; i < r.nrow; i++)
                for (int q = 0; q < r.ncol; q++)
                    peak[q] = fmax(peak[q], r.S[(size_t)i * (size_t)r.ncol + (size_t)q]);
            int w = mrb_plot_random(dir, csv, gp, m, a, r.ncol, (const char *const *)r.label, r.kind, r.rms, peak, d);
            rc = mrb_draw_script(out, dir, gp, w, d);
            free(peak);
            free(csv);
            free(gp);
        }
        free(cols);
        free(pp);
    }
    mrb_random_free(&r);
    return rc;
}
