/* modal.c -- the modal analysis written: frequencies with their dominant
 * coordinate, the kinetic-energy table, the torque-roll axis report, the
 * damped modes, the CSV files and the figure. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "output/out.h"
#include "output/scene.h"
#include "element/element.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* units of mass-normalised mode shape components */
static const char *const unit_of[6] = {"1/sqrt(kg)", "1/sqrt(kg)", "1/sqrt(kg)",
                                       "1/(m*sqrt(kg))", "1/(m*sqrt(kg))", "1/(m*sqrt(kg))"};

/* The torque-roll axis of 'torque_roll BODY = e' and, for each mode, how far
 * the body's rotation axis is from it; the mode most like a roll about it is
 * the one with the largest share of its kinetic energy in rotation about
 * the TRA, the body's rotational share times cos^2 of the angle.  The same
 * table goes to modal_tra.csv in dir (NULL: none). */
static int report_torque_roll(FILE *f, const mrb_model *m, const mrb_analysis *a, const mrb_modal *r, const char *dir,
                              mrb_diag *d)
{
    const mrb_body *bd = &m->body[a->tra_body];
    const double *e = a->tra_axis;
    double tra[3];
    mrb_torque_roll_axis(bd, e, tra);
    double off = mrb_line_angle(tra, e);         /* below 90 deg: tra . e > 0 */
    fprintf(f, "\ntorque-roll axis of %s (J^-1 e for the crankshaft e = (%.6g, %.6g, %.6g))\n", bd->name,
            mrb_nz(e[0]), mrb_nz(e[1]), mrb_nz(e[2]));
    fprintf(f, "  direction    (%.6f, %.6f, %.6f), %.4g deg from the crankshaft\n", mrb_nz(tra[0]), mrb_nz(tra[1]),
            mrb_nz(tra[2]), off * 180 / M_PI);
    fprintf(f, "  through      (%.6g, %.6g, %.6g) m, the centre of mass\n", bd->c[0], bd->c[1], bd->c[2]);
    fprintf(f, "  %4s %14s %12s %14s %12s\n", "mode", "f [Hz]", "angle [deg]", "rotation [%]", "roll [%]");
    mrb_out o;
    char *path = dir ? mrb_result_path(dir, "modal_tra", a, ".csv") : NULL;
    int rc = path ? mrb_out_open(&o, path, d) : 0;
    free(path);
    if (path && !rc)
        fprintf(o.f, "mode,f [Hz],angle [deg],rotation [%%],roll about the TRA [%%]\n");
    int best = -1;
    double best_roll = 0;
    for (int k = 0; k < r->nmodes; k++) {
        double ang = mrb_mode_axis_angle(r, k, a->tra_body, tra);
        const double *en = r->energy + (size_t)k * (size_t)r->n + 6 * a->tra_body + 3;
        double rot = en[0] + en[1] + en[2], roll = isnan(ang) ? 0 : rot * cos(ang) * cos(ang);
        if (isnan(ang))
            fprintf(f, "  %4d %14.6g %12s %14.1f %12.1f\n", k + 1, r->freq[k], "-", mrb_nz(rot), 0.0);
        else
            fprintf(f, "  %4d %14.6g %12.2f %14.1f %12.1f\n", k + 1, r->freq[k], ang * 180 / M_PI, rot, roll);
        if (path && !rc)
            fprintf(o.f, "%d,%.10g,%.8g,%.8g,%.8g\n", k + 1, r->freq[k], isnan(ang) ? NAN : ang * 180 / M_PI,
                    mrb_nz(rot), roll);
        if (!isnan(ang) && (best < 0 || roll > best_roll)) {
            best = k;
            best_roll = roll;
        }
    }
    fprintf(f, "  (angle: of the body's rotation axis in the mode to the TRA; rotation: the body's rotational "
               "share of the mode's kinetic energy; roll: rotation x cos^2 angle, how nearly the mode is a turn "
               "about the TRA)\n");
    if (best >= 0) {
        double ang = mrb_mode_axis_angle(r, best, a->tra_body, tra);
        fprintf(f, "  most like a roll about the TRA: mode %d (%.6g Hz), roll %.1f %%, its axis %.2f deg from the "
                   "TRA\n", best + 1, r->freq[best], best_roll, ang * 180 / M_PI);
    }
    if (path && !rc)
        rc = mrb_out_commit(&o, d);
    return rc;
}

/* A row of modal_strain.csv: element e's share of each mode's strain
 * energy, se (ne x nm, a mode a column). */
