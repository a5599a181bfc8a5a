/* call.c -- calls: the time functions (step, rect, ramp, halfsine, sine, table,
 * and the shock pulses haversine, sawtooth, isawtooth, trapezoid)
 * and the mathematical functions, with their arguments bound by position or name. */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- calls ------------------------------------------------------------------ */


/* Bind the arguments of call n to params (positional, then by name). */
int mrbl_bind(ev *e, const mrb_node *n, const char *fname, const param *p, int np, double *out)
{
    int set[8] = {0}, pos = 0, ok = 1;
    char b1[48], b2[48];
    for (const mrb_node *a = n->list; a; a = a->next) {
        int idx;
        const mrb_node *vx = a;
        if (a->kind == N_ARG) {
            idx = -1;
            for (int i = 0; i < np; i++)
                if (!strcmp(p[i].name, a->s))
                    idx = i;
            if (idx < 0) {
                const char *cand[8];
                for (int i = 0; i < np; i++)
                    cand[i] = p[i].name;
                const char *hint = mrb_suggest(a->s, cand, (size_t)np);
                mrb_error(e->d, a->loc, "%s() has no parameter '%s'%s%s%s", fname, a->s,
                          hint ? " (did you mean '" : "", hint ? hint : "", hint ? "'?)" : "");
                ok = 0;
                continue;
            }
            vx = a->a;
        } else {
            idx = pos++;
            if (idx >= np) {
                mrb_error(e->d, a->loc, "%s() takes at most %d argument%s", fname, np, np == 1 ? "" : "s");
                return 0;
            }
        }
        if (set[idx]) {
            mrb_error(e->d, a->loc, "%s(): '%s' is given twice", fname, p[idx].name);
            ok = 0;
            continue;
        }
        value v = mrbl_eval(e, vx);
        if (v.k == V_ERR) {
            ok = 0;
            continue;
        }
        if (v.k != V_NUM) {
            mrb_error(e->d, vx->loc, "%s(): '%s' expects a number in %s, got %s", fname, p[idx].name,
                      mrbl_dstr(p[idx].dim, b1), mrbl_kind_name(&v));
            ok = 0;
            continue;
        }
        if (!mrbl_dim_ok(&v, p[idx].dim)) {
            mrb_error(e->d, vx->loc, "%s(): '%s' expects %s, got %s%s", fname, p[idx].name,
                      mrbl_dstr(p[idx].dim, b1), mrbl_dstr(v.d, b2), mrbl_dim_hint(p[idx].dim, v.d));
            ok = 0;
            continue;
        }
        set[idx] = 1;
        out[idx] = p[idx].dim.e[MRB_DIM_CYCLE] ? mrbl_hz(&v) : v.x;
    }
    for (int i = 0; i < np; i++)
        if (!set[i]) {
            if (p[i].required && ok) {
                mrb_error(e->d, n->loc, "%s() needs '%s' (%s)", fname, p[i].name, mrbl_dstr(p[i].dim, b1));
                ok = 0;
            }
            out[i] = p[i].def;
        }
    return ok;
}

value mrbl_tfunc_value(ev *e, mrb_tfunc f)
{
    mrb_tfunc *p = mrb_arena_alloc(&e->perm, sizeof *p);
    *p = f;
    value v = {.k = V_TFUNC, .f = p};
    return v;
}

