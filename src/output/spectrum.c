/* spectrum.c -- the response spectrum analysis: the peak response of the
 * model to a design shock spectrum S_d(f) along each base axis d, by modal
 * combination (mrb_spectrum), and as a user sees it: each
 * mode's participation and effective mass along the excited axes (with the
 * share the kept modes carry), the combined peaks of the outputs in SI and
 * in gn or mm where that reads better, the mounts' deflections against
 * their travel; spectrum_modes.csv and spectrum.csv. */
#include "config.h"
#include "mrb.h"
#include "base/sparse.h"
#include "base/util.h"
#include "element/element.h"
#include "model/model.h"
#include "output/out.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void add_out(mrb_spectrum_result *r, int kind, const char *name, const char *what, const char *unit)
{
    mrb_outcol_add(&r->ncol, &r->label, &r->unit, &r->kind, &r->mount, &r->axis, kind, name, what, unit);
}

void mrb_spectrum_free(mrb_spectrum_result *r)
{
    mrb_outcol_free(r->ncol, r->label, r->unit, r->kind, r->mount, r->axis);
    free(r->peak);
    free(r->freq);
    free(r->zeta);
    free(r->gamma);
    free(r->meff);
    memset(r, 0, sizeof *r);
}

/* The outputs of mode shape u (nfull, a peak relative displacement) into
 * o[0..ncol): displacements and pseudo-accelerations w2 u of the bodies
 * and points, mounts' forces and deflections. */
static void outputs_of(const mrb_model *m, const mrb_analysis *a, const int *body, int nbody, const int *elem,
                       int nelem, const double *u, double w2, double *o)
{
    int k = 0;
    for (int i = 0; i < nbody; i++)
        for (int j = 0; j < 6; j++)
            o[k++] = u[6L * body[i] + j];
    for (int i = 0; i < nbody; i++)
        for (int j = 0; j < 6; j++)
            o[k++] = w2 * u[6L * body[i] + j];
    for (int p = 0; p < a->npoint; p++) {
        double r[3], v[3];
        for (int j = 0; j < 3; j++)
            r[j] = a->point[p].p[j] - m->body[a->point[p].body].c[j];
        mrb_point_motion(u + 6L * a->point[p].body, r, v);
        for (int j = 0; j < 3; j++)
            o[k++] = v[j];
        for (int j = 0; j < 3; j++)
            o[k++] = w2 * v[j];
    }
    for (int e = 0; e < nelem; e++) {
        int i;
        const mrb_element_ops *op = mrb_element_at(m, elem[e], &i);
        double defl[3], force[3];
        op->response(m, i, u, NULL, 0, defl, force);
        for (int j = 0; j < op->ncomp; j++)
            o[k++] = force[j];
        for (int j = 0; j < op->ncomp; j++)
            o[k++] = defl[j];
    }
}