typedef struct strain_rows {
    const mrb_model *m;
    const double *se;
    int ne, nm;
} strain_rows;

static void strain_row(FILE *f, long e, void *user)
{
    const strain_rows *s = user;
    int i;
    const mrb_element_ops *op = mrb_element_at(s->m, (int)e, &i);
    mrb_csv_field(f, op->name(s->m, i));
    fprintf(f, ",%s", op->kind);
    for (int k = 0; k < s->nm; k++)
        mrb_csv_g(f, s->se[(size_t)k * (size_t)s->ne + (size_t)e], 10);
    fputc('\n', f);
}

/* A row of modal_shapes.csv or modal_energy.csv: DOF i's label, unit and
 * value in each mode, src (n x nmodes, a mode a column). */
typedef struct mode_rows {
    const mrb_model *m;
    const double *src;
    long n;
    int nmodes, shapes;
} mode_rows;

static void mode_row(FILE *f, long i, void *user)
{
    const mode_rows *r = user;
    char lab[300];
    mrb_csv_field(f, mrb_dof_label(r->m, i, lab, sizeof lab));
    fprintf(f, ",%s", r->shapes ? unit_of[i % 6] : "%");
    for (int k = 0; k < r->nmodes; k++)
        mrb_csv_g(f, r->src[(size_t)k * (size_t)r->n + (size_t)i], 12);
    fputc('\n', f);
}

/* The strain energy of every element in every mode: a table (up to 40
 * elements) and modal_strain.csv. */
static int strain_energy(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                         const mrb_modal *r, const char *dir, mrb_diag *d)
{
    int ne = mrb_element_total(m), nm = r->nmodes;
    if (ne == 0 || nm == 0)
        return 0;
    double *se = malloc((size_t)ne * (size_t)nm * sizeof *se);
    if (!se || mrb_mode_strain_energy(m, sys, r, se)) {
        free(se);
        mrb_error(d, mrb_noloc, "modal: out of memory for the strain energy of the mounts");
        return -1;
    }
    if (ne <= 40) {
        fprintf(f, "\nstrain energy of the mounts and links [%% of each mode's strain energy]\n");
        for (int k0 = 0; k0 < nm; k0 += 6) {
            int k1 = k0 + 6 < nm ? k0 + 6 : nm;
            fprintf(f, "  %-18s", "element \\ mode");
            for (int k = k0; k < k1; k++)
                fprintf(f, " %8d", k + 1);
            fprintf(f, "\n");
            for (int e = 0; e < ne; e++) {
                int i;
                const mrb_element_ops *op = mrb_element_at(m, e, &i);
                fputs("  ", f);
                mrb_fputs_printable(f, op->name(m, i));
                fprintf(f, "%*s", (int)(18 - (strlen(op->name(m, i)) < 18 ? strlen(op->name(m, i)) : 18)), "");
                for (int k = k0; k < k1; k++)
                    fprintf(f, " %8.2f", mrb_nz(se[(size_t)k * (size_t)ne + e] < 0.005 ? 0 : se[(size_t)k * (size_t)ne + e]));
                fprintf(f, "\n");
            }
        }
    } else
        fprintf(f, "(the strain energy of the %d mounts and links in each mode is in modal_strain.csv)\n", ne);
    int rc = 0;
    if (dir) {
        char *path = mrb_result_path(dir, "modal_strain", a, ".csv");
        mrb_out o;
        if ((rc = mrb_out_open(&o, path, d)) == 0) {
            fprintf(o.f, "element,kind");
            for (int k = 0; k < nm; k++)
                fprintf(o.f, ",mode %d [%%]", k + 1);
            fprintf(o.f, "\n");
            rc = mrb_out_rows(&o, ne, strain_row, &(strain_rows){m, se, ne, nm}, d);
        }
        free(path);
    }
    free(se);
    return rc;
}

long mrb_mode_dominant_dof(const mrb_system *sys, const mrb_modal *r, int k, double *share)
{
    long best = 0;
    const double *e = r->energy + (size_t)k * (size_t)r->n;
    for (long i = 1; i < r->n; i++)
        if (e[i] > e[best])
            best = i;
    *share = e[best];
    return r->n == sys->nfull || !sys->master ? best : sys->master[best];
}

const char *mrb_mode_dominant(const mrb_model *m, const mrb_system *sys, const mrb_modal *r, int k, double *share,
                              char *lab, size_t len)
{
    return mrb_dof_label(m, mrb_mode_dominant_dof(sys, r, k, share), lab, len);
}

