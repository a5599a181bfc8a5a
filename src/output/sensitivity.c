/* sensitivity.c -- the sensitivity analysis: the model read again at p +- h
 * of each parameter (a let), the derivatives of its natural frequencies
 * (analytic, solve/sensitivity.c), of its kinetic-energy shares and of its
 * static deflection (central differences) assembled into
 * mrb_sensitivity_result, and written as tables, sensitivity.csv,
 * sensitivity_energy.csv and sensitivity_static.csv. */
#include "config.h"
#include "mrb.h"
#include "base/sparse.h"
#include "base/util.h"
#include "output/out.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void mrb_sensitivity_free(mrb_sensitivity_result *r)
{
    free(r->param);
    free(r->step);
    free(r->freq);
    free(r->cluster);
    free(r->dfreq);
    free(r->energy);
    free(r->denergy);
    free(r->q);
    free(r->dq);
    memset(r, 0, sizeof *r);
}

/* The model at one value of a parameter: read, assembled, its modes and
 * its static deflection (q NULL when the supports leave it free). */
typedef struct point {
    mrb_model *m;
    mrb_system sys;
    mrb_modal modes;
    double *q;
} point;

static void point_free(point *p)
{
    mrb_modal_free(&p->modes);
    mrb_system_free(&p->sys);
    mrb_model_free(&p->m);
    free(p->q);
    p->q = NULL;
}

/* The first error of sd, for a message of d: its line without the file's
 * place, at most 300 characters. */
static void first_error(const mrb_diag *sd, char *buf, size_t len)
{
    const char *t = mrb_diag_text(sd), *e = strstr(t, "error: ");
    const char *s = e ? e + 7 : "the model could not be read";
    size_t n = strcspn(s, "\n");
    snprintf(buf, len, "%.*s", (int)(n < 300 ? n : 300), s);
}

/* Solve m (owned by p from here) at one point: modes (nsolve, 0 all) and,
 * when stat, the static deflection of a's load case. */
static int solve_point(point *p, const mrb_analysis *a, int nsolve, int stat, mrb_diag *d)
{
    if (mrb_assemble(p->m, &p->sys, d) || mrb_modal_solve(&p->sys, nsolve, &p->modes, d))
        return -1;
    if (!stat)
        return 0;
    p->q = mrb_xcalloc((size_t)p->sys.nfull + 1, sizeof *p->q);
    mrb_model cv;
    int rc = mrb_static(mrb_model_case(p->m, a, &cv), &p->sys, a ? a->time : 0, p->q, d);
    mrb_model_case_free(&cv);
    return rc;
}

/* The model read again with let l at x, and solved; errors, which the
 * model's own reading did not have, said once in d: as an error, or as a
 * warning that l is left out when quiet (a let the analysis chose by
 * default, such as a count of a loop, which takes no fraction). */
static int perturbed(const mrb_model *m, const mrb_let *l, double x, const char *side, const mrb_analysis *a,
                     int nsolve, int stat, int quiet, point *p, mrb_diag *d)
{
    mrb_diag *sd = mrb_diag_new(NULL);
    for (int i = 0; i < MRB_NLIMITS; i++)
        mrb_diag_set_limit(sd, i, mrb_diag_limit(d, i));
    mrb_define def = {.name = l->name, .si = 1, .x = x};
    memset(p, 0, sizeof *p);
    p->m = mrb_model_reread(m, &def, 1, sd);
    int rc = p->m ? solve_point(p, a, nsolve, stat, sd) : -1;
    if (rc || mrb_diag_errors(sd)) {
        char msg[400];
        first_error(sd, msg, sizeof msg);
        if (quiet)
            mrb_warning(d, l->loc, "sensitivity: '%s' is left out: at p %s h = %.10g %s the model fails: %s", l->name,
                        side, x, l->unit, msg);
        else
            mrb_error(d, l->loc, "sensitivity: with %s at p %s h = %.10g %s the model fails: %s", l->name, side, x,
                      l->unit, msg);
        rc = -1;
    }
    mrb_diag_free(&sd);
    return rc;
}

/* Which lets of m the patterns select (each must select one): indices into
 * m->let in *idx, their count returned, -1 after an error. */
