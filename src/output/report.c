/* report.c -- what mrb prints and writes: the check summary, the matrices
 * in Matrix Market, and the tables and CSV files of each analysis. */
#include "config.h"
#include "mrb.h"
#include "linalg.h"
#include "util.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* units of mass-normalised mode shape components */
static const char *const unit_of[6] = {"1/sqrt(kg)", "1/sqrt(kg)", "1/sqrt(kg)",
                                       "1/(m*sqrt(kg))", "1/(m*sqrt(kg))", "1/(m*sqrt(kg))"};

/* -0 prints as 0 */
static double nz(double x) { return x == 0 ? 0 : x; }

static const char *end_name(const mrb_model *m, int b)
{
    return b == MRB_GROUND ? "ground" : m->body[b].name;
}

static void m3_print(FILE *f, const char *indent, const char *label, const double A[9], const char *unit)
{
    for (int i = 0; i < 3; i++)
        fprintf(f, "%s%-12s [ %13.6g %13.6g %13.6g ]%s%s\n", indent, i == 0 ? label : "", A[3 * i],
                A[3 * i + 1], A[3 * i + 2], i == 0 ? " " : "", i == 0 ? unit : "");
}

void mrb_report_check(FILE *f, const mrb_model *m, const mrb_system *sys)
{
    fprintf(f, "model: %s\n", m->file);
    if (m->title)
        fprintf(f, "title: %s\n", m->title);
    fprintf(f, "%d bod%s, %d mount%s, %d load%s, %ld DOFs\n", m->nbody, m->nbody == 1 ? "y" : "ies",
            m->nmount, m->nmount == 1 ? "" : "s", m->nload, m->nload == 1 ? "" : "s", sys->n);
    int detail = m->nbody <= 50;
    if (!detail)
        fprintf(f, "(per-body and per-mount details are printed for models of up to 50 bodies)\n");
    for (int b = 0; detail && b < m->nbody; b++) {
        const mrb_body *bd = &m->body[b];
        double w[3], V[9];
        mrb_sym3_eig(bd->J, w, V);
        fprintf(f, "\nbody %s\n", bd->name);
        fprintf(f, "  mass         %.6g kg\n", bd->mass);
        fprintf(f, "  centre       (%.6g, %.6g, %.6g) m\n", bd->c[0], bd->c[1], bd->c[2]);
        m3_print(f, "  ", "inertia", bd->J, "kg*m^2 about the centre, global axes");
        fprintf(f, "  principal    %.6g, %.6g, %.6g kg*m^2\n", w[0], w[1], w[2]);
    }
    for (int i = 0; detail && i < m->nmount; i++) {
        const mrb_mount *mt = &m->mount[i];
        double k[9];
        mrb_axes_matrix(mt->T, mt->k, k);
        fprintf(f, "\nmount %s: %s to %s\n", mt->name, end_name(m, mt->body[0]), end_name(m, mt->body[1]));
        if (mt->body[0] == MRB_GROUND || !memcmp(mt->p[0], mt->p[1], sizeof mt->p[0]))
            fprintf(f, "  at           (%.6g, %.6g, %.6g) m\n", mt->p[1][0], mt->p[1][1], mt->p[1][2]);
        else
            fprintf(f, "  at           (%.6g, %.6g, %.6g) m to (%.6g, %.6g, %.6g) m\n", mt->p[0][0], mt->p[0][1],
                    mt->p[0][2], mt->p[1][0], mt->p[1][1], mt->p[1][2]);
        static const char *const ax[3] = {"P", "Q", "R"};
        for (int a = 0; a < 3; a++)
            fprintf(f, "  axis %s       (%9.6f, %9.6f, %9.6f)  k %.6g N/m  c %.6g N*s/m\n", ax[a], mt->T[a],
                    mt->T[3 + a], mt->T[6 + a], mt->k[a], mt->c[a]);
        if (mt->kr[0] || mt->kr[1] || mt->kr[2])
            fprintf(f, "  rotational   k %.6g, %.6g, %.6g N*m/rad\n", mt->kr[0], mt->kr[1], mt->kr[2]);
        if (mt->loss > 0)
            fprintf(f, "  loss factor  %.6g (stiffness k (1 + i %.6g))\n", mt->loss, mt->loss);
        m3_print(f, "  ", "global k", k, "N/m");
    }
    for (int i = 0; detail && i < m->nload; i++) {
        const mrb_load *ld = &m->load[i];
        fprintf(f, "\nload %s: on %s at (%.6g, %.6g, %.6g) m, %d term%s\n", ld->name, m->body[ld->body].name,
                ld->p[0], ld->p[1], ld->p[2], ld->nterm, ld->nterm == 1 ? "" : "s");
    }
    if (m->has_gravity)
        fprintf(f, "\ngravity (%.6g, %.6g, %.6g) m/s^2\n", m->gravity[0], m->gravity[1], m->gravity[2]);
    if (m->modal_zeta > 0)
        fprintf(f, "\ndamping of the model: modal, zeta = %.6g for every mode\n", m->modal_zeta);
    else if (m->has_rayleigh)
        fprintf(f, "\ndamping of the model: Rayleigh, C += %.6g M + %.6g K\n", m->rayleigh[0], m->rayleigh[1]);
    if (m->base) {
        static const char *const kind[] = {"", "displacement", "velocity", "acceleration"};
        static const char *const unit[] = {"", "m", "m/s", "m/s^2"};
        fprintf(f, "\nbase moves: %s, %d term%s", kind[m->base], m->nbase, m->nbase == 1 ? "" : "s");
        for (int k = 0; k < m->nbase && k < 4; k++)
            fprintf(f, "%s(%.6g, %.6g, %.6g) %s", k ? ", " : " ", m->base_term[k].amp[0], m->base_term[k].amp[1],
                    m->base_term[k].amp[2], unit[m->base]);
        fprintf(f, "\n");
    }
    char *desc = NULL;
    int r = mrb_rigid_modes(m, sys, &desc);
    if (r == -1)
        fprintf(f, "\nrigid-body modes: not counted (more than %ld DOFs)\n", MRB_DENSE_LIMIT);
    else if (r < 0)
        fprintf(f, "\nrigid-body modes: not counted (the eigensolver failed)\n");
    else if (r == 0)
        fprintf(f, "\nrigid-body modes: 0 (every motion is held by a mount)\n");
    else
        fprintf(f, "\nrigid-body modes: %d (%s)\n", r, desc ? desc : "");
    free(desc);
}

