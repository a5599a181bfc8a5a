/* value.c -- values with dimensions, their arithmetic, and the names they are bound to
 * (lets, loop variables, type parameters), with "did you mean" for unknown ones. */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- values ------------------------------------------------------------ */


static value *vnew(ev *e, int k)
{
    value *v = mrb_arena_alloc(&e->tmp, sizeof *v);
    v->k = k;
    return v;
}

int mrbl_dim_ok(const value *v, mrb_dim d)
{
    return v->free || mrb_dim_eq(v->d, d);
}

const char *mrbl_kind_name(const value *v)
{
    switch (v->k) {
    case V_NUM: return "a number";
    case V_TUPLE: return "a vector";
    case V_TFUNC: return "a time function";
    case V_SIGNAL: return "a load history";
    case V_STRING: return "a string";
    case V_ROT: return "an orientation";
    default: return "an invalid value";
    }
}

const char *mrbl_dstr(mrb_dim d, char *buf)
{
    return mrb_dim_str(d, buf, 48);
}

/* Deep copy into an arena (let values must outlive their statement). */
value mrbl_copy_value(mrb_arena *a, const value *v)
{
    value r = *v;
    if (v->k == V_TUPLE) {
        r.it = mrb_arena_alloc(a, (size_t)v->n * sizeof *r.it);
        for (int i = 0; i < v->n; i++)
            r.it[i] = mrbl_copy_value(a, &v->it[i]);
    } else if (v->k == V_ROT) {
        double *T = mrb_arena_alloc(a, 9 * sizeof *T);
        memcpy(T, v->rot, 9 * sizeof *T);
        r.rot = T;
    } else if (v->k == V_SIGNAL) {
        r.t = mrb_arena_alloc(a, (size_t)v->n * sizeof *r.t);
        for (int i = 0; i < v->n; i++) {
            r.t[i].f = v->t[i].f;
            r.t[i].amp = mrb_arena_alloc(a, sizeof *r.t[i].amp);
            *r.t[i].amp = mrbl_copy_value(a, v->t[i].amp);
        }
    }
    return r;
}

static value compare(ev *e, int op, value a, value b, mrb_loc loc);

/* ---- arithmetic ---------------------------------------------------------- */

value mrbl_signal_of(ev *e, const value *v)
{
    value r = err_value;
    r.k = V_SIGNAL;
    if (v->k == V_SIGNAL)
        return *v;
    r.n = 1;
    r.t = mrb_arena_alloc(&e->tmp, sizeof *r.t);
    if (v->k == V_TFUNC) {
        r.t[0].amp = vnew(e, V_NUM);
        *r.t[0].amp = mrbl_num(1, mrb_dim_none);
        r.t[0].f = v->f;
    } else {
        r.t[0].amp = vnew(e, V_NUM);
        *r.t[0].amp = *v;
    }
    return r;
}


static value map2(ev *e, int op, const value *a, const value *b, mrb_loc loc)
{
    /* tuple (op) tuple elementwise, tuple (op) number broadcast */
    int n = a->k == V_TUPLE ? a->n : b->n;
    if (a->k == V_TUPLE && b->k == V_TUPLE && a->n != b->n) {
        mrb_error(e->d, loc, "vectors of different lengths (%d and %d)", a->n, b->n);
        return err_value;
    }
    value r = {.k = V_TUPLE, .n = n, .it = mrb_arena_alloc(&e->tmp, (size_t)n * sizeof *r.it)};
    for (int i = 0; i < n; i++) {
        r.it[i] = mrbl_arith(e, op, a->k == V_TUPLE ? a->it[i] : *a, b->k == V_TUPLE ? b->it[i] : *b, loc);
        if (r.it[i].k == V_ERR)
            return err_value;
    }
    return r;
}