static value call_tfunc(ev *e, const mrb_node *n)
{
    const mrb_dim S = mrb_dim_time;
    double a[4];
    mrb_tfunc f;
    memset(&f, 0, sizeof f);
    const char *s = n->s;
    if (!strcmp(s, "rect") || !strcmp(s, "halfsine")) {
        static const param p[] = {{"start", {{0, 0, 1}}, 0, 0}, {"width", {{0, 0, 1}}, 1, 0}};
        if (!mrbl_bind(e, n, s, p, 2, a))
            return err_value;
        if (a[1] <= 0) {
            mrb_error(e->d, n->loc, "%s(): 'width' must be positive", s);
            return err_value;
        }
        f.kind = s[0] == 'r' ? MRB_TF_RECT : MRB_TF_HALFSINE;
        f.start = a[0];
        f.width = a[1];
    } else if (!strcmp(s, "haversine") || !strcmp(s, "sawtooth") || !strcmp(s, "isawtooth") ||
               !strcmp(s, "trapezoid")) {
        /* the shock pulses: their duration, and the edges that may take time */
        static const param ph[] = {{"start", {{0, 0, 1}}, 0, 0}, {"width", {{0, 0, 1}}, 1, 0}};
        static const param ps[] = {{"start", {{0, 0, 1}}, 0, 0}, {"width", {{0, 0, 1}}, 1, 0},
                                   {"fall", {{0, 0, 1}}, 0, 0}};
        static const param pi[] = {{"start", {{0, 0, 1}}, 0, 0}, {"width", {{0, 0, 1}}, 1, 0},
                                   {"rise", {{0, 0, 1}}, 0, 0}};
        static const param pt[] = {{"start", {{0, 0, 1}}, 0, 0}, {"rise", {{0, 0, 1}}, 1, 0},
                                   {"width", {{0, 0, 1}}, 1, 0}, {"fall", {{0, 0, 1}}, 1, 0}};
        int kind = s[0] == 'h' ? MRB_TF_HAVERSINE : s[0] == 's' ? MRB_TF_SAWTOOTH : s[0] == 'i' ? MRB_TF_ISAWTOOTH
                                                                                              : MRB_TF_TRAPEZOID;
        const param *p = kind == MRB_TF_HAVERSINE ? ph : kind == MRB_TF_SAWTOOTH ? ps : kind == MRB_TF_ISAWTOOTH ? pi : pt;
        int np = kind == MRB_TF_HAVERSINE ? 2 : kind == MRB_TF_TRAPEZOID ? 4 : 3;
        if (!mrbl_bind(e, n, s, p, np, a))
            return err_value;
        f.kind = kind;
        f.start = a[0];
        if (kind == MRB_TF_TRAPEZOID) {
            f.rise = a[1];
            f.width = a[2];
            f.fall = a[3];
        } else {
            f.width = a[1];
            f.fall = kind == MRB_TF_SAWTOOTH ? a[2] : 0;
            f.rise = kind == MRB_TF_ISAWTOOTH ? a[2] : 0;
        }
        if (kind == MRB_TF_TRAPEZOID && f.width > 0 && f.rise == 0 && f.fall == 0) {
            mrb_error(e->d, n->loc, "trapezoid(): with no 'rise' and no 'fall' it is rect(start, width)");
            return err_value;
        }
        if (!(f.width > 0) || f.rise < 0 || f.fall < 0) {
            mrb_error(e->d, n->loc, "%s(): %s", s,
                      kind == MRB_TF_TRAPEZOID ? "'rise', 'width' and 'fall' must not be negative, and 'width' "
                                                 "positive" : "'width' must be positive, and its edges not negative");
            return err_value;
        }
    } else if (!strcmp(s, "step")) {
        static const param p[] = {{"start", {{0, 0, 1}}, 0, 0}};
        if (!mrbl_bind(e, n, s, p, 1, a))
            return err_value;
        f.kind = MRB_TF_STEP;
        f.start = a[0];
    } else if (!strcmp(s, "ramp")) {
        static const param p[] = {{"start", {{0, 0, 1}}, 0, 0}, {"duration", {{0, 0, 1}}, 1, 0}};
        if (!mrbl_bind(e, n, s, p, 2, a))
            return err_value;
        if (a[1] <= 0) {
            mrb_error(e->d, n->loc, "ramp(): 'duration' must be positive");
            return err_value;
        }
        f.kind = MRB_TF_RAMP;
        f.start = a[0];
        f.width = a[1];
    } else if (!strcmp(s, "sine")) {
        static const param p[] = {{"freq", {{0, 0, -1, 0, 1}}, 1, 0}, {"phase", {{0, 0, 0}}, 0, 0},
                                  {"start", {{0, 0, 1}}, 0, -INFINITY}};
        if (!mrbl_bind(e, n, s, p, 3, a))
            return err_value;
        if (a[0] <= 0) {
            mrb_error(e->d, n->loc, "sine(): 'freq' must be positive");
            return err_value;
        }
        f.kind = MRB_TF_SINE;
        f.freq = a[0];
        f.phase = a[1];
        f.start = a[2];
    } else if (n->list && n->list->kind == N_STRING) {  /* table("file.csv", ...) */
        return mrbl_table_file(e, n);
    } else {                                        /* table((t, v), ...) */
        f.kind = MRB_TF_TABLE;
        f.n = n->n;
        if (f.n < 2) {
            mrb_error(e->d, n->loc, "table() needs at least two points (t, value)");
            return err_value;
        }
        f.t = mrb_arena_alloc(&e->perm, (size_t)f.n * sizeof *f.t);
        f.v = mrb_arena_alloc(&e->perm, (size_t)f.n * sizeof *f.v);
        int i = 0;
        char b1[48];
        for (const mrb_node *a1 = n->list; a1; a1 = a1->next, i++) {
            value v = mrbl_eval(e, a1);
            if (v.k == V_ERR)
                return err_value;
            if (v.k != V_TUPLE || v.n != 2 || v.it[0].k != V_NUM || v.it[1].k != V_NUM) {
                mrb_error(e->d, a1->loc, "table() point %d must be (time, value)", i + 1);
                return err_value;
            }
            if (!mrbl_dim_ok(&v.it[0], S)) {
                mrb_error(e->d, a1->loc, "table() point %d: time expects s, got %s", i + 1, mrbl_dstr(v.it[0].d, b1));
                return err_value;
            }
            if (!mrbl_dim_ok(&v.it[1], mrb_dim_none)) {
                mrb_error(e->d, a1->loc, "table() point %d: the value is a dimensionless factor, got %s "
                          "(put the unit on the amplitude)", i + 1, mrbl_dstr(v.it[1].d, b1));
                return err_value;
            }
            f.t[i] = v.it[0].x;
            f.v[i] = v.it[1].x;
            if (i > 0 && !(f.t[i] > f.t[i - 1])) {
                mrb_error(e->d, a1->loc, "table() times must increase: point %d is not after point %d", i + 1, i);
                return err_value;
            }
        }
    }
    return mrbl_tfunc_value(e, f);
}

