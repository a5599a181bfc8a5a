/* optimize.c -- analysis optimize: mrb_optimize, which drives NLopt's
 * COBYLA over the design variables (scaled to [0, 1]), each design the
 * model read again with the variables' values (mrb_model_reread, SI) and
 * its modes solved; and its writer: the table of the optimum with every
 * target's value and margin, optimize_history.csv, the convergence figure
 * and optimum.param for -P. */
#include "config.h"
#include "mrb_design.h"
#include "output/out.h"
#include "base/util.h"

#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>

typedef struct ctx {
    const mrb_model *m;
    const mrb_optspec *o;
    mrb_optimum *r;
    mrb_diag *d;
    nlopt_opt opt;
    double *u;               /* the last design evaluated, scaled */
    double *g;               /* its constraints, normalised, <= 0 met */
    double obj;
    int have, failed;
    char why[400];           /* the first failure's message */
} ctx;

/* The kinetic-energy share (percent) of full DOF dof in mode k. */
static double share_of(const mrb_system *sys, const mrb_modal *r, int k, long dof)
{
    const double *e = r->energy + (size_t)k * (size_t)r->n;
    if (r->n == sys->nfull || !sys->master)
        return dof < r->n ? e[dof] : 0;
    for (long i = 0; i < r->n; i++)
        if (sys->master[i] == dof)
            return e[i];
    return 0;
}

/* A roll target: the angle (deg) between the torque-roll axis and the
 * rotation axis of the mode most like a roll about it (the body's
 * rotational share times cos^2 of that angle, as the modal analysis
 * says), its margin and its constraint; NAN when there is no such mode. */
static void roll_target(ctx *c, const mrb_model *m, const mrb_system *sys, const mrb_modal *r, int ok,
                        const mrb_opttarget *tg, double *value, double *margin, double *g)
{
    *value = *margin = NAN;
    *g = 1;
    if (!ok)
        return;
    if (r->n != sys->nfull) {
        if (!c->failed)
            snprintf(c->why, sizeof c->why, "a roll target needs a model without joints or constraints");
        c->failed = 1;
        return;
    }
    int b = (int)tg->dof;
    double tra[3], best_roll = -1;
    mrb_torque_roll_axis(&m->body[b], tg->axis, tra);
    for (int k = r->nrigid; k < r->nmodes; k++) {
        double ang = mrb_mode_axis_angle(r, k, b, tra);
        const double *en = r->energy + (size_t)k * (size_t)r->n + 6 * (size_t)b + 3;
        double rl = isnan(ang) ? -1 : (en[0] + en[1] + en[2]) * cos(ang) * cos(ang);
        if (rl > best_roll) {
            best_roll = rl;
            *value = ang * 180 / M_PI;
        }
    }
    if (isnan(*value))
        return;
    *margin = tg->lo * 180 / M_PI - *value;
    *g = -*margin / 90;
}