static char *join(const char *dir, const char *name)
{
    char *p = mrb_xmalloc(strlen(dir) + strlen(name) + 2);
    sprintf(p, "%s/%s", dir, name);
    return p;
}

/* dir/base.csv, or dir/base_N.csv for the N-th analysis of a kind */
static char *result_path(const char *dir, const char *base, const mrb_analysis *a)
{
    char name[128];
    if (a && a->ordinal > 1)
        snprintf(name, sizeof name, "%s_%d.csv", base, a->ordinal);
    else
        snprintf(name, sizeof name, "%s.csv", base);
    return join(dir, name);
}

static int write_mtx(const mrb_system *sys, const char *dir, const char *name, cholmod_sparse *A,
                     const char *comment, mrb_diag *d)
{
    char *path = join(dir, name);
    mrb_out o;
    int rc = mrb_out_open(&o, path, d);
    if (!rc) {
        /* CHOLMOD writes the file; comments name the DOF order */
        char *cfile = join(dir, ".mrb-comment.tmp");
        FILE *cf = fopen(cfile, "w");
        if (cf) {
            fprintf(cf, "%s\n", comment);
            fclose(cf);
        }
        if (cholmod_l_write_sparse(o.f, A, NULL, cf ? cfile : NULL, sys->cc) < 0) {
            mrb_error(d, mrb_noloc, "cannot write '%s': CHOLMOD status %d", path, sys->cc->status);
            mrb_out_abort(&o);
            rc = -1;
        } else
            rc = mrb_out_commit(&o, d);
        remove(cfile);
        free(cfile);
    }
    free(path);
    return rc;
}

static int write_labels(const mrb_model *m, const char *path, mrb_diag *d)
{
    mrb_out o;
    if (mrb_out_open(&o, path, d))
        return -1;
    char lab[300];
    for (long i = 0; i < 6L * m->nbody; i++)
        fprintf(o.f, "%s\n", mrb_dof_label(m, i, lab, sizeof lab));
    return mrb_out_commit(&o, d);
}

int mrb_write_matrices(const mrb_model *m, const mrb_system *sys, const char *dir, mrb_diag *d)
{
    if (sys->Kl)
        mrb_warning(d, mrb_noloc, "the loss factors of the mounts are not in these real matrices: they are the "
                    "imaginary part eta k of the stiffness, used by analysis frequency");
    if (mrb_mkdir_p(dir, d))
        return -1;
    char *lab = join(dir, "dofs.txt");
    int rc = write_labels(m, lab, d);
    free(lab);
    if (!rc)
        rc = write_mtx(sys, dir, "M.mtx", sys->M, "mrb mass matrix (kg, kg*m^2); DOF order in dofs.txt", d);
    if (!rc)
        rc = write_mtx(sys, dir, "C.mtx", sys->C, "mrb damping matrix (SI); DOF order in dofs.txt", d);
    if (!rc)
        rc = write_mtx(sys, dir, "K.mtx", sys->K, "mrb stiffness matrix (SI); DOF order in dofs.txt", d);
    return rc;
}

