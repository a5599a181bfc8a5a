/* spectrum.c -- the response spectrum analysis: the peak response of the
 * model to a design shock spectrum S_d(f) along each base axis d, by modal
 * combination.  doc/theory.md "Response spectrum analysis".
 *
 * With mass-normalised modes phi_j, the participation of mode j in a base
 * motion along d is Gamma_jd = phi_j' M R_d (R_d the rigid translation of
 * every body along d), its effective mass Gamma_jd^2 (summing to the
 * model's mass over all modes), and its peak relative displacement
 * u_jd = Gamma_jd S_d(f_j) / w_j^2 phi_j.  Every output (displacement,
 * pseudo-acceleration w_j^2 u, a point's, a mount's force and deflection)
 * is computed for each mode and combined over the modes: SRSS, CQC with
 * Der Kiureghian's correlation coefficients, or the absolute sum; the
 * directions are combined by SRSS. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "base/sparse.h"
#include "element/element.h"
#include "model/model.h"
#include "output/out.h"
#include "solve/modal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double mrb_cqc_rho(double wi, double wj, double zi, double zj)
{
    double r = wj / wi;
    double num = 8 * sqrt(zi * zj) * (zi + r * zj) * pow(r, 1.5);
    double den = (1 - r * r) * (1 - r * r) + 4 * zi * zj * r * (1 + r * r) + 4 * (zi * zi + zj * zj) * r * r;
    return den > 0 ? num / den : 1;
}

/* The design spectrum of input k at f: log-log between its breakpoints,
 * its end values held outside them. */
static double spectrum_at(const mrb_analysis *a, int k, double f)
{
    const mrb_rinput *in = &a->rin[k];
    if (f <= in->f[0])
        return in->s[0];
    if (f >= in->f[in->n - 1])
        return in->s[in->n - 1];
    return mrb_psd_at(a, k, f);
}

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
    double *sum = mrb_xcalloc((size_t)nc + 1, sizeof *sum);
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
            double w2 = md.lambda[j], sa = spectrum_at(a, k, md.freq[j]), c = r->gamma[3L * j + dd] * sa / w2;
            const double *phi = md.phi + (size_t)j * (size_t)nf;
            for (long i = 0; i < nf; i++)
                u[i] = c * phi[i];
            outputs_of(m, a, body, nb, elem, nel, u, w2, o);
        }
        for (int o = 0; o < nc; o++) {
            double v = 0;
            if (a->combine == MRB_COMBINE_ABS)
                for (int j = 0; j < nm; j++)
                    v += fabs(resp[(size_t)j * (size_t)nc + (size_t)o]);
            else if (a->combine == MRB_COMBINE_SRSS) {
                for (int j = 0; j < nm; j++)
                    v += resp[(size_t)j * (size_t)nc + (size_t)o] * resp[(size_t)j * (size_t)nc + (size_t)o];
                v = sqrt(v);
            } else {
                for (int i = 0; i < nm; i++) {
                    double ri = resp[(size_t)i * (size_t)nc + (size_t)o];
                    if (ri == 0 || !(md.lambda[i] > 0))
                        continue;
                    for (int j = 0; j < nm; j++) {
                        double rj = resp[(size_t)j * (size_t)nc + (size_t)o];
                        if (rj == 0 || !(md.lambda[j] > 0))
                            continue;
                        v += ri * rj * (i == j ? 1 : mrb_cqc_rho(sqrt(md.lambda[i]), sqrt(md.lambda[j]), r->zeta[i],
                                                                r->zeta[j]));
                    }
                }
                v = sqrt(fmax(v, 0));
            }
            sum[o] += v * v;                     /* the directions by SRSS */
        }
    }
    for (int o = 0; o < nc; o++)
        r->peak[o] = sqrt(sum[o]);
    free(Mphi);
    free(t);
    free(u);
    free(resp);
    free(sum);
    free(body);
    free(elem);
    mrb_modal_free(&md);
    return 0;
}
