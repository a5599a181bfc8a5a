/* static.c -- the static analysis written: the deflection of every body and
 * the deflection and force of every mount, as tables and CSV files. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "element/element.h"
#include "output/out.h"

#include <stdlib.h>

/* A row of static_mounts.csv (element k's deflection along its axes and
 * its force), for mrb_csv_rows: the same text as "%.12g" (mrb_csv_g);
 * static.csv's rows are mrb_body_row's. */
typedef struct static_rows {
    const mrb_model *m;
    const mrb_static_result *r;
} static_rows;

static void mount_row(FILE *f, long k, void *user)
{
    const static_rows *s = user;
    int i;
    mrb_csv_field(f, mrb_element_at(s->m, (int)k, &i)->name(s->m, i));
    mrb_csv_gs(f, s->r->defl + 3 * k, 3, 12);
    mrb_csv_gs(f, s->r->force + 3 * k, 3, 12);
    fputc('\n', f);
}

/* What each joint passes to its second body (force, and moment about its
 * point, global axes) and each constraint's multiplier. */
static int write_reactions(FILE *f, const mrb_model *m, const mrb_static_result *r, const mrb_analysis *a, int show,
                           const char *dir, mrb_diag *d)
{
    if (show) {
        fprintf(f, "\n  joint reactions: on the second body, global axes, moment about the joint's point\n");
        fprintf(f, "  %-16s %12s %12s %12s %12s %12s %12s\n", "joint", "Fx [N]", "Fy [N]", "Fz [N]", "Mx [N*m]",
                "My [N*m]", "Mz [N*m]");
        for (int k = 0; k < m->njoint; k++) {
            const double *v = r->reaction + 6L * k;
            fprintf(f, "  %-16s %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g\n", m->joint[k].name, mrb_nz(v[0]),
                    mrb_nz(v[1]), mrb_nz(v[2]), mrb_nz(v[3]), mrb_nz(v[4]), mrb_nz(v[5]));
        }
        for (int k = 0; k < m->nmpc; k++)
            fprintf(f, "  constraint %-16s multiplier %.6g (N for an equation in m, N*m in rad)\n", m->mpc[k].name,
                    mrb_nz(r->reaction[6L * (m->njoint + k)]));
    }
    if (!dir)
        return 0;
    char *path = mrb_result_path(dir, "static_reactions", a, ".csv");
    mrb_out o;
    int rc = mrb_out_open(&o, path, d);
    free(path);
    if (rc)
        return rc;
    fprintf(o.f, "constraint,kind,Fx [N],Fy [N],Fz [N],Mx [N*m],My [N*m],Mz [N*m]\n");
    for (int k = 0; k < r->nconstraint; k++) {
        const double *v = r->reaction + 6L * k;
        int j = k < m->njoint;
        mrb_csv_field(o.f, j ? m->joint[k].name : m->mpc[k - m->njoint].name);
        fprintf(o.f, ",%s,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", j ? "joint" : "constraint", v[0], v[1], v[2], v[3],
                v[4], v[5]);
    }
    return mrb_out_commit(&o, d);
}

int mrb_write_static(FILE *f, const mrb_model *m, const mrb_static_result *r, const mrb_analysis *a,
                     const char *dir, mrb_diag *d)
{
    const double *q = r->q;
    fprintf(f, "\nstatic deflection (loads at t = %g s%s)\n", r->t, m->has_gravity ? ", with gravity" : "");
    int show = m->nbody <= 50;
    if (show) {
        fprintf(f, "  %-16s %12s %12s %12s %12s %12s %12s\n", "body", "x [mm]", "y [mm]", "z [mm]",
                "alpha [mrad]", "beta [mrad]", "gamma [mrad]");
        for (int b = 0; b < m->nbody; b++) {
            const double *v = q + 6L * b;
            fprintf(f, "  %-16s %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g\n", m->body[b].name, mrb_nz(1e3 * v[0]),
                    mrb_nz(1e3 * v[1]), mrb_nz(1e3 * v[2]), mrb_nz(1e3 * v[3]), mrb_nz(1e3 * v[4]),
                    mrb_nz(1e3 * v[5]));
        }
    }
    int rc = 0;
    if (dir) {
        char *path = mrb_result_path(dir, "static", a, ".csv");
        mrb_out o;
        if (!(rc = mrb_out_open(&o, path, d))) {
            fprintf(o.f, "body,x [m],y [m],z [m],alpha [rad],beta [rad],gamma [rad]\n");
            rc = mrb_out_rows(&o, m->nbody, mrb_body_row, &(mrb_body_rows){m, r->q, 6, 12}, d);
        }
        free(path);
    }
    /* mount deflections along their own axes and the forces they carry */
    mrb_out o;
    char *path = dir ? mrb_result_path(dir, "static_mounts", a, ".csv") : NULL;
    if (!rc && path && (rc = mrb_out_open(&o, path, d)) == 0)
        fprintf(o.f, "mount,dP [m],dQ [m],dR [m],FP [N],FQ [N],FR [N]\n");
    if (show && r->nmount)
        fprintf(f, "\n  %-16s %12s %12s %12s %12s %12s %12s\n", "mount", "dP [mm]", "dQ [mm]", "dR [mm]", "FP [N]",
                "FQ [N]", "FR [N]");
    for (int k = 0; show && k < r->nmount; k++) {
        const double *loc = r->defl + 3 * k, *F = r->force + 3 * k;
        int i;
        const char *name = mrb_element_at(m, k, &i)->name(m, i);
        fprintf(f, "  %-16s %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g\n", name, mrb_nz(1e3 * loc[0]),
                mrb_nz(1e3 * loc[1]), mrb_nz(1e3 * loc[2]), mrb_nz(F[0]), mrb_nz(F[1]), mrb_nz(F[2]));
    }
    if (!rc && path)
        rc = mrb_out_rows(&o, r->nmount, mount_row, &(static_rows){m, r}, d);
    free(path);
    if (!rc && r->nconstraint)
        rc = write_reactions(f, m, r, a, show, dir, d);
    return rc ? MRB_EOUTPUT : 0;
}

static int run_static(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                   const char *dir, mrb_table *tab, mrb_diag *d)
{
    (void)tab;                               /* no streamed rows */
    mrb_warn_tables(m, "analysis static", a ? a->loc : mrb_noloc, d);
    mrb_warn_unbalance(m, "analysis static", a ? a->loc : mrb_noloc, d);
    mrb_static_result r;
    if (mrb_static_analysis(m, sys, a ? a->time : 0, &r, d))
        return -1;
    mrb_travel tr = {0};
    mrb_travel_check(&tr, m, r.t, r.q, NULL);
    mrb_travel_warn(&tr, m, "analysis static", a ? a->loc : mrb_noloc, d);
    int rc = mrb_write_static(f, m, &r, a, dir, d);
    void *so = mrb_summary_analysis("static", a);
    static const char *const key[6] = {"x", "y", "z", "alpha", "beta", "gamma"};
    for (int b = 0; so && b < m->nbody && b < 1000; b++)
        mrb_summary_row(so, "bodies", m->body[b].name, "m, rad", 6, key, r.q + 6L * b);
    mrb_static_result_free(&r);
    return rc;
}

int mrb_run_static(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                   const char *dir, mrb_diag *d)
{
    return mrb_run_case(run_static, f, m, sys, a, dir, NULL, d);
}