static int select_params(const mrb_model *m, const mrb_analysis *a, const char *const *params, int nparams, int **idx,
                         mrb_diag *d)
{
    const char *one = a && a->params ? a->params : NULL;
    const char *const *pat = nparams > 0 ? params : one ? &one : NULL;
    int np = nparams > 0 ? nparams : one ? 1 : 0;
    mrb_loc loc = nparams > 0 || !a ? mrb_noloc : a->params_loc;
    if (!m->nlet) {
        mrb_error(d, a ? a->loc : mrb_noloc, "sensitivity: the model has no parameter (a 'let' of a number)");
        return -1;
    }
    for (int i = 0; i < np; i++) {
        const char *p = pat[i];
        char w[256];
        while (mrb_next_word(&p, w, sizeof w) > 0) {
            int found = 0;
            for (int j = 0; !found && j < m->nlet; j++)
                found = mrb_name_match(w, m->let[j].name);
            if (!found) {
                mrb_error(d, loc, "sensitivity: \"%s\" matches no 'let' of a number of the model", w);
                return -1;
            }
        }
    }
    *idx = mrb_xmalloc((size_t)m->nlet * sizeof **idx);
    int n = 0;
    for (int j = 0; j < m->nlet; j++) {
        int sel = !pat;
        for (int i = 0; !sel && i < np; i++)
            sel = mrb_name_match(pat[i], m->let[j].name);
        if (sel)
            (*idx)[n++] = j;
    }
    return n;
}