const char *mrbl_dim_hint(mrb_dim want, mrb_dim got)
{
    if (mrb_dim_eq(want, mrb_dim_accel) && mrb_dim_eq(got, mrb_dim_mass))
        return " (g is the gram, a mass: write gn for the standard gravity, 9.80665 m/s^2)";
    if (mrb_dim_eq(mrb_dim_mul(got, mrb_dim_accel), want) && want.e[0] == 1)
        return " (lb is the pound of mass: write lbf for the pound-force, and N rather than kg)";
    return "";
}

double mrbl_hz(const value *v)
{
    if (v->d.e[MRB_DIM_ANGLE] == 1 && v->d.e[MRB_DIM_CYCLE] == 0)
        return v->x / (2 * M_PI);            /* rad/s, deg/s: an angle per second */
    return v->x;                             /* Hz, rpm, 1/s */
}

int mrbl_want_hz(ev *e, const mrb_node *n, value *v, const char *what)
{
    if (!mrbl_want_num(e, n, v, mrb_dim_hz, what))
        return 0;
    v->x = mrbl_hz(v);
    return 1;
}

int mrbl_want_num(ev *e, const mrb_node *n, const value *v, mrb_dim d, const char *what)
{
    char b1[48], b2[48];
    if (v->k == V_ERR)
        return 0;
    if (v->k != V_NUM) {
        mrb_error(e->d, n->loc, "%s expects a number, got %s", what, mrbl_kind_name(v));
        return 0;
    }
    if (!mrbl_dim_ok(v, d)) {
        mrb_error(e->d, n->loc, "%s expects %s, got %s%s", what, mrbl_dstr(d, b1), mrbl_dstr(v->d, b2),
                  mrbl_dim_hint(d, v->d));
        return 0;
    }
    return 1;
}