/* Evaluate the design u (scaled) into the point p and the constraints g. */
static void evaluate(ctx *c, const double *u, mrb_optpoint *p, double *g)
{
    const mrb_optspec *o = c->o;
    mrb_define *defs = mrb_xcalloc((size_t)o->nvar, sizeof *defs);
    for (int j = 0; j < o->nvar; j++) {
        p->x[j] = o->var[j].lo + u[j] * (o->var[j].hi - o->var[j].lo);
        defs[j] = (mrb_define){.name = o->var[j].name, .si = 1, .x = p->x[j]};
    }
    mrb_diag *sd = mrb_diag_new(NULL);
    mrb_system sys = {0};
    mrb_modal r = {0};
    mrb_model *m = mrb_model_reread(c->m, defs, o->nvar, sd);
    int ok = m && !mrb_assemble(m, &sys, sd);
    if (ok) {
        long n = sys.n;
        ok = !mrb_modal_solve(&sys, (int)(n <= MRB_DENSE_LIMIT ? n : (n - 2 < 40 ? n - 2 : 40)), &r, sd);
    }
    p->mode_ok = ok;
    double least = HUGE_VAL, slack = HUGE_VAL;
    int ndec = 0;
    for (int t = 0; t < o->ntarget; t++) {
        const mrb_opttarget *tg = &o->target[t];
        if (tg->kind == MRB_OPT_ROLL) {
            roll_target(c, m, &sys, &r, ok, tg, &p->value[t], &p->margin[t], &g[t]);
            p->mode_ok &= !isnan(p->value[t]);
            continue;
        }
        int best = -1;
        double bs = -1;
        for (int k = ok ? r.nrigid : 0; ok && k < r.nmodes; k++) {
            double s = share_of(&sys, &r, k, tg->dof);
            if (s > bs) {
                bs = s;
                best = k;
            }
        }
        if (best < 0) {
            p->mode_ok = 0;
            p->value[t] = p->margin[t] = NAN;
            g[t] = 1;
            continue;
        }
        if (tg->kind == MRB_OPT_WINDOW) {
            double f = r.freq[best], mid = (tg->lo + tg->hi) / 2, half = (tg->hi - tg->lo) / 2;
            p->value[t] = f;
            p->margin[t] = fmin(f - tg->lo, tg->hi - f);
            g[t] = (fabs(f - mid) - half) / mid;
            slack = fmin(slack, p->margin[t] / half);
        } else {
            p->value[t] = bs;
            p->margin[t] = bs - tg->lo;
            g[t] = (tg->lo - bs) / 100;
            least = fmin(least, bs);
            ndec++;
        }
    }
    /* the objective: the smallest decoupling share; without one, the
       smallest margin of the windows as a share of their half-widths */
    p->objective = !p->mode_ok ? NAN : ndec ? least : 100 * slack;
    if (!ok && !c->failed) {
        const char *t = mrb_diag_text(sd), *e = strstr(t, "error: ");
        snprintf(c->why, sizeof c->why, "%.300s", e ? e + 7 : "the model could not be read");
        char *nl = strchr(c->why, '\n');
        if (nl)
            *nl = '\0';
        c->failed = 1;
    }
    mrb_modal_free(&r);
    mrb_system_free(&sys);
    mrb_model_free(&m);
    mrb_diag_free(&sd);
    free(defs);
}

static void point_alloc(mrb_optpoint *p, int nvar, int nt)
{
    p->x = mrb_xcalloc((size_t)nvar + 1, sizeof *p->x);
    p->value = mrb_xcalloc((size_t)nt + 1, sizeof *p->value);
    p->margin = mrb_xcalloc((size_t)nt + 1, sizeof *p->margin);
}

static void point_copy(mrb_optpoint *to, const mrb_optpoint *from, int nvar, int nt)
{
    memcpy(to->x, from->x, (size_t)nvar * sizeof *to->x);
    memcpy(to->value, from->value, (size_t)nt * sizeof *to->value);
    memcpy(to->margin, from->margin, (size_t)nt * sizeof *to->margin);
    to->objective = from->objective;
    to->mode_ok = from->mode_ok;
}

static int feasible(const mrb_optpoint *p, int nt)
{
    for (int t = 0; t < nt; t++)
        if (!(p->margin[t] >= 0))
            return 0;
    return p->mode_ok;
}

/* The worst violation of p, each target's relative to its scale. */
static double violation(const mrb_optspec *o, const mrb_optpoint *p)
{
    double v = 0;
    for (int t = 0; t < o->ntarget; t++) {
        const mrb_opttarget *tg = &o->target[t];
        double s = tg->kind == MRB_OPT_WINDOW ? (tg->hi - tg->lo) / 2 : tg->kind == MRB_OPT_ROLL ? 90 : 100;
        v = fmax(v, isnan(p->margin[t]) ? HUGE_VAL : -p->margin[t] / s);
    }
    return v;
}

