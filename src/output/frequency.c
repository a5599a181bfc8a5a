/* frequency.c -- the frequency response as a user sees it: amplitude and
 * phase of the chosen body coordinates and points streamed into the CSV,
 * transmissibility under a moving base, peaks, and the figures. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "element/element.h"
#include "output/out.h"
#include "model/model.h"
#include "base/sparse.h"

#include <cholmod.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

typedef struct fctx {
    const mrb_model *m;
    const mrb_analysis *a;
    mrb_out o;
    mrb_table *tab;          /* the rows go here instead of o when not NULL */
    int *body, nbody, ncol;
    mrb_column *col;
    double *peak, *fpeak;
    int *qty, nqty;          /* each peak's quantity (MRB_Q_*), for its unit */
    mrb_stream_err err;
    double *row;             /* the values of one row, for their check */
    int nrow;
    const mrb_system *sys;
    int *elem, nelem;        /* the elements whose forces are written */
    int ground;              /* write the force passed to the ground */
    int ntrans;              /* ... and its ratio to the applied force */
    double applied;          /* |F applied|: the harmonic loads' force phasors */
    mrb_reactions *re;       /* the joints to ground add their reactions */
    double *g, *react;
    double *F;               /* the harmonic loads' phasors: 2 nfull, real then imaginary */
    double *F0;              /* ... without the unbalances, which grow with w^2 */
    int nunb;                /* the rotating unbalances */
    double *xr, *xi;         /* the motion relative to a moving base */
    int rows;                /* frequencies written */
    mrb_travel travel;       /* the first mount whose amplitude passes its travel */
    double *tr[3];           /* the motion for a unit base motion along each axis: 2 nfull each */
} fctx;

/* the base's unit cases, kept for the row that follows */
static int on_base(void *user, double hz, int axis, const double *Tr, const double *Ti)
{
    (void)hz;
    fctx *c = user;
    long nf = c->sys->nfull;
    memcpy(c->tr[axis], Tr, (size_t)nf * sizeof *Tr);
    memcpy(c->tr[axis] + nf, Ti, (size_t)nf * sizeof *Ti);
    return 0;
}

static int amp_phase(fctx *c, int k, double hz, int p, double xr, double xi);

static void fcol(fctx *c, const char *name, const char *dof, const char *what, const char *unit)
{
    c->col = mrb_xrealloc(c->col, (size_t)(c->ncol + 1) * sizeof *c->col);
    snprintf(c->col[c->ncol].label, sizeof c->col[0].label, "%s%s %s [%s]", name, dof, what, unit);
    c->col[c->ncol].digits = strcmp(what, "phase") ? 10 : 9;
    c->ncol++;
}

/* The columns of one output of quantity q (MRB_Q_*): amplitude in its
 * unit, phase, and with 'output complex' the real and imaginary parts. */