static value call_math(ev *e, const mrb_node *n)
{
    const char *s = n->s;
    value arg[3];
    int na = 0;
    char b1[48], b2[48];
    for (const mrb_node *a = n->list; a; a = a->next) {
        if (a->kind == N_ARG) {
            mrb_error(e->d, a->loc, "%s() takes no named arguments", s);
            return err_value;
        }
        if (na == 3) {
            mrb_error(e->d, a->loc, "too many arguments to %s()", s);
            return err_value;
        }
        arg[na] = mrbl_eval(e, a);
        if (arg[na].k == V_ERR)
            return err_value;
        na++;
    }
    int want = (!strcmp(s, "atan2") || !strcmp(s, "min") || !strcmp(s, "max") || !strcmp(s, "hypot") ||
                !strcmp(s, "dot") || !strcmp(s, "cross")) ? 2 : 1;
    if (na != want) {
        mrb_error(e->d, n->loc, "%s() takes %d argument%s, got %d", s, want, want == 1 ? "" : "s", na);
        return err_value;
    }
    if (!strcmp(s, "norm") || !strcmp(s, "dot") || !strcmp(s, "cross")) {
        for (int i = 0; i < na; i++)
            if (arg[i].k != V_TUPLE || arg[i].n != 3) {
                mrb_error(e->d, n->loc, "%s() expects 3-vectors", s);
                return err_value;
            }
        mrb_dim vd[2] = {mrb_dim_none, mrb_dim_none};
        int allfree = 1;
        for (int i = 0; i < na; i++) {
            int have = 0;
            for (int j = 0; j < 3; j++) {
                const value *c = &arg[i].it[j];
                if (c->k != V_NUM) {
                    mrb_error(e->d, n->loc, "%s() expects vectors of numbers", s);
                    return err_value;
                }
                if (c->free)
                    continue;
                allfree = 0;
                if (have && !mrb_dim_eq(c->d, vd[i])) {
                    mrb_error(e->d, n->loc, "%s(): the components of a vector must share one unit", s);
                    return err_value;
                }
                vd[i] = c->d;
                have = 1;
            }
        }
        double a[3], b[3];
        for (int j = 0; j < 3; j++) {
            a[j] = arg[0].it[j].x;
            b[j] = na > 1 ? arg[1].it[j].x : 0;
        }
        mrb_dim d = na > 1 ? mrb_dim_mul(vd[0], vd[1]) : vd[0];
        value res;
        if (s[0] == 'n' || s[0] == 'd') {
            res = mrbl_num(s[0] == 'n' ? sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
                                  : a[0] * b[0] + a[1] * b[1] + a[2] * b[2], d);
            res.free = allfree;
            return res;
        }
        double c[3];
        mrb_cross(a, b, c);
        value r = {.k = V_TUPLE, .n = 3, .it = mrb_arena_alloc(&e->tmp, 3 * sizeof *r.it)};
        for (int j = 0; j < 3; j++) {
            r.it[j] = mrbl_num(c[j], d);
            r.it[j].free = allfree;
        }
        return r;
    }
    for (int i = 0; i < na; i++)
        if (arg[i].k != V_NUM) {
            mrb_error(e->d, n->loc, "%s() expects numbers, got %s", s, mrbl_kind_name(&arg[i]));
            return err_value;
        }
    double x = arg[0].x, r;
    value res;
    if (want == 2) {
        if (!arg[0].free && !arg[1].free && !mrb_dim_eq(arg[0].d, arg[1].d)) {
            mrb_error(e->d, n->loc, "%s(): both arguments need the same unit, got %s and %s", s,
                      mrbl_dstr(arg[0].d, b1), mrbl_dstr(arg[1].d, b2));
            return err_value;
        }
        double y = arg[1].x;
        mrb_dim d = arg[0].free ? arg[1].d : arg[0].d;
        if (!strcmp(s, "atan2"))
            return mrbl_numw(atan2(x, y));
        res = mrbl_num(!strcmp(s, "min") ? fmin(x, y) : !strcmp(s, "max") ? fmax(x, y) : hypot(x, y), d);
        res.free = arg[0].free && arg[1].free;
        return res;
    }
    if (!strcmp(s, "abs")) {
        res = arg[0];
        res.x = fabs(x);
        return res;
    }
    if (!strcmp(s, "sqrt")) {
        mrb_dim d = mrb_dim_none;
        for (int i = 0; i < 3; i++)
            if (arg[0].d.e[i] % 2) {
                mrb_error(e->d, n->loc, "sqrt() of %s has no whole dimension", mrbl_dstr(arg[0].d, b1));
                return err_value;
            }
        if (x < 0) {
            mrb_error(e->d, n->loc, "sqrt() of a negative number");
            return err_value;
        }
        for (int i = 0; i < 5; i++)
            d.e[i] = (signed char)(arg[0].d.e[i] / 2);
        res = mrbl_num(sqrt(x), d);
        res.free = arg[0].free;
        return res;
    }
    if (!mrbl_dim_ok(&arg[0], mrb_dim_none)) {
        mrb_error(e->d, n->loc, "%s() expects a dimensionless argument (an angle in rad or deg), got %s",
                  s, mrbl_dstr(arg[0].d, b1));
        return err_value;
    }
    if ((!strcmp(s, "asin") || !strcmp(s, "acos")) && fabs(x) > 1) {
        mrb_error(e->d, n->loc, "%s() of a number outside [-1, 1]", s);
        return err_value;
    }
    if (!strcmp(s, "log") && x <= 0) {
        mrb_error(e->d, n->loc, "log() of a number that is not positive");
        return err_value;
    }
    r = !strcmp(s, "sin") ? sin(x) : !strcmp(s, "cos") ? cos(x) : !strcmp(s, "tan") ? tan(x)
      : !strcmp(s, "asin") ? asin(x) : !strcmp(s, "acos") ? acos(x) : !strcmp(s, "atan") ? atan(x)
      : !strcmp(s, "exp") ? exp(x) : log(x);
    if (!isfinite(r)) {
        mrb_error(e->d, n->loc, "%s() is not a finite number here", s);
        return err_value;
    }
    /* a pure number: it fits wherever a plain number does (1e5 * cos(10 deg)) */
    res = mrbl_numw(r);
    return res;
}