const double *mrb_mode_shapes(const mrb_system *sys, const mrb_modal *r, double **owned)
{
    long nf = sys->nfull;
    *owned = NULL;
    if (r->n == nf)                          /* already the bodies' coordinates */
        return r->phi;
    double *phi = mrb_xmalloc((size_t)nf * (size_t)(r->nmodes > 0 ? r->nmodes : 1) * sizeof *phi);
    for (int k = 0; k < r->nmodes; k++)
        mrb_system_expand(sys, r->phi + (size_t)k * (size_t)r->n, phi + (size_t)k * (size_t)nf);
    return *owned = phi;
}

int mrb_write_modal(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                    const mrb_modal *rp, const mrb_damped *dm, const char *dir, mrb_diag *d)
{
    const mrb_modal r = *rp;
    int drc = 0;
    long n = r.n;
    char lab[300];
    fprintf(f, "\nnatural frequencies (%d mode%s, %d rigid-body)\n", r.nmodes, r.nmodes == 1 ? "" : "s", r.nrigid);
    fprintf(f, "  %4s %14s %14s   %s\n", "mode", "f [Hz]", "omega [rad/s]", "largest kinetic energy share");
    for (int k = 0; k < r.nmodes; k++) {
        double share;
        mrb_mode_dominant(m, sys, rp, k, &share, lab, sizeof lab);
        fprintf(f, "  %4d %14.6g %14.6g   %5.1f %% %s\n", k + 1, r.freq[k], 2 * M_PI * r.freq[k], share, lab);
    }
    if (r.sparse)
        fprintf(f, "  (the lowest %d of %ld modes, by shift-invert Lanczos at shift %.3g rad^2/s^2: %d ARPACK "
                "run%s, %ld solves, %.3g s;\n   Sturm check: %d eigenvalues below the check point, none missed; "
                "largest backward error %.2g)\n", r.nmodes, n, r.shift, r.rounds, r.rounds == 1 ? "" : "s", r.nsolve,
                r.wall, r.sturm, r.resid);
    /* a model too large for the dense solver gets no energy file: it would
       be as large as modal_shapes.csv and say no more than it */
    int energy_file = n <= MRB_DENSE_LIMIT;
    if (n <= 36) {
        fprintf(f, "\nkinetic energy distribution [%% per DOF, each mode sums to 100]\n");
        for (int k0 = 0; k0 < r.nmodes; k0 += 6) {
            int k1 = k0 + 6 < r.nmodes ? k0 + 6 : r.nmodes;
            fprintf(f, "  %-18s", "DOF \\ mode");
            for (int k = k0; k < k1; k++)
                fprintf(f, " %8d", k + 1);
            fprintf(f, "\n  %-18s", "f [Hz]");
            for (int k = k0; k < k1; k++)
                fprintf(f, " %8.3f", r.freq[k]);
            fprintf(f, "\n");
            for (long i = 0; i < n; i++) {
                fprintf(f, "  %-18s", mrb_dof_label(m, i, lab, sizeof lab));
                for (int k = k0; k < k1; k++)
                    fprintf(f, " %8.2f", fabs(r.energy[(size_t)k * (size_t)n + i]) < 0.005 ? 0.0
                                                                                  : r.energy[(size_t)k * (size_t)n + i]);
                fprintf(f, "\n");
            }
        }
    } else if (energy_file)
        fprintf(f, "(the energy table of all %ld DOFs is in modal_energy.csv)\n", n);
    else
        fprintf(f, "(no modal_energy.csv for more than %ld DOFs: the energy of DOF i in a mode is "
                "100 phi_i (M phi)_i %%, from modal_shapes.csv and M)\n", MRB_DENSE_LIMIT);
    int rc = strain_energy(f, m, sys, a, &r, dir, d);
    if (a && a->tra_body >= 0 && !rc)
        rc = report_torque_roll(f, m, a, &r, dir, d);
    if (dir && !rc) {
        static const char *const files[3] = {"modal_frequencies", "modal_shapes", "modal_energy"};
        for (int w = 0; w < 2 + energy_file && !rc; w++) {
            char *path = mrb_result_path(dir, files[w], a, ".csv");
            mrb_out o;
            if ((rc = mrb_out_open(&o, path, d)) == 0) {
                if (w == 0) {
                    fprintf(o.f, "mode,f [Hz],omega [rad/s],rigid\n");
                    for (int k = 0; k < r.nmodes; k++)
                        fprintf(o.f, "%d,%.12g,%.12g,%d\n", k + 1, r.freq[k], 2 * M_PI * r.freq[k],
                                r.lambda[k] == 0);
                    rc = mrb_out_commit(&o, d);
                } else {
                    fprintf(o.f, "dof,unit");
                    for (int k = 0; k < r.nmodes; k++)
                        fprintf(o.f, ",mode %d", k + 1);
                    fprintf(o.f, "\n");
                    rc = mrb_out_rows(&o, n, mode_row, &(mode_rows){m, w == 1 ? r.phi : r.energy, n,
                                                                           r.nmodes, w == 1}, d);
                }
            }
            free(path);
        }
    }
    /* damped modes, when the model has damping */
    if (dm->state == MRB_DAMPED_TOO_LARGE)
        fprintf(f, "\n(damped modes need the dense eigenproblem of 2n = %ld states, more than %ld: not computed)\n",
                2 * n, MRB_DENSE_LIMIT);
    if (dm->state == MRB_DAMPED_DONE && !rc) {
        int nd = dm->nmodes;
        fprintf(f, "\ndamped modes (eigenvalues s of the first-order system%s)\n",
                sys->Kl ? "; loss factors are not included" : "");
        fprintf(f, "  %4s %14s %14s %12s\n", "mode", "fn [Hz]", "fd [Hz]", "zeta [%]");
        for (int k = 0; k < nd; k++)
            fprintf(f, "  %4d %14.6g %14.6g %12.4g\n", k + 1, dm->fn[k], dm->fd[k], mrb_nz(100 * dm->zeta[k]));
        if (2 * nd < 2 * n - 2 * r.nrigid)
            fprintf(f, "  (%ld roots are overdamped or zero and have no frequency)\n", 2 * n - 2L * nd);
        if (dir) {
            char *path = mrb_result_path(dir, "modal_damped", a, ".csv");
            mrb_out o;
            if ((rc = mrb_out_open(&o, path, d)) == 0) {
                fprintf(o.f, "mode,fn [Hz],fd [Hz],zeta\n");
                for (int k = 0; k < nd; k++)
                    fprintf(o.f, "%d,%.12g,%.12g,%.12g\n", k + 1, dm->fn[k], dm->fd[k], dm->zeta[k]);
                rc = mrb_out_commit(&o, d);
            }
            free(path);
        }
    }
    if (!rc && dir) {
        char *script = mrb_result_name("modal", a, ".gp");
        drc = mrb_draw_script(f, dir, script, mrb_plot_modal(dir, script, m, rp, d), d);
        free(script);
    }
    return rc ? MRB_EOUTPUT : drc;             /* an interrupted drawing is -1, not an output error */
}