value mrbl_arith(ev *e, int op, value a, value b, mrb_loc loc)
{
    char b1[48], b2[48];
    if (a.k == V_ERR || b.k == V_ERR)
        return err_value;
    if (a.k == V_STRING || b.k == V_STRING) {
        mrb_error(e->d, loc, "'%c' cannot be applied to a string", op);
        return err_value;
    }
    if (a.k == V_ROT || b.k == V_ROT) {
        mrb_error(e->d, loc, "'%c' cannot be applied to an orientation (it is used after 'orient')", op);
        return err_value;
    }
    if (a.k == V_NUM && b.k == V_NUM) {
        value r;
        switch (op) {
        case '+': case '-':
            if (!a.free && !b.free && !mrb_dim_eq(a.d, b.d)) {
                mrb_error(e->d, loc, "cannot %s %s and %s", op == '+' ? "add" : "subtract",
                          mrbl_dstr(a.d, b1), mrbl_dstr(b.d, b2));
                return err_value;
            }
            if (!a.free && !b.free &&
                ((a.d.e[MRB_DIM_ANGLE] && b.d.e[MRB_DIM_CYCLE]) || (a.d.e[MRB_DIM_CYCLE] && b.d.e[MRB_DIM_ANGLE]))) {
                mrb_error(e->d, loc, "cannot %s a value in radians and one in cycles (rad/s and Hz or rpm): "
                          "write both in one unit (1 Hz = 2 pi rad/s)", op == '+' ? "add" : "subtract");
                return err_value;
            }
            r = mrbl_num(op == '+' ? a.x + b.x : a.x - b.x, a.free ? b.d : a.d);
            r.free = a.free && b.free;
            return r;
        case '*':
        case '/':
            if (!mrb_dim_fits(a.d, b.d, op == '*' ? 1 : -1)) {
                mrb_error(e->d, loc, "the dimension of the result has an exponent beyond %d", MRB_DIM_MAX);
                return err_value;
            }
            if (op == '*') {
                r = mrbl_num(a.x * b.x, mrb_dim_mul(a.d, b.d));
                r.free = a.free && b.free;
                return r;
            }
            if (b.x == 0) {
                mrb_error(e->d, loc, "division by zero");
                return err_value;
            }
            r = mrbl_num(a.x / b.x, mrb_dim_div(a.d, b.d));
            r.free = a.free && b.free;
            return r;
        case '^': {
            if (!mrbl_dim_ok(&b, mrb_dim_none)) {
                mrb_error(e->d, loc, "an exponent must be dimensionless, got %s", mrbl_dstr(b.d, b1));
                return err_value;
            }
            mrb_dim d = a.d;
            if (!mrb_dim_eq(a.d, mrb_dim_none)) {
                if (b.x != floor(b.x) || fabs(b.x) > MRB_DIM_MAX) {
                    mrb_error(e->d, loc, "a quantity with dimension %s can only be raised to a whole power",
                              mrbl_dstr(a.d, b1));
                    return err_value;
                }
                for (int i = 0; i < 5; i++) {
                    int ex = d.e[i] * (int)b.x;
                    if (ex < -MRB_DIM_MAX || ex > MRB_DIM_MAX) {
                        mrb_error(e->d, loc, "the dimension of the result has an exponent beyond %d", MRB_DIM_MAX);
                        return err_value;
                    }
                    d.e[i] = (signed char)ex;
                }
            }
            double p = pow(a.x, b.x);
            if (!isfinite(p)) {
                mrb_error(e->d, loc, "the power is not a finite number");
                return err_value;
            }
            r = mrbl_num(p, d);
            r.free = a.free;
            return r;
        }
        }
    }
    if ((a.k == V_TUPLE || a.k == V_NUM) && (b.k == V_TUPLE || b.k == V_NUM)) {
        if ((op == '*' || op == '/') && a.k == V_TUPLE && b.k == V_TUPLE) {
            mrb_error(e->d, loc, "'%c' of two vectors is not defined: use dot(a, b) or cross(a, b)", op);
            return err_value;
        }
        if ((op == '+' || op == '-') && (a.k != b.k)) {
            mrb_error(e->d, loc, "cannot %s a number and a vector", op == '+' ? "add" : "subtract");
            return err_value;
        }
        if (op == '^' || (op == '/' && a.k == V_NUM)) {
            mrb_error(e->d, loc, "'%c' is not defined for a vector", op);
            return err_value;
        }
        return map2(e, op, &a, &b, loc);
    }
    /* time functions and load histories */
    if (op == '*' && (a.k == V_TFUNC || b.k == V_TFUNC)) {
        value *amp = a.k == V_TFUNC ? &b : &a, *f = a.k == V_TFUNC ? &a : &b;
        if (amp->k != V_NUM && amp->k != V_TUPLE) {
            mrb_error(e->d, loc, "cannot multiply a time function by %s", mrbl_kind_name(amp));
            return err_value;
        }
        value r = mrbl_signal_of(e, f);
        r.t[0].amp = vnew(e, V_NUM);
        *r.t[0].amp = *amp;
        return r;
    }
    if ((op == '*' || op == '/') && (a.k == V_SIGNAL || b.k == V_SIGNAL)) {
        value *s = a.k == V_SIGNAL ? &a : &b, *k = a.k == V_SIGNAL ? &b : &a;
        if (k->k != V_NUM || (op == '/' && s != &a)) {
            mrb_error(e->d, loc, "a load history can only be scaled by a number");
            return err_value;
        }
        value r = *s;
        r.t = mrb_arena_alloc(&e->tmp, (size_t)r.n * sizeof *r.t);
        for (int i = 0; i < r.n; i++) {
            r.t[i].f = s->t[i].f;
            r.t[i].amp = vnew(e, V_NUM);
            *r.t[i].amp = mrbl_arith(e, op, *s->t[i].amp, *k, loc);
            if (r.t[i].amp->k == V_ERR)
                return err_value;
        }
        return r;
    }
    if ((op == '+' || op == '-') &&
        (a.k == V_SIGNAL || b.k == V_SIGNAL || a.k == V_TFUNC || b.k == V_TFUNC)) {
        if (a.k == V_TFUNC || b.k == V_TFUNC) {
            mrb_error(e->d, loc, "a time function must be multiplied by an amplitude before it is added");
            return err_value;
        }
        value sa = mrbl_signal_of(e, &a), sb = mrbl_signal_of(e, &b);
        value r = sa;
        r.n = sa.n + sb.n;
        r.t = mrb_arena_alloc(&e->tmp, (size_t)r.n * sizeof *r.t);
        memcpy(r.t, sa.t, (size_t)sa.n * sizeof *r.t);
        for (int i = 0; i < sb.n; i++) {
            r.t[sa.n + i] = sb.t[i];
            if (op == '-') {
                r.t[sa.n + i].amp = vnew(e, V_NUM);
                *r.t[sa.n + i].amp = mrbl_arith(e, '*', *sb.t[i].amp, mrbl_numw(-1), loc);
            }
        }
        return r;
    }
    mrb_error(e->d, loc, "'%c' cannot combine %s and %s", op, mrbl_kind_name(&a), mrbl_kind_name(&b));
    return err_value;
}