/* An orientation as a value of the statement (e->tmp: a let copies it). */
static value rot_value(ev *e, const double T[9])
{
    double *p = mrb_arena_alloc(&e->tmp, 9 * sizeof *p);
    memcpy(p, T, 9 * sizeof *p);
    value v = {.k = V_ROT, .rot = p};
    return v;
}

/* axes(P = u, Q = v, R = w): two of the three axes of a frame, as CAD gives
 * them, the third by the right-hand rule (P x Q = R).  The first one given
 * is kept; the second is made perpendicular to it, with a warning when it
 * was more than 0.1 degree off. */
static value call_axes(ev *e, const mrb_node *n)
{
    static const char *const ax[3] = {"P", "Q", "R"};
    double v[3][3];
    int given[3] = {0, 0, 0}, order[3], ng = 0;
    const mrb_node *where[3] = {NULL, NULL, NULL};
    for (const mrb_node *a = n->list; a; a = a->next) {
        int k = -1;
        if (a->kind == N_ARG)
            for (int i = 0; i < 3; i++)
                if (!strcmp(a->s, ax[i]))
                    k = i;
        if (k < 0) {
            mrb_error(e->d, a->loc, "axes() takes two of P = (x, y, z), Q = (x, y, z) and R = (x, y, z)%s",
                      a->kind == N_ARG ? "" : ", each with its name");
            return err_value;
        }
        if (given[k]) {
            mrb_error(e->d, a->loc, "axis %s is given twice", ax[k]);
            return err_value;
        }
        value x = mrbl_eval(e, a->a);
        if (!mrbl_want_vec(e, a->a, &x, 3, mrb_dim_none, "an axis", 0, v[k]))
            return err_value;
        double len = mrb_v3_norm(v[k]);
        if (!(len > 0) || !isfinite(len)) {
            mrb_error(e->d, a->a->loc, "axis %s has no direction (its length is %g)", ax[k], len);
            return err_value;
        }
        for (int i = 0; i < 3; i++)
            v[k][i] /= len;
        given[k] = 1;
        where[k] = a;
        order[ng++] = k;            /* at most 3: no axis is given twice */
    }
    if (ng != 2) {
        mrb_error(e->d, n->loc, "axes() takes two of P, Q and R (the third follows by the right-hand rule), got %d",
                  ng);
        return err_value;
    }
    int a = order[0], b = order[1];
    double c = mrb_v3_dot(v[a], v[b]), x[3];
    mrb_cross(v[a], v[b], x);
    if (mrb_v3_norm(x) < 1e-9) {
        mrb_error(e->d, where[b]->loc, "axes %s and %s are parallel: they must be two different directions", ax[a],
                  ax[b]);
        return err_value;
    }
    if (fabs(c) > sin(0.1 * M_PI / 180))
        mrb_warning(e->d, where[b]->loc, "axes %s and %s are %.4g degrees apart, not 90: %s is made perpendicular "
                    "to %s", ax[a], ax[b], acos(fmax(-1, fmin(1, c))) * 180 / M_PI, ax[b], ax[a]);
    for (int i = 0; i < 3; i++)
        v[b][i] -= c * v[a][i];
    double lb = mrb_v3_norm(v[b]);
    for (int i = 0; i < 3; i++)
        v[b][i] /= lb;
    /* the third: P = Q x R, Q = R x P, R = P x Q */
    int t = 3 - a - b;
    mrb_cross(v[(t + 1) % 3], v[(t + 2) % 3], v[t]);
    double T[9];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            T[3 * i + k] = fabs(v[k][i]) < 1e-15 ? 0 : v[k][i];    /* no -0 in the reports */
    return rot_value(e, T);
}