/* ---- static ---------------------------------------------------------------- */

int mrb_run_static(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                   const char *dir, mrb_diag *d)
{
    long n = sys->n;
    double *q = malloc((size_t)n * sizeof *q);
    if (!q) {
        mrb_error(d, mrb_noloc, "static: out of memory");
        return -1;
    }
    double t = a ? a->time : 0;
    if (mrb_static(m, sys, t, q, d)) {
        free(q);
        return -1;
    }
    fprintf(f, "\nstatic deflection (loads at t = %g s%s)\n", t, m->has_gravity ? ", with gravity" : "");
    int show = m->nbody <= 50;
    if (show) {
        fprintf(f, "  %-16s %12s %12s %12s %12s %12s %12s\n", "body", "x [mm]", "y [mm]", "z [mm]",
                "alpha [mrad]", "beta [mrad]", "gamma [mrad]");
        for (int b = 0; b < m->nbody; b++) {
            const double *v = q + 6L * b;
            fprintf(f, "  %-16s %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g\n", m->body[b].name, nz(1e3 * v[0]),
                    nz(1e3 * v[1]), nz(1e3 * v[2]), nz(1e3 * v[3]), nz(1e3 * v[4]), nz(1e3 * v[5]));
        }
    }
    int rc = 0;
    if (dir) {
        char *path = result_path(dir, "static", a);
        mrb_out o;
        if (!(rc = mrb_out_open(&o, path, d))) {
            fprintf(o.f, "body,x [m],y [m],z [m],alpha [rad],beta [rad],gamma [rad]\n");
            for (int b = 0; b < m->nbody; b++) {
                const double *v = q + 6L * b;
                mrb_csv_field(o.f, m->body[b].name);
                fprintf(o.f, ",%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", v[0], v[1], v[2], v[3],
                        v[4], v[5]);
            }
            rc = mrb_out_commit(&o, d);
        }
        free(path);
    }
    /* mount deflections along their own axes and the forces they carry */
    mrb_out o;
    char *path = dir ? result_path(dir, "static_mounts", a) : NULL;
    if (!rc && path && (rc = mrb_out_open(&o, path, d)) == 0)
        fprintf(o.f, "mount,dP [m],dQ [m],dR [m],FP [N],FQ [N],FR [N]\n");
    if (show && m->nmount)
        fprintf(f, "\n  %-16s %12s %12s %12s %12s %12s %12s\n", "mount", "dP [mm]", "dQ [mm]", "dR [mm]", "FP [N]",
                "FQ [N]", "FR [N]");
    for (int i = 0; i < m->nmount; i++) {
        const mrb_mount *mt = &m->mount[i];
        double dd[3] = {0, 0, 0};
        for (int e = 0; e < 2; e++) {
            int b = mt->body[e];
            if (b == MRB_GROUND)
                continue;
            const double *v = q + 6L * b;
            double r[3], th[3] = {v[3], v[4], v[5]}, tr[3];
            for (int k = 0; k < 3; k++)
                r[k] = mt->p[e][k] - m->body[b].c[k];
            mrb_cross(th, r, tr);
            for (int k = 0; k < 3; k++)
                dd[k] += (e ? 1 : -1) * (v[k] + tr[k]);
        }
        double loc[3], F[3];
        for (int k = 0; k < 3; k++) {                /* T^T d */
            loc[k] = mt->T[k] * dd[0] + mt->T[3 + k] * dd[1] + mt->T[6 + k] * dd[2];
            F[k] = -mt->k[k] * loc[k];              /* force the mount exerts on end j */
        }
        if (show)
            fprintf(f, "  %-16s %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g\n", mt->name, nz(1e3 * loc[0]),
                    nz(1e3 * loc[1]), nz(1e3 * loc[2]), nz(F[0]), nz(F[1]), nz(F[2]));
        if (!rc && path) {
            mrb_csv_field(o.f, mt->name);
            fprintf(o.f, ",%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", loc[0], loc[1], loc[2], F[0], F[1], F[2]);
        }
    }
    if (!rc && path)
        rc = mrb_out_commit(&o, d);
    free(path);
    free(q);
    return rc ? MRB_EOUTPUT : 0;
}

/* ---- modal ---------------------------------------------------------------------- */