int mrb_sensitivity(const mrb_model *m, const mrb_analysis *a, const char *const *params, int nparams,
                    mrb_sensitivity_result *r, mrb_diag *d)
{
    memset(r, 0, sizeof *r);
    int *idx = NULL;
    int np = select_params(m, a, params, nparams, &idx, d);
    if (np < 0)
        return -1;
    point p0 = {0};
    p0.m = (mrb_model *)m;                   /* borrowed: not freed with p0 */
    if (mrb_assemble(m, &p0.sys, d)) {
        free(idx);
        return -1;
    }
    long n = p0.sys.n, nf = p0.sys.nfull;
    int want = a && a->nmodes > 0 ? a->nmodes : 0;
    /* a few modes beyond those reported, so that a cluster at the last one is whole */
    int nsolve = want > 0 && want + 4 < n ? want + 4 : want > 0 ? (int)n : 0;
    if (mrb_modal_solve(&p0.sys, nsolve, &p0.modes, d)) {
        mrb_system_free(&p0.sys);
        free(idx);
        return -1;
    }
    int stat = p0.modes.nrigid == 0;
    if (stat) {
        p0.q = mrb_xcalloc((size_t)nf + 1, sizeof *p0.q);
        mrb_model cv;
        stat = !mrb_static(mrb_model_case(m, a, &cv), &p0.sys, a ? a->time : 0, p0.q, d);
        mrb_model_case_free(&cv);
        if (!stat) {
            mrb_modal_free(&p0.modes);
            mrb_system_free(&p0.sys);
            free(p0.q);
            free(idx);
            return -1;
        }
    }
    int nm = want > 0 && want < p0.modes.nmodes ? want : p0.modes.nmodes, ns = p0.modes.nmodes;
    r->nparam = np;
    r->param = idx;
    r->step = mrb_xcalloc((size_t)np + 1, sizeof *r->step);
    r->nmodes = nm;
    r->nrigid = p0.modes.nrigid < nm ? p0.modes.nrigid : nm;
    r->n = nf;
    r->freq = mrb_xmalloc((size_t)nm * sizeof *r->freq + 1);
    memcpy(r->freq, p0.modes.freq, (size_t)nm * sizeof *r->freq);
    r->energy = mrb_xmalloc((size_t)nm * (size_t)nf * sizeof *r->energy + 1);
    memcpy(r->energy, p0.modes.energy, (size_t)nm * (size_t)nf * sizeof *r->energy);
    r->cluster = mrb_xcalloc((size_t)ns + 1, sizeof *r->cluster);
    r->dfreq = mrb_xcalloc((size_t)np * (size_t)nm + 1, sizeof *r->dfreq);
    if ((double)np * nm * nf <= MRB_SENS_ENERGY_MAX)
        r->denergy = mrb_xcalloc((size_t)np * (size_t)nm * (size_t)nf + 1, sizeof *r->denergy);
    r->has_static = stat;
    if (stat) {
        r->q = p0.q;
        p0.q = NULL;
        r->dq = mrb_xcalloc((size_t)np * (size_t)nf + 1, sizeof *r->dq);
    }
    double *dlam = mrb_xmalloc((size_t)ns * sizeof *dlam + 1), *work = mrb_xmalloc((size_t)nf * sizeof *work);
    const struct cholmod_sparse_struct *Mf = mrb_system_full(&p0.sys, 'M');
    int rc = 0, chosen = nparams <= 0 && !(a && a->params), o = 0;
    for (int j = 0; j < np && !rc; j++) {
        const mrb_let *l = &m->let[idx[j]];
        double h = l->value != 0 ? MRB_SENS_STEP * fabs(l->value) : MRB_SENS_STEP;
        point pp, pm;
        rc = perturbed(m, l, l->value + h, "+", a, nsolve, stat, chosen, &pp, d);
        if (!rc)
            rc = perturbed(m, l, l->value - h, "-", a, nsolve, stat, chosen, &pm, d);
        else
            memset(&pm, 0, sizeof pm);
        if (rc && chosen) {                  /* left out, with a warning */
            point_free(&pp);
            point_free(&pm);
            rc = 0;
            continue;
        }
        if (!rc && (pp.modes.nmodes != ns || pm.modes.nmodes != ns)) {
            mrb_error(d, l->loc, "sensitivity: a step of %s changes the number of modes", l->name);
            rc = -1;
        }
        if (!rc)
            rc = mrb_eigen_derivatives(&p0.sys, &p0.modes, &pp.sys, &pm.sys, h, dlam, r->cluster, d);
        /* the results of parameter j go to slot o: the ones left out leave none */
        r->param[o] = idx[j];
        r->step[o] = h;
        for (int k = 0; !rc && k < nm; k++) {
            double f = r->freq[k];
            /* a change over the steps below roundoff is none */
            int moves = fabs(2 * h * dlam[k]) > MRB_SENS_ROUNDOFF * p0.modes.lambda[k];
            r->dfreq[(size_t)o * (size_t)nm + (size_t)k] = f > 0 && r->cluster[k] && moves ? dlam[k] / (8 * M_PI * M_PI * f)
                                                                                          : 0;
            if (!r->denergy)
                continue;
            double *de = r->denergy + ((size_t)o * (size_t)nm + (size_t)k) * (size_t)nf;
            const double *phi0 = p0.modes.phi + (size_t)k * (size_t)nf;
            /* the same mode at p +- h: its shape overlaps the one at p */
            mrb_sym_mult(Mf, phi0, work);
            double op = 0, om = 0;
            for (long i = 0; i < nf; i++) {
                op += work[i] * pp.modes.phi[(size_t)k * (size_t)nf + (size_t)i];
                om += work[i] * pm.modes.phi[(size_t)k * (size_t)nf + (size_t)i];
            }
            int defined = r->cluster[k] == 1 && fabs(op) > 0.9 && fabs(om) > 0.9;
            for (long i = 0; i < nf; i++) {
                double de2 = pp.modes.energy[(size_t)k * (size_t)nf + (size_t)i] -
                             pm.modes.energy[(size_t)k * (size_t)nf + (size_t)i];
                de[i] = !defined ? NAN : fabs(de2) > MRB_SENS_SHARE_ROUNDOFF ? de2 / (2 * h) : 0;
            }
        }
        double qtop = 0;                     /* the largest |q|, m or rad */
        for (long i = 0; !rc && stat && i < nf; i++)
            qtop = fmax(qtop, fabs(r->q[i]));
        for (long i = 0; !rc && stat && i < nf; i++) {
            double dq2 = pp.q[i] - pm.q[i];
            r->dq[(size_t)o * (size_t)nf + (size_t)i] = fabs(dq2) > MRB_SENS_ROUNDOFF * qtop ? dq2 / (2 * h) : 0;
        }
        point_free(&pp);
        point_free(&pm);
        o++;
    }
    r->nparam = o;
    free(dlam);
    free(work);
    mrb_modal_free(&p0.modes);
    mrb_system_free(&p0.sys);
    if (rc) {
        mrb_sensitivity_free(r);
        return -1;
    }
    return 0;
}