static void fpair(fctx *c, const char *name, const char *dof, int q)
{
    const char *u = c->a->uname[q];
    fcol(c, name, dof, "amplitude", u);
    fcol(c, name, dof, "phase", "deg");
    if (c->a->out_complex) {
        fcol(c, name, dof, "real", u);
        fcol(c, name, dof, "imaginary", u);
    }
    c->qty = mrb_xrealloc(c->qty, (size_t)(c->nqty + 1) * sizeof *c->qty);
    c->qty[c->nqty++] = q;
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

/* amplitude and phase (deg) of (i w)^p (xr + i xi) in the unit of its
 * quantity, with its peak; with 'output complex' its real and imaginary
 * parts too */
static int amp_phase(fctx *c, int k, double hz, int p, double xr, double xi)
{
    double sc = pow(2 * M_PI * hz, p) / c->a->uscale[c->qty[k]];
    double amp = sc * hypot(xr, xi);
    double ph = remainder(atan2(xi, xr) + p * M_PI / 2, 2 * M_PI) * 180 / M_PI;
    c->row[c->nrow++] = amp;
    c->row[c->nrow++] = amp > 0 ? ph : 0;
    if (c->a->out_complex) {
        /* (i w)^p X: i^p turns it by p quarter turns */
        double re = sc * xr, im = sc * xi, t;
        for (int q = 0; q < p; q++) {
            t = re;
            re = -im;
            im = t;
        }
        c->row[c->nrow++] = re;
        c->row[c->nrow++] = im;
    }
    if (amp > c->peak[k]) {
        c->peak[k] = amp;
        c->fpeak[k] = hz;
    }
    return k + 1;
}

/* Add to (gr, gi) the force the joints to ground pass to it: their
 * reactions from g = (K + i Kl - w^2 M + i w C) X - F (the bodies'
 * matrices; both parts). */
static int ground_reactions(fctx *c, double hz, const double *Xr, const double *Xi, double gr[3], double gi[3])
{
    const mrb_model *m = c->m;
    const mrb_system *sys = c->sys;
    long nf = sys->nfull;
    double w = 2 * M_PI * hz, *g = c->g, *t = g + nf, D[2][3];
    mrb_base_phasor(m, w, D[0], D[1]);               /* relative to the base: -M R A, A = -w^2 D */
    for (int part = 0; part < 2; part++) {
        const double *X = part ? Xi : Xr, *Y = part ? Xr : Xi;   /* i Y enters the real part as -Y */
        double sy = part ? 1 : -1;
        for (long j = 0; j < nf; j++)
            g[j] = -c->F[part * nf + j];
        for (int b = 0; m->base && b < m->nbody; b++)
            for (int j = 0; j < 3; j++)
                g[6L * b + j] -= m->body[b].mass * w * w * D[part][j];
        const cholmod_sparse *A[4] = {sys->Kf, sys->Mf, sys->Cf, sys->Klf};
        const double sc[4] = {1, -w * w, w, 1};
        for (int a = 0; a < 4; a++) {
            if (!A[a])
                continue;
            int imag = a >= 2;                /* w C and Kl multiply i X */
            mrb_sym_mult(A[a], imag ? Y : X, t);
            for (long j = 0; j < nf; j++)
                g[j] += (imag ? sy : 1) * sc[a] * t[j];
        }
        if (mrb_reactions_eval(c->re, g, c->react))
            return -1;
        for (int k = 0; k < m->njoint; k++)
            if (m->joint[k].body[0] == MRB_GROUND)
                for (int j = 0; j < 3; j++)
                    (part ? gi : gr)[j] -= c->react[6L * k + j];
    }
    return 0;
}

/* The loads' phasors at hz into c->F, and the magnitude of their sum in
 * c->applied. */
static void applied_at(fctx *c, double hz)
{
    long nf = c->sys->nfull;
    memcpy(c->F, c->F0, 2 * (size_t)nf * sizeof *c->F);
    if (c->nunb)
        mrb_unbalance_loads(c->m, 2 * M_PI * hz, c->F, c->F + nf);
    double ap[6] = {0};
    for (int b = 0; b < c->m->nbody; b++)
        for (int j = 0; j < 3; j++) {
            ap[j] += c->F[6L * b + j];
            ap[3 + j] += c->F[nf + 6L * b + j];
        }
    c->applied = sqrt(ap[0] * ap[0] + ap[1] * ap[1] + ap[2] * ap[2] + ap[3] * ap[3] + ap[4] * ap[4] + ap[5] * ap[5]);
}

static int on_freq(void *user, double hz, const double *Xr, const double *Xi, double base)
{
    fctx *c = user;
    const mrb_analysis *a = c->a;
    const mrb_model *m = c->m;
    int k = 0;
    c->nrow = 0;
    c->rows++;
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
    /* the elements: force (and moment) in their axes and the force in global
       axes, on their second end; what those to ground pass to it.  Their
       deflections are relative to the base when it moves. */
    double g[2][3] = {{0, 0, 0}, {0, 0, 0}}, *gr = g[0], *gi = g[1];
    const double *ur = Xr, *ui = Xi;
    if (m->base) {
        double Dr[3], Di[3];
        mrb_base_phasor(m, 2 * M_PI * hz, Dr, Di);
        memcpy(c->xr, Xr, (size_t)c->sys->nfull * sizeof *c->xr);
        memcpy(c->xi, Xi, (size_t)c->sys->nfull * sizeof *c->xi);
        for (int b = 0; b < m->nbody; b++)
            for (int j = 0; j < 3; j++) {
                c->xr[6L * b + j] -= Dr[j];
                c->xi[6L * b + j] -= Di[j];
            }
        ur = c->xr;
        ui = c->xi;
    }
    mrb_travel_check(&c->travel, m, hz, ur, ui);
    for (int e = 0, ne = mrb_element_total(m); e < ne && (c->nelem || c->ground); e++) {
        int i, sel;
        double F[2][3], Mo[2][3], fg[2][3];
        const mrb_element_ops *op = mrb_harmonic_element(m, e, c->elem, c->nelem, hz, ur, ui, &sel, &i, F, Mo, fg, g);
        if (!op || !sel)
            continue;
        for (int j = 0; j < op->ncomp; j++)
            k = amp_phase(c, k, hz, 0, F[0][j], F[1][j]);
        for (int j = 0; j < 3 && mrb_element_has_moment(m, e); j++)
            k = amp_phase(c, k, hz, 0, Mo[0][j], Mo[1][j]);
        for (int j = 0; j < 3; j++)
            k = amp_phase(c, k, hz, 0, fg[0][j], fg[1][j]);
    }
    if (c->ground) {
        if (c->nunb)
            applied_at(c, hz);
        if (c->re && ground_reactions(c, hz, ur, ui, gr, gi))
            return 1;
        double mag = 0;
        for (int j = 0; j < 3; j++) {
            k = amp_phase(c, k, hz, 0, gr[j], gi[j]);
            mag += gr[j] * gr[j] + gi[j] * gi[j];
        }
        mag = sqrt(mag);
        c->row[c->nrow++] = mag / c->a->uscale[MRB_Q_FORCE];
        if (c->ntrans) {
            double tr = c->applied > 0 ? mag / c->applied : 0;
            c->row[c->nrow++] = tr;
        }
    }
    if (c->m->base) {                        /* the transmissibility matrix: each DOF from each base axis */
        (void)base;
        for (int i = 0; i < c->nbody; i++)
            for (int j = 0; j < 6; j++)
                for (int ax = 0; ax < 3; ax++) {
                    long dof = 6L * c->body[i] + j;
                    const double *T = c->tr[ax];
                    double tr = hypot(T[dof], T[c->sys->nfull + dof]);
                    c->row[c->nrow++] = tr;
                }
        for (int i = 0; i < a->npoint; i++)
            for (int ax = 0; ax < 3; ax++) {
                double ur[3], ui[3];
                point_phasor(m, &a->point[i], c->tr[ax], c->tr[ax] + c->sys->nfull, ur, ui);
                for (int j = 0; j < 3; j++) {
                    double tr = hypot(ur[j], ui[j]);
                    c->row[c->nrow++] = tr;
                }
            }
    }
    return mrb_stream_put(&c->o, c->tab, &c->err, hz, c->row, c->col, c->nrow);
}

static int run_frequency(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                         const char *dir, mrb_table *tab, mrb_diag *d)
{
    static const char *const dof[6] = {".x", ".y", ".z", ".alpha", ".beta", ".gamma"};
    static const char *const tick[3] = {"", "'", "''"};
    fctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.a = a;
    c.tab = tab;
    c.travel.harmonic = 1;
    c.body = mrb_select_bodies(m, a->bodies, &c.nbody);
    char name[300];
    int npeak = 0;
    /* what the figures draw: the outputs of each body's x, x', x'', each
       point's x and x'', each element's forces */
    int nplot = c.nbody < 12 ? c.nbody : 12;
    int *bout[3], *pout[2];
    for (int p = 0; p < 3; p++)
        bout[p] = mrb_xmalloc((size_t)(c.nbody + 1) * sizeof *bout[p]);
    for (int p = 0; p < 2; p++)
        pout[p] = mrb_xmalloc((size_t)(a->npoint + 1) * sizeof *pout[p]);
    for (int p = 0; p < 3; p++) {
        for (int i = 0; i < c.nbody; i++)
            bout[p][i] = -1;
        if ((p == 1 && !a->out_velocity) || (p == 2 && !a->out_acceleration))
            continue;
        for (int i = 0; i < c.nbody; i++)
            for (int j = 0; j < 6; j++) {
                if (j == 0)
                    bout[p][i] = npeak;
                snprintf(name, sizeof name, "%s%s", dof[j], tick[p]);
                fpair(&c, m->body[c.body[i]].name, name, (j >= 3 ? MRB_Q_ANGLE : MRB_Q_DISP) + p);
                npeak++;
            }
    }
    for (int i = 0; i < a->npoint; i++)
        for (int p = 0; p < 3; p++) {
            if (p != 1)
                pout[p / 2][i] = -1;
            if ((p == 1 && !a->out_velocity) || (p == 2 && !a->out_acceleration))
                continue;
            for (int j = 0; j < 3; j++) {
                if (j == 0 && p != 1)
                    pout[p / 2][i] = npeak;
                snprintf(name, sizeof name, "%s%s", dof[j], tick[p]);
                fpair(&c, a->point[i].name, name, MRB_Q_DISP + p);
                npeak++;
            }
        }
    const char **pname = mrb_xmalloc((size_t)(a->npoint + 1) * sizeof *pname);
    for (int i = 0; i < a->npoint; i++)
        pname[i] = a->point[i].name;
    /* the elements' forces, and what reaches the ground */
    c.sys = sys;
    int ne = mrb_element_total(m), ground = 0, jground = 0;
    c.elem = mrb_xmalloc((size_t)(ne + 1) * sizeof *c.elem);
    int *mout = mrb_xmalloc((size_t)(ne + 1) * sizeof *mout), *mncomp = mrb_xmalloc((size_t)(ne + 1) * sizeof *mncomp);
    const char **mname = mrb_xmalloc((size_t)(ne + 1) * sizeof *mname);
    static const char *const fl[3] = {".FP", ".FQ", ".FR"}, *const ml[3] = {".MP", ".MQ", ".MR"},
                             *const fgl[3] = {".Fx", ".Fy", ".Fz"};
    for (int k = 0; k < ne; k++) {
        int i, body[2];
        const mrb_element_ops *op = mrb_element_at(m, k, &i);
        op->ends(m, i, body);
        ground |= body[0] == MRB_GROUND;
        if (!a->out_mounts || (a->mounts && !mrb_name_match(a->mounts, op->name(m, i))))
            continue;
        mout[c.nelem] = npeak;
        mncomp[c.nelem] = op->ncomp;
        mname[c.nelem] = op->name(m, i);
        c.elem[c.nelem++] = k;
        for (int j = 0; j < op->ncomp; j++) {
            fpair(&c, op->name(m, i), op->ncomp == 1 ? ".F" : fl[j], MRB_Q_FORCE);
            npeak++;
        }
        for (int j = 0; j < 3 && mrb_element_has_moment(m, k); j++) {
            fpair(&c, op->name(m, i), ml[j], MRB_Q_MOMENT);
            npeak++;
        }
        for (int j = 0; j < 3; j++) {
            fpair(&c, op->name(m, i), fgl[j], MRB_Q_FORCE);
            npeak++;
        }
    }
    for (int k = 0; k < m->njoint; k++)
        jground |= m->joint[k].body[0] == MRB_GROUND;
    c.ground = a->out_mounts && (ground || jground);
    if (c.ground) {
        for (int j = 0; j < 3; j++) {
            fpair(&c, "ground", fgl[j], MRB_Q_FORCE);
            npeak++;
        }
        fcol(&c, "ground", ".|F|", "amplitude", a->uname[MRB_Q_FORCE]);
        /* the force applied: the harmonic loads' force phasors, kept for the
           joints' reactions (the unbalances' are added at each frequency) */
        c.F = mrb_xcalloc(2 * (size_t)sys->nfull + 1, sizeof *c.F);
        c.F0 = mrb_xcalloc(2 * (size_t)sys->nfull + 1, sizeof *c.F0);
        mrb_harmonic_loads(m, c.F0, c.F0 + sys->nfull);
        for (int l = 0; l < m->nload; l++)
            c.nunb += m->load[l].unbalance > 0;
        applied_at(&c, a->f_from > 0 ? a->f_from : a->f_to);
        c.ntrans = (c.applied > 0 || c.nunb) && !m->base;
        if (c.ntrans)
            fcol(&c, "ground", "", "force transmissibility", "1");
        if (jground) {
            for (int k = 0; k < m->nmount; k++)
                if (mrb_mount_varies(&m->mount[k])) {
                    mrb_warning(d, a->loc, "the force to ground leaves out the joints' reactions: mount '%s' "
                                "depends on frequency, and the reactions use the bodies' matrices at its "
                                "reference", m->mount[k].name);
                    jground = 0;
                    break;
                }
            if (jground) {
                c.re = mrb_reactions_new(m, sys, d);
                c.g = mrb_xmalloc(2 * (size_t)sys->nfull * sizeof *c.g);
                c.react = mrb_xmalloc((6 * (size_t)mrb_constraint_count(m) + 1) * sizeof *c.react);
            }
        }
    }
    if (m->base) {
        c.xr = mrb_xmalloc((size_t)sys->nfull * sizeof *c.xr);
        c.xi = mrb_xmalloc((size_t)sys->nfull * sizeof *c.xi);
    }
    int tcol = 0;                            /* gnuplot mrb_column of the first transmissibility */
    if (m->base) {
        tcol = c.ncol + 2;
        static const char *const ax[3] = {"x", "y", "z"};
        for (int i = 0; i < c.nbody; i++)
            for (int j = 0; j < 6; j++)
                for (int k = 0; k < 3; k++) {
                    snprintf(name, sizeof name, "%s/base.%s", dof[j], ax[k]);
                    fcol(&c, m->body[c.body[i]].name, name, "transmissibility", j < 3 ? "1" : "rad/m");
                }
        for (int i = 0; i < a->npoint; i++)
            for (int k = 0; k < 3; k++)
                for (int j = 0; j < 3; j++) {
                    snprintf(name, sizeof name, ".%s/base.%s", ax[j], ax[k]);
                    fcol(&c, a->point[i].name, name, "transmissibility", "1");
                }
        for (int k = 0; k < 3; k++)
            c.tr[k] = mrb_xcalloc(2 * (size_t)sys->nfull, sizeof *c.tr[k]);
    }
    c.row = mrb_xcalloc((size_t)c.ncol + 1, sizeof *c.row);
    c.peak = mrb_xcalloc((size_t)npeak + 1, sizeof *c.peak);
    c.fpeak = mrb_xcalloc((size_t)npeak + 1, sizeof *c.fpeak);
    char *csv = mrb_result_path(dir ? dir : ".", "frequency", a, ".csv");
    int rc = -1;
    if (!mrb_output_fits("frequency", a->npoints + (a->resonances ? (double)sys->n : 0), c.ncol, d, a->loc))
        goto done;
    if (mrb_stream_open(&c.o, tab, csv, "f [Hz]", c.col, c.ncol, d)) {
        rc = MRB_EOUTPUT;
        goto done;
    }
    int frc = mrb_frequency_base(m, sys, a, on_freq, on_base, &c, d);
    if (frc > 0) {                           /* interrupted */
        rc = mrb_stream_partial(&c.o, dir, "frequency", a, "", d);
        goto done;
    }
    if (frc) {
        rc = mrb_stream_fail(&c.o, csv, &c.err, "frequency", "Hz", c.col, d);
        goto done;
    }
    if (mrb_stream_commit(&c.o, tab, d)) {
        rc = MRB_EOUTPUT;
        goto done;
    }
    if (a->nlist)
        fprintf(f, "\nfrequency response at %d frequenc%s from %g to %g Hz (x(t) = Im(X exp(i w t)) for sin(w t + "
                   "phase) loads)\n", a->nlist, a->nlist == 1 ? "y" : "ies", a->f_from, a->f_to);
    else if (c.rows > a->npoints)
        fprintf(f, "\nfrequency response, %g to %g Hz, %d %s points and the %d natural frequenc%s inside (x(t) = "
                   "Im(X exp(i w t)) for sin(w t + phase) loads)\n", a->f_from, a->f_to, a->npoints,
                a->logspace ? "logarithmic" : "linear", c.rows - a->npoints, c.rows - a->npoints == 1 ? "y" : "ies");
    else
        fprintf(f, "\nfrequency response, %g to %g Hz, %d %s points (x(t) = Im(X exp(i w t)) for sin(w t + phase) "
                   "loads)\n", a->f_from, a->f_to, a->npoints, a->logspace ? "logarithmic" : "linear");
    if (m->base)
        fprintf(f, "  the base moves: amplitudes are absolute; the transmissibility BODY.DOF/base.AXIS is |X| when "
                   "the base moves by 1 m along AXIS alone\n");
    mrb_say_selection(f, m, a, c.nbody);
    if (npeak > 0 && npeak <= 60) {
        fprintf(f, "  %-36s %14s %12s\n", "output", "peak amplitude", "at f [Hz]");
        for (int i = 0; i < npeak; i++) {
            char lab[400];
            snprintf(lab, sizeof lab, "%s", c.col[(a->out_complex ? 4 : 2) * i].label);
            char *amp = strstr(lab, " amplitude");
            if (amp)
                memmove(amp, amp + 10, strlen(amp + 10) + 1);
            fprintf(f, "  %-36s %14.6g %12.6g\n", lab, c.peak[i], c.fpeak[i]);
        }
    }
    void *so = mrb_summary_analysis("frequency", a);
    for (int i = 0; so && i < npeak; i++) {
        static const char *const key[2] = {"peak", "f"};
        double val[2] = {c.peak[i], c.fpeak[i]};
        mrb_summary_row(so, "peaks", c.col[(a->out_complex ? 4 : 2) * i].label, NULL, 2, key, val);
    }
    mrb_travel_report(f, &c.travel, m);
    mrb_travel_warn(&c.travel, m, "analysis frequency", a->loc, d);
    rc = 0;
    if (dir && (c.nbody > 0 || a->npoint > 0 || c.nelem > 0)) {
        char *script = mrb_result_name("frequency", a, ".gp");
        mrb_fplot t = {.w = a->out_complex ? 4 : 2, .nbody = nplot, .body = c.body,
                       .out = {bout[0], bout[1], bout[2]}, .npoint = a->npoint < 8 ? a->npoint : 8, .pname = pname,
                       .pout = {pout[0], pout[1]}, .nmount = c.nelem < 12 ? c.nelem : 12, .mname = mname,
                       .mout = mout, .mncomp = mncomp, .peak = c.peak, .tcol = tcol};
        rc = mrb_draw_script(f, dir, script, mrb_plot_frequency(dir, strrchr(csv, '/') + 1, script, m, a, &t, d), d);
        free(script);
    }
done:
    for (int p = 0; p < 3; p++)
        free(bout[p]);
    free(pout[0]);
    free(pout[1]);
    free(pname);
    free(mout);
    free(mncomp);
    free(mname);
    free(csv);
    free(c.body);
    free(c.col);
    free(c.peak);
    free(c.fpeak);
    free(c.row);
    free(c.elem);
    free(c.g);
    free(c.F);
    free(c.F0);
    free(c.qty);
    free(c.react);
    free(c.xr);
    free(c.xi);
    for (int k = 0; k < 3; k++)
        free(c.tr[k]);
    free(c.travel.beyond);
    free(c.travel.peak);
    free(c.travel.with);
    mrb_reactions_free(&c.re);
    return rc;
}

int mrb_run_frequency(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                      const char *dir, mrb_diag *d)
{
    return mrb_run_case(run_frequency, f, m, sys, a, dir, NULL, d);
}

int mrb_frequency_table(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_table *tab,
                        mrb_diag *d)
{
    return mrb_run_case(run_frequency, f, m, sys, a, NULL, tab, d);
}