const char *const mrbl_functions[] = {
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "abs", "exp", "log",
    "min", "max", "hypot", "norm", "dot", "cross",
    "rect", "step", "ramp", "halfsine", "sine", "table", "haversine", "sawtooth", "isawtooth", "trapezoid",
};
const size_t mrbl_nfunctions = sizeof mrbl_functions / sizeof mrbl_functions[0];

int mrbl_is_math(const char *s)
{
    for (size_t i = 0; i < 17; i++)            /* the first 17 of mrbl_functions */
        if (!strcmp(s, mrbl_functions[i]))
            return 1;
    return 0;
}

/* ---- names ---------------------------------------------------------------- */


int mrbl_find_body(ev *e, const char *name) { return mrb_tab_get(&e->bodies, name); }


/* A body whose definition failed: later uses are errors already reported. */
static int failed_body(ev *e, const char *name) { return mrb_tab_get(&e->failed, name) >= 0; }

/* The value of a name: loop variables, type parameters and local lets
 * (innermost first), then the model's lets. */
const struct binding *mrbl_local(const ev *e, const char *name)
{
    for (int i = e->nscope - 1; i >= 0; i--)
        if (!strcmp(e->scope[i].name, name))
            return &e->scope[i];
    return NULL;
}

const value *mrbl_lookup(const ev *e, const char *name)
{
    const struct binding *b = mrbl_local(e, name);
    if (b)
        return &b->v;
    int i = mrb_tab_get(&e->lets, name);
    return i >= 0 ? &e->letval[i] : NULL;
}

void mrbl_bind_local(ev *e, const char *name, value v, mrb_loc loc)
{
    if (e->nscope == e->capscope) {
        e->capscope = e->capscope ? 2 * e->capscope : 16;
        e->scope = mrb_xrealloc(e->scope, (size_t)e->capscope * sizeof *e->scope);
    }
    e->scope[e->nscope].name = name;
    e->scope[e->nscope].v = v;
    e->scope[e->nscope].loc = loc;
    e->nscope++;
}

void mrbl_unknown_name(ev *e, const char *name, mrb_loc loc, const char *what)
{
    size_t n = (size_t)e->nlet + (size_t)e->nscope + 1;
    const char **cand = mrb_xmalloc((n + mrbl_nfunctions) * sizeof *cand);
    size_t k = 0;
    for (int i = 0; i < e->nlet; i++)
        cand[k++] = e->letname[i];
    for (int i = 0; i < e->nscope; i++)
        cand[k++] = e->scope[i].name;
    cand[k++] = "pi";
    const char *hint = mrb_suggest(name, cand, k);
    if (hint)
        mrb_error(e->d, loc, "unknown %s '%s' (did you mean '%s'?)", what, name, hint);
    else
        mrb_error(e->d, loc, "unknown %s '%s'", what, name);
    free(cand);
}

void mrbl_unknown_body(ev *e, const char *name, mrb_loc loc)
{
    if (failed_body(e, name)) {
        mrb_error(e->d, loc, "body '%s' has errors (reported above)", name);
        return;
    }
    int n = e->m->nbody < 5000 ? e->m->nbody : 5000;
    const char **cand = mrb_xmalloc((size_t)(n + 1) * sizeof *cand);
    for (int i = 0; i < n; i++)
        cand[i] = e->m->body[i].name;
    const char *hint = mrb_suggest(name, cand, (size_t)n);
    if (hint)
        mrb_error(e->d, loc, "unknown body '%s' (did you mean '%s'?)", name, hint);
    else if (e->m->nbody == 0)
        mrb_error(e->d, loc, "unknown body '%s' (no body is defined before this line)", name);
    else
        mrb_error(e->d, loc, "unknown body '%s'", name);
    free(cand);
}