void mrb_torque_roll_axis(const mrb_body *b, const double e[3], double tra[3])
{
    double w[3], V[9], y[3] = {0, 0, 0}, len = 0;
    mrb_sym3_eig(b->J, w, V);                /* J^-1 e = V diag(1/w) V^T e */
    for (int i = 0; i < 3; i++) {
        double c = (V[i] * e[0] + V[3 + i] * e[1] + V[6 + i] * e[2]) / w[i];
        for (int j = 0; j < 3; j++)
            y[j] += V[3 * j + i] * c;
    }
    for (int j = 0; j < 3; j++)
        len += y[j] * y[j];
    len = sqrt(len);
    for (int j = 0; j < 3; j++)
        tra[j] = y[j] / len;                 /* e . J^-1 e > 0: J is positive definite */
}

/* The angle between the lines along u and v, 0 to pi/2; atan2 keeps small
 * angles accurate, where acos of the cosine loses half the digits. */
static double line_angle(const double u[3], const double v[3])
{
    double c[3];
    mrb_cross(u, v, c);
    return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), fabs(u[0] * v[0] + u[1] * v[1] + u[2] * v[2]));
}

double mrb_mode_axis_angle(const mrb_modal *r, int k, int b, const double ax[3])
{
    const double *th = r->phi + (size_t)k * (size_t)r->n + 6 * b + 3;
    const double *en = r->energy + (size_t)k * (size_t)r->n + 6 * b + 3;
    if (!(en[0] + en[1] + en[2] >= 1e-4))   /* percent: 1e-6 of the mode */
        return NAN;
    return line_angle(th, ax);
}

/* The torque-roll axis of 'torque_roll BODY = e' and, for each mode, how far
 * the body's rotation axis is from it. */
static void report_torque_roll(FILE *f, const mrb_model *m, const mrb_analysis *a, const mrb_modal *r)
{
    const mrb_body *bd = &m->body[a->tra_body];
    const double *e = a->tra_axis;
    double tra[3];
    mrb_torque_roll_axis(bd, e, tra);
    double off = line_angle(tra, e);         /* below 90 deg: tra . e > 0 */
    fprintf(f, "\ntorque-roll axis of %s (J^-1 e for the crankshaft e = (%.6g, %.6g, %.6g))\n", bd->name,
            nz(e[0]), nz(e[1]), nz(e[2]));
    fprintf(f, "  direction    (%.6f, %.6f, %.6f), %.4g deg from the crankshaft\n", nz(tra[0]), nz(tra[1]),
            nz(tra[2]), off * 180 / M_PI);
    fprintf(f, "  through      (%.6g, %.6g, %.6g) m, the centre of mass\n", bd->c[0], bd->c[1], bd->c[2]);
    fprintf(f, "  %4s %14s %12s %14s\n", "mode", "f [Hz]", "angle [deg]", "rotation [%]");
    int best = -1;
    double best_angle = 0;
    for (int k = 0; k < r->nmodes; k++) {
        double ang = mrb_mode_axis_angle(r, k, a->tra_body, tra);
        const double *en = r->energy + (size_t)k * (size_t)r->n + 6 * a->tra_body + 3;
        if (isnan(ang)) {
            fprintf(f, "  %4d %14.6g %12s %14.1f\n", k + 1, r->freq[k], "-", nz(en[0] + en[1] + en[2]));
            continue;
        }
        fprintf(f, "  %4d %14.6g %12.2f %14.1f\n", k + 1, r->freq[k], ang * 180 / M_PI, en[0] + en[1] + en[2]);
        if (best < 0 || ang < best_angle) {
            best = k;
            best_angle = ang;
        }
    }
    fprintf(f, "  (angle: of the body's rotation axis in the mode to the TRA; rotation: the body's rotational "
               "share of the mode's kinetic energy)\n");
    if (best >= 0)
        fprintf(f, "  closest to the TRA: mode %d (%.6g Hz), %.2f deg\n", best + 1, r->freq[best],
                best_angle * 180 / M_PI);
}

