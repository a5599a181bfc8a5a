/* eval.c -- evaluates the syntax tree into an mrb_model: values with
 * dimensions, parameters, bodies, mounts, loads and analyses, reporting every
 * semantic error at the location of the construct that caused it. */
#include "config.h"
#include "ast.h"
#include "linalg.h"
#include "units.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

const char *const mrb_keyword_name[] = {
    "body", "mount", "load", "analysis", "shape", "density", "mass", "inertia", "at",
    "place", "orient", "point", "stiffness", "damping", "rotational stiffness",
    "rotational damping", "on", "force", "moment", "loss", "base",
};

/* ---- values ------------------------------------------------------------ */

enum { V_NUM, V_TUPLE, V_TFUNC, V_SIGNAL, V_STRING, V_ERR };

typedef struct value value;
typedef struct sterm {
    value *amp;              /* V_NUM or V_TUPLE */
    const mrb_tfunc *f;      /* NULL: constant */
} sterm;

struct value {
    int k;
    double x;
    mrb_dim d;
    int free;                /* a plain number: SI, fits any dimension */
    int n;                   /* tuple length / signal terms */
    value *it;               /* tuple items */
    sterm *t;                /* signal terms */
    const mrb_tfunc *f;
    const char *s;
};

typedef struct ev {
    mrb_diag *d;
    mrb_model *m;
    mrb_arena tmp;           /* values of one statement */
    mrb_arena perm;          /* let values and time functions */
    mrb_tab lets, bodies, mounts, loads, failed, failed_lets;
    int nlet, caplet;
    const char **letname;
    value *letval;
    mrb_loc *letloc;
    int capbody, capmount, capload, capan;
    mrb_define *defs;
    int ndefs;
    int title_seen;
    mrb_loc gravity_loc;
    int depth, too_deep;
    int over_limit;
    /* loops, types and includes */
    struct binding { const char *name; value v; mrb_loc loc; } *scope;   /* innermost last */
    int nscope, capscope;
    int nest;                /* statements being run inside for / if */
    long iterations;         /* loop iterations so far */
    mrb_tab types;
    struct tdef { int kw; const char *name; const mrb_node *params, *blk; mrb_loc loc; } *type;
    int ntype, captype;
    char **inc;              /* the include chain, real paths */
    int ninc;
    const char *self;        /* the body whose block is being read */
    mrb_node **defnode;      /* the parsed value of each -D, once used */
    struct pdef { const mrb_node *let; int used; } *pdef;   /* lets of parameter files */
    int npdef;
} ev;

static const value err_value = { V_ERR, 0, {{0, 0, 0}}, 0, 0, NULL, NULL, NULL, NULL };

static value *vnew(ev *e, int k)
{
    value *v = mrb_arena_alloc(&e->tmp, sizeof *v);
    v->k = k;
    return v;
}

static value num(double x, mrb_dim d)
{
    value v = err_value;
    v.k = V_NUM;
    v.x = x;
    v.d = d;
    return v;
}

/* A plain number, in SI: it takes whatever dimension its use needs. */
static value numw(double x)
{
    value v = num(x, mrb_dim_none);
    v.free = 1;
    return v;
}

static int dim_ok(const value *v, mrb_dim d)
{
    return v->free || mrb_dim_eq(v->d, d);
}

static const char *kind_name(const value *v)
{
    switch (v->k) {
    case V_NUM: return "a number";
    case V_TUPLE: return "a vector";
    case V_TFUNC: return "a time function";
    case V_SIGNAL: return "a load history";
    case V_STRING: return "a string";
    default: return "an invalid value";
    }
}

static const char *dstr(mrb_dim d, char *buf)
{
    return mrb_dim_str(d, buf, 48);
}

/* Deep copy into an arena (let values must outlive their statement). */
static value copy_value(mrb_arena *a, const value *v)
{
    value r = *v;
    if (v->k == V_TUPLE) {
        r.it = mrb_arena_alloc(a, (size_t)v->n * sizeof *r.it);
        for (int i = 0; i < v->n; i++)
            r.it[i] = copy_value(a, &v->it[i]);
    } else if (v->k == V_SIGNAL) {
        r.t = mrb_arena_alloc(a, (size_t)v->n * sizeof *r.t);
        for (int i = 0; i < v->n; i++) {
            r.t[i].f = v->t[i].f;
            r.t[i].amp = mrb_arena_alloc(a, sizeof *r.t[i].amp);
            *r.t[i].amp = copy_value(a, v->t[i].amp);
        }
    }
    return r;
}

static value eval(ev *e, const mrb_node *n);
static const char *ident(ev *e, const mrb_node *n);
static int truth(ev *e, const mrb_node *n, const value *v, int *t);
static value compare(ev *e, int op, value a, value b, mrb_loc loc);

/* ---- arithmetic ---------------------------------------------------------- */

static value signal_of(ev *e, const value *v)
{
    value r = err_value;
    r.k = V_SIGNAL;
    if (v->k == V_SIGNAL)
        return *v;
    r.n = 1;
    r.t = mrb_arena_alloc(&e->tmp, sizeof *r.t);
    if (v->k == V_TFUNC) {
        r.t[0].amp = vnew(e, V_NUM);
        *r.t[0].amp = num(1, mrb_dim_none);
        r.t[0].f = v->f;
    } else {
        r.t[0].amp = vnew(e, V_NUM);
        *r.t[0].amp = *v;
    }
    return r;
}

static value arith(ev *e, int op, value a, value b, mrb_loc loc);

static value map2(ev *e, int op, const value *a, const value *b, mrb_loc loc)
{
    /* tuple (op) tuple elementwise, tuple (op) number broadcast */
    int n = a->k == V_TUPLE ? a->n : b->n;
    if (a->k == V_TUPLE && b->k == V_TUPLE && a->n != b->n) {
        mrb_error(e->d, loc, "vectors of different lengths (%d and %d)", a->n, b->n);
        return err_value;
    }
    value r = err_value;
    r.k = V_TUPLE;
    r.n = n;
    r.it = mrb_arena_alloc(&e->tmp, (size_t)n * sizeof *r.it);
    for (int i = 0; i < n; i++) {
        r.it[i] = arith(e, op, a->k == V_TUPLE ? a->it[i] : *a, b->k == V_TUPLE ? b->it[i] : *b, loc);
        if (r.it[i].k == V_ERR)
            return err_value;
    }
    return r;
}