/* "Hz/(N/m)": what per an SI unit of a parameter, in brackets when the unit
 * is compound; what alone for a dimensionless one. */
static const char *per_unit(const char *what, const char *unit, char *buf, size_t len)
{
    if (!strcmp(unit, "1"))
        snprintf(buf, len, "%s", what);
    else
        snprintf(buf, len, strpbrk(unit, "/*^") ? "%s/(%s)" : "%s/%s", what, unit);
    return buf;
}

/* The coordinate with the largest kinetic-energy share of mode k. */
static long dominant(const mrb_sensitivity_result *r, int k)
{
    const double *e = r->energy + (size_t)k * (size_t)r->n;
    long best = 0;
    for (long i = 1; i < r->n; i++)
        if (e[i] > e[best])
            best = i;
    return best;
}

static void print_frequencies(FILE *f, const mrb_model *m, const mrb_sensitivity_result *r, int j)
{
    const mrb_let *l = &m->let[r->param[j]];
    char u1[80], u2[80], lab[300];
    int nm = r->nmodes, repeated = 0;
    fprintf(f, "\nsensitivity of the natural frequencies to %s = %.6g %s\n", l->name, l->value, l->unit);
    char head[100];
    snprintf(head, sizeof head, "%s]", per_unit("df/dp [Hz", l->unit, u1, sizeof u1));
    fprintf(f, "  %4s %14s %17s %10s   %-24s %14s\n", "mode", "f [Hz]", head, "p/f df/dp", "largest energy share",
            "d(share)/dp");
    for (int k = 0; k < nm; k++) {
        double df = r->dfreq[(size_t)j * (size_t)nm + (size_t)k], fk = r->freq[k];
        long i = dominant(r, k);
        char share[340];
        snprintf(share, sizeof share, "%5.1f %% %s", r->energy[(size_t)k * (size_t)r->n + (size_t)i],
                 mrb_dof_label(m, i, lab, sizeof lab));
        double ds = r->denergy ? r->denergy[((size_t)j * (size_t)nm + (size_t)k) * (size_t)r->n + (size_t)i] : NAN;
        if (!r->cluster[k]) {
            fprintf(f, "  %4d %14.6g %17s %10s   %-24s %14s\n", k + 1, fk, "0 (rigid)", "-", "-", "-");
            continue;
        }
        repeated |= r->cluster[k] > 1;
        char dss[40];
        if (isnan(ds))
            snprintf(dss, sizeof dss, "-");
        else
            snprintf(dss, sizeof dss, "%.6g", mrb_nz(ds));
        fprintf(f, "  %4d %14.6g %17.6g %10.4g%s  %-24s %14s\n", k + 1, fk, mrb_nz(df), mrb_nz(l->value / fk * df),
                r->cluster[k] > 1 ? "*" : " ", share, dss);
    }
    fprintf(f, "  (d(share)/dp in %s; relative p/f df/dp: 0.5 means 1 %% more p gives 0.5 %% more f)\n",
            per_unit("%", l->unit, u2, sizeof u2));
    if (repeated)
        fprintf(f, "  * a repeated frequency: the derivatives of its cluster are the eigenvalues of "
                   "Phi' (dK - w^2 dM) Phi over it, increasing, as p increases\n");
}

static void print_static(FILE *f, const mrb_model *m, const mrb_sensitivity_result *r)
{
    char lab[300];
    if (!r->has_static) {
        fprintf(f, "\n(no static deflection: the supports leave %d rigid-body motion%s)\n", r->nrigid,
                r->nrigid == 1 ? "" : "s");
        return;
    }
    if (r->n > 36) {
        fprintf(f, "\n(the derivatives of the static deflection of all %ld DOFs are in sensitivity_static.csv)\n",
                r->n);
        return;
    }
    fprintf(f, "\nsensitivity of the static deflection (q in m or rad; dq/dp in m or rad per SI unit of p)\n");
    for (int j0 = 0; j0 < r->nparam; j0 += 4) {
        int j1 = j0 + 4 < r->nparam ? j0 + 4 : r->nparam;
        fprintf(f, "  %-18s %5s %13s", "DOF", "unit", "q");
        for (int j = j0; j < j1; j++) {
            const mrb_let *l = &m->let[r->param[j]];
            char what[300];
            snprintf(what, sizeof what, "dq/d%s", l->name);
            fprintf(f, " %18s", what);
        }
        fprintf(f, "\n");
        for (long i = 0; i < r->n; i++) {
            fprintf(f, "  %-18s %5s %13.6g", mrb_dof_label(m, i, lab, sizeof lab), i % 6 < 3 ? "m" : "rad",
                    mrb_nz(r->q[i]));
            for (int j = j0; j < j1; j++)
                fprintf(f, " %18.6g", mrb_nz(r->dq[(size_t)j * (size_t)r->n + (size_t)i]));
            fprintf(f, "\n");
        }
    }
}