static value call_orientation(ev *e, const mrb_node *n)
{
    if (!strcmp(n->s, "axes"))
        return call_axes(e, n);
    double a[3], T[9];
    if (!mrbl_int_args(e, n, 3, a, mrb_dim_none))
        return err_value;
    mrb_euler(n->s, a, T);
    return rot_value(e, T);
}

value mrbl_call(ev *e, const mrb_node *n)
{
    const char *s = n->s;
    if (!strcmp(s, "rect") || !strcmp(s, "step") || !strcmp(s, "ramp") || !strcmp(s, "halfsine") ||
        !strcmp(s, "sine") || !strcmp(s, "table") || !strcmp(s, "haversine") || !strcmp(s, "sawtooth") ||
        !strcmp(s, "isawtooth") || !strcmp(s, "trapezoid"))
        return call_tfunc(e, n);
    if (mrbl_is_math(s))
        return call_math(e, n);
    if (mrb_euler_valid(s) || !strcmp(s, "axes"))
        return call_orientation(e, n);
    const char *hint = mrb_suggest(s, mrbl_functions, mrbl_nfunctions);
    if (hint)
        mrb_error(e->d, n->loc, "unknown function '%s' (did you mean '%s'?)", s, hint);
    else
        mrb_error(e->d, n->loc, "unknown function '%s'", s);
    return err_value;
}