static value arith(ev *e, int op, value a, value b, mrb_loc loc)
{
    char b1[48], b2[48];
    if (a.k == V_ERR || b.k == V_ERR)
        return err_value;
    if (a.k == V_STRING || b.k == V_STRING) {
        mrb_error(e->d, loc, "'%c' cannot be applied to a string", op);
        return err_value;
    }
    if (a.k == V_NUM && b.k == V_NUM) {
        value r;
        switch (op) {
        case '+': case '-':
            if (!a.free && !b.free && !mrb_dim_eq(a.d, b.d)) {
                mrb_error(e->d, loc, "cannot %s %s and %s", op == '+' ? "add" : "subtract",
                          dstr(a.d, b1), dstr(b.d, b2));
                return err_value;
            }
            r = num(op == '+' ? a.x + b.x : a.x - b.x, a.free ? b.d : a.d);
            r.free = a.free && b.free;
            return r;
        case '*':
        case '/':
            if (!mrb_dim_fits(a.d, b.d, op == '*' ? 1 : -1)) {
                mrb_error(e->d, loc, "the dimension of the result has an exponent beyond %d", MRB_DIM_MAX);
                return err_value;
            }
            if (op == '*') {
                r = num(a.x * b.x, mrb_dim_mul(a.d, b.d));
                r.free = a.free && b.free;
                return r;
            }
            if (b.x == 0) {
                mrb_error(e->d, loc, "division by zero");
                return err_value;
            }
            r = num(a.x / b.x, mrb_dim_div(a.d, b.d));
            r.free = a.free && b.free;
            return r;
        case '^': {
            if (!dim_ok(&b, mrb_dim_none)) {
                mrb_error(e->d, loc, "an exponent must be dimensionless, got %s", dstr(b.d, b1));
                return err_value;
            }
            mrb_dim d = a.d;
            if (!mrb_dim_eq(a.d, mrb_dim_none)) {
                if (b.x != floor(b.x) || fabs(b.x) > MRB_DIM_MAX) {
                    mrb_error(e->d, loc, "a quantity with dimension %s can only be raised to a whole power",
                              dstr(a.d, b1));
                    return err_value;
                }
                for (int i = 0; i < 3; i++) {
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
            r = num(p, d);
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
            mrb_error(e->d, loc, "cannot multiply a time function by %s", kind_name(amp));
            return err_value;
        }
        value r = signal_of(e, f);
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
            *r.t[i].amp = arith(e, op, *s->t[i].amp, *k, loc);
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
        value sa = signal_of(e, &a), sb = signal_of(e, &b);
        value r = sa;
        r.n = sa.n + sb.n;
        r.t = mrb_arena_alloc(&e->tmp, (size_t)r.n * sizeof *r.t);
        memcpy(r.t, sa.t, (size_t)sa.n * sizeof *r.t);
        for (int i = 0; i < sb.n; i++) {
            r.t[sa.n + i] = sb.t[i];
            if (op == '-') {
                r.t[sa.n + i].amp = vnew(e, V_NUM);
                *r.t[sa.n + i].amp = arith(e, '*', *sb.t[i].amp, numw(-1), loc);
            }
        }
        return r;
    }
    mrb_error(e->d, loc, "'%c' cannot combine %s and %s", op, kind_name(&a), kind_name(&b));
    return err_value;
}

/* ---- names ---------------------------------------------------------------- */

static const char *const functions[] = {
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "abs", "exp", "log",
    "min", "max", "hypot", "norm", "dot", "cross",
    "rect", "step", "ramp", "halfsine", "sine", "table",
};
#define NFUNC (sizeof functions / sizeof functions[0])

static int find_body(ev *e, const char *name) { return mrb_tab_get(&e->bodies, name); }

/* A body whose definition failed: later uses are errors already reported. */
static int failed_body(ev *e, const char *name) { return mrb_tab_get(&e->failed, name) >= 0; }

/* The value of a name: loop variables, type parameters and local lets
 * (innermost first), then the model's lets. */
static const value *lookup(const ev *e, const char *name)
{
    for (int i = e->nscope - 1; i >= 0; i--)
        if (!strcmp(e->scope[i].name, name))
            return &e->scope[i].v;
    int i = mrb_tab_get(&e->lets, name);
    return i >= 0 ? &e->letval[i] : NULL;
}

static void bind_local(ev *e, const char *name, value v, mrb_loc loc)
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

static void unknown_name(ev *e, const char *name, mrb_loc loc, const char *what)
{
    size_t n = (size_t)e->nlet + (size_t)e->nscope + 1;
    const char **cand = mrb_xmalloc((n + NFUNC) * sizeof *cand);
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

static void unknown_body(ev *e, const char *name, mrb_loc loc)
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

/* ---- calls ------------------------------------------------------------------ */

typedef struct param {
    const char *name;
    mrb_dim dim;
    int required;
    double def;
} param;

/* Bind the arguments of call n to params (positional, then by name). */
static int bind(ev *e, const mrb_node *n, const char *fname, const param *p, int np, double *out)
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
        value v = eval(e, vx);
        if (v.k == V_ERR) {
            ok = 0;
            continue;
        }
        if (v.k != V_NUM) {
            mrb_error(e->d, vx->loc, "%s(): '%s' expects a number in %s, got %s", fname, p[idx].name,
                      dstr(p[idx].dim, b1), kind_name(&v));
            ok = 0;
            continue;
        }
        if (!dim_ok(&v, p[idx].dim)) {
            mrb_error(e->d, vx->loc, "%s(): '%s' expects %s, got %s", fname, p[idx].name,
                      dstr(p[idx].dim, b1), dstr(v.d, b2));
            ok = 0;
            continue;
        }
        set[idx] = 1;
        out[idx] = v.x;
    }
    for (int i = 0; i < np; i++)
        if (!set[i]) {
            if (p[i].required && ok) {
                mrb_error(e->d, n->loc, "%s() needs '%s' (%s)", fname, p[i].name, dstr(p[i].dim, b1));
                ok = 0;
            }
            out[i] = p[i].def;
        }
    return ok;
}

static value tfunc_value(ev *e, mrb_tfunc f)
{
    mrb_tfunc *p = mrb_arena_alloc(&e->perm, sizeof *p);
    *p = f;
    value v = err_value;
    v.k = V_TFUNC;
    v.f = p;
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
        if (!bind(e, n, s, p, 2, a))
            return err_value;
        if (a[1] <= 0) {
            mrb_error(e->d, n->loc, "%s(): 'width' must be positive", s);
            return err_value;
        }
        f.kind = s[0] == 'r' ? MRB_TF_RECT : MRB_TF_HALFSINE;
        f.start = a[0];
        f.width = a[1];
    } else if (!strcmp(s, "step")) {
        static const param p[] = {{"start", {{0, 0, 1}}, 0, 0}};
        if (!bind(e, n, s, p, 1, a))
            return err_value;
        f.kind = MRB_TF_STEP;
        f.start = a[0];
    } else if (!strcmp(s, "ramp")) {
        static const param p[] = {{"start", {{0, 0, 1}}, 0, 0}, {"duration", {{0, 0, 1}}, 1, 0}};
        if (!bind(e, n, s, p, 2, a))
            return err_value;
        if (a[1] <= 0) {
            mrb_error(e->d, n->loc, "ramp(): 'duration' must be positive");
            return err_value;
        }
        f.kind = MRB_TF_RAMP;
        f.start = a[0];
        f.width = a[1];
    } else if (!strcmp(s, "sine")) {
        static const param p[] = {{"freq", {{0, 0, -1}}, 1, 0}, {"phase", {{0, 0, 0}}, 0, 0},
                                  {"start", {{0, 0, 1}}, 0, -INFINITY}};
        if (!bind(e, n, s, p, 3, a))
            return err_value;
        if (a[0] <= 0) {
            mrb_error(e->d, n->loc, "sine(): 'freq' must be positive");
            return err_value;
        }
        f.kind = MRB_TF_SINE;
        f.freq = a[0];
        f.phase = a[1];
        f.start = a[2];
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
            value v = eval(e, a1);
            if (v.k == V_ERR)
                return err_value;
            if (v.k != V_TUPLE || v.n != 2 || v.it[0].k != V_NUM || v.it[1].k != V_NUM) {
                mrb_error(e->d, a1->loc, "table() point %d must be (time, value)", i + 1);
                return err_value;
            }
            if (!dim_ok(&v.it[0], S)) {
                mrb_error(e->d, a1->loc, "table() point %d: time expects s, got %s", i + 1, dstr(v.it[0].d, b1));
                return err_value;
            }
            if (!dim_ok(&v.it[1], mrb_dim_none)) {
                mrb_error(e->d, a1->loc, "table() point %d: the value is a dimensionless factor, got %s "
                          "(put the unit on the amplitude)", i + 1, dstr(v.it[1].d, b1));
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
    return tfunc_value(e, f);
}

static int want_num(ev *e, const mrb_node *n, const value *v, mrb_dim d, const char *what)
{
    char b1[48], b2[48];
    if (v->k == V_ERR)
        return 0;
    if (v->k != V_NUM) {
        mrb_error(e->d, n->loc, "%s expects a number, got %s", what, kind_name(v));
        return 0;
    }
    if (!dim_ok(v, d)) {
        mrb_error(e->d, n->loc, "%s expects %s, got %s", what, dstr(d, b1), dstr(v->d, b2));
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
        arg[na] = eval(e, a);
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
            res = num(s[0] == 'n' ? sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
                                  : a[0] * b[0] + a[1] * b[1] + a[2] * b[2], d);
            res.free = allfree;
            return res;
        }
        double c[3];
        mrb_cross(a, b, c);
        value r = err_value;
        r.k = V_TUPLE;
        r.n = 3;
        r.it = mrb_arena_alloc(&e->tmp, 3 * sizeof *r.it);
        for (int j = 0; j < 3; j++) {
            r.it[j] = num(c[j], d);
            r.it[j].free = allfree;
        }
        return r;
    }
    for (int i = 0; i < na; i++)
        if (arg[i].k != V_NUM) {
            mrb_error(e->d, n->loc, "%s() expects numbers, got %s", s, kind_name(&arg[i]));
            return err_value;
        }
    double x = arg[0].x, r;
    value res;
    if (want == 2) {
        if (!arg[0].free && !arg[1].free && !mrb_dim_eq(arg[0].d, arg[1].d)) {
            mrb_error(e->d, n->loc, "%s(): both arguments need the same unit, got %s and %s", s,
                      dstr(arg[0].d, b1), dstr(arg[1].d, b2));
            return err_value;
        }
        double y = arg[1].x;
        mrb_dim d = arg[0].free ? arg[1].d : arg[0].d;
        if (!strcmp(s, "atan2"))
            return numw(atan2(x, y));
        res = num(!strcmp(s, "min") ? fmin(x, y) : !strcmp(s, "max") ? fmax(x, y) : hypot(x, y), d);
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
                mrb_error(e->d, n->loc, "sqrt() of %s has no whole dimension", dstr(arg[0].d, b1));
                return err_value;
            }
        if (x < 0) {
            mrb_error(e->d, n->loc, "sqrt() of a negative number");
            return err_value;
        }
        for (int i = 0; i < 3; i++)
            d.e[i] = (signed char)(arg[0].d.e[i] / 2);
        res = num(sqrt(x), d);
        res.free = arg[0].free;
        return res;
    }
    if (!dim_ok(&arg[0], mrb_dim_none)) {
        mrb_error(e->d, n->loc, "%s() expects a dimensionless argument (an angle in rad or deg), got %s",
                  s, dstr(arg[0].d, b1));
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
    res = numw(r);
    return res;
}

static value call(ev *e, const mrb_node *n)
{
    const char *s = n->s;
    if (!strcmp(s, "rect") || !strcmp(s, "step") || !strcmp(s, "ramp") || !strcmp(s, "halfsine") ||
        !strcmp(s, "sine") || !strcmp(s, "table"))
        return call_tfunc(e, n);
    for (size_t i = 0; i < 17; i++)
        if (!strcmp(s, functions[i]))
            return call_math(e, n);
    if (mrb_euler_valid(s)) {
        mrb_error(e->d, n->loc, "'%s(...)' is an orientation: use it after 'orient'", s);
        return err_value;
    }
    const char *hint = mrb_suggest(s, functions, NFUNC);
    if (hint)
        mrb_error(e->d, n->loc, "unknown function '%s' (did you mean '%s'?)", s, hint);
    else
        mrb_error(e->d, n->loc, "unknown function '%s'", s);
    return err_value;
}

/* ---- points of bodies ------------------------------------------------------------- */

static value vec3(ev *e, const double p[3], mrb_dim d)
{
    value r = err_value;
    r.k = V_TUPLE;
    r.n = 3;
    r.it = mrb_arena_alloc(&e->tmp, 3 * sizeof *r.it);
    for (int i = 0; i < 3; i++)
        r.it[i] = num(p[i], d);
    return r;
}

static int int_args(ev *e, const mrb_node *n, int want, double *out, mrb_dim d)
{
    int i = 0;
    if (n->n != want) {
        mrb_error(e->d, n->loc, "'%s' takes %d argument%s, got %d", n->s, want, want == 1 ? "" : "s", n->n);
        return 0;
    }
    for (const mrb_node *a = n->list; a; a = a->next, i++) {
        value v = eval(e, a);
        if (!want_num(e, a, &v, d, n->s))
            return 0;
        out[i] = v.x;
    }
    return 1;
}

/* Local coordinates of a named point of body b's shape; n is N_ID, N_CALL
 * or N_MEMBER naming it.  Returns 0 after an error. */
static int shape_point(ev *e, const mrb_body *b, const mrb_node *n, int has_args, double out[3])
{
    const char *s = n->s;
    double a[3];
    int box = b->shape == MRB_SHAPE_BOX || b->shape == MRB_SHAPE_PARALLELEPIPED;
    int cyl = b->shape == MRB_SHAPE_CYLINDER;
    double u[3] = {0.5, 0.5, 0.5};
    int ok = 0;
    if (!strcmp(s, "center") && !has_args) {
        if (cyl) {
            out[0] = out[1] = 0;
            out[2] = b->E[1] / 2;
            return 1;
        }
        if (!box) {
            out[0] = out[1] = out[2] = 0;   /* mass-only body: frame origin is the CoM */
            return 1;
        }
        ok = 1;
    } else if ((!strcmp(s, "top") || !strcmp(s, "bottom")) && !has_args && (box || cyl)) {
        if (cyl) {
            out[0] = out[1] = 0;
            out[2] = s[0] == 't' ? b->E[1] : 0;
            return 1;
        }
        u[2] = s[0] == 't' ? 1 : 0;
        ok = 1;
    } else if (box && !has_args && (!strcmp(s, "left") || !strcmp(s, "right") || !strcmp(s, "front") ||
                                    !strcmp(s, "back"))) {
        /* face centres: left/right across edge 1, front/back across edge 2 */
        int ax = (s[0] == 'l' || s[0] == 'r') ? 0 : 1;
        u[ax] = (s[0] == 'r' || s[0] == 'b') ? 1 : 0;
        ok = 1;
    } else if (!strcmp(s, "corner") && has_args && box) {
        if (!int_args(e, n, 3, a, mrb_dim_none))
            return 0;
        for (int i = 0; i < 3; i++) {
            if (a[i] != 0 && a[i] != 1) {
                mrb_error(e->d, n->loc, "corner indices are 0 or 1 along each edge, got (%g, %g, %g)",
                          a[0], a[1], a[2]);
                return 0;
            }
            u[i] = a[i];
        }
        ok = 1;
    } else if (!strcmp(s, "point") && has_args && box) {
        if (!int_args(e, n, 3, a, mrb_dim_none))
            return 0;
        memcpy(u, a, sizeof u);
        ok = 1;
    } else if (!strcmp(s, "rim") && has_args && cyl) {
        if (!int_args(e, n, 2, a, mrb_dim_none))
            return 0;
        out[0] = b->E[0] * cos(a[0]);
        out[1] = b->E[0] * sin(a[0]);
        out[2] = a[1] * b->E[1];
        return 1;
    }
    if (ok) {
        for (int i = 0; i < 3; i++)
            out[i] = b->E[3 * i] * u[0] + b->E[3 * i + 1] * u[1] + b->E[3 * i + 2] * u[2];
        return 1;
    }
    const char *shape = box ? "a box or parallelepiped" : cyl ? "a cylinder" : "a body without a shape";
    const char *names = box ? "center, corner(i, j, k), the face centres left, right, front, back, bottom, top, "
                              "point(u, v, w)"
                      : cyl ? "center, top, bottom, rim(angle, w)" : "center";
    mrb_error(e->d, n->loc, "'%s%s' is not a point of %s (%s has: %s)", s, has_args ? "(...)" : "",
              shape, b->name ? b->name : "it", names);
    return 0;
}

static void to_global(const mrb_body *b, const double local[3], double g[3])
{
    mrb_m3_vec(b->T, local, g);
    for (int i = 0; i < 3; i++)
        g[i] += b->origin[i];
}

static value member(ev *e, const mrb_node *n)
{
    const mrb_node *base = n->a;
    if (base->kind == N_ID && (base->ix || !lookup(e, base->s))) {
        const char *bname = ident(e, base);
        if (!bname)
            return err_value;
        if (!base->ix && !strcmp(bname, "self")) {
            if (!e->self) {
                mrb_error(e->d, base->loc, "'self' is the body being defined: it is used inside a body block");
                return err_value;
            }
            bname = e->self;
        }
        int bi = find_body(e, bname);
        if (bi < 0) {
            unknown_body(e, bname, base->loc);
            return err_value;
        }
        const mrb_body *b = &e->m->body[bi];
        double p[3];
        if (!n->op) {
            if (!strcmp(n->s, "cg"))
                return vec3(e, b->c, mrb_dim_length);
            for (int i = 0; i < b->npoint; i++)
                if (!strcmp(b->point[i].name, n->s))
                    return vec3(e, b->point[i].p, mrb_dim_length);
        }
        double local[3];
        if (!shape_point(e, b, n, n->op, local))
            return err_value;
        to_global(b, local, p);
        return vec3(e, p, mrb_dim_length);
    }
    value v = eval(e, base);
    if (v.k == V_ERR)
        return err_value;
    if (v.k == V_TUPLE && !n->op && strlen(n->s) == 1 && n->s[0] >= 'x' && n->s[0] <= 'z' &&
        v.n > n->s[0] - 'x')
        return v.it[n->s[0] - 'x'];
    mrb_error(e->d, n->loc, "'.%s' is not defined for %s (vectors have .x, .y, .z; bodies have points)",
              n->s, kind_name(&v));
    return err_value;
}

/* ---- expressions ------------------------------------------------------------------ */

/* Overflow (1e308 * 10) must not reach the model as inf or nan. */
static int finite_value(const value *v)
{
    if (v->k == V_NUM)
        return isfinite(v->x);
    if (v->k == V_TUPLE)
        for (int i = 0; i < v->n; i++)
            if (!finite_value(&v->it[i]))
                return 0;
    return 1;
}

/* Deeper expressions are refused rather than allowed to exhaust the stack;
 * a long chain of left-associative operators (1 + 1 + ... + 1) is folded
 * in a loop and does not count as depth. */
#define MRB_MAX_DEPTH 400

/* A condition: a number without units (a comparison gives 1 or 0). */
static int truth(ev *e, const mrb_node *n, const value *v, int *t)
{
    if (v->k != V_NUM || !(v->free || mrb_dim_eq(v->d, mrb_dim_none))) {
        char b[48];
        if (v->k == V_NUM)
            mrb_error(e->d, n->loc, "a condition is a comparison or a number without units, not a value in %s",
                      dstr(v->d, b));
        else
            mrb_error(e->d, n->loc, "a condition is a comparison or a number without units, not %s", kind_name(v));
        return 0;
    }
    *t = v->x != 0;
    return 1;
}

static value compare(ev *e, int op, value a, value b, mrb_loc loc)
{
    static const char *const sym[] = {['E'] = "==", ['N'] = "!=", ['L'] = "<=", ['G'] = ">=", ['<'] = "<",
                                      ['>'] = ">"};
    if (a.k == V_ERR || b.k == V_ERR)
        return err_value;
    if (a.k != V_NUM || b.k != V_NUM) {
        mrb_error(e->d, loc, "'%s' compares numbers, not %s", sym[op], kind_name(a.k != V_NUM ? &a : &b));
        return err_value;
    }
    if (!a.free && !b.free && !mrb_dim_eq(a.d, b.d)) {
        char ba[48], bb[48];
        mrb_error(e->d, loc, "'%s' compares values in %s and %s", sym[op], dstr(a.d, ba), dstr(b.d, bb));
        return err_value;
    }
    int r = op == 'E' ? a.x == b.x : op == 'N' ? a.x != b.x : op == 'L' ? a.x <= b.x :
            op == 'G' ? a.x >= b.x : op == '<' ? a.x < b.x : a.x > b.x;
    return numw(r);
}

/* A whole number without units, as loop bounds and indices are. */
static int whole(ev *e, const mrb_node *n, const char *what, long long *out)
{
    value v = eval(e, n);
    if (v.k == V_ERR)
        return 0;
    if (v.k != V_NUM || !(v.free || mrb_dim_eq(v.d, mrb_dim_none))) {
        mrb_error(e->d, n->loc, "%s is a whole number without units, not %s", what,
                  v.k == V_NUM ? "a quantity with units" : kind_name(&v));
        return 0;
    }
    if (v.x != floor(v.x) || fabs(v.x) > 1e15) {
        mrb_error(e->d, n->loc, "%s is a whole number, got %.17g", what, v.x);
        return 0;
    }
    *out = (long long)v.x;
    return 1;
}

/* The name a body, mount or load reference gives: NAME or NAME[i, j]
 * with its indices evaluated.  NULL after an error. */
static const char *ident(ev *e, const mrb_node *n)
{
    if (!n->ix)
        return n->s;
    mrb_buf b = {0};
    mrb_buf_printf(&b, "%s[", n->s);
    for (const mrb_node *x = n->ix->list; x; x = x->next) {
        long long i;
        if (!whole(e, x, "an index", &i)) {
            mrb_buf_free(&b);
            return NULL;
        }
        mrb_buf_printf(&b, "%s%lld", x == n->ix->list ? "" : ",", i);
    }
    mrb_buf_add(&b, "]");
    char *r = mrb_arena_strdup(&e->tmp, b.s, b.len);
    mrb_buf_free(&b);
    return r;
}


static value eval_node(ev *e, const mrb_node *n);

static value eval(ev *e, const mrb_node *n)
{
    if (e->depth >= MRB_MAX_DEPTH) {
        if (!e->too_deep++)
            mrb_error(e->d, n->loc, "expression nested deeper than %d levels", MRB_MAX_DEPTH);
        return err_value;
    }
    e->depth++;
    value v = eval_node(e, n);
    e->depth--;
    if (!finite_value(&v)) {
        mrb_error(e->d, n->loc, "the value is not a finite number (it overflows)");
        return err_value;
    }
    return v;
}

static value eval_node(ev *e, const mrb_node *n)
{
    switch (n->kind) {
    case N_NUM:
        return numw(n->x);
    case N_STRING: {
        value v = err_value;
        v.k = V_STRING;
        v.s = n->s;
        return v;
    }
    case N_ID: {
        if (n->ix) {
            const char *nm = ident(e, n);
            if (!nm)
                return err_value;
            if (find_body(e, nm) >= 0)
                mrb_error(e->d, n->loc, "'%s' is a body, not a value: name one of its points, such as %s.center",
                          nm, nm);
            else
                mrb_error(e->d, n->loc, "unknown body '%s' (an indexed name is a body, a mount or a load)", nm);
            return err_value;
        }
        const value *lv = lookup(e, n->s);
        if (lv)
            return *lv;
        if (mrb_tab_get(&e->failed_lets, n->s) >= 0)
            return err_value;            /* its error is reported already */
        if (!strcmp(n->s, "pi"))
            return numw(M_PI);
        if (find_body(e, n->s) >= 0) {
            mrb_error(e->d, n->loc, "'%s' is a body, not a value: name one of its points, such as %s.center",
                      n->s, n->s);
            return err_value;
        }
        if (!strcmp(n->s, "ground")) {
            mrb_error(e->d, n->loc, "'ground' is not a value: it can only be an end of a mount");
            return err_value;
        }
        unknown_name(e, n->s, n->loc, "name");
        return err_value;
    }
    case N_CALL:
        return call(e, n);
    case N_MEMBER:
        return member(e, n);
    case N_NEG:
        return arith(e, '*', eval(e, n->a), numw(-1), n->loc);
    case N_BIN: {
        size_t k = 0, cap = 16;
        const mrb_node *small[16], **spine = small;
        const mrb_node *x = n;
        for (; x->kind == N_BIN; x = x->a) {       /* the left spine */
            if (k == cap) {
                const mrb_node **big = mrb_xmalloc(2 * cap * sizeof *big);
                memcpy(big, spine, cap * sizeof *big);
                if (spine != small)
                    free(spine);
                spine = big;
                cap *= 2;
            }
            spine[k++] = x;
        }
        value acc = eval(e, x);
        while (k-- > 0) {
            int op = spine[k]->op;
            if (op == '&' || op == '|') {         /* 'and', 'or': the right side only when it decides */
                int t;
                if (acc.k == V_ERR || !truth(e, spine[k]->a, &acc, &t)) {
                    acc = err_value;
                    continue;
                }
                if ((op == '&' && !t) || (op == '|' && t)) {
                    acc = numw(t);
                    continue;
                }
                value b = eval(e, spine[k]->b);
                acc = b.k != V_ERR && truth(e, spine[k]->b, &b, &t) ? numw(t) : err_value;
                continue;
            }
            value b = eval(e, spine[k]->b);
            acc = strchr("ENLG<>", op) ? compare(e, op, acc, b, spine[k]->loc) : arith(e, op, acc, b, spine[k]->loc);
        }
        if (spine != small)
            free(spine);
        return acc;
    }
    case N_TUPLE: {
        value r = err_value;
        r.k = V_TUPLE;
        r.n = n->n;
        r.it = mrb_arena_alloc(&e->tmp, (size_t)n->n * sizeof *r.it);
        int i = 0, bad = 0;
        for (const mrb_node *x = n->list; x; x = x->next, i++) {
            r.it[i] = eval(e, x);
            if (r.it[i].k == V_ERR)
                bad = 1;
            else if (r.it[i].k != V_NUM && r.it[i].k != V_TUPLE) {
                mrb_error(e->d, x->loc, "a vector holds numbers, not %s", kind_name(&r.it[i]));
                bad = 1;
            }
        }
        return bad ? err_value : r;
    }
    case N_UNIT: {
        double f;
        mrb_dim d;
        char bad[64];
        const char *hint;
        int urc = mrb_unit_parse(n->s, &f, &d, bad, sizeof bad, &hint);
        if (urc == -2) {
            mrb_error(e->d, n->loc2, "the unit '%s' has an exponent beyond %d", n->s, MRB_DIM_MAX);
            return err_value;
        }
        if (urc) {
            if (hint)
                mrb_error(e->d, n->loc2, "unknown unit '%s' in '%s' (did you mean '%s'?)", bad, n->s, hint);
            else
                mrb_error(e->d, n->loc2, "unknown unit '%s' in '%s'", bad, n->s);
            return err_value;
        }
        value v = eval(e, n->a);
        if (v.k != V_NUM && v.k != V_TUPLE) {
            if (v.k != V_ERR)
                mrb_error(e->d, n->loc2, "a unit can follow a number or a vector, not %s", kind_name(&v));
            return err_value;
        }
        return arith(e, '*', v, num(f, d), n->loc2);
    }
    case N_ARG:
        mrb_error(e->d, n->loc, "named argument '%s = ...' is not accepted here: give the values in order", n->s);
        return err_value;
    case N_NOT: {
        value v = eval(e, n->a);
        int t;
        return v.k != V_ERR && truth(e, n->a, &v, &t) ? numw(!t) : err_value;
    }
    case N_COND: {
        value c = eval(e, n->a);
        int t;
        if (c.k == V_ERR || !truth(e, n->a, &c, &t))
            return err_value;
        return eval(e, t ? n->b : n->c);
    }
    default:
        mrb_error(e->d, n->loc, "this is not an expression");
        return err_value;
    }
}

/* A finite vector of k numbers of dimension d, or a number meaning the same
 * value on every axis when scalar_ok. */
static int want_vec(ev *e, const mrb_node *n, const value *v, int k, mrb_dim d, const char *what,
                    int scalar_ok, double *out)
{
    char b1[48], b2[48];
    if (v->k == V_ERR)
        return 0;
    if (v->k == V_NUM && scalar_ok) {
        if (!want_num(e, n, v, d, what))
            return 0;
        for (int i = 0; i < k; i++)
            out[i] = v->x;
        return 1;
    }
    if (v->k != V_TUPLE || v->n != k) {
        if (v->k == V_TUPLE)
            mrb_error(e->d, n->loc, "%s expects %d components, got %d", what, k, v->n);
        else
            mrb_error(e->d, n->loc, "%s expects a vector of %d components in %s, got %s", what, k,
                      dstr(d, b1), kind_name(v));
        return 0;
    }
    for (int i = 0; i < k; i++) {
        if (v->it[i].k != V_NUM) {
            mrb_error(e->d, n->loc, "%s: component %d is %s", what, i + 1, kind_name(&v->it[i]));
            return 0;
        }
        if (!dim_ok(&v->it[i], d)) {
            mrb_error(e->d, n->loc, "%s expects %s, got %s", what, dstr(d, b1), dstr(v->it[i].d, b2));
            return 0;
        }
        out[i] = v->it[i].x;
        if (!isfinite(out[i])) {
            mrb_error(e->d, n->loc, "%s is not a finite number", what);
            return 0;
        }
    }
    return 1;
}

static int want_point(ev *e, const mrb_node *n, double p[3])
{
    value v = eval(e, n);
    return want_vec(e, n, &v, 3, mrb_dim_length, "a point", 0, p);
}

static int orientation(ev *e, const mrb_node *n, double T[9])
{
    if (n->kind != N_CALL) {
        mrb_error(e->d, n->loc, "orient expects an Euler sequence such as xyz(a1, a2, a3)");
        return 0;
    }
    if (!mrb_euler_valid(n->s)) {
        mrb_error(e->d, n->loc, "unknown Euler sequence '%s': use three of x, y, z with no axis twice in a "
                  "row (xyz, xzy, yxz, yzx, zxy, zyx, xyx, xzx, yxy, yzy, zxz, zyz)", n->s);
        return 0;
    }
    double a[3];
    if (!int_args(e, n, 3, a, mrb_dim_none))
        return 0;
    mrb_euler(n->s, a, T);
    return 1;
}

/* ---- statements -------------------------------------------------------------------------- */

static int parse_define(ev *e, mrb_define *def, mrb_node **out);

static void do_let(ev *e, const mrb_node *n)
{
    if (n->broken) {                 /* a syntax error, reported: uses stay quiet */
        mrb_tab_put(&e->failed_lets, mrb_arena_strdup(&e->perm, n->s, strlen(n->s)), 1);
        return;
    }
    int old = mrb_tab_get(&e->lets, n->s);
    if (old >= 0) {
        mrb_error(e->d, n->loc, "'%s' is already defined at line %d", n->s, e->letloc[old].line);
        return;
    }
    for (int i = e->nscope - 1; i >= 0; i--)
        if (!strcmp(e->scope[i].name, n->s)) {
            mrb_error(e->d, n->loc, "'%s' is already defined at line %d", n->s, e->scope[i].loc.line);
            return;
        }
    if (!strcmp(n->s, "pi") || !strcmp(n->s, "ground")) {
        mrb_error(e->d, n->loc, "'%s' is a reserved name", n->s);
        return;
    }
    if (find_body(e, n->s) >= 0) {
        mrb_error(e->d, n->loc, "'%s' is already the name of a body (line %d)", n->s,
                  e->m->body[find_body(e, n->s)].loc.line);
        return;
    }
    const mrb_node *x = n->a;
    for (int i = 0; i < e->npdef; i++)
        if (!strcmp(e->pdef[i].let->s, n->s)) {
            e->pdef[i].used = 1;
            x = e->pdef[i].let->a;
        }
    for (int i = 0; i < e->ndefs; i++)
        if (e->defs[i].name && !strcmp(e->defs[i].name, n->s)) {
            /* parsed once, also for a local let that runs in every pass */
            if (!e->defs[i].used && !parse_define(e, &e->defs[i], &e->defnode[i]))
                e->defnode[i] = NULL;
            e->defs[i].used = 1;
            if (!e->defnode[i])
                return;              /* its error is reported */
            x = e->defnode[i];
        }
    if (e->nest) {                   /* inside for / if: local to the block */
        value v = eval(e, x);
        if (v.k != V_ERR)
            bind_local(e, n->s, v, n->loc);
        return;
    }
    value v = eval(e, x);
    if (v.k == V_ERR) {
        mrb_tab_put(&e->failed_lets, mrb_arena_strdup(&e->perm, n->s, strlen(n->s)), 1);
        return;
    }
    if (e->nlet == e->caplet) {
        e->caplet = e->caplet ? 2 * e->caplet : 64;
        e->letname = mrb_xrealloc(e->letname, (size_t)e->caplet * sizeof *e->letname);
        e->letval = mrb_xrealloc(e->letval, (size_t)e->caplet * sizeof *e->letval);
        e->letloc = mrb_xrealloc(e->letloc, (size_t)e->caplet * sizeof *e->letloc);
    }
    char *name = mrb_arena_strdup(&e->perm, n->s, strlen(n->s));
    e->letname[e->nlet] = name;
    e->letval[e->nlet] = copy_value(&e->perm, &v);
    e->letloc[e->nlet] = n->loc;
    mrb_tab_put(&e->lets, name, e->nlet);
    e->nlet++;
}

static const mrb_node *find_item(const mrb_node *blk, int kw)
{
    const mrb_node *found = NULL;
    for (const mrb_node *it = blk->list; it; it = it->next)
        if (it->kind == N_ITEM && it->op == kw)
            found = it;
    return found;
}

/* Each block kind allows some items; report the others and duplicates. */
static int check_items(ev *e, const mrb_node *blk, const int *allowed, int na, const char *kind)
{
    int ok = 1;
    const mrb_node *seen[32] = {0};
    for (const mrb_node *it = blk->list; it; it = it->next) {
        int kw = it->kind == N_CONNECT ? -2 : it->op, good = 0;
        for (int i = 0; i < na; i++)
            if (allowed[i] == kw)
                good = 1;
        const char *word = kw == -2 ? "connect" : mrb_keyword_name[kw];
        if (!good) {
            mrb_buf b = {0};
            for (int i = 0; i < na; i++) {
                mrb_buf_add(&b, i ? (i == na - 1 ? " or " : ", ") : "");
                mrb_buf_add(&b, allowed[i] == -2 ? "connect" : mrb_keyword_name[allowed[i]]);
            }
            mrb_error(e->d, it->loc, "'%s' is not part of a %s block (expected %s)", word, kind, b.s);
            mrb_buf_free(&b);
            ok = 0;
            continue;
        }
        int slot = kw == -2 ? 31 : kw;
        if (kw == K_FORCE || kw == K_MOMENT || kw == K_POINT)
            continue;                       /* these may repeat */
        if (seen[slot]) {
            mrb_error(e->d, it->loc, "'%s' is given twice in this %s (first at line %d)", word, kind,
                      seen[slot]->loc.line);
            ok = 0;
        }
        seen[slot] = it;
    }
    return ok;
}

static void *grow(void *p, int n, int *cap, size_t size)
{
    if (n < *cap)
        return p;
    *cap = *cap ? 2 * *cap : 16;
    return mrb_xrealloc(p, (size_t)*cap * size);
}

/* Is name new in table t?  locs/stride find the earlier definition. */
static int new_name(ev *e, mrb_tab *t, const char *name, mrb_loc loc, const char *kind, const void *items,
                    size_t stride, size_t locoff)
{
    int i = mrb_tab_get(t, name);
    if (i >= 0) {
        const mrb_loc *prev = (const mrb_loc *)((const char *)items + (size_t)i * stride + locoff);
        mrb_error(e->d, loc, "%s '%s' is already defined at line %d", kind, name, prev->line);
        return 0;
    }
    return 1;
}

static int valid_inertia(ev *e, const mrb_node *n, const double J[9])
{
    double w[3], V[9];
    mrb_sym3_eig(J, w, V);
    if (w[0] <= 0) {
        mrb_error(e->d, n->loc, "the inertia tensor is not positive definite (principal moments %g, %g, %g kg*m^2)",
                  w[0], w[1], w[2]);
        return 0;
    }
    double tol = 1e-9 * (w[0] + w[1] + w[2]);
    if (w[2] > w[0] + w[1] + tol) {
        mrb_error(e->d, n->loc, "the inertia tensor violates the triangle inequality: principal moment %g is "
                  "larger than %g + %g, which no real body has", w[2], w[0], w[1]);
        return 0;
    }
    return 1;
}

static void do_body(ev *e, const mrb_node *blk)
{
    static const int allowed[] = {K_SHAPE, K_DENSITY, K_MASS, K_INERTIA, K_AT, K_PLACE, K_ORIENT, K_POINT};
    mrb_model *m = e->m;
    int bad = !check_items(e, blk, allowed, 8, "body");
    if (!new_name(e, &e->bodies, blk->s, blk->loc, "body", m->body, sizeof *m->body, offsetof(mrb_body, loc)))
        bad = 1;
    if (!strcmp(blk->s, "ground")) {
        mrb_error(e->d, blk->loc, "'ground' is reserved for the fixed frame and cannot name a body");
        bad = 1;
    }
    int li = mrb_tab_get(&e->lets, blk->s);
    if (li >= 0) {
        mrb_error(e->d, blk->loc, "'%s' is already the name of a parameter (let at line %d)", blk->s,
                  e->letloc[li].line);
        bad = 1;
    }
    mrb_body b;
    memset(&b, 0, sizeof b);
    b.loc = blk->loc;
    mrb_m3_eye(b.T);
    const mrb_node *it;
    double clocal[3] = {0, 0, 0}, Jl[9] = {0}, rho = 0, mass = 0, vol = 0;
    if ((it = find_item(blk, K_ORIENT)) && !orientation(e, it->a, b.T))
        bad = 1;
    if ((it = find_item(blk, K_SHAPE))) {
        const mrb_node *s = it->a;
        double a[9];
        if (s->kind == N_UNIT && s->a->kind == N_CALL) {
            mrb_error(e->d, s->loc2, "a shape takes its units inside: write %s(1 m, 2 m, 3 m), not %s(1, 2, 3) m",
                      s->a->s, s->a->s);
            bad = 1;
        } else if (s->kind != N_CALL || (strcmp(s->s, "box") && strcmp(s->s, "parallelepiped") &&
                                  strcmp(s->s, "cylinder"))) {
            const char *nm = (s->kind == N_CALL || s->kind == N_ID) ? s->s : "this";
            static const char *const shapes[] = {"box", "parallelepiped", "cylinder"};
            const char *hint = (s->kind == N_CALL || s->kind == N_ID) ? mrb_suggest(nm, shapes, 3) : NULL;
            mrb_error(e->d, s->loc, "unknown shape '%s'%s%s%s (expected box(a, b, c), "
                      "parallelepiped(e1, e2, e3) or cylinder(radius, length))", nm,
                      hint ? " (did you mean '" : "", hint ? hint : "", hint ? "'?)" : "");
            bad = 1;
        } else if (!strcmp(s->s, "parallelepiped")) {
            int i = 0, okk = s->n == 3;
            if (!okk)
                mrb_error(e->d, s->loc, "parallelepiped takes three edge vectors, got %d", s->n);
            for (const mrb_node *x = s->list; okk && x; x = x->next, i++) {
                value v = eval(e, x);
                double ed[3];
                if (!want_vec(e, x, &v, 3, mrb_dim_length, "an edge", 0, ed))
                    okk = 0;
                else
                    for (int r = 0; r < 3; r++)
                        b.E[3 * r + i] = ed[r];
            }
            b.shape = MRB_SHAPE_PARALLELEPIPED;
            if (!okk)
                bad = 1;
            else {
                double n0 = 1;
                for (int c = 0; c < 3; c++)
                    n0 *= sqrt(b.E[c] * b.E[c] + b.E[3 + c] * b.E[3 + c] + b.E[6 + c] * b.E[6 + c]);
                if (!(fabs(mrb_m3_det(b.E)) > 1e-9 * n0)) {
                    mrb_error(e->d, s->loc, "the edges of the parallelepiped are coplanar: it has no volume");
                    bad = 1;
                }
            }
        } else {
            int cyl = s->s[0] == 'c', want = cyl ? 2 : 3;
            if (!int_args(e, s, want, a, mrb_dim_length))
                bad = 1;
            else {
                for (int i = 0; i < want; i++)
                    if (!(a[i] > 0)) {
                        mrb_error(e->d, s->loc, "%s dimensions must be positive, got %g m", s->s, a[i]);
                        bad = 1;
                        break;
                    }
                if (cyl) {
                    b.shape = MRB_SHAPE_CYLINDER;
                    b.E[0] = a[0];
                    b.E[1] = a[1];
                } else {
                    b.shape = MRB_SHAPE_BOX;
                    b.E[0] = a[0];
                    b.E[4] = a[1];
                    b.E[8] = a[2];
                }
            }
        }
    }
    const mrb_node *dn = find_item(blk, K_DENSITY), *mn = find_item(blk, K_MASS);
    const mrb_node *jn = find_item(blk, K_INERTIA);
    if (dn) {
        value v = eval(e, dn->a);
        if (!want_num(e, dn->a, &v, mrb_dim_density, "density"))
            bad = 1;
        else if (!(v.x > 0) || !isfinite(v.x)) {
            mrb_error(e->d, dn->a->loc, "density must be positive, got %g kg/m^3", v.x);
            bad = 1;
        } else
            rho = v.x;
        if (!b.shape && !find_item(blk, K_SHAPE)) {
            mrb_error(e->d, dn->loc, "density needs a shape to give a mass");
            bad = 1;
        }
    }
    if (mn) {
        value v = eval(e, mn->a);
        if (!want_num(e, mn->a, &v, mrb_dim_mass, "mass"))
            bad = 1;
        else if (!(v.x > 0) || !isfinite(v.x)) {
            mrb_error(e->d, mn->a->loc, "mass must be positive, got %g kg", v.x);
            bad = 1;
        } else
            mass = v.x;
    }
    if (dn && mn) {
        mrb_error(e->d, mn->loc, "give either 'mass' or 'density', not both");
        bad = 1;
    }
    if (!dn && !mn && !bad && !blk->broken) {
        mrb_error(e->d, blk->loc, "body '%s' has no mass: give 'mass' (kg), or a 'shape' with 'density'", blk->s);
        bad = 1;
    }
    if (!bad && b.shape) {
        double unit_m;
        if (b.shape == MRB_SHAPE_CYLINDER)
            vol = mrb_cylinder(b.E[0], b.E[1], 1, &unit_m, clocal, Jl);
        else
            vol = mrb_parallelepiped(b.E, 1, &unit_m, clocal, Jl);
        if (!rho)
            rho = mass / vol;
        for (int i = 0; i < 9; i++)
            Jl[i] *= rho;
        mass = rho * vol;
        int finite = isfinite(mass) && mass > 0;
        for (int i = 0; i < 9; i++)
            finite &= isfinite(Jl[i]);
        if (!finite || !(Jl[0] > 0 && Jl[4] > 0 && Jl[8] > 0)) {
            const mrb_node *where = find_item(blk, K_SHAPE);
            mrb_error(e->d, where ? where->loc : blk->loc, "the mass or inertia of body '%s' is out of the range "
                      "of floating point (mass %g kg): check the size of the shape and the density", blk->s, mass);
            bad = 1;
        }
    }
    if (jn) {
        value v = eval(e, jn->a);
        double j6[6] = {0};
        int k = v.k == V_TUPLE ? v.n : 0;
        if (k != 3 && k != 6) {
            if (v.k != V_ERR)
                mrb_error(e->d, jn->a->loc, "inertia expects (Jxx, Jyy, Jzz) or (Jxx, Jyy, Jzz, Jxy, Jyz, Jzx) in kg*m^2");
            bad = 1;
        } else if (!want_vec(e, jn->a, &v, k, mrb_dim_inertia, "inertia", 0, j6))
            bad = 1;
        else {
            double J[9] = {j6[0], j6[3], j6[5], j6[3], j6[1], j6[4], j6[5], j6[4], j6[2]};
            if (!valid_inertia(e, jn->a, J))
                bad = 1;
            memcpy(Jl, J, sizeof J);
        }
    } else if (!b.shape && !bad && !blk->broken) {
        mrb_error(e->d, blk->loc, "body '%s' has no inertia: give 'inertia (Jxx, Jyy, Jzz)' or a 'shape'", blk->s);
        bad = 1;
    }
    const mrb_node *an = find_item(blk, K_AT), *pn = find_item(blk, K_PLACE);
    if (an && pn) {
        mrb_error(e->d, pn->loc, "give either 'at' (the centre of mass) or 'place', not both");
        bad = 1;
    }
    b.name = (char *)blk->s;
    double org[3] = {0, 0, 0};
    if (an) {
        double P[3], tc[3];
        if (!want_point(e, an->a, P))
            bad = 1;
        mrb_m3_vec(b.T, clocal, tc);
        for (int i = 0; i < 3; i++)
            org[i] = P[i] - tc[i];
    } else if (pn) {
        double P[3], local[3], tl[3];
        const mrb_node *x = pn->a;
        int okp = 1;
        if (x->kind != N_ID && x->kind != N_CALL) {
            mrb_error(e->d, x->loc, "place expects a point of the shape, such as corner(0, 0, 0) or center");
            okp = 0;
        } else if (!shape_point(e, &b, x, x->kind == N_CALL, local))
            okp = 0;
        if (!want_point(e, pn->b, P))
            okp = 0;
        if (!okp)
            bad = 1;
        else {
            mrb_m3_vec(b.T, local, tl);
            for (int i = 0; i < 3; i++)
                org[i] = P[i] - tl[i];
        }
    } else if (!b.shape) {
        /* a body given by mass: its frame origin is the centre of mass */
    }
    if (bad) {
        mrb_tab_put(&e->failed, mrb_arena_strdup(&e->perm, blk->s, strlen(blk->s)), 1);
        return;
    }
    if (m->nbody >= mrb_diag_limit(e->d, MRB_LIMIT_BODIES)) {
        if (m->nbody == mrb_diag_limit(e->d, MRB_LIMIT_BODIES))
            mrb_error(e->d, blk->loc, "more than %ld bodies: the limit stops a runaway model before it takes "
                      "all memory (raise it with --max-bodies)", mrb_diag_limit(e->d, MRB_LIMIT_BODIES));
        mrb_tab_put(&e->failed, mrb_arena_strdup(&e->perm, blk->s, strlen(blk->s)), 1);
        e->over_limit = 1;
        return;
    }
    mrb_body *nb;
    m->body = grow(m->body, m->nbody, &e->capbody, sizeof *m->body);
    nb = &m->body[m->nbody];
    *nb = b;
    nb->name = mrb_xstrdup(blk->s);
    nb->mass = mass;
    memcpy(nb->origin, org, sizeof org);
    memcpy(nb->Jbody, Jl, sizeof Jl);
    mrb_m3_rotate(nb->T, Jl, nb->J);
    to_global(nb, clocal, nb->c);
    mrb_tab_put(&e->bodies, nb->name, m->nbody);
    m->nbody++;
    /* user points, evaluated now so that they may name this body's points */
    int bi = m->nbody - 1;
    for (it = blk->list; it; it = it->next) {
        if (it->kind != N_ITEM || it->op != K_POINT)
            continue;
        double p[3];
        if (!want_point(e, it->a, p))
            continue;
        mrb_body *bb = &m->body[bi];
        static const char *const builtin[] = {"cg", "center", "top", "bottom", "left", "right", "front",
                                              "back", "corner", "point", "rim"};
        int clash = 0;
        for (size_t i = 0; i < sizeof builtin / sizeof builtin[0]; i++)
            clash |= !strcmp(builtin[i], it->s);
        if (clash) {
            mrb_error(e->d, it->loc, "'%s' is a built-in point name; give the point another name", it->s);
            continue;
        }
        for (int i = 0; i < bb->npoint; i++)
            if (!strcmp(bb->point[i].name, it->s)) {
                mrb_error(e->d, it->loc, "point '%s' is already defined in body '%s'", it->s, bb->name);
                goto next;
            }
        bb->point = mrb_xrealloc(bb->point, (size_t)(bb->npoint + 1) * sizeof *bb->point);
        bb->point[bb->npoint].name = mrb_xstrdup(it->s);
        memcpy(bb->point[bb->npoint].p, p, sizeof p);
        bb->npoint++;
    next:;
    }
}

/* The name an end of a mount refers to: 'if C then A else B' chosen, the
 * indices evaluated.  Returns 0 after an error. */
static int resolve_end(ev *e, const mrb_node *end, mrb_node *out)
{
    *out = *end;
    const mrb_node *r = end->b;
    while (r && r->kind == N_COND) {
        value c = eval(e, r->a);
        int t;
        if (c.k == V_ERR || !truth(e, r->a, &c, &t))
            return 0;
        r = t ? r->b : r->c;
    }
    if (!r)
        return 1;                    /* already resolved */
    out->s = ident(e, r);
    out->loc = r->loc;
    out->b = NULL;
    return out->s != NULL;
}

static int end_body(ev *e, const mrb_node *end)
{
    if (!strcmp(end->s, "ground"))
        return MRB_GROUND;
    int i = find_body(e, end->s);
    if (i < 0) {
        unknown_body(e, end->s, end->loc);
        return -2;
    }
    return i;
}

static void do_mount(ev *e, const mrb_node *blk)
{
    static const int allowed[] = {-2, K_STIFFNESS, K_DAMPING, K_RSTIFFNESS, K_RDAMPING, K_LOSS, K_ORIENT};
    mrb_model *m = e->m;
    int bad = !check_items(e, blk, allowed, 7, "mount");
    if (!new_name(e, &e->mounts, blk->s, blk->loc, "mount", m->mount, sizeof *m->mount, offsetof(mrb_mount, loc)))
        bad = 1;
    mrb_mount mt;
    memset(&mt, 0, sizeof mt);
    mt.loc = blk->loc;
    mrb_m3_eye(mt.T);
    const mrb_node *cn = NULL, *it;
    for (it = blk->list; it; it = it->next)
        if (it->kind == N_CONNECT)
            cn = it;
    if (!cn) {
        if (!blk->broken)
            mrb_error(e->d, blk->loc, "mount '%s' has no 'connect A to B at P'", blk->s);
        bad = 1;
    } else {
        mrb_node endv[2];
        const mrb_node *ends[2] = {&endv[0], &endv[1]};
        for (int k = 0; k < 2; k++) {
            if (!resolve_end(e, k ? cn->b : cn->a, &endv[k])) {
                endv[k].s = "ground";
                mt.body[k] = -2;
                bad = 1;
                continue;
            }
            mt.body[k] = end_body(e, ends[k]);
            if (mt.body[k] == -2)
                bad = 1;
        }
        if (!bad && mt.body[0] == MRB_GROUND && mt.body[1] == MRB_GROUND) {
            mrb_error(e->d, cn->loc, "mount '%s' joins ground to ground", blk->s);
            bad = 1;
        } else if (!bad && mt.body[0] == mt.body[1]) {
            mrb_error(e->d, cn->loc, "mount '%s' joins body '%s' to itself", blk->s, ends[0]->s);
            bad = 1;
        }
        if (!ends[0]->a && !ends[1]->a) {
            mrb_error(e->d, cn->loc, "mount '%s' needs a point: 'connect %s to %s at P'", blk->s, ends[0]->s,
                      ends[1]->s);
            bad = 1;
        }
        for (int k = 0; k < 2; k++)
            if (ends[k]->a && !want_point(e, ends[k]->a, mt.p[k]))
                bad = 1;
        if (!ends[0]->a)                 /* one point for both ends */
            memcpy(mt.p[0], mt.p[1], sizeof mt.p[0]);
        if (!ends[1]->a)
            memcpy(mt.p[1], mt.p[0], sizeof mt.p[1]);
    }
    if ((it = find_item(blk, K_ORIENT)) && !orientation(e, it->a, mt.T))
        bad = 1;
    static const struct { int kw; double off; const char *what; int req; } props[] = {
        {K_STIFFNESS, offsetof(mrb_mount, k), "stiffness", 1},
        {K_DAMPING, offsetof(mrb_mount, c), "damping", 0},
        {K_RSTIFFNESS, offsetof(mrb_mount, kr), "rotational stiffness", 0},
        {K_RDAMPING, offsetof(mrb_mount, cr), "rotational damping", 0},
    };
    const mrb_dim dims[4] = {mrb_dim_stiffness, mrb_dim_damping, mrb_dim_rstiff, mrb_dim_rdamp};
    for (int k = 0; k < 4; k++) {
        double *dst = (double *)((char *)&mt + (size_t)props[k].off);
        if (!(it = find_item(blk, props[k].kw))) {
            if (props[k].req && !blk->broken) {
                mrb_error(e->d, blk->loc, "mount '%s' has no stiffness: give 'stiffness (P, Q, R)' in N/m", blk->s);
                bad = 1;
            }
            continue;
        }
        value v = eval(e, it->a);
        if (!want_vec(e, it->a, &v, 3, dims[k], props[k].what, 1, dst)) {
            bad = 1;
            continue;
        }
        for (int i = 0; i < 3; i++)
            if (dst[i] < 0) {
                mrb_error(e->d, it->a->loc, "%s must not be negative, got %g", props[k].what, dst[i]);
                bad = 1;
                break;
            }
    }
    if ((it = find_item(blk, K_LOSS))) {
        value v = eval(e, it->a);
        if (!want_num(e, it->a, &v, mrb_dim_none, "loss"))
            bad = 1;
        else if (!(v.x >= 0 && v.x <= 10)) {
            mrb_error(e->d, it->a->loc, "a loss factor is between 0 and 10 (0.05 to 0.3 for rubber), got %g", v.x);
            bad = 1;
        } else
            mt.loss = v.x;
    }
    if (bad)
        return;
    /* store a mount to ground with the body at end j */
    if (mt.body[1] == MRB_GROUND) {
        int tb = mt.body[0];
        mt.body[0] = mt.body[1];
        mt.body[1] = tb;
        double tp[3];
        memcpy(tp, mt.p[0], sizeof tp);
        memcpy(mt.p[0], mt.p[1], sizeof tp);
        memcpy(mt.p[1], tp, sizeof tp);
    }
    m->mount = grow(m->mount, m->nmount, &e->capmount, sizeof *m->mount);
    mt.name = mrb_xstrdup(blk->s);
    m->mount[m->nmount] = mt;
    mrb_tab_put(&e->mounts, m->mount[m->nmount].name, m->nmount);
    m->nmount++;
}

/* A history: a vector of dimension d, optionally times time functions,
 * appended as terms to *terms. */
static int signal_terms(ev *e, const mrb_node *n, int what, mrb_dim d, const char *name, const char *unit,
                        mrb_term **terms, int *nterm)
{
    value v = eval(e, n);
    if (v.k == V_ERR)
        return 0;
    if (v.k != V_SIGNAL && v.k != V_TUPLE) {
        mrb_error(e->d, n->loc, "%s expects a vector (x, y, z) in %s, optionally times a time function", name, unit);
        return 0;
    }
    value s = signal_of(e, &v);
    for (int i = 0; i < s.n; i++) {
        double amp[3];
        if (!want_vec(e, n, s.t[i].amp, 3, d, name, 0, amp))
            return 0;
        *terms = mrb_xrealloc(*terms, (size_t)(*nterm + 1) * sizeof **terms);
        mrb_term *t = &(*terms)[(*nterm)++];
        memset(t, 0, sizeof *t);
        t->what = what;
        memcpy(t->amp, amp, sizeof amp);
        if (s.t[i].f) {
            t->f = *s.t[i].f;
            if (t->f.kind == MRB_TF_TABLE) {
                t->f.t = mrb_xmalloc((size_t)t->f.n * sizeof *t->f.t);
                t->f.v = mrb_xmalloc((size_t)t->f.n * sizeof *t->f.v);
                memcpy(t->f.t, s.t[i].f->t, (size_t)t->f.n * sizeof *t->f.t);
                memcpy(t->f.v, s.t[i].f->v, (size_t)t->f.n * sizeof *t->f.v);
            }
        } else
            t->f.kind = MRB_TF_CONST;
    }
    return 1;
}

/* base { acceleration (ax, ay, az) * halfsine(...) }: the ground moves. */
static void do_base(ev *e, const mrb_node *blk)
{
    static const char *const kinds[] = {"displacement", "velocity", "acceleration"};
    static const char *const units[] = {"m", "m/s", "m/s^2"};
    const mrb_dim dims[3] = {mrb_dim_length, {{0, 1, -1}}, mrb_dim_accel};
    mrb_model *m = e->m;
    if (m->base) {
        mrb_error(e->d, blk->loc, "the model already has a base motion");
        return;
    }
    int kind = -1;
    for (const mrb_node *s = blk->list; s; s = s->next) {
        int k = -1;
        for (int i = 0; i < 3; i++)
            if (s->kind == N_SETTING && !strcmp(s->s, kinds[i]))
                k = i;
        if (k < 0 || !s->a || s->b) {
            const char *nm = s->kind == N_SETTING ? s->s : "this";
            const char *hint = mrb_suggest(nm, kinds, 3);
            if (k >= 0)
                mrb_error(e->d, s->loc, "write '%s (x, y, z) %s' times a time function", kinds[k], units[k]);
            else if (hint)
                mrb_error(e->d, s->loc, "unknown base motion '%s' (did you mean '%s'?)", nm, hint);
            else
                mrb_error(e->d, s->loc, "unknown base motion '%s' (expected displacement, velocity or "
                          "acceleration)", nm);
            kind = -2;
            continue;
        }
        if (kind >= 0) {
            mrb_error(e->d, s->loc, "give the base motion once: as displacement, velocity or acceleration");
            continue;
        }
        kind = k;
        if (!signal_terms(e, s->a, MRB_LOAD_FORCE, dims[k], kinds[k], units[k], &m->base_term, &m->nbase))
            kind = -2;
    }
    if (kind == -1 && !blk->broken)
        mrb_error(e->d, blk->loc, "base has no motion: give 'acceleration (x, y, z) * halfsine(...)' or "
                  "a displacement or velocity");
    if (kind >= 0)
        m->base = MRB_BASE_DISPLACEMENT + kind;
}

static void do_load(ev *e, const mrb_node *blk)
{
    static const int allowed[] = {K_ON, K_FORCE, K_MOMENT};
    mrb_model *m = e->m;
    int bad = !check_items(e, blk, allowed, 3, "load");
    if (!new_name(e, &e->loads, blk->s, blk->loc, "load", m->load, sizeof *m->load, offsetof(mrb_load, loc)))
        bad = 1;
    mrb_load ld;
    memset(&ld, 0, sizeof ld);
    ld.loc = blk->loc;
    const mrb_node *on = find_item(blk, K_ON), *it;
    const char *onname = NULL;
    if (!on) {
        if (!blk->broken)
            mrb_error(e->d, blk->loc, "load '%s' has no 'on BODY at POINT'", blk->s);
        bad = 1;
    } else if (!(onname = ident(e, on->b))) {
        bad = 1;
    } else {
        ld.body = find_body(e, onname);
        if (ld.body < 0) {
            if (!strcmp(onname, "ground"))
                mrb_error(e->d, on->loc, "a load on ground does nothing: name a body");
            else
                unknown_body(e, onname, on->loc);
            bad = 1;
        } else if (on->a) {
            if (!want_point(e, on->a, ld.p))
                bad = 1;
            else {
                /* a load acts on its body: a point far outside the shape is a slip */
                const mrb_body *b = &m->body[ld.body];
                double R = 0, dist = 0;
                if (b->shape == MRB_SHAPE_CYLINDER)
                    R = hypot(b->E[0], b->E[1] / 2);
                if (b->shape && b->shape != MRB_SHAPE_CYLINDER) {
                    /* half the longest diagonal of the parallelepiped */
                    for (int sx = -1; sx <= 1; sx += 2)
                        for (int sy = -1; sy <= 1; sy += 2) {
                            double dgl[3];
                            for (int i = 0; i < 3; i++)
                                dgl[i] = b->E[3 * i] + sx * b->E[3 * i + 1] + sy * b->E[3 * i + 2];
                            R = fmax(R, 0.5 * sqrt(dgl[0] * dgl[0] + dgl[1] * dgl[1] + dgl[2] * dgl[2]));
                        }
                }
                for (int i = 0; i < 3; i++)
                    dist += (ld.p[i] - b->c[i]) * (ld.p[i] - b->c[i]);
                dist = sqrt(dist);
                if (b->shape && dist > 2 * R + 1e-12) {
                    mrb_error(e->d, on->a->loc, "the point is %.4g m from the centre of body '%s', whose shape "
                              "reaches %.4g m from it: a load acts on a point of its body", dist, b->name, R);
                    bad = 1;
                }
            }
        } else
            memcpy(ld.p, m->body[ld.body].c, sizeof ld.p);
    }
    int nf = 0;
    for (it = blk->list; it; it = it->next) {
        if (it->kind != N_ITEM || (it->op != K_FORCE && it->op != K_MOMENT))
            continue;
        nf++;
        int f = it->op == K_FORCE;
        if (!signal_terms(e, it->a, f ? MRB_LOAD_FORCE : MRB_LOAD_MOMENT, f ? mrb_dim_force : mrb_dim_moment,
                          f ? "force" : "moment", f ? "N" : "N*m", &ld.term, &ld.nterm))
            bad = 1;
    }
    if (!nf && !bad && !blk->broken) {
        mrb_error(e->d, blk->loc, "load '%s' has no 'force' or 'moment'", blk->s);
        bad = 1;
    }
    if (bad) {
        for (int i = 0; i < ld.nterm; i++) {
            free(ld.term[i].f.t);
            free(ld.term[i].f.v);
        }
        free(ld.term);
        return;
    }
    m->load = grow(m->load, m->nload, &e->capload, sizeof *m->load);
    ld.name = mrb_xstrdup(blk->s);
    m->load[m->nload] = ld;
    mrb_tab_put(&e->loads, m->load[m->nload].name, m->nload);
    m->nload++;
}

/* The body a point expression is on: the first body named in it. */
static int body_of(ev *e, const mrb_node *n)
{
    if (!n)
        return -1;
    if (n->kind == N_MEMBER && n->a && n->a->kind == N_ID && (n->a->ix || !lookup(e, n->a->s))) {
        const char *bn = ident(e, n->a);
        int b = bn ? find_body(e, bn) : -1;
        if (b >= 0)
            return b;
    }
    int b = body_of(e, n->a);
    if (b < 0)
        b = body_of(e, n->b);
    for (const mrb_node *x = n->list; b < 0 && x; x = x->next)
        b = body_of(e, x);
    return b;
}


static const char *const setting_names[4][16] = {
    {"time"},
    {"modes", "torque_roll"},
    {"end", "step", "rtol", "atol", "initial", "displacement", "velocity", "output", "point", "bodies",
     "loss_frequency", "mounts", "method", "modes"},
    {"from", "points", "log", "linear", "output", "point", "bodies"},
};

/* One setting of a transient analysis; returns 0 after an error. */
static int transient_setting(ev *e, mrb_analysis *a, const mrb_node *s)
{
    const char *k = s->s;
    if (!strcmp(k, "method")) {
        const char *w = s->a && s->a->kind == N_ID ? s->a->s : NULL;
        if (w && !strcmp(w, "direct"))
            a->method = MRB_TR_DIRECT;
        else if (w && !strcmp(w, "modal"))
            a->method = MRB_TR_MODAL;
        else if (w && !strcmp(w, "ritz"))
            a->method = MRB_TR_RITZ;
        else {
            mrb_error(e->d, s->loc, "method expects 'direct' (the integration of every DOF, the default), "
                      "'modal' (superposition of the lowest modes) or 'ritz' (of load-dependent Ritz vectors)");
            return 0;
        }
        return 1;
    }
    if (!strcmp(k, "modes")) {
        value v = s->a ? eval(e, s->a) : err_value;
        if (v.k == V_ERR && s->a)
            return 0;
        if (v.k != V_NUM || v.x < 1 || v.x != floor(v.x) || v.x > 1e6 || !dim_ok(&v, mrb_dim_none)) {
            mrb_error(e->d, s->a ? s->a->loc : s->loc, "modes is the number of modes 'method modal' keeps: a "
                      "whole number of at least 1");
            return 0;
        }
        a->nmodes = (int)v.x;
        return 1;
    }
    if (!strcmp(k, "initial") || !strcmp(k, "output")) {
        const char *w = s->a && s->a->kind == N_ID ? s->a->s : NULL;
        if (!strcmp(k, "initial")) {
            if (w && !strcmp(w, "zero"))
                a->initial = MRB_IC_ZERO;
            else if (w && !strcmp(w, "static"))
                a->initial = MRB_IC_STATIC;
            else {
                mrb_error(e->d, s->loc, "initial expects 'zero' or 'static'");
                return 0;
            }
            return 1;
        }
        if (w && !strcmp(w, "velocity"))
            a->out_velocity = 1;
        else if (w && !strcmp(w, "acceleration"))
            a->out_acceleration = 1;
        else if (w && !strcmp(w, "mounts"))
            a->out_mounts = 1;
        else {
            mrb_error(e->d, s->loc, "output expects velocity, acceleration or mounts");
            return 0;
        }
        return 1;
    }
    if (!strcmp(k, "displacement") || !strcmp(k, "velocity")) {
        int vel = k[0] == 'v';
        if (!s->b) {
            mrb_error(e->d, s->loc, "write '%s BODY = (x, y, z, alpha, beta, gamma)'", k);
            return 0;
        }
        const char *bn = ident(e, s->b);
        if (!bn)
            return 0;
        int b = find_body(e, bn);
        if (b < 0) {
            unknown_body(e, bn, s->b->loc);
            return 0;
        }
        value v = eval(e, s->a);
        double q[6], t3[3], r3[3];
        value lin = v, ang = v;
        if (v.k == V_TUPLE && v.n == 6) {
            lin.n = ang.n = 3;
            ang.it = v.it + 3;
        }
        mrb_dim dl = vel ? mrb_dim_mul(mrb_dim_length, mrb_dim_freq) : mrb_dim_length;
        mrb_dim da = vel ? mrb_dim_freq : mrb_dim_none;
        if (v.k != V_TUPLE || v.n != 6) {
            if (v.k != V_ERR)
                mrb_error(e->d, s->a->loc, "%s expects six components (x, y, z, alpha, beta, gamma)", k);
            return 0;
        }
        if (!want_vec(e, s->a, &lin, 3, dl, k, 0, t3) || !want_vec(e, s->a, &ang, 3, da, k, 0, r3))
            return 0;
        memcpy(q, t3, sizeof t3);
        memcpy(q + 3, r3, sizeof r3);
        a->ic = mrb_xrealloc(a->ic, (size_t)(a->nic + 1) * sizeof *a->ic);
        a->ic[a->nic].body = b;
        a->ic[a->nic].velocity = vel;
        memcpy(a->ic[a->nic].v, q, sizeof q);
        a->nic++;
        return 1;
    }
    if (!strcmp(k, "point")) {
        double p[3];
        int b = body_of(e, s->a);
        if (!want_point(e, s->a, p))
            return 0;
        if (b < 0) {
            mrb_error(e->d, s->a->loc, "say which body the point is on: name one of its points, such as "
                      "BODY.corner(1, 1, 1) or BODY.cg + (0, 0, 0.1)");
            return 0;
        }
        if (find_body(e, s->b->s) >= 0) {
            mrb_error(e->d, s->b->loc, "'%s' is the name of a body: an output point needs a name of its own",
                      s->b->s);
            return 0;
        }
        for (int i = 0; i < a->npoint; i++)
            if (!strcmp(a->point[i].name, s->b->s)) {
                mrb_error(e->d, s->b->loc, "point '%s' is already an output of this analysis", s->b->s);
                return 0;
            }
        a->point = mrb_xrealloc(a->point, (size_t)(a->npoint + 1) * sizeof *a->point);
        a->point[a->npoint].name = mrb_xstrdup(s->b->s);
        a->point[a->npoint].body = b;
        memcpy(a->point[a->npoint].p, p, sizeof p);
        a->npoint++;
        return 1;
    }
    if (!strcmp(k, "bodies") || !strcmp(k, "mounts")) {
        value v = s->a && s->a->kind == N_STRING ? eval(e, s->a) : err_value;
        if (v.k != V_STRING) {
            mrb_error(e->d, s->a ? s->a->loc : s->loc, "%s expects name patterns in quotes, such as \"car*\" or "
                      "\"car[1] car[2?]\"", k);
            return 0;
        }
        int mounts = k[0] == 'm', found = 0;
        for (int i = 0; !found && i < (mounts ? e->m->nmount : e->m->nbody); i++)
            found = mrb_name_match(v.s, mounts ? e->m->mount[i].name : e->m->body[i].name);
        if (!found) {
            mrb_error(e->d, s->a->loc, "\"%s\" matches no %s defined before this analysis (patterns use * and ?)",
                      v.s, mounts ? "mount" : "body");
            return 0;
        }
        char **dst = mounts ? &a->mounts : &a->bodies;
        free(*dst);
        *dst = mrb_xstrdup(v.s);
        if (mounts)
            a->out_mounts = 1;
        return 1;
    }
    if (!strcmp(k, "loss_frequency")) {
        value v = eval(e, s->a);
        if (!want_num(e, s->a, &v, mrb_dim_freq, k))
            return 0;
        if (!(v.x > 0)) {
            mrb_error(e->d, s->a->loc, "loss_frequency must be positive, got %g Hz", v.x);
            return 0;
        }
        a->loss_freq = v.x;
        return 1;
    }
    value v = eval(e, s->a);                 /* end, step, rtol, atol */
    int is_time = !strcmp(k, "end") || !strcmp(k, "step");
    mrb_dim want = is_time ? mrb_dim_time : !strcmp(k, "atol") ? mrb_dim_length : mrb_dim_none;
    if (!want_num(e, s->a, &v, want, k))
        return 0;
    if (!(v.x > 0)) {
        mrb_error(e->d, s->a->loc, "%s must be positive, got %g", k, v.x);
        return 0;
    }
    if (!strcmp(k, "rtol") && (v.x < 1e-14 || v.x > 0.1)) {
        mrb_error(e->d, s->a->loc, "rtol %g is outside [1e-14, 0.1]: double precision cannot do better than "
                  "1e-14, and above 0.1 the result is not worth having", v.x);
        return 0;
    }
    if (!strcmp(k, "atol") && v.x < 1e-30) {
        mrb_error(e->d, s->a->loc, "atol %g m is below 1e-30 m: it is the smallest displacement (m) or "
                  "rotation (rad) that matters", v.x);
        return 0;
    }
    if (!strcmp(k, "end"))
        a->t_end = v.x;
    else if (!strcmp(k, "step"))
        a->dt = v.x;
    else if (!strcmp(k, "rtol"))
        a->rtol = v.x;
    else
        a->atol = v.x;
    return 1;
}

/* 'torque_roll BODY = (ex, ey, ez)' of a modal analysis: the body and its
 * crankshaft direction (doc/theory.md, Torque-roll axis); 0 after an error. */
static int modal_torque_roll(ev *e, mrb_analysis *a, const mrb_node *s)
{
    if (!s->b) {
        mrb_error(e->d, s->loc, "write 'torque_roll BODY = (ex, ey, ez)' (the crankshaft direction)");
        return 0;
    }
    int b = find_body(e, s->b->s);
    if (b < 0) {
        unknown_body(e, s->b->s, s->b->loc);
        return 0;
    }
    value v = eval(e, s->a);
    double ax[3];
    if (!want_vec(e, s->a, &v, 3, mrb_dim_none, "torque_roll", 0, ax))
        return 0;
    double len = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    if (!(len > 0)) {
        mrb_error(e->d, s->a->loc, "torque_roll needs a direction, got (0, 0, 0)");
        return 0;
    }
    a->tra_body = b;
    for (int i = 0; i < 3; i++)
        a->tra_axis[i] = ax[i] / len;
    return 1;
}

static void do_analysis(ev *e, const mrb_node *blk)
{
    static const char *const kinds[] = {"static", "modal", "transient", "frequency"};
    static const char *const later[] = {"harmonic"};
    if (!strcmp(blk->s, "statespace")) {
        mrb_error(e->d, blk->loc, "the state-space form is a command, not an analysis: run 'mrb statespace FILE'");
        return;
    }
    mrb_analysis a;
    memset(&a, 0, sizeof a);
    a.loc = blk->loc;
    a.kind = -1;
    for (int i = 0; i < 4; i++)
        if (!strcmp(blk->s, kinds[i]))
            a.kind = i;
    if (a.kind < 0) {
        for (int i = 0; i < 1; i++)
            if (!strcmp(blk->s, later[i])) {
                mrb_error(e->d, blk->loc, "analysis '%s' is not available in this version of mrb "
                          "(available: static, modal, transient, frequency)", blk->s);
                return;
            }
        const char *hint = mrb_suggest(blk->s, kinds, 4);
        mrb_error(e->d, blk->loc, "unknown analysis '%s'%s%s%s (expected static, modal, transient or frequency)", blk->s,
                  hint ? " (did you mean '" : "", hint ? hint : "", hint ? "'?)" : "");
        return;
    }
    a.rtol = 1e-8;
    a.atol = 1e-12;
    a.tra_body = -1;
    int bad = 0;
    const char *const *names = setting_names[a.kind];
    size_t nn = 0;
    while (nn < 16 && names[nn])
        nn++;
    const mrb_node *given[16] = {0}, *spacing = NULL;
    for (const mrb_node *s = blk->list; s; s = s->next) {
        int idx = -1;
        for (size_t i = 0; i < nn; i++)
            if (s->kind == N_SETTING && !strcmp(s->s, names[i]))
                idx = (int)i;
        if (idx < 0) {
            const char *nm = s->kind == N_SETTING ? s->s : "this";
            const char *hint = mrb_suggest(nm, names, nn);
            mrb_buf list = {0};
            for (size_t i = 0; i < nn; i++) {
                mrb_buf_add(&list, i ? (i == nn - 1 ? " or " : ", ") : "");
                mrb_buf_add(&list, names[i]);
            }
            if (hint)
                mrb_error(e->d, s->loc, "unknown setting '%s' for analysis %s (did you mean '%s'?)", nm, blk->s, hint);
            else
                mrb_error(e->d, s->loc, "unknown setting '%s' for analysis %s (expected %s)", nm, blk->s, list.s);
            mrb_buf_free(&list);
            bad = 1;
            continue;
        }
        int repeats = !strcmp(s->s, "displacement") || !strcmp(s->s, "velocity") || !strcmp(s->s, "output") ||
                      !strcmp(s->s, "point");
        if (given[idx] && !repeats) {
            mrb_error(e->d, s->loc, "'%s' is given twice (first at line %d)", s->s, given[idx]->loc.line);
            bad = 1;
            continue;
        }
        given[idx] = s;
        int bare = !strcmp(s->s, "log") || !strcmp(s->s, "linear");
        if (bare) {
            if (s->a) {
                mrb_error(e->d, s->a->loc, "'%s' takes no value", s->s);
                bad = 1;
            } else if (spacing) {
                mrb_error(e->d, s->loc, "the spacing is already given at line %d ('log' or 'linear', once)",
                          spacing->loc.line);
                bad = 1;
            } else {
                a.logspace = s->s[1] == 'o';
                spacing = s;
            }
            continue;
        }
        if (!s->a) {
            mrb_error(e->d, s->loc, "'%s' needs a value", s->s);
            bad = 1;
            continue;
        }
        if (a.kind == MRB_AN_FREQUENCY && !strcmp(s->s, "from")) {
            value v1 = eval(e, s->a), v2 = s->op ? eval(e, s->b) : err_value;
            if (!s->op) {
                mrb_error(e->d, s->loc, "write 'from F1 to F2'");
                bad = 1;
            } else if (!want_num(e, s->a, &v1, mrb_dim_freq, "from") || !want_num(e, s->b, &v2, mrb_dim_freq, "to"))
                bad = 1;
            else if (!(v1.x >= 0) || !(v2.x > v1.x)) {
                mrb_error(e->d, s->loc, "the range must run from a frequency of at least 0 to a higher one, got "
                          "%g Hz to %g Hz", v1.x, v2.x);
                bad = 1;
            } else {
                a.f_from = v1.x;
                a.f_to = v2.x;
            }
            continue;
        }
        if (a.kind == MRB_AN_FREQUENCY && !strcmp(s->s, "points")) {
            value v = eval(e, s->a);
            if (!want_num(e, s->a, &v, mrb_dim_none, "points"))
                bad = 1;
            else if (v.x < 2 || v.x > 1e6 || v.x != floor(v.x)) {
                mrb_error(e->d, s->a->loc, "points must be a whole number from 2 to 1e6, got %g", v.x);
                bad = 1;
            } else
                a.npoints = (int)v.x;
            continue;
        }
        if (s->op) {
            mrb_error(e->d, s->b->loc, "'%s' takes one value ('A to B' is for 'from')", s->s);
            bad = 1;
            continue;
        }
        if (s->b && strcmp(s->s, "displacement") && strcmp(s->s, "velocity") && strcmp(s->s, "point") &&
            strcmp(s->s, "torque_roll")) {
            mrb_error(e->d, s->b->loc, "'%s' takes a value, not a name and a value", s->s);
            bad = 1;
            continue;
        }
        if (a.kind == MRB_AN_TRANSIENT || a.kind == MRB_AN_FREQUENCY) {
            if (!transient_setting(e, &a, s))
                bad = 1;
            continue;
        }
        if (!strcmp(s->s, "torque_roll")) {
            if (!modal_torque_roll(e, &a, s))
                bad = 1;
            continue;
        }
        value v = eval(e, s->a);
        if (a.kind == MRB_AN_STATIC) {
            if (!want_num(e, s->a, &v, mrb_dim_time, "time"))
                bad = 1;
            else
                a.time = v.x;
        } else {
            if (!want_num(e, s->a, &v, mrb_dim_none, "modes"))
                bad = 1;
            else if (v.x < 1 || v.x != floor(v.x) || v.x > 1e6) {
                mrb_error(e->d, s->a->loc, "modes must be a whole number of at least 1, got %g", v.x);
                bad = 1;
            } else
                a.nmodes = (int)v.x;
        }
    }
    if (a.kind == MRB_AN_FREQUENCY && !bad) {
        if (a.out_mounts) {
            mrb_error(e->d, blk->loc, "analysis frequency writes bodies and points; 'output mounts' is for a transient");
            bad = 1;
        }
        if (!a.f_to && !bad) {
            mrb_error(e->d, blk->loc, "analysis frequency needs 'from F1 to F2'");
            bad = 1;
        }
        if (!a.npoints)
            a.npoints = 200;
        if (a.logspace && !(a.f_from > 0) && !bad) {
            mrb_error(e->d, blk->loc, "a log sweep must start above 0 Hz");
            bad = 1;
        }
    }
    if (a.kind == MRB_AN_TRANSIENT && !bad) {
        if (!a.t_end) {
            mrb_error(e->d, blk->loc, "analysis transient needs 'end T' (the time to integrate to)");
            bad = 1;
        } else if (!a.dt)
            a.dt = a.t_end / 500;
        else if (a.dt > a.t_end) {
            mrb_error(e->d, given[1]->loc, "the output step %g s is longer than the end time %g s", a.dt, a.t_end);
            bad = 1;
        } else if (a.t_end / a.dt > 1e8) {
            mrb_error(e->d, given[1]->loc, "%g output steps are too many (at most 1e8)", a.t_end / a.dt);
            bad = 1;
        }
    }
    if (bad) {
        mrb_analysis_clear(&a);
        return;
    }
    mrb_model *m = e->m;
    a.ordinal = 1;
    for (int i = 0; i < m->nanalysis; i++)
        a.ordinal += m->analysis[i].kind == a.kind;
    m->analysis = grow(m->analysis, m->nanalysis, &e->capan, sizeof *m->analysis);
    m->analysis[m->nanalysis++] = a;
}

/* ---- loops, conditions, types and includes ---------------------------------------------- */

static void statement(ev *e, const mrb_node *n);

/* The statements of a for / if block, with a scope of their own. */
static void run_block(ev *e, const mrb_node *blk)
{
    int scope = e->nscope;
    mrb_arena_mark mark = mrb_arena_here(&e->tmp);
    e->nest++;
    for (const mrb_node *x = blk->list; x && !e->over_limit; x = x->next)
        statement(e, x);
    e->nest--;
    e->nscope = scope;
    mrb_arena_release(&e->tmp, mark);
}

static void do_for(ev *e, const mrb_node *n)
{
    long long from, to;
    int okf = whole(e, n->a, "the start of a range", &from);
    int okt = whole(e, n->b, "the end of a range", &to);
    if (!okf || !okt)
        return;
    if (lookup(e, n->s)) {
        mrb_error(e->d, n->loc, "the loop variable '%s' is already defined", n->s);
        return;
    }
    long limit = mrb_diag_limit(e->d, MRB_LIMIT_ITERATIONS);
    double count = to >= from ? (double)to - (double)from + 1 : 0;
    if (count > (double)(limit - e->iterations)) {
        mrb_error(e->d, n->loc, "this loop would run %.0f times, and the model may run at most %ld loop "
                  "iterations in all (raise it with --max-iterations)", count, limit);
        return;
    }
    e->iterations += (long)count;
    for (long long i = from; i <= to && !e->over_limit; i++) {
        int before = mrb_diag_errors(e->d);
        bind_local(e, n->s, numw((double)i), n->loc);
        run_block(e, n->c);
        e->nscope--;
        if (mrb_diag_errors(e->d) != before) {
            /* an error in one pass is most likely in all: say which, then stop */
            mrb_note(e->d, n->loc, "in the pass with %s = %lld of this loop (the passes after it are not run)",
                     n->s, i);
            return;
        }
    }
}

static void *grow(void *p, int n, int *cap, size_t size);

/* Deep copy of a syntax tree into the model's arena: a type outlives the
 * statement that defines it. */
static mrb_node *copy_tree(ev *e, const mrb_node *n, int depth)
{
    if (!n)
        return NULL;
    if (depth > MRB_MAX_DEPTH) {
        if (!e->too_deep++)
            mrb_error(e->d, n->loc, "the type definition is nested deeper than %d levels", MRB_MAX_DEPTH);
        return NULL;
    }
    mrb_node *r = mrb_arena_alloc(&e->perm, sizeof *r);
    *r = *n;
    if (n->s)
        r->s = mrb_arena_strdup(&e->perm, n->s, strlen(n->s));
    r->a = copy_tree(e, n->a, depth + 1);
    r->b = copy_tree(e, n->b, depth + 1);
    r->c = copy_tree(e, n->c, depth + 1);
    r->ix = copy_tree(e, n->ix, depth + 1);
    r->list = r->tail = NULL;
    r->n = 0;
    for (const mrb_node *x = n->list; x; x = x->next) {
        mrb_node *c = copy_tree(e, x, depth + 1);    /* NULL only when too deep: reported */
        mrb_node_append(r, c ? c : mrb_arena_alloc(&e->perm, sizeof *r));
    }
    r->next = NULL;
    return r;
}

static const char *const kind_word[] = {[K_BODY] = "body", [K_MOUNT] = "mount", [K_LOAD] = "load"};

static void do_typedef(ev *e, const mrb_node *n)
{
    if (e->nest) {
        mrb_error(e->d, n->loc, "a type is defined at the top level of a file, not inside 'for' or 'if'");
        return;
    }
    int old = mrb_tab_get(&e->types, n->s);
    if (old >= 0) {
        mrb_error(e->d, n->loc, "type '%s' is already defined at line %d", n->s, e->type[old].loc.line);
        return;
    }
    int ok = 1;
    for (const mrb_node *p = n->a ? n->a->list : NULL; p; p = p->next) {
        if (p->kind != N_ID && p->kind != N_ARG) {
            mrb_error(e->d, p->loc, "a parameter of a type is a name, or 'name = default'");
            ok = 0;
            continue;
        }
        for (const mrb_node *q = n->a->list; q != p; q = q->next)
            if ((q->kind == N_ID || q->kind == N_ARG) && !strcmp(q->s, p->s)) {
                mrb_error(e->d, p->loc, "parameter '%s' is given twice", p->s);
                ok = 0;
            }
    }
    if (!ok || n->b->broken)
        return;
    e->type = grow(e->type, e->ntype, &e->captype, sizeof *e->type);
    struct tdef *t = &e->type[e->ntype];
    t->kw = n->op;
    t->name = mrb_arena_strdup(&e->perm, n->s, strlen(n->s));
    t->loc = n->loc;
    int deep = e->too_deep;
    t->params = copy_tree(e, n->a, 0);
    t->blk = copy_tree(e, n->b, 0);
    if (e->too_deep != deep)
        return;
    mrb_tab_put(&e->types, t->name, e->ntype);
    e->ntype++;
}

/* Bind the arguments of use to the parameters of type t (values are
 * evaluated where the block is, before any parameter is visible). */
static int bind_type_args(ev *e, const struct tdef *t, const mrb_node *use)
{
    int np = 0;
    for (const mrb_node *p = t->params ? t->params->list : NULL; p; p = p->next)
        np++;
    const mrb_node **given = mrb_arena_alloc(&e->tmp, (size_t)(np + 1) * sizeof *given);
    int pos = 0, ok = 1;
    for (const mrb_node *a = use->list; a; a = a->next) {
        int k = -1, i = 0;
        if (a->kind == N_ARG) {
            for (const mrb_node *p = t->params ? t->params->list : NULL; p; p = p->next, i++)
                if (!strcmp(p->s, a->s))
                    k = i;
            if (k < 0) {
                mrb_error(e->d, a->loc, "type '%s' has no parameter '%s'", t->name, a->s);
                ok = 0;
                continue;
            }
        } else if ((k = pos++) >= np) {
            mrb_error(e->d, a->loc, "type '%s' takes %d parameter%s, got more", t->name, np, np == 1 ? "" : "s");
            return 0;
        }
        if (given[k]) {
            const mrb_node *p = t->params->list;
            for (int i = 0; i < k; i++)
                p = p->next;
            mrb_error(e->d, a->loc, "parameter '%s' of type '%s' is given twice", p->s, t->name);
            ok = 0;
        }
        given[k] = a->kind == N_ARG ? a->a : a;
    }
    if (!ok)
        return 0;
    value *vals = mrb_arena_alloc(&e->tmp, (size_t)(np + 1) * sizeof *vals);
    for (int k = 0; k < np; k++)
        if (given[k]) {
            vals[k] = eval(e, given[k]);
            if (vals[k].k == V_ERR)
                ok = 0;
        }
    if (!ok)
        return 0;
    int k = 0;
    for (const mrb_node *p = t->params ? t->params->list : NULL; p; p = p->next, k++) {
        if (!given[k] && p->kind != N_ARG) {
            mrb_error(e->d, use->loc, "type '%s' needs a value for its parameter '%s' (defined at line %d)",
                      t->name, p->s, p->loc.line);
            return 0;
        }
        value v = given[k] ? vals[k] : eval(e, p->a);     /* defaults see the parameters before them */
        if (v.k == V_ERR)
            return 0;
        bind_local(e, p->s, v, p->loc);
    }
    return 1;
}

/* Is item x (of a type) replaced by an item of the block? */
static int overridden(const mrb_node *x, const mrb_node *blk)
{
    for (const mrb_node *y = blk->list; y; y = y->next) {
        if (x->kind == N_CONNECT || y->kind == N_CONNECT) {
            if (x->kind == y->kind)
                return 1;
            continue;
        }
        if (x->kind != N_ITEM || y->kind != N_ITEM || x->op != y->op)
            continue;
        if (x->op == K_POINT) {
            if (!strcmp(x->s, y->s))
                return 1;
        } else if (x->op != K_FORCE && x->op != K_MOMENT)
            return 1;
    }
    return 0;
}

static void named_block(ev *e, const mrb_node *n)
{
    mrb_node blk = *n;
    blk.s = ident(e, n);
    if (!blk.s)
        return;
    blk.ix = NULL;
    int scope = e->nscope, before = mrb_diag_errors(e->d);
    const struct tdef *t = NULL;
    if (n->c) {                      /* NAME : TYPE(args): the type's items, then the block's */
        int ti = mrb_tab_get(&e->types, n->c->s);
        if (ti < 0) {
            const char **cand = mrb_xmalloc((size_t)(e->ntype + 1) * sizeof *cand);
            int k = 0;
            for (int i = 0; i < e->ntype; i++)
                if (e->type[i].kw == n->op)
                    cand[k++] = e->type[i].name;
            const char *hint = mrb_suggest(n->c->s, cand, (size_t)k);
            if (hint)
                mrb_error(e->d, n->c->loc, "unknown %s type '%s' (did you mean '%s'?)", kind_word[n->op], n->c->s,
                          hint);
            else
                mrb_error(e->d, n->c->loc, "unknown %s type '%s' (define it first with '%s type %s(...) { ... }')",
                          kind_word[n->op], n->c->s, kind_word[n->op], n->c->s);
            free(cand);
            return;
        }
        t = &e->type[ti];
        if (t->kw != n->op) {
            mrb_error(e->d, n->c->loc, "'%s' is a %s type (line %d), not a %s type", t->name, kind_word[t->kw],
                      t->loc.line, kind_word[n->op]);
            return;
        }
        if (!bind_type_args(e, t, n->c)) {
            e->nscope = scope;
            return;
        }
        blk.list = blk.tail = NULL;
        blk.n = 0;
        for (const mrb_node *x = t->blk->list; x; x = x->next)
            if (!overridden(x, n)) {
                mrb_node *c = mrb_arena_alloc(&e->tmp, sizeof *c);
                *c = *x;
                mrb_node_append(&blk, c);
            }
        for (const mrb_node *x = n->list; x; x = x->next) {
            mrb_node *c = mrb_arena_alloc(&e->tmp, sizeof *c);
            *c = *x;
            mrb_node_append(&blk, c);
        }
    }
    switch (n->op) {
    case K_BODY:
        e->self = blk.s;
        do_body(e, &blk);
        e->self = NULL;
        break;
    case K_MOUNT: do_mount(e, &blk); break;
    default: do_load(e, &blk); break;
    }
    e->nscope = scope;
    if (t && mrb_diag_errors(e->d) != before)
        mrb_note(e->d, n->c->loc, "in %s '%s' of type '%s' (defined at line %d)", kind_word[n->op], blk.s, t->name,
                 t->loc.line);
}

static int read_file(const char *path, mrb_buf *b, mrb_diag *d, mrb_loc loc, const char *shown);
static void on_statement(void *user, const mrb_node *n);

/* Parse source src of the diagnostics, handing each statement to fn as it
 * is read; a statement's nodes are released after the next one. */
static void read_source(ev *e, int src, void (*fn)(void *user, const mrb_node *n))
{
    mrb_arena ast[2] = {{0}, {0}};
    mrb_pstate ps;
    memset(&ps, 0, sizeof ps);
    ps.diag = e->d;
    ps.arena = &ast[0];
    ps.spare = &ast[1];
    ps.src = src;
    ps.on_stmt = fn;
    ps.user = e;
    size_t len;
    const char *t = mrb_diag_source_text(e->d, src, &len);
    mrb_syntax(&ps, t, len);
    mrb_arena_free(&ast[0]);
    mrb_arena_free(&ast[1]);
}

static void do_include(ev *e, const mrb_node *n)
{
    if (e->nest) {
        mrb_error(e->d, n->loc, "'include' reads a file at the top level, not inside 'for' or 'if'");
        return;
    }
    if (e->ninc >= mrb_diag_limit(e->d, MRB_LIMIT_INCLUDE_DEPTH)) {
        mrb_error(e->d, n->loc, "includes are nested more than %ld files deep",
                  mrb_diag_limit(e->d, MRB_LIMIT_INCLUDE_DEPTH));
        return;
    }
    /* relative to the directory of the including file */
    const char *from = mrb_diag_source_name(e->d, n->loc.src);
    const char *slash = strrchr(from, '/');
    mrb_buf path = {0};
    if (n->s[0] != '/' && slash)
        mrb_buf_addn(&path, from, (size_t)(slash - from + 1));
    mrb_buf_add(&path, n->s);
    char *real = realpath(path.s, NULL);
    if (!real) {
        mrb_error(e->d, n->loc, "cannot include \"%s\": %s (looked for %s)", n->s, strerror(errno), path.s);
        mrb_buf_free(&path);
        return;
    }
    struct stat st;
    if (stat(real, &st) || !S_ISREG(st.st_mode)) {
        mrb_error(e->d, n->loc, "cannot include \"%s\": it is not a regular file", n->s);
        free(real);
        mrb_buf_free(&path);
        return;
    }
    for (int i = 0; i < e->ninc; i++)
        if (!strcmp(e->inc[i], real)) {
            mrb_error(e->d, n->loc, "\"%s\" is already being read: it would include itself, directly or "
                      "through the files it includes, without end", n->s);
            free(real);
            mrb_buf_free(&path);
            return;
        }
    mrb_buf text = {0};
    if (read_file(path.s, &text, e->d, n->loc, n->s) <= 0) {
        free(real);
        mrb_buf_free(&path);
        return;
    }
    e->inc = mrb_xrealloc(e->inc, (size_t)(e->ninc + 1) * sizeof *e->inc);
    e->inc[e->ninc++] = real;
    size_t len = text.len;
    int src = mrb_diag_adopt_source(e->d, path.s, text.s, len);
    mrb_diag_set_parent(e->d, src, n->loc);
    mrb_buf_free(&path);
    read_source(e, src, on_statement);
    free(e->inc[--e->ninc]);
}

static void statement(ev *e, const mrb_node *n)
{
    switch (n->kind) {
    case N_TITLE:
        if (e->m->title) {
            mrb_error(e->d, n->loc, "the model already has a title");
            return;
        }
        e->m->title = mrb_xstrdup(n->s);
        return;
    case N_LET:
        do_let(e, n);
        return;
    case N_GRAVITY: {
        value v = eval(e, n->a);
        double g[3];
        if (e->m->has_gravity) {
            mrb_error(e->d, n->loc, "gravity is already given at line %d", e->gravity_loc.line);
            return;
        }
        if (v.k == V_NUM) {
            if (!want_num(e, n->a, &v, mrb_dim_accel, "gravity"))
                return;
            g[0] = g[1] = 0;
            g[2] = -v.x;
        } else if (!want_vec(e, n->a, &v, 3, mrb_dim_accel, "gravity", 0, g))
            return;
        memcpy(e->m->gravity, g, sizeof g);
        e->m->has_gravity = 1;
        e->gravity_loc = n->loc;
        return;
    }
    case N_DAMPSTMT: {
        const mrb_node *c = n->a;
        if (e->m->has_rayleigh) {
            mrb_error(e->d, n->loc, "the model's damping is already given");
            return;
        }
        if (c->kind == N_CALL && !strcmp(c->s, "modal")) {
            static const param pz[] = {{"zeta", {{0, 0, 0}}, 1, 0}};
            double z;
            if (!bind(e, c, "modal", pz, 1, &z))
                return;
            if (!(z > 0 && z < 1)) {
                mrb_error(e->d, c->loc, "modal(): zeta is a damping ratio between 0 and 1, got %g", z);
                return;
            }
            e->m->modal_zeta = z;
            e->m->has_rayleigh = 1;      /* the model's damping is given */
            return;
        }
        if (c->kind != N_CALL || strcmp(c->s, "rayleigh")) {
            mrb_error(e->d, c->loc, "damping of the whole model is rayleigh(alpha = A, beta = B): "
                      "C = alpha M + beta K, or modal(zeta = Z): every mode damped by Z "
                      "(mounts take 'damping' and 'loss' in their blocks)");
            return;
        }
        static const param p[] = {{"alpha", {{0, 0, -1}}, 0, 0}, {"beta", {{0, 0, 1}}, 0, 0}};
        double ab[2];
        if (!bind(e, c, "rayleigh", p, 2, ab))
            return;
        if (ab[0] < 0 || ab[1] < 0) {
            mrb_error(e->d, c->loc, "rayleigh(): alpha and beta must not be negative");
            return;
        }
        e->m->rayleigh[0] = ab[0];
        e->m->rayleigh[1] = ab[1];
        e->m->has_rayleigh = 1;
        return;
    }
    case N_BLOCK:
        switch (n->op) {
        case K_BODY: case K_MOUNT: case K_LOAD: named_block(e, n); return;
        case K_BASE: do_base(e, n); return;
        default: do_analysis(e, n); return;
        }
    case N_FOR: do_for(e, n); return;
    case N_IF: {
        value c = eval(e, n->a);
        int t;
        if (c.k == V_ERR || !truth(e, n->a, &c, &t))
            return;
        const mrb_node *part = t ? n->b : n->c;
        if (part && part->kind == N_IF)
            statement(e, part);      /* else if */
        else if (part)
            run_block(e, part);
        return;
    }
    case N_TYPEDEF: do_typedef(e, n); return;
    case N_INCLUDE: do_include(e, n); return;
    }
}

/* ---- entry points ------------------------------------------------------------------------ */

static int parse_define(ev *e, mrb_define *def, mrb_node **out)
{
    /* parsed as the source "-D name" so errors point into the value */
    char *name = mrb_xmalloc(strlen(def->name) + 4);
    sprintf(name, "-D %s", def->name);
    mrb_buf b = {0};
    mrb_buf_printf(&b, "let %s = %s\n", def->name, def->value);
    int src = mrb_diag_add_source(e->d, name, b.s, b.len);
    free(name);
    mrb_pstate ps;
    memset(&ps, 0, sizeof ps);
    ps.diag = e->d;
    ps.arena = &e->perm;
    ps.src = src;
    int errs = mrb_syntax(&ps, b.s, b.len);
    mrb_buf_free(&b);
    if (errs)
        return 0;
    if (!ps.first || ps.first->kind != N_LET || ps.first->next) {
        mrb_error(e->d, mrb_noloc, "-D %s=%s: the value must be one expression", def->name, def->value);
        return 0;
    }
    *out = ps.first->a;
    return 1;
}

/* A statement of a parameter file: only 'let NAME = VALUE'. */
static void on_param(void *user, const mrb_node *n)
{
    ev *e = user;
    if (n->kind != N_LET) {
        mrb_error(e->d, n->loc, "a parameter file holds only 'let NAME = VALUE' lines");
        return;
    }
    if (n->broken)
        return;
    for (int i = 0; i < e->npdef; i++)
        if (!strcmp(e->pdef[i].let->s, n->s)) {
            mrb_error(e->d, n->loc, "'%s' is already given at line %d", n->s, e->pdef[i].let->loc.line);
            return;
        }
    mrb_node *c = copy_tree(e, n, 0);
    if (!c)
        return;
    e->pdef = mrb_xrealloc(e->pdef, (size_t)(e->npdef + 1) * sizeof *e->pdef);
    e->pdef[e->npdef].let = c;
    e->pdef[e->npdef].used = 0;
    e->npdef++;
}

static void read_params(ev *e, const char *path)
{
    mrb_buf b = {0};
    int rc = read_file(path, &b, e->d, mrb_noloc, path);
    if (rc < 0)
        mrb_error(e->d, mrb_noloc, "parameter file '%s' contains NUL bytes: it is not a text", path);
    if (rc <= 0)
        return;
    read_source(e, mrb_diag_adopt_source(e->d, path, b.s, b.len), on_param);
}

static void on_statement(void *user, const mrb_node *n)
{
    ev *e = user;
    if (e->over_limit)
        return;                      /* the model is refused: the rest is not worth reading */
    statement(e, n);
    e->too_deep = 0;
    mrb_arena_reset(&e->tmp);
}

/* src: the text's index in d, which holds the text for the messages. */
static mrb_model *parse(const char *name, int src, mrb_define *defs, int ndefs, mrb_diag *d)
{
    int before = mrb_diag_errors(d);
    ev e;
    memset(&e, 0, sizeof e);
    e.d = d;
    e.m = mrb_xcalloc(1, sizeof *e.m);
    e.m->file = mrb_xstrdup(name);
    e.defs = defs;
    e.ndefs = ndefs;
    e.defnode = mrb_xcalloc((size_t)ndefs + 1, sizeof *e.defnode);
    for (int i = 0; i < ndefs; i++) {
        defs[i].used = 0;
        if (defs[i].file)
            read_params(&e, defs[i].file);
    }
    /* statements are evaluated as they are parsed, even after a syntax
       error: the ones that parsed may hold more errors worth reporting */
    char *real = realpath(name, NULL);     /* a file that includes itself */
    if (real) {
        e.inc = mrb_xmalloc(sizeof *e.inc);
        e.inc[e.ninc++] = real;
    }
    read_source(&e, src, on_statement);
    mrb_arena_free(&e.tmp);
    while (e.ninc > 0)
        free(e.inc[--e.ninc]);
    free(e.inc);
    free(e.scope);
    free(e.type);
    mrb_tab_free(&e.types);
    for (int i = 0; i < ndefs; i++)
        if (!defs[i].used && !defs[i].file)
            mrb_error(d, mrb_noloc, "-D %s: the model has no 'let %s' to override", defs[i].name, defs[i].name);
    for (int i = 0; i < e.npdef; i++)
        if (!e.pdef[i].used)
            mrb_error(d, e.pdef[i].let->loc, "the model has no 'let %s' for this parameter to override",
                      e.pdef[i].let->s);
    free(e.pdef);
    free(e.defnode);
    for (int i = 0; e.m->base && i < e.m->nanalysis; i++)
        if (e.m->analysis[i].kind == MRB_AN_FREQUENCY && !(e.m->analysis[i].f_from > 0))
            mrb_error(d, e.m->analysis[i].loc, "a frequency sweep of a model with a base motion must start above "
                      "0 Hz (the base displacement of an acceleration is -A / w^2)");
    if (mrb_diag_errors(d) == before) {
        if (e.m->nbody == 0)
            mrb_error(d, (mrb_loc){src, 0, 0, 0, 0}, "the model has no body");
    }
    mrb_arena_free(&e.perm);
    mrb_tab_free(&e.lets);
    mrb_tab_free(&e.bodies);
    mrb_tab_free(&e.mounts);
    mrb_tab_free(&e.loads);
    mrb_tab_free(&e.failed);
    mrb_tab_free(&e.failed_lets);
    free(e.letname);
    free(e.letval);
    free(e.letloc);
    if (mrb_diag_errors(d) != before) {
        int n = mrb_diag_errors(d) - before;
        if (n > 1)
            mrb_note(d, mrb_noloc, "%d errors", n);
        mrb_model_free(&e.m);
        return NULL;
    }
    return e.m;
}

mrb_model *mrb_parse_string(const char *name, const char *text, mrb_define *defs, int ndefs, mrb_diag *d)
{
    return parse(name, mrb_diag_add_source(d, name, text, strlen(text)), defs, ndefs, d);
}

mrb_model *mrb_parse_buffer(const char *name, const char *text, size_t len, mrb_define *defs, int ndefs,
                            mrb_diag *d)
{
    if (memchr(text, '\0', len)) {
        mrb_loc l = {mrb_diag_add_source(d, name, "", 0), 0, 0, 0, 0};
        mrb_error(d, l, "the file contains NUL bytes: it is not a model text");
        return NULL;
    }
    return parse(name, mrb_diag_add_source(d, name, text, len), defs, ndefs, d);
}

static int read_file(const char *path, mrb_buf *b, mrb_diag *d, mrb_loc loc, const char *shown)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        mrb_error(d, loc, "cannot open '%s': %s", shown, strerror(errno));
        return 0;
    }
    char chunk[65536];
    size_t n;
    while ((n = fread(chunk, 1, sizeof chunk, f)) > 0)
        mrb_buf_addn(b, chunk, n);
    int err = ferror(f);
    fclose(f);
    if (err) {
        mrb_error(d, loc, "cannot read '%s'", shown);
        mrb_buf_free(b);
        return 0;
    }
    if (!b->s)
        mrb_buf_add(b, "");
    if (memchr(b->s, '\0', b->len)) {
        if (loc.src >= 0)
            mrb_error(d, loc, "'%s' contains NUL bytes: it is not a model text", shown);
        mrb_buf_free(b);
        return -1;
    }
    return 1;
}

mrb_model *mrb_parse_file(const char *path, mrb_define *defs, int ndefs, mrb_diag *d)
{
    mrb_buf b = {0};
    int rc = read_file(path, &b, d, mrb_noloc, path);
    if (rc < 0)
        return mrb_parse_buffer(path, "\0", 1, defs, ndefs, d);     /* reports the NUL */
    if (!rc)
        return NULL;
    /* the diagnostics keep the text read, without a copy */
    int src = mrb_diag_adopt_source(d, path, b.s, b.len);
    return parse(path, src, defs, ndefs, d);
}