/* sensitivity.csv: a row a mode; per parameter its df/dp, p/f df/dp and
 * the derivative of the dominant share. */
static int write_csv(const mrb_model *m, const mrb_analysis *a, const mrb_sensitivity_result *r, const char *dir,
                     mrb_diag *d)
{
    char *path = mrb_result_path(dir, "sensitivity", a, ".csv"), u[400], lab[300];
    mrb_out o;
    int rc = mrb_out_open(&o, path, d), nm = r->nmodes;
    free(path);
    if (rc)
        return rc;
    fprintf(o.f, "mode,f [Hz],rigid,repeated,dominant,share [%%]");
    for (int j = 0; j < r->nparam; j++) {
        const mrb_let *l = &m->let[r->param[j]];
        char what[300];
        snprintf(what, sizeof what, "df/d%s [Hz", l->name);
        fputc(',', o.f);
        mrb_csv_field(o.f, per_unit(what, l->unit, u, sizeof u));
        fputs("]", o.f);
        snprintf(what, sizeof what, "%s/f df/d%s", l->name, l->name);
        fputc(',', o.f);
        mrb_csv_field(o.f, what);
        snprintf(what, sizeof what, "d(share)/d%s [%%", l->name);
        fputc(',', o.f);
        mrb_csv_field(o.f, per_unit(what, l->unit, u, sizeof u));
        fputs("]", o.f);
    }
    fputc('\n', o.f);
    for (int k = 0; k < nm; k++) {
        long i = dominant(r, k);
        fprintf(o.f, "%d,%.12g,%d,%d,", k + 1, r->freq[k], !r->cluster[k], r->cluster[k] > 1 ? r->cluster[k] : 0);
        mrb_csv_field(o.f, mrb_dof_label(m, i, lab, sizeof lab));
        fprintf(o.f, ",%.10g", r->energy[(size_t)k * (size_t)r->n + (size_t)i]);
        for (int j = 0; j < r->nparam; j++) {
            double df = r->dfreq[(size_t)j * (size_t)nm + (size_t)k], p = m->let[r->param[j]].value;
            double ds = r->denergy ? r->denergy[((size_t)j * (size_t)nm + (size_t)k) * (size_t)r->n + (size_t)i] : NAN;
            fprintf(o.f, ",%.10g,%.10g,%.10g", mrb_nz(df), r->freq[k] > 0 ? mrb_nz(p / r->freq[k] * df) : 0.0,
                    mrb_nz(ds));
        }
        fputc('\n', o.f);
    }
    return mrb_out_commit(&o, d);
}

/* sensitivity_energy.csv (a row a mode and DOF) or sensitivity_static.csv
 * (a row a DOF): the value, then its derivative by each parameter. */