/* Evaluate u unless it is the last design evaluated; record it. */
static void at(ctx *c, const double *u)
{
    int n = c->o->nvar, nt = c->o->ntarget;
    if (c->have && !memcmp(u, c->u, (size_t)n * sizeof *u))
        return;
    memcpy(c->u, u, (size_t)n * sizeof *u);
    c->have = 1;
    mrb_optimum *r = c->r;
    r->hist = mrb_xrealloc(r->hist, (size_t)(r->neval + 1) * sizeof *r->hist);
    mrb_optpoint *p = &r->hist[r->neval++];
    point_alloc(p, n, nt);
    evaluate(c, u, p, c->g);
    c->obj = p->objective;
    int fe = feasible(p, nt), bf = r->neval > 1 && feasible(&r->best, nt);
    if (r->neval == 1 || (fe && !bf) || (fe && bf && p->objective > r->best.objective) ||
        (!fe && !bf && violation(c->o, p) < violation(c->o, &r->best)))
        point_copy(&r->best, p, n, nt);
}

static double objective(unsigned n, const double *u, double *grad, void *data)
{
    (void)n;
    (void)grad;
    ctx *c = data;
    at(c, u);
    if (mrb_interrupted())
        nlopt_force_stop(c->opt);
    return isnan(c->obj) ? 1e3 : -c->obj;   /* NLopt minimises */
}

static void constraints(unsigned mc, double *res, unsigned n, const double *u, double *grad, void *data)
{
    (void)n;
    (void)grad;
    ctx *c = data;
    at(c, u);
    memcpy(res, c->g, mc * sizeof *res);
}

int mrb_optimize(const mrb_model *m, const mrb_analysis *a, mrb_optimum *r, mrb_diag *d)
{
    memset(r, 0, sizeof *r);
    const mrb_optspec *o = a->opt;
    if (!o || !o->nvar || !o->ntarget) {
        mrb_error(d, a->loc, "analysis optimize has no design variable or no target");
        return -1;
    }
    int n = o->nvar, nt = o->ntarget;
    r->nvar = n;
    r->ntarget = nt;
    point_alloc(&r->best, n, nt);
    point_alloc(&r->start, n, nt);
    ctx c = {.m = m, .o = o, .r = r, .d = d};
    c.u = mrb_xcalloc((size_t)n, sizeof *c.u);
    c.g = mrb_xcalloc((size_t)nt, sizeof *c.g);
    double *u = mrb_xcalloc((size_t)n, sizeof *u), *lo = mrb_xcalloc((size_t)n, sizeof *lo);
    double *hi = mrb_xcalloc((size_t)n, sizeof *hi), *tol = mrb_xcalloc((size_t)nt, sizeof *tol);
    for (int j = 0; j < n; j++) {
        double x = NAN;
        for (int i = 0; i < m->nlet; i++)
            if (!strcmp(m->let[i].name, o->var[j].name))
                x = m->let[i].value;
        u[j] = (x - o->var[j].lo) / (o->var[j].hi - o->var[j].lo);
        if (!(u[j] >= 0 && u[j] <= 1)) {
            mrb_warning(d, o->var[j].loc, "optimize: the model's %s = %g is outside its bounds; the search starts "
                        "at the nearest bound", o->var[j].name, x);
            u[j] = u[j] > 1 ? 1 : 0;
        }
        hi[j] = 1;
    }
    at(&c, u);
    point_copy(&r->start, &r->hist[0], n, nt);
    int rc = 0;
    if (!r->start.mode_ok) {
        mrb_error(d, a->loc, "optimize: the starting design fails: %s", c.failed ? c.why : "a target's mode family "
                  "has no mode");
        rc = -1;
    } else {
        nlopt_opt opt = c.opt = nlopt_create(NLOPT_LN_COBYLA, (unsigned)n);
        nlopt_set_lower_bounds(opt, lo);
        nlopt_set_upper_bounds(opt, hi);
        nlopt_set_min_objective(opt, objective, &c);
        for (int t = 0; t < nt; t++)
            tol[t] = 1e-9;
        nlopt_add_inequality_mconstraint(opt, (unsigned)nt, constraints, &c, tol);
        nlopt_set_xtol_abs1(opt, o->tol);
        nlopt_set_maxeval(opt, o->maxeval);
        nlopt_set_initial_step1(opt, 0.1);
        double fmin;
        r->status = (int)nlopt_optimize(opt, u, &fmin);
        nlopt_destroy(opt);
        if (mrb_interrupted())
            rc = -1;
        else if (r->status < 0 && r->status != NLOPT_ROUNDOFF_LIMITED) {
            mrb_error(d, a->loc, "optimize: NLopt failed (status %d)", r->status);
            rc = -1;
        }
    }
    r->feasible = feasible(&r->best, nt);
    free(c.u);
    free(c.g);
    free(u);
    free(lo);
    free(hi);
    free(tol);
    return rc;
}