int mrb_spectrum(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_spectrum_result *r,
                 mrb_diag *d)
{
    static const char *const dof[6] = {".x", ".y", ".z", ".alpha", ".beta", ".gamma"};
    static const char *const acc[6] = {".x''", ".y''", ".z''", ".alpha''", ".beta''", ".gamma''"};
    static const char *const fl[3] = {".FP", ".FQ", ".FR"}, *const dl[3] = {".dP", ".dQ", ".dR"};
    memset(r, 0, sizeof *r);
    r->combine = a->combine;
    mrb_modal md;
    memset(&md, 0, sizeof md);
    int want = a->nmodes > 0 ? a->nmodes : sys->n <= MRB_DENSE_LIMIT ? 0 : 50;
    if (mrb_modal_solve(sys, want, &md, d))
        return -1;
    long nf = sys->nfull;
    int nb, *body = mrb_select_bodies(m, a->bodies, &nb);
    int ne = mrb_element_total(m), nel = 0, *elem = mrb_xmalloc((size_t)(ne + 1) * sizeof *elem);
    for (int i = 0; i < nb; i++)
        for (int j = 0; j < 6; j++)
            add_out(r, 0, m->body[body[i]].name, dof[j], j < 3 ? "m" : "rad");
    for (int i = 0; i < nb; i++)
        for (int j = 0; j < 6; j++)
            add_out(r, 1, m->body[body[i]].name, acc[j], j < 3 ? "m/s^2" : "rad/s^2");
    for (int p = 0; p < a->npoint; p++) {
        for (int j = 0; j < 3; j++)
            add_out(r, 0, a->point[p].name, dof[j], "m");
        for (int j = 0; j < 3; j++)
            add_out(r, 1, a->point[p].name, acc[j], "m/s^2");
    }
    for (int k = 0; a->out_mounts && k < ne; k++) {
        int i;
        const mrb_element_ops *op = mrb_element_at(m, k, &i);
        if (a->mounts && !mrb_name_match(a->mounts, op->name(m, i)))
            continue;
        elem[nel++] = k;
        for (int j = 0; j < op->ncomp; j++)
            add_out(r, 2, op->name(m, i), op->ncomp == 1 ? ".F" : fl[j], "N");
        for (int j = 0; j < op->ncomp; j++) {
            add_out(r, 3, op->name(m, i), op->ncomp == 1 ? ".d" : dl[j], "m");
            if (op == &mrb_mount_ops) {
                r->mount[r->ncol - 1] = i;
                r->axis[r->ncol - 1] = j;
            }
        }
    }
    int nm = md.nmodes, nc = r->ncol;
    r->nmodes = nm;
    r->freq = mrb_xcalloc((size_t)nm + 1, sizeof *r->freq);
    r->zeta = mrb_xcalloc((size_t)nm + 1, sizeof *r->zeta);
    r->gamma = mrb_xcalloc(3 * (size_t)nm + 1, sizeof *r->gamma);
    r->meff = mrb_xcalloc(3 * (size_t)nm + 1, sizeof *r->meff);
    r->peak = mrb_xcalloc((size_t)nc + 1, sizeof *r->peak);
    for (int b = 0; b < m->nbody; b++)
        for (int j = 0; j < 3; j++)
            r->mtotal[j] += m->body[b].mass;
    double *Mphi = mrb_xmalloc((size_t)nf * sizeof *Mphi), *t = mrb_xmalloc((size_t)nf * sizeof *t);
    double *u = mrb_xmalloc((size_t)nf * sizeof *u);
    double *resp = mrb_xcalloc((size_t)nm * (size_t)nc + 1, sizeof *resp);
    double *sum = mrb_xcalloc((size_t)nc + 1, sizeof *sum), *comb = mrb_xcalloc((size_t)nc + 1, sizeof *comb);
    const cholmod_sparse *M = mrb_system_full(sys, 'M'), *C = mrb_system_full(sys, 'C'), *Kl = mrb_system_full(sys, 'L');
    /* each mode's damping and participation */
    for (int j = 0; j < nm; j++) {
        const double *phi = md.phi + (size_t)j * (size_t)nf;
        r->freq[j] = md.freq[j];
        mrb_sym_mult(M, phi, Mphi);
        for (int dd = 0; dd < 3; dd++) {
            double g = 0;
            for (int b = 0; b < m->nbody; b++)
                g += Mphi[6L * b + dd];
            r->gamma[3L * j + dd] = g;
            r->meff[3L * j + dd] = g * g;
        }
        double z = a->zeta;
        if (!(z > 0) && md.lambda[j] > 0) {
            double c = 0, l = 0;
            if (C) {
                mrb_sym_mult(C, phi, t);
                for (long i = 0; i < nf; i++)
                    c += phi[i] * t[i];
            }
            if (Kl) {
                mrb_sym_mult(Kl, phi, t);
                for (long i = 0; i < nf; i++)
                    l += phi[i] * t[i];
            }
            double w = sqrt(md.lambda[j]);
            z = c / (2 * w) + l / (2 * md.lambda[j]);
        }
        r->zeta[j] = z;
    }
    r->nrigid = md.nrigid;
    /* each direction: the modes' responses, combined over the modes */
    for (int k = 0; k < a->nrin; k++) {
        int dd = a->rin[k].axis;
        for (int j = 0; j < nm; j++) {
            double *o = resp + (size_t)j * (size_t)nc;
            if (!(md.lambda[j] > 0)) {         /* a rigid-body mode has no spectral response */
                memset(o, 0, (size_t)nc * sizeof *o);
                continue;
            }
            double w2 = md.lambda[j], sa = mrb_loglog(a->rin[k].f, a->rin[k].s, a->rin[k].n, md.freq[j]), c = r->gamma[3L * j + dd] * sa / w2;
            const double *phi = md.phi + (size_t)j * (size_t)nf;
            for (long i = 0; i < nf; i++)
                u[i] = c * phi[i];
            outputs_of(m, a, body, nb, elem, nel, u, w2, o);
        }
        mrb_modal_combine(resp, nm, nc, md.lambda, r->zeta, a->combine, comb);
        for (int o = 0; o < nc; o++)
            sum[o] += comb[o] * comb[o];         /* the directions by SRSS */
    }
    for (int o = 0; o < nc; o++)
        r->peak[o] = sqrt(sum[o]);
    free(Mphi);
    free(t);
    free(u);
    free(resp);
    free(sum);
    free(comb);
    free(body);
    free(elem);
    mrb_modal_free(&md);
    return 0;
}

