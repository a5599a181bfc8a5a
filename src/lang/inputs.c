/* inputs.c -- the inputs of the random and spectrum analyses: the
 * breakpoints of a PSD, of a design spectrum or of a fragility curve
 * (frequency, value, interpolated log-log), the random inputs with their
 * correlations (checked to be a possible set), and the design spectra of a
 * response spectrum analysis. */
#include "config.h"
#include "lang/eval.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The breakpoints (frequency, value) of psd(...) or of a tuple of pairs
 * (list: the node whose list they are): frequencies above 0 and
 * increasing, values of dimension d above 0 (log-log interpolation), into
 * *f and *v (malloc'd).  Returns their count, 0 after an error. */
int mrbl_read_breakpoints(ev *e, const mrb_node *list, const char *fname, mrb_dim dim, const char *what,
                          const char *units, double **fo, double **vo)
{
    int n = 0;
    for (const mrb_node *p = list->list; p; p = p->next)
        n++;
    if (n < 2) {
        mrb_error(e->d, list->loc, "%s takes two or more breakpoints (frequency, value), got %d", fname, n);
        return 0;
    }
    double *f = mrb_xmalloc((size_t)n * sizeof *f), *v = mrb_xmalloc((size_t)n * sizeof *v);
    int k = 0, ok = 1;
    for (const mrb_node *p = list->list; p && ok; p = p->next, k++) {
        value pv = mrbl_eval(e, p);
        ok = 0;
        if (pv.k == V_ERR)
            break;
        if (p->kind == N_ARG || pv.k != V_TUPLE || pv.n != 2) {
            mrb_error(e->d, p->loc, "breakpoint %d of %s is (frequency, value), such as (20 Hz, %s)", k + 1, fname,
                      units);
            break;
        }
        value fx = pv.it[0], x = pv.it[1];
        if (!mrbl_want_hz(e, p, &fx, "a breakpoint's frequency"))
            break;
        if (x.k == V_NUM && !x.free && !mrbl_dim_ok(&x, dim)) {
            char got[64];
            mrb_error(e->d, p->loc, "%s is in %s, got %s", what, units, mrb_dim_str(x.d, got, sizeof got));
            break;
        }
        if (!mrbl_want_num(e, p, &x, dim, what))
            break;
        if (!(fx.x > 0) || (k > 0 && !(fx.x > f[k - 1]))) {
            mrb_error(e->d, p->loc, "the breakpoints of %s are above 0 Hz and increasing; breakpoint %d is at %g Hz",
                      fname, k + 1, fx.x);
            break;
        }
        if (!(x.x > 0) || !isfinite(x.x)) {
            mrb_error(e->d, p->loc, "%s is above 0 at each breakpoint (log-log interpolation), got %g", what, x.x);
            break;
        }
        f[k] = fx.x;
        v[k] = x.x;
        ok = 1;
    }
    if (!ok) {
        free(f);
        free(v);
        return 0;
    }
    *fo = f;
    *vo = v;
    return n;
}

/* 'input AXIS = psd((f1, S1), (f2, S2), ...)': a base acceleration PSD
 * along a global axis, S in (m/s^2)^2/Hz (gn^2/Hz); 'input LOAD = psd(...)':
 * the force (N^2/Hz) or moment ((N*m)^2/Hz) of a load defined before,
 * along its direction at its point.  Breakpoints have frequencies above 0
 * and increasing.  Returns 0 after an error. */
int mrbl_random_input(ev *e, mrb_analysis *a, const mrb_node *s)
{
    static const char *const axes[3] = {"x", "y", "z"};
    const mrb_model *m = e->m;
    if (!s->b || s->op) {
        mrb_error(e->d, s->loc, "write 'input z = psd(...)' (the base acceleration along x, y or z) or "
                  "'input LOAD = psd(...)' (the force or moment of a load)");
        return 0;
    }
    const char *name = mrbl_ident(e, s->b);
    if (!name)
        return 0;
    mrb_rinput in;
    memset(&in, 0, sizeof in);
    in.axis = -1;
    in.load = -1;
    in.loc = s->b->loc;
    for (int k = 0; k < 3; k++)
        if (!strcmp(name, axes[k]))
            in.axis = k;
    mrb_dim dpsd = {{0, 2, -3, 0, 0}};            /* (m/s^2)^2 / Hz */
    const char *what = "a base acceleration PSD", *units = "gn^2/Hz or (m/s^2)^2/Hz";
    if (in.axis < 0) {
        in.load = mrb_tab_get(&e->loads, name);
        if (in.load < 0) {
            mrb_error(e->d, s->b->loc, "'%s' is neither a base axis (x, y or z) nor a load defined before this "
                      "analysis", name);
            return 0;
        }
        const mrb_load *ld = &m->load[in.load];
        double F[2][3] = {{0}};
        for (int t = 0; t < ld->nterm; t++)
            for (int k = 0; k < 3; k++)
                F[ld->term[t].what == MRB_LOAD_MOMENT][k] += ld->term[t].amp[k];
        double nf = sqrt(F[0][0] * F[0][0] + F[0][1] * F[0][1] + F[0][2] * F[0][2]);
        double nm = sqrt(F[1][0] * F[1][0] + F[1][1] * F[1][1] + F[1][2] * F[1][2]);
        if ((nf > 0) == (nm > 0)) {
            mrb_error(e->d, s->b->loc, nf > 0 ? "load '%s' has a force and a moment: a random input is one of them "
                      "(give each its own load, and 'correlation' if they are one signal)"
                      : "load '%s' has no force or moment to give the input's direction", name);
            return 0;
        }
        in.moment = nm > 0;
        for (int k = 0; k < 3; k++)
            in.dir[k] = F[in.moment][k] / (in.moment ? nm : nf);
        dpsd = in.moment ? (mrb_dim){{2, 4, -3, 0, 0}} : (mrb_dim){{2, 2, -3, 0, 0}};
        what = in.moment ? "a moment PSD" : "a force PSD";
        units = in.moment ? "(N*m)^2/Hz" : "N^2/Hz";
    }
    for (int k = 0; k < a->nrin; k++)
        if (!strcmp(a->rin[k].name, name)) {
            mrb_error(e->d, s->loc, "the input %s%s is given twice", in.axis >= 0 ? "along " : "", name);
            return 0;
        }
    const mrb_node *c = s->a;
    if (c->kind != N_CALL || strcmp(c->s, "psd")) {
        mrb_error(e->d, c->loc, "an input is a spectrum: psd((f1, S1), (f2, S2), ...) with S in %s", units);
        return 0;
    }
    int n = mrbl_read_breakpoints(e, c, "psd()", dpsd, what, units, &in.f, &in.s);
    if (!n)
        return 0;
    in.n = n;
    in.name = mrb_xstrdup(name);
    a->rin = mrb_xrealloc(a->rin, (size_t)(a->nrin + 1) * sizeof *a->rin);
    a->rin[a->nrin++] = in;
    return 1;
}

/* 'correlation (A, B) = rho': inputs A and B given before are correlated,
 * S_AB = rho sqrt(S_A S_B), -1 <= rho <= 1.  Returns 0 after an error. */
int mrbl_random_correlation(ev *e, mrb_analysis *a, const mrb_node *s)
{
    if (s->op != 2 || !s->b || s->b->n != 2) {
        mrb_error(e->d, s->loc, "write 'correlation (A, B) = rho': two inputs of this analysis and their "
                  "correlation coefficient, from -1 to 1");
        return 0;
    }
    int ix[2];
    const mrb_node *nd = s->b->list;
    for (int t = 0; t < 2; t++, nd = nd->next) {
        const char *nm = nd->kind == N_ID ? mrbl_ident(e, nd) : NULL;
        ix[t] = -1;
        for (int k = 0; nm && k < a->nrin; k++)
            if (!strcmp(a->rin[k].name, nm))
                ix[t] = k;
        if (ix[t] < 0) {
            mrb_error(e->d, nd->loc, "a correlation joins two inputs given before it in this analysis ('input %s "
                      "= psd(...)')", nm ? nm : "x");
            return 0;
        }
    }
    if (ix[0] == ix[1]) {
        mrb_error(e->d, s->b->loc, "a correlation joins two different inputs");
        return 0;
    }
    for (int k = 0; k < a->nrcorr; k++)
        if ((a->rcorr[k].i == ix[0] && a->rcorr[k].j == ix[1]) || (a->rcorr[k].i == ix[1] && a->rcorr[k].j == ix[0])) {
            mrb_error(e->d, s->loc, "the correlation of %s and %s is given twice", a->rin[ix[0]].name,
                      a->rin[ix[1]].name);
            return 0;
        }
    value v = mrbl_eval(e, s->a);
    if (!mrbl_want_num(e, s->a, &v, mrb_dim_none, "a correlation coefficient"))
        return 0;
    if (!(v.x >= -1 && v.x <= 1)) {
        mrb_error(e->d, s->a->loc, "a correlation coefficient is from -1 to 1, got %g", v.x);
        return 0;
    }
    a->rcorr = mrb_xrealloc(a->rcorr, (size_t)(a->nrcorr + 1) * sizeof *a->rcorr);
    a->rcorr[a->nrcorr++] = (mrb_rcorr){ix[0] < ix[1] ? ix[0] : ix[1], ix[0] < ix[1] ? ix[1] : ix[0], v.x, s->loc};
    return 1;
}

/* The correlation matrix of the inputs is a covariance: positive
 * semidefinite (Cholesky with a tolerance).  Returns 0 if not. */
int mrbl_correlations_valid(const mrb_analysis *a)
{
    int n = a->nrin;
    double *R = mrb_xcalloc((size_t)n * (size_t)n + 1, sizeof *R);
    for (int i = 0; i < n; i++)
        R[i * n + i] = 1;
    for (int k = 0; k < a->nrcorr; k++)
        R[a->rcorr[k].i * n + a->rcorr[k].j] = R[a->rcorr[k].j * n + a->rcorr[k].i] = a->rcorr[k].rho;
    int ok = 1;
    for (int j = 0; j < n && ok; j++) {
        double d = R[j * n + j];
        for (int k = 0; k < j; k++)
            d -= R[j * n + k] * R[j * n + k];
        if (d < -1e-12)
            ok = 0;
        d = d > 0 ? sqrt(d) : 0;
        R[j * n + j] = d;
        for (int i = j + 1; i < n && ok; i++) {
            double x = R[i * n + j];
            for (int k = 0; k < j; k++)
                x -= R[i * n + k] * R[j * n + k];
            if (d > 1e-9)
                R[i * n + j] = x / d;
            else if (fabs(x) > 1e-9)
                ok = 0;                       /* a fully correlated pair, and a third that breaks it */
            else
                R[i * n + j] = 0;
        }
    }
    free(R);
    return ok;
}

/* 'input AXIS = spectrum((f1, A1), ...)', 'combine srss|cqc|abs', 'zeta Z':
 * a response spectrum analysis.  Returns 0 after an error. */
int mrbl_spectrum_setting(ev *e, mrb_analysis *a, const mrb_node *s)
{
    if (!strcmp(s->s, "input")) {
        static const char *const axes[3] = {"x", "y", "z"};
        int j = -1;
        for (int k = 0; s->b && !s->op && k < 3; k++)
            if (!strcmp(s->b->s, axes[k]) && !s->b->ix)
                j = k;
        if (j < 0) {
            mrb_error(e->d, s->loc, "write 'input x = spectrum(...)', 'input y = ...' or 'input z = ...': the design "
                      "shock spectrum along a global axis of the base");
            return 0;
        }
        for (int k = 0; k < a->nrin; k++)
            if (a->rin[k].axis == j) {
                mrb_error(e->d, s->loc, "the input along %s is given twice", axes[j]);
                return 0;
            }
        const mrb_node *c = s->a;
        if (c->kind != N_CALL || strcmp(c->s, "spectrum")) {
            mrb_error(e->d, c->loc, "an input is a design spectrum: spectrum((f1, A1), (f2, A2), ...), A the peak "
                      "acceleration in gn or m/s^2");
            return 0;
        }
        mrb_rinput in;
        memset(&in, 0, sizeof in);
        in.axis = j;
        in.load = -1;
        in.loc = s->b->loc;
        in.n = mrbl_read_breakpoints(e, c, "spectrum()", mrb_dim_accel, "a design spectrum", "gn or m/s^2", &in.f, &in.s);
        if (!in.n)
            return 0;
        in.name = mrb_xstrdup(axes[j]);
        a->rin = mrb_xrealloc(a->rin, (size_t)(a->nrin + 1) * sizeof *a->rin);
        a->rin[a->nrin++] = in;
        return 1;
    }
    if (!strcmp(s->s, "combine")) {
        static const char *const how[3] = {"srss", "cqc", "abs"};
        const char *w = s->a && s->a->kind == N_ID && !s->a->ix ? s->a->s : "";
        for (int k = 0; k < 3; k++)
            if (!strcmp(w, how[k])) {
                a->combine = k;
                return 1;
            }
        mrb_error(e->d, s->a ? s->a->loc : s->loc, "combine expects srss (square root of the sum of squares), cqc "
                  "(complete quadratic combination, with the modes' damping) or abs (the absolute sum)");
        return 0;
    }
    value v = mrbl_eval(e, s->a);
    if (!mrbl_want_num(e, s->a, &v, mrb_dim_none, "zeta"))
        return 0;
    if (!(v.x > 0) || !(v.x < 1)) {
        mrb_error(e->d, s->a->loc, "zeta is a damping ratio above 0 and below 1, got %g (5 %% is 0.05)", v.x);
        return 0;
    }
    a->zeta = v.x;
    return 1;
}