int mrb_run_modal(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                  const char *dir, mrb_diag *d)
{
    mrb_warn_tables(m, "analysis modal", a ? a->loc : mrb_noloc, d);
    if (dir && a && a->out_vtk && !mrb_vtk_fits(m, mrb_vtk_modes_count(sys, a->nmodes), a->loc, d))
        return -1;
    mrb_modal r;
    if (mrb_modal_solve(sys, a ? a->nmodes : 0, &r, d))
        return -1;
    mrb_damped dm;
    int drc = mrb_damped_analysis(sys, &dm, d);
    if (drc)
        dm.state = MRB_DAMPED_NONE;          /* reported; the undamped modes are still written */
    int rc = mrb_write_modal(f, m, sys, a, &r, &dm, dir, d);
    void *so = mrb_summary_analysis("modal", a);
    for (int k = 0; so && k < r.nmodes; k++) {
        char lab[300];
        static const char *const key[2] = {"f", "share"};
        double val[2] = {r.freq[k], 0};
        mrb_mode_dominant(m, sys, &r, k, &val[1], lab, sizeof lab);
        mrb_summary_row(so, "modes", lab, NULL, 2, key, val);
    }
    if (!rc && dir && a && a->out_vtk) {
        double *owned;
        const double *phi = mrb_mode_shapes(sys, &r, &owned);
        char *stem = mrb_result_name("modes", a, "");
        rc = mrb_vtk_modes(dir, stem, m, &r, phi, r.nmodes, d);
        if (!rc)
            fprintf(f, "  ParaView: %s/%s.pvd (each mode's shape as the point data 'displacement')\n", dir, stem);
        free(stem);
        free(owned);
    }
    mrb_damped_free(&dm);
    mrb_modal_free(&r);
    return rc;
}