int mrb_run_modal(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                  const char *dir, mrb_diag *d)
{
    mrb_modal r;
    if (mrb_modal_solve(sys, a ? a->nmodes : 0, &r, d))
        return -1;
    long n = r.n;
    char lab[300];
    fprintf(f, "\nnatural frequencies (%d mode%s, %d rigid-body)\n", r.nmodes, r.nmodes == 1 ? "" : "s", r.nrigid);
    fprintf(f, "  %4s %14s %14s   %s\n", "mode", "f [Hz]", "omega [rad/s]", "largest kinetic energy share");
    for (int k = 0; k < r.nmodes; k++) {
        const double *en = r.energy + (size_t)k * (size_t)n;
        long big = 0;
        for (long i = 1; i < n; i++)
            if (en[i] > en[big])
                big = i;
        fprintf(f, "  %4d %14.6g %14.6g   %5.1f %% %s\n", k + 1, r.freq[k], 2 * M_PI * r.freq[k], en[big],
                mrb_dof_label(m, big, lab, sizeof lab));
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
    if (a && a->tra_body >= 0)
        report_torque_roll(f, m, a, &r);
    int rc = 0;
    if (dir) {
        static const char *const files[3] = {"modal_frequencies", "modal_shapes", "modal_energy"};
        for (int w = 0; w < 2 + energy_file && !rc; w++) {
            char *path = result_path(dir, files[w], a);
            mrb_out o;
            if ((rc = mrb_out_open(&o, path, d)) == 0) {
                if (w == 0) {
                    fprintf(o.f, "mode,f [Hz],omega [rad/s],rigid\n");
                    for (int k = 0; k < r.nmodes; k++)
                        fprintf(o.f, "%d,%.12g,%.12g,%d\n", k + 1, r.freq[k], 2 * M_PI * r.freq[k],
                                r.lambda[k] == 0);
                } else {
                    const double *src = w == 1 ? r.phi : r.energy;
                    fprintf(o.f, "dof,unit");
                    for (int k = 0; k < r.nmodes; k++)
                        fprintf(o.f, ",mode %d", k + 1);
                    fprintf(o.f, "\n");
                    for (long i = 0; i < n; i++) {
                        mrb_csv_field(o.f, mrb_dof_label(m, i, lab, sizeof lab));
                        fprintf(o.f, ",%s", w == 1 ? unit_of[i % 6] : "%");
                        for (int k = 0; k < r.nmodes; k++)
                            fprintf(o.f, ",%.12g", src[(size_t)k * (size_t)n + i]);
                        fprintf(o.f, "\n");
                    }
                }
                rc = mrb_out_commit(&o, d);
            }
            free(path);
        }
    }
    /* damped modes, when the model has damping */
    const double *cx = sys->C->x;
    long cnz = ((SuiteSparse_long *)sys->C->p)[n];
    int damped = 0;
    for (long k = 0; k < cnz; k++)
        damped |= cx[k] != 0;
    if (damped && 2 * n > MRB_DENSE_LIMIT)
        fprintf(f, "\n(damped modes need the dense eigenproblem of 2n = %ld states, more than %ld: not computed)\n",
                2 * n, MRB_DENSE_LIMIT);
    if (damped && 2 * n <= MRB_DENSE_LIMIT && !rc) {
        double *fn, *fd, *zeta;
        int nd;
        if (mrb_damped_modes(sys, &fn, &fd, &zeta, &nd, d) == 0) {
            fprintf(f, "\ndamped modes (eigenvalues s of the first-order system%s)\n",
                    sys->Kl ? "; loss factors are not included" : "");
            fprintf(f, "  %4s %14s %14s %12s\n", "mode", "fn [Hz]", "fd [Hz]", "zeta [%]");
            for (int k = 0; k < nd; k++)
                fprintf(f, "  %4d %14.6g %14.6g %12.4g\n", k + 1, fn[k], fd[k], nz(100 * zeta[k]));
            if (2 * nd < 2 * n - 2 * r.nrigid)
                fprintf(f, "  (%ld roots are overdamped or zero and have no frequency)\n", 2 * n - 2L * nd);
            if (dir) {
                char *path = result_path(dir, "modal_damped", a);
                mrb_out o;
                if ((rc = mrb_out_open(&o, path, d)) == 0) {
                    fprintf(o.f, "mode,fn [Hz],fd [Hz],zeta\n");
                    for (int k = 0; k < nd; k++)
                        fprintf(o.f, "%d,%.12g,%.12g,%.12g\n", k + 1, fn[k], fd[k], zeta[k]);
                    rc = mrb_out_commit(&o, d);
                }
                free(path);
            }
            free(fn);
            free(fd);
            free(zeta);
        }
    }
    if (!rc && dir) {
        char script[64];
        if (a && a->ordinal > 1)
            snprintf(script, sizeof script, "modal_%d.gp", a->ordinal);
        else
            snprintf(script, sizeof script, "modal.gp");
        int prc = mrb_plot_modal(dir, script, m, &r, d);
        if (prc < 0)
            rc = -1;
        else if (prc == 0)
            mrb_draw(f, dir, script, d);
    }
    mrb_modal_free(&r);
    return rc ? MRB_EOUTPUT : 0;
}