static int write_table(const mrb_model *m, const mrb_analysis *a, const mrb_sensitivity_result *r, int stat,
                       const char *dir, mrb_diag *d)
{
    char *path = mrb_result_path(dir, stat ? "sensitivity_static" : "sensitivity_energy", a, ".csv");
    char u[400], lab[300];
    mrb_out o;
    int rc = mrb_out_open(&o, path, d), nm = r->nmodes;
    free(path);
    if (rc)
        return rc;
    fprintf(o.f, stat ? "dof,unit,q" : "mode,dof,share [%%]");
    for (int j = 0; j < r->nparam; j++) {
        const mrb_let *l = &m->let[r->param[j]];
        char what[300];
        snprintf(what, sizeof what, stat ? "dq/d%s [unit" : "d(share)/d%s [%%", l->name);
        fputc(',', o.f);
        mrb_csv_field(o.f, per_unit(what, l->unit, u, sizeof u));
        fputs("]", o.f);
    }
    fputc('\n', o.f);
    for (int k = 0; k < (stat ? 1 : nm); k++)
        for (long i = 0; i < r->n; i++) {
            if (!stat)
                fprintf(o.f, "%d,", k + 1);
            mrb_csv_field(o.f, mrb_dof_label(m, i, lab, sizeof lab));
            if (stat)
                fprintf(o.f, ",%s,%.12g", i % 6 < 3 ? "m" : "rad", mrb_nz(r->q[i]));
            else
                fprintf(o.f, ",%.10g", mrb_nz(r->energy[(size_t)k * (size_t)r->n + (size_t)i]));
            for (int j = 0; j < r->nparam; j++)
                fprintf(o.f, ",%.10g", stat ? mrb_nz(r->dq[(size_t)j * (size_t)r->n + (size_t)i])
                                             : mrb_nz(r->denergy[((size_t)j * (size_t)nm + (size_t)k) * (size_t)r->n +
                                                                 (size_t)i]));
            fputc('\n', o.f);
        }
    return mrb_out_commit(&o, d);
}

int mrb_write_sensitivity(FILE *f, const mrb_model *m, const mrb_analysis *a, const mrb_sensitivity_result *r,
                          const char *dir, mrb_diag *d)
{
    fprintf(f, "\nsensitivity to %d parameter%s (frequencies: phi' (dK - w^2 dM) phi / (4 pi w), dK and dM central "
               "differences;\n  energy shares and static deflection: central differences of the analyses; step "
               "h = %g |p|, or %g when p = 0)\n", r->nparam, r->nparam == 1 ? "" : "s", MRB_SENS_STEP, MRB_SENS_STEP);
    fprintf(f, "  %-16s %14s %-10s %12s\n", "parameter", "value", "unit", "step h");
    for (int j = 0; j < r->nparam; j++) {
        const mrb_let *l = &m->let[r->param[j]];
        fprintf(f, "  %-16s %14.8g %-10s %12.4g\n", l->name, mrb_nz(l->value), l->unit, r->step[j]);
    }
    for (int j = 0; j < r->nparam; j++)
        print_frequencies(f, m, r, j);
    print_static(f, m, r);
    if (!r->denergy)
        fprintf(f, "(no sensitivity_energy.csv: %d parameters x %d modes x %ld DOFs are more than %ld numbers)\n",
                r->nparam, r->nmodes, r->n, MRB_SENS_ENERGY_MAX);
    if (!dir)
        return 0;
    int rc = write_csv(m, a, r, dir, d);
    if (!rc && r->denergy)
        rc = write_table(m, a, r, 0, dir, d);
    if (!rc && r->has_static)
        rc = write_table(m, a, r, 1, dir, d);
    return rc ? MRB_EOUTPUT : 0;
}

int mrb_run_sensitivity(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, const char *dir,
                        mrb_diag *d)
{
    (void)sys;                               /* each point assembles its own */
    mrb_warn_tables(m, "analysis sensitivity", a ? a->loc : mrb_noloc, d);
    mrb_sensitivity_result r;
    if (mrb_sensitivity(m, a, NULL, 0, &r, d))
        return -1;
    int rc = mrb_write_sensitivity(f, m, a, &r, dir, d);
    void *so = mrb_summary_analysis("sensitivity", a);
    for (int j = 0; so && j < r.nparam; j++) {
        const mrb_let *l = &m->let[r.param[j]];
        char u[400];
        per_unit("Hz", l->unit, u, sizeof u);
        for (int k = 0; k < r.nmodes; k++) {
            static const char *const key[4] = {"mode", "f", "df", "relative"};
            double df = r.dfreq[(size_t)j * (size_t)r.nmodes + (size_t)k];
            double val[4] = {k + 1, r.freq[k], df, r.freq[k] > 0 ? l->value / r.freq[k] * df : 0};
            mrb_summary_row(so, "frequencies", l->name, u, 4, key, val);
        }
    }
    mrb_sensitivity_free(&r);
    return rc;
}