int mrb_run_spectrum(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, const char *dir,
                     mrb_diag *d)
{
    static const char *const how[3] = {"SRSS", "CQC", "absolute sum"};
    static const char *const ax[3] = {"x", "y", "z"};
    mrb_spectrum_result r;
    if (mrb_spectrum(m, sys, a, &r, d))
        return -1;
    int excited[3] = {0, 0, 0};
    for (int k = 0; k < a->nrin; k++)
        excited[a->rin[k].axis] = 1;
    fprintf(f, "\nresponse spectrum analysis: %d mode%s, combined by %s%s, the directions by SRSS\n", r.nmodes,
            r.nmodes == 1 ? "" : "s", how[r.combine],
            r.combine == MRB_COMBINE_CQC ? (a->zeta > 0 ? " (every mode's damping as given)" : " (each mode's own "
                                                                                               "damping)")
                                         : "");
    if (r.nrigid)
        fprintf(f, "  %d rigid-body mode%s: no spectral response\n", r.nrigid, r.nrigid == 1 ? "" : "s");
    fprintf(f, "  %4s %12s %8s", "mode", "f [Hz]", "zeta");
    for (int j = 0; j < 3; j++)
        if (excited[j]) {
            char g[16], me[24], sm[24];
            snprintf(g, sizeof g, "Gamma %s", ax[j]);
            snprintf(me, sizeof me, "m_eff %s [kg]", ax[j]);
            snprintf(sm, sizeof sm, "sum %s [%%]", ax[j]);
            fprintf(f, " %12s %14s %10s", g, me, sm);
        }
    fputc('\n', f);
    double cum[3] = {0, 0, 0};
    for (int i = 0; i < r.nmodes; i++) {
        if (r.nmodes > 60 && i >= 30) {
            if (i == 30)
                fprintf(f, "  ... (%d modes: every one in spectrum_modes.csv)\n", r.nmodes);
            for (int j = 0; j < 3 && r.freq[i] > 0; j++)
                cum[j] += r.meff[3L * i + j];
            continue;
        }
        fprintf(f, "  %4d %12.6g %8.4g", i + 1, r.freq[i], r.zeta[i]);
        for (int j = 0; j < 3; j++) {
            if (r.freq[i] > 0)                   /* a rigid-body mode carries no response */
                cum[j] += r.meff[3L * i + j];
            if (excited[j])
                fprintf(f, " %12.6g %14.6g %10.2f", r.gamma[3L * i + j], r.meff[3L * i + j], 100 * cum[j] / r.mtotal[j]);
        }
        fputc('\n', f);
    }
    for (int j = 0; j < 3; j++)
        if (excited[j] && cum[j] < 0.9 * r.mtotal[j])
            mrb_warning(d, a->loc, "analysis spectrum: the %d modes kept carry %.1f %% of the mass along %s (less than "
                        "90 %%): the response to the input along %s is short of what the rest would add; keep more "
                        "modes", r.nmodes, 100 * cum[j] / r.mtotal[j], ax[j], ax[j]);
    void *so = mrb_summary_analysis("spectrum", a);
    for (int i = 0; so && i < r.nmodes; i++) {
        static const char *const key[4] = {"f", "m_eff x", "m_eff y", "m_eff z"};
        double val[4] = {r.freq[i], r.meff[3L * i], r.meff[3L * i + 1], r.meff[3L * i + 2]};
        mrb_summary_row(so, "modes", NULL, NULL, 4, key, val);     /* Hz and kg */
    }
    for (int i = 0; so && i < r.ncol; i++) {
        static const char *const key[1] = {"peak"};
        mrb_summary_row(so, "peaks", r.label[i], r.unit[i], 1, key, &r.peak[i]);
    }
    int nb;
    free(mrb_select_bodies(m, a->bodies, &nb));
    mrb_say_selection(f, m, a, nb);
    fprintf(f, "  %-28s %14s\n", "output", "peak");
    int worst = -1;
    double over = 1;
    for (int i = 0; i < r.ncol; i++) {
        if (r.kind[i] == 1 && strstr(r.unit[i], "m/s"))
            fprintf(f, "  %-28s %14.6g  %s (%.4g gn)\n", r.label[i], r.peak[i], r.unit[i], r.peak[i] / MRB_GN);
        else if (!strcmp(r.unit[i], "m"))
            fprintf(f, "  %-28s %14.6g  m (%.4g mm)\n", r.label[i], r.peak[i], 1e3 * r.peak[i]);
        else
            fprintf(f, "  %-28s %14.6g  %s\n", r.label[i], r.peak[i], r.unit[i]);
        if (r.kind[i] == 3 && r.mount[i] >= 0) {
            double tr = m->mount[r.mount[i]].pr->travel[r.axis[i]];
            if (tr > 0 && r.peak[i] / tr > over) {
                over = r.peak[i] / tr;
                worst = i;
            }
        }
    }
    if (worst >= 0) {
        static const char pqr[3] = {'P', 'Q', 'R'};
        const mrb_mount *mt = &m->mount[r.mount[worst]];
        mrb_warning(d, a->loc, "analysis spectrum: mount '%s' deflects %.4g mm along %c at the combined peak, beyond its "
                    "travel of %.4g mm: it would bottom out on its stops, which this linear model does not represent",
                    mt->name, 1e3 * r.peak[worst], pqr[r.axis[worst]], 1e3 * mt->pr->travel[r.axis[worst]]);
    }
    int rc = 0;
    if (dir) {
        mrb_out o;
        char *path = mrb_result_path(dir, "spectrum_modes", a, ".csv");
        if (mrb_out_open(&o, path, d))
            rc = MRB_EOUTPUT;
        else {
            fputs("mode,f [Hz],zeta", o.f);
            for (int j = 0; j < 3; j++)
                fprintf(o.f, ",Gamma %s [sqrt(kg)],m_eff %s [kg],m_eff %s [%%]", ax[j], ax[j], ax[j]);
            fputc('\n', o.f);
            for (int i = 0; i < r.nmodes; i++) {
                fprintf(o.f, "%d,%.10g,%.6g", i + 1, r.freq[i], r.zeta[i]);
                for (int j = 0; j < 3; j++)
                    fprintf(o.f, ",%.10g,%.10g,%.6g", r.gamma[3L * i + j], r.meff[3L * i + j],
                            100 * r.meff[3L * i + j] / r.mtotal[j]);
                fputc('\n', o.f);
            }
            rc = mrb_out_commit(&o, d) ? MRB_EOUTPUT : 0;
        }
        free(path);
        path = mrb_result_path(dir, "spectrum", a, ".csv");
        if (!rc && mrb_out_open(&o, path, d))
            rc = MRB_EOUTPUT;
        else if (!rc) {
            fputs("output,unit,peak\n", o.f);
            for (int i = 0; i < r.ncol; i++) {
                mrb_csv_field(o.f, r.label[i]);
                fprintf(o.f, ",%s,%.10g\n", r.unit[i], r.peak[i]);
            }
            rc = mrb_out_commit(&o, d) ? MRB_EOUTPUT : 0;
        }
        free(path);
    }
    mrb_spectrum_free(&r);
    return rc;
}