static void point_free(mrb_optpoint *p)
{
    free(p->x);
    free(p->value);
    free(p->margin);
}

void mrb_optimum_free(mrb_optimum *r)
{
    for (int i = 0; i < r->neval; i++)
        point_free(&r->hist[i]);
    free(r->hist);
    point_free(&r->best);
    point_free(&r->start);
    memset(r, 0, sizeof *r);
}

/* "f engine.z" or "share engine.z" into buf. */
static const char *target_name(const mrb_model *m, const mrb_opttarget *t, char *buf, size_t len)
{
    char lab[300];
    if (t->kind == MRB_OPT_ROLL)
        snprintf(buf, len, "roll %s", m->body[t->dof].name);
    else
        snprintf(buf, len, "%s %s", t->kind == MRB_OPT_WINDOW ? "f" : "share",
                 mrb_dof_label(m, t->dof, lab, sizeof lab));
    return buf;
}

static const char *let_unit(const mrb_model *m, const char *name)
{
    for (int i = 0; i < m->nlet; i++)
        if (!strcmp(m->let[i].name, name))
            return strcmp(m->let[i].unit, "SI") && strcmp(m->let[i].unit, "1") ? m->let[i].unit : "";
    return "";
}

static int write_history(const mrb_model *m, const mrb_analysis *a, const mrb_optimum *r, const char *dir,
                         mrb_diag *d)
{
    const mrb_optspec *o = a->opt;
    char *path = mrb_result_path(dir, "optimize_history", a, ".csv"), buf[400];
    mrb_out op;
    int rc = mrb_out_open(&op, path, d);
    free(path);
    if (rc)
        return MRB_EOUTPUT;
    FILE *f = op.f;
    fprintf(f, "evaluation");
    for (int j = 0; j < o->nvar; j++) {
        const char *u = let_unit(m, o->var[j].name);
        snprintf(buf, sizeof buf, *u ? "%s [%s]" : "%s", o->var[j].name, u);
        fputc(',', f);
        mrb_csv_field(f, buf);
    }
    fprintf(f, ",objective [%%],feasible,best feasible objective [%%]");
    for (int t = 0; t < o->ntarget; t++) {
        char tn[340];
        snprintf(buf, sizeof buf, "%s [%s]", target_name(m, &o->target[t], tn, sizeof tn),
                 o->target[t].kind == MRB_OPT_WINDOW ? "Hz" : o->target[t].kind == MRB_OPT_ROLL ? "deg" : "%");
        fputc(',', f);
        mrb_csv_field(f, buf);
    }
    fputc('\n', f);
    double best = NAN;
    for (int i = 0; i < r->neval; i++) {
        const mrb_optpoint *p = &r->hist[i];
        int fe = feasible(p, o->ntarget);
        if (fe && !(p->objective <= best))
            best = p->objective;
        fprintf(f, "%d", i + 1);
        for (int j = 0; j < o->nvar; j++)
            fprintf(f, ",%.10g", p->x[j]);
        fprintf(f, ",%.10g,%d,%.10g", p->objective, fe, best);
        for (int t = 0; t < o->ntarget; t++)
            fprintf(f, ",%.10g", p->value[t]);
        fputc('\n', f);
    }
    return mrb_out_commit(&op, d) ? MRB_EOUTPUT : 0;
}

/* optimum.param: 'let NAME = VALUE UNIT' of each variable at the optimum. */
static int write_param(const mrb_model *m, const mrb_analysis *a, const mrb_optimum *r, const char *dir, mrb_diag *d)
{
    const mrb_optspec *o = a->opt;
    char *path = mrb_result_path(dir, "optimum", a, ".param");
    mrb_out op;
    int rc = mrb_out_open(&op, path, d);
    free(path);
    if (rc)
        return MRB_EOUTPUT;
    fprintf(op.f, "# the optimum of analysis optimize (line %d of %s)%s: run it with 'mrb -P optimum.param run MODEL'\n",
            a->loc.line, m->file ? m->file : "the model", r->feasible ? "" : ", which does not meet every target");
    for (int j = 0; j < o->nvar; j++) {
        const char *u = let_unit(m, o->var[j].name);
        fprintf(op.f, "let %s = %.17g%s%s\n", o->var[j].name, r->best.x[j], *u ? " " : "", u);
    }
    return mrb_out_commit(&op, d) ? MRB_EOUTPUT : 0;
}

int mrb_write_optimize(FILE *f, const mrb_model *m, const mrb_analysis *a, const mrb_optimum *r, const char *dir,
                       mrb_diag *d)
{
    const mrb_optspec *o = a->opt;
    char buf[400];
    fprintf(f, "\noptimisation (NLopt COBYLA, %d evaluations, status %d): %s\n", r->neval, r->status,
            r->feasible ? "every target met" : "NOT every target met (the least violating design is shown)");
    fprintf(f, "  %-24s %16s %16s %16s %16s  %s\n", "variable", "start", "optimum", "lower", "upper", "unit");
    for (int j = 0; j < o->nvar; j++) {
        const char *u = let_unit(m, o->var[j].name);
        fprintf(f, "  %-24s %16.8g %16.8g %16.8g %16.8g  %s\n", o->var[j].name, r->start.x[j], r->best.x[j],
                o->var[j].lo, o->var[j].hi, *u ? u : "-");
    }
    fprintf(f, "  %-24s %16s %16s %16s %16s  %s\n", "target", "start", "optimum", "bound", "margin", "met");
    for (int t = 0; t < o->ntarget; t++) {
        const mrb_opttarget *tg = &o->target[t];
        char bound[64];
        if (tg->kind == MRB_OPT_WINDOW)
            snprintf(bound, sizeof bound, "%.4g-%.4g Hz", tg->lo, tg->hi);
        else if (tg->kind == MRB_OPT_ROLL)
            snprintf(bound, sizeof bound, "<= %.4g deg", tg->lo * 180 / M_PI);
        else
            snprintf(bound, sizeof bound, ">= %.4g %%", tg->lo);
        fprintf(f, "  %-24s %16.8g %16.8g %16s %16.6g  %s\n", target_name(m, tg, buf, sizeof buf), r->start.value[t],
                r->best.value[t], bound, r->best.margin[t], r->best.margin[t] >= 0 ? "yes" : "NO");
    }
    int ndec = 0;
    for (int t = 0; t < o->ntarget; t++)
        ndec += o->target[t].kind == MRB_OPT_DECOUPLE;
    fprintf(f, "  objective (%s): %.8g at the start, %.8g at the optimum\n",
            ndec ? "the smallest decoupling share, %" : "the smallest window margin, % of its half-width",
            r->start.objective, r->best.objective);
    if (!dir)
        return 0;
    int rc = write_history(m, a, r, dir, d);
    if (!rc)
        rc = write_param(m, a, r, dir, d);
    if (!rc) {
        char *csv = mrb_result_name("optimize_history", a, ".csv"), *gp = mrb_result_name("optimize", a, ".gp");
        int w = mrb_plot_optimize(dir, csv, gp, m, o->nvar, d);
        int drc = mrb_draw_script(f, dir, gp, w, d);
        rc = drc ? drc : rc;
        free(csv);
        free(gp);
    }
    return rc;
}

int mrb_run_optimize(FILE *f, const mrb_model *m, const mrb_analysis *a, const char *dir, mrb_diag *d)
{
    mrb_optimum r;
    if (mrb_optimize(m, a, &r, d)) {
        mrb_optimum_free(&r);
        return -1;
    }
    int rc = mrb_write_optimize(f, m, a, &r, dir, d);
    mrb_optimum_free(&r);
    return rc;
}
