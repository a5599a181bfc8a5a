/* expr.c -- expressions: points of bodies (centre, corners, user points),
 * members, comparisons and truth, and the evaluation of every expression node. */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- points of bodies ------------------------------------------------------------- */

static value vec3(ev *e, const double p[3], mrb_dim d)
{
    value r = {.k = V_TUPLE, .n = 3, .it = mrb_arena_alloc(&e->tmp, 3 * sizeof *r.it)};
    for (int i = 0; i < 3; i++)
        r.it[i] = mrbl_num(p[i], d);
    return r;
}

int mrbl_int_args(ev *e, const mrb_node *n, int want, double *out, mrb_dim d)
{
    int i = 0;
    if (n->n != want) {
        mrb_error(e->d, n->loc, "'%s' takes %d argument%s, got %d", n->s, want, want == 1 ? "" : "s", n->n);
        return 0;
    }
    for (const mrb_node *a = n->list; a; a = a->next, i++) {
        if (a->kind == N_NUM && isfinite(a->x)) {  /* a plain number fits any dimension */
            out[i] = a->x;
            continue;
        }
        value v = mrbl_eval(e, a);
        if (!mrbl_want_num(e, a, &v, d, n->s))
            return 0;
        out[i] = v.x;
    }
    return 1;
}

/* Local coordinates of a named point of body b's shape; n is N_ID, N_CALL
 * or N_MEMBER naming it.  Returns 0 after an error. */
int mrbl_shape_point(ev *e, const mrb_body *b, const mrb_node *n, int has_args, double out[3])
{
    const char *s = n->s;
    double a[3];
    int box = b->pr->shape == MRB_SHAPE_BOX || b->pr->shape == MRB_SHAPE_PARALLELEPIPED;
    int cyl = b->pr->shape == MRB_SHAPE_CYLINDER;
    double u[3] = {0.5, 0.5, 0.5};
    int ok = 0;
    if (!has_args && !strcmp(s, "center")) {     /* has_args first: a corner(...) meets one strcmp */
        if (cyl) {
            out[0] = out[1] = 0;
            out[2] = b->pr->E[1] / 2;
            return 1;
        }
        if (!box) {
            out[0] = out[1] = out[2] = 0;   /* mass-only body: frame origin is the CoM */
            return 1;
        }
        ok = 1;
    } else if (!has_args && (box || cyl) && (!strcmp(s, "top") || !strcmp(s, "bottom"))) {
        if (cyl) {
            out[0] = out[1] = 0;
            out[2] = s[0] == 't' ? b->pr->E[1] : 0;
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
        if (!mrbl_int_args(e, n, 3, a, mrb_dim_none))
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
        if (!mrbl_int_args(e, n, 3, a, mrb_dim_none))
            return 0;
        memcpy(u, a, sizeof u);
        ok = 1;
    } else if (!strcmp(s, "rim") && has_args && cyl) {
        if (!mrbl_int_args(e, n, 2, a, mrb_dim_none))
            return 0;
        out[0] = b->pr->E[0] * cos(a[0]);
        out[1] = b->pr->E[0] * sin(a[0]);
        out[2] = a[1] * b->pr->E[1];
        return 1;
    }
    if (ok) {
        for (int i = 0; i < 3; i++)
            out[i] = b->pr->E[3 * i] * u[0] + b->pr->E[3 * i + 1] * u[1] + b->pr->E[3 * i + 2] * u[2];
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

void mrbl_to_global(const mrb_body *b, const double local[3], double g[3])
{
    mrb_m3_vec(b->pr->T, local, g);
    for (int i = 0; i < 3; i++)
        g[i] += b->origin[i];
}

/* A point of a body, B.NAME or B.corner(...) (n a member whose base names
 * a body or a part), into p: 1, or 0 after an error; -1 when the base is
 * no body but a value (v.x of a vector). */
static int body_point(ev *e, const mrb_node *n, double p[3])
{
    const mrb_node *base = n->a;
    if (!(base->kind == N_ID && (base->ix || !mrbl_lookup(e, base->s))))
        return -1;
    const char *bname;
    int bi = mrbl_find_body_ix(e, base, &bname);
    if (bi == -2)
        return 0;
    const mrb_body *b = bi >= 0 ? &e->m->body[bi] : NULL;
    if (!b) {
        if (!bname)
            bname = mrbl_ident(e, base);
        if (!bname)
            return 0;
        if (!base->ix && !strcmp(bname, "self")) {
            if (!e->self) {
                mrb_error(e->d, base->loc, "'self' is the body being defined: it is used inside a body block");
                return 0;
            }
            bname = e->self;
        }
        bi = mrbl_find_body(e, bname);
        b = bi >= 0 ? &e->m->body[bi] : mrbl_find_part(e, bname);   /* or a part's point */
        if (!b) {
            mrbl_unknown_body(e, bname, base->loc);
            return 0;
        }
    }
    if (!n->op) {
        if (!strcmp(n->s, "cg")) {
            memcpy(p, b->c, 3 * sizeof *p);
            return 1;
        }
        for (int i = 0; i < b->npoint; i++)
            if (!strcmp(b->point[i].name, n->s)) {
                memcpy(p, b->point[i].p, 3 * sizeof *p);
                return 1;
            }
    }
    double local[3];
    if (!mrbl_shape_point(e, b, n, n->op, local))
        return 0;
    mrbl_to_global(b, local, p);
    return 1;
}

static value member(ev *e, const mrb_node *n)
{
    double p[3];
    int r = body_point(e, n, p);
    if (r >= 0)
        return r ? vec3(e, p, mrb_dim_length) : err_value;
    value v = mrbl_eval(e, n->a);
    if (v.k == V_ERR)
        return err_value;
    if (v.k == V_TUPLE && !n->op && strlen(n->s) == 1 && n->s[0] >= 'x' && n->s[0] <= 'z' &&
        v.n > n->s[0] - 'x')
        return v.it[n->s[0] - 'x'];
    mrb_error(e->d, n->loc, "'.%s' is not defined for %s (vectors have .x, .y, .z; bodies have points)",
              n->s, mrbl_kind_name(&v));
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

/* A condition: a number without units (a comparison gives 1 or 0). */
int mrbl_truth(ev *e, const mrb_node *n, const value *v, int *t)
{
    if (v->k != V_NUM || !(v->free || mrb_dim_eq(v->d, mrb_dim_none))) {
        char b[48];
        if (v->k == V_NUM)
            mrb_error(e->d, n->loc, "a condition is a comparison or a number without units, not a value in %s",
                      mrbl_dstr(v->d, b));
        else
            mrb_error(e->d, n->loc, "a condition is a comparison or a number without units, not %s", mrbl_kind_name(v));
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
        mrb_error(e->d, loc, "'%s' compares numbers, not %s", sym[op], mrbl_kind_name(a.k != V_NUM ? &a : &b));
        return err_value;
    }
    if (!a.free && !b.free && !mrb_dim_eq(a.d, b.d)) {
        char ba[48], bb[48];
        mrb_error(e->d, loc, "'%s' compares values in %s and %s", sym[op], mrbl_dstr(a.d, ba), mrbl_dstr(b.d, bb));
        return err_value;
    }
    int r = op == 'E' ? a.x == b.x : op == 'N' ? a.x != b.x : op == 'L' ? a.x <= b.x :
            op == 'G' ? a.x >= b.x : op == '<' ? a.x < b.x : a.x > b.x;
    return mrbl_numw(r);
}

static int index_quick(ev *e, const mrb_node *n, value *out);

/* A whole number without units, as loop bounds and indices are. */
int mrbl_whole(ev *e, const mrb_node *n, const char *what, long long *out)
{
    value v;
    if (!index_quick(e, n, &v))
        v = mrbl_eval(e, n);
    if (v.k == V_ERR)
        return 0;
    if (v.k != V_NUM || !(v.free || mrb_dim_eq(v.d, mrb_dim_none))) {
        mrb_error(e->d, n->loc, "%s is a whole number without units, not %s", what,
                  v.k == V_NUM ? "a quantity with units" : mrbl_kind_name(&v));
        return 0;
    }
    if (v.x != floor(v.x) || fabs(v.x) > 1e15) {
        mrb_error(e->d, n->loc, "%s is a whole number, got %.17g", what, v.x);
        return 0;
    }
    *out = (long long)v.x;
    return 1;
}

/* The decimal digits of i, written backwards from end; returns where they
 * start. */
static char *digits(char *end, long long i)
{
    unsigned long long u = i < 0 ? 0ULL - (unsigned long long)i : (unsigned long long)i;
    do
        *--end = (char)('0' + u % 10);
    while (u /= 10);
    if (i < 0)
        *--end = '-';
    return end;
}

/* The name a body, mount or load reference gives: NAME or NAME[i, j]
 * with its indices evaluated (NAME[i,j] without blanks, as printf's %lld
 * writes them); with first, the first index is *first, evaluated already.
 * NULL after an error. */
static const char *ident_from(ev *e, const mrb_node *n, const long long *first)
{
    if (!n->ix)
        return n->s;
    size_t len = strlen(n->s), cap = len + 3;
    for (const mrb_node *x = n->ix->list; x; x = x->next)
        cap += 21;                               /* a comma, a sign and 19 digits */
    char *r = mrb_arena_alloc(&e->tmp, cap), *w = r, num[24];
    memcpy(w, n->s, len);
    w += len;
    *w++ = '[';
    for (const mrb_node *x = n->ix->list; x; x = x->next) {
        long long i;
        if (x == n->ix->list && first)
            i = *first;
        else if (!mrbl_whole(e, x, "an index", &i))
            return NULL;
        if (x != n->ix->list)
            *w++ = ',';
        char *d = digits(num + sizeof num, i);
        memcpy(w, d, (size_t)(num + sizeof num - d));
        w += num + sizeof num - d;
    }
    *w++ = ']';
    *w = '\0';
    return r;
}

const char *mrbl_ident(ev *e, const mrb_node *n)
{
    return ident_from(e, n, NULL);
}

int mrbl_find_body_ix(ev *e, const mrb_node *id, const char **name)
{
    *name = NULL;
    if (id->kind != N_ID || !id->ix || !id->ix->list || id->ix->list->next)
        return -1;
    long long i;
    if (!mrbl_whole(e, id->ix->list, "an index", &i))
        return -2;
    int b = mrb_tab_get_index(&e->bodies, id->s, i);
    if (b < 0)
        *name = ident_from(e, id, &i);   /* not evaluated twice */
    return b >= 0 ? b : -1;
}


static value eval_node(ev *e, const mrb_node *n);

/* ---- pure expressions: evaluated once ---------------------------------------------
 * An expression of numbers, units, arithmetic, comparisons, conditions,
 * vectors and the mathematical and orientation functions whose names are
 * all global lets (or pi) has the same value wherever it is evaluated: a
 * global let is defined once and never changes.  A type's stiffness
 * (0.4 * kz, 0.4 * kz, kz) or an orient xyz(0, tilt, 0) in a loop is such
 * an expression, evaluated once a mount.  From its second evaluation on,
 * the node keeps its value (in e->perm) and the names it reads; a later
 * evaluation returns it when none of those names is bound in the local
 * scope there (a type's parameter may hide a global let), and evaluates
 * it as before otherwise.  Only values are kept: an error is met again
 * and reported where it is, and axes(), which may warn, is not kept.
 * What is kept is small and bounded, as a model file is untrusted: a
 * number, an orientation or a vector of at most MEMO_ITEMS numbers, and
 * MEMO_MAX_BYTES in all (a nested tuple in a loop would otherwise keep a
 * copy of each of its levels, for the rest of the parse). */

#define MEMO_IDS 8
#define MEMO_ITEMS 16
#define MEMO_MAX_BYTES ((size_t)64 << 20)
typedef struct memo {
    value v;
    int nid;
    const char *id[MEMO_IDS];
} memo;

static char memo_seen, memo_impure;           /* n->memo: evaluated once; not pure */

/* Is n pure, its names (at most MEMO_IDS) added to id?  Depth-limited; a
 * left-associative chain is walked in a loop, as eval_node does. */
static int pure(const mrb_node *n, const char **id, int *nid, int depth)
{
    if (!n || depth > 32)
        return 0;
    switch (n->kind) {
    case N_NUM: return 1;
    case N_ID:
        if (n->ix)
            return 0;
        for (int k = 0; k < *nid; k++)
            if (!strcmp(id[k], n->s))
                return 1;
        if (*nid == MEMO_IDS)
            return 0;
        id[(*nid)++] = n->s;
        return 1;
    case N_UNIT: case N_NEG: case N_NOT: return pure(n->a, id, nid, depth + 1);
    case N_COND: return pure(n->a, id, nid, depth + 1) && pure(n->b, id, nid, depth + 1) &&
                        pure(n->c, id, nid, depth + 1);
    case N_BIN: {
        const mrb_node *x = n;
        for (; x->kind == N_BIN; x = x->a)
            if (!pure(x->b, id, nid, depth + 1))
                return 0;
        return pure(x, id, nid, depth + 1);
    }
    case N_TUPLE: case N_CALL:
        if (n->kind == N_CALL && !mrbl_is_math(n->s) && !mrb_euler_valid(n->s))
            return 0;                                   /* time functions, axes() (it may warn), unknown names */
        for (const mrb_node *x = n->list; x; x = x->next)
            if (!pure(x->kind == N_ARG ? x->a : x, id, nid, depth + 1))
                return 0;
        return 1;
    default: return 0;
    }
}

/* The kept value of n, when it has one and it holds here. */
static const value *memo_hit(const ev *e, const mrb_node *n)
{
    const memo *mo = n->memo;
    if (!mo || mo == (void *)&memo_seen || mo == (void *)&memo_impure)
        return NULL;
    for (int k = 0; k < mo->nid; k++)
        if (mrbl_local(e, mo->id[k]))
            return NULL;
    return &mo->v;
}

/* After an evaluation of n to v: the first marks it seen, the second keeps
 * v if n is pure and every name it reads is a global let here. */
static void memo_keep(ev *e, const mrb_node *n, const value *v)
{
    mrb_node *w = (mrb_node *)n;                 /* the memo is a cache: the tree is unchanged */
    if (n->memo == (void *)&memo_impure || (n->memo && n->memo != (void *)&memo_seen))
        return;
    if (!n->memo) {
        w->memo = &memo_seen;
        return;
    }
    memo mo = {.nid = 0};
    int small = v->k == V_NUM || v->k == V_ROT;
    if (v->k == V_TUPLE && v->n <= MEMO_ITEMS) {
        small = 1;
        for (int i = 0; i < v->n; i++)
            small &= v->it[i].k == V_NUM;
    }
    size_t bytes = sizeof mo + (v->k == V_TUPLE ? (size_t)v->n * sizeof *v->it :
                                v->k == V_ROT ? 9 * sizeof(double) : 0);
    if (!small || e->memo_bytes + bytes > MEMO_MAX_BYTES) {
        w->memo = &memo_impure;
        return;
    }
    if (!pure(n, mo.id, &mo.nid, 0)) {
        w->memo = &memo_impure;
        return;
    }
    for (int k = 0; k < mo.nid; k++)
        if (mrbl_local(e, mo.id[k]) || (mrb_tab_get(&e->lets, mo.id[k]) < 0 && strcmp(mo.id[k], "pi"))) {
            w->memo = &memo_impure;              /* reads a local, or a name that is not a let */
            return;
        }
    memo *keep = mrb_arena_alloc(&e->perm, sizeof *keep);
    *keep = mo;
    keep->v = mrbl_copy_value(&e->perm, v);
    w->memo = keep;
    e->memo_bytes += bytes;
}

int mrbl_steady(const ev *e, const mrb_node *n)
{
    switch (n->kind) {
    case N_NUM: case N_STRING: return 1;
    case N_ID: return !n->ix && !mrbl_local(e, n->s) && mrb_tab_get(&e->lets, n->s) >= 0;
    default: return memo_hit(e, n) != NULL;
    }
}

/* May n be evaluated: not too deep, and within the model's count of
 * evaluations (each counted here)?  0 after the error. */
static int may_evaluate(ev *e, const mrb_node *n)
{
    if (e->depth >= MRB_MAX_DEPTH) {
        if (!e->too_deep++)
            mrb_error(e->d, n->loc, "expression nested deeper than %d levels", MRB_MAX_DEPTH);
        return 0;
    }
    if (++e->evaluations > mrb_diag_limit(e->d, MRB_LIMIT_EVALUATIONS)) {
        if (!e->over_limit) {
            mrb_error(e->d, n->loc, "the model has evaluated %ld expressions, the most one model may (raise it "
                      "with --max-evaluations)", mrb_diag_limit(e->d, MRB_LIMIT_EVALUATIONS));
            e->over_limit = 1;
        }
        return 0;
    }
    return 1;
}

/* The plain number a leaf of an index stands for: a number written, or a
 * name bound to a plain number without a dimension (a loop's variable, a
 * parameter, a let), finite.  NULL for anything else. */
static const double *plain_leaf(const ev *e, const mrb_node *n)
{
    const double *x = NULL;
    if (n->kind == N_NUM)
        x = &n->x;
    else if (n->kind == N_ID && !n->ix) {
        const value *v = mrbl_lookup(e, n->s);
        if (v && v->k == V_NUM && v->free && mrb_dim_eq(v->d, mrb_dim_none))
            x = &v->x;
    }
    return x && isfinite(*x) ? x : NULL;
}

/* The value mrbl_eval gives an index in the forms loops write, i, 3,
 * i - 1, 2 * i, without the general evaluator: a plain leaf, or two joined
 * by +, - or *.  Everything mrbl_eval does on the way is done as it does
 * it: each node counted (three for i - 1), the kept value of a pure
 * expression used and kept (n - 1 of a let n counts one from its third
 * time on).  0 with nothing done when n has another form, its value is
 * not finite, or the count or the depth would reach its limit: the caller
 * then evaluates it in full, which reports what is wrong where it does. */
static int index_quick(ev *e, const mrb_node *n, value *out)
{
    const double *a, *b;
    double x;
    int bin = n->kind == N_BIN && (n->op == '+' || n->op == '-' || n->op == '*');
    if (bin) {
        if (!(a = plain_leaf(e, n->a)) || !(b = plain_leaf(e, n->b)))
            return 0;
        x = n->op == '+' ? *a + *b : n->op == '-' ? *a - *b : *a * *b;
    } else if ((n->kind == N_NUM || n->kind == N_ID) && (a = plain_leaf(e, n)))
        x = *a;
    else
        return 0;
    if (!isfinite(x) || e->depth + bin >= MRB_MAX_DEPTH ||
        e->evaluations + (bin ? 3 : 1) > mrb_diag_limit(e->d, MRB_LIMIT_EVALUATIONS))
        return 0;
    e->evaluations++;                           /* n, as may_evaluate counts it */
    const value *kept = bin ? memo_hit(e, n) : NULL;
    if (kept) {
        *out = *kept;
        return 1;
    }
    e->evaluations += bin ? 2 : 0;              /* its two leaves */
    *out = mrbl_numw(x);                        /* mrbl_arith's sum, difference or product of plain numbers */
    if (bin)
        memo_keep(e, n, out);
    return 1;
}

value mrbl_eval(ev *e, const mrb_node *n)
{
    if (!may_evaluate(e, n))
        return err_value;
    int compound = n->kind != N_NUM && n->kind != N_ID && n->kind != N_STRING;
    const value *kept = compound ? memo_hit(e, n) : NULL;
    if (kept)
        return *kept;
    e->depth++;
    value v = eval_node(e, n);
    e->depth--;
    if (!finite_value(&v)) {
        mrb_error(e->d, n->loc, "the value is not a finite number (it overflows)");
        return err_value;
    }
    if (compound && v.k != V_ERR)
        memo_keep(e, n, &v);
    return v;
}

static value eval_node(ev *e, const mrb_node *n)
{
    switch (n->kind) {
    case N_NUM:
        return mrbl_numw(n->x);
    case N_STRING: {
        value v = {.k = V_STRING, .s = n->s};
        return v;
    }
    case N_ID: {
        if (n->ix) {
            const char *nm = mrbl_ident(e, n);
            if (!nm)
                return err_value;
            if (mrbl_find_body(e, nm) >= 0)
                mrb_error(e->d, n->loc, "'%s' is a body, not a value: name one of its points, such as %s.center",
                          nm, nm);
            else
                mrb_error(e->d, n->loc, "unknown body '%s' (an indexed name is a body, a mount or a load)", nm);
            return err_value;
        }
        const value *lv = mrbl_lookup(e, n->s);
        if (lv)
            return *lv;
        if (mrb_tab_get(&e->failed_lets, n->s) >= 0)
            return err_value;            /* its error is reported already */
        if (!strcmp(n->s, "pi"))
            return mrbl_numw(M_PI);
        if (mrbl_find_body(e, n->s) >= 0) {
            mrb_error(e->d, n->loc, "'%s' is a body, not a value: name one of its points, such as %s.center",
                      n->s, n->s);
            return err_value;
        }
        if (!strcmp(n->s, "ground")) {
            mrb_error(e->d, n->loc, "'ground' is not a value: it can only be an end of a mount");
            return err_value;
        }
        mrbl_unknown_name(e, n->s, n->loc, "name");
        return err_value;
    }
    case N_CALL:
        return mrbl_call(e, n);
    case N_MEMBER:
        return member(e, n);
    case N_NEG:
        return mrbl_arith(e, '*', mrbl_eval(e, n->a), mrbl_numw(-1), n->loc);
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
        value acc = mrbl_eval(e, x);
        while (k-- > 0) {
            int op = spine[k]->op;
            if (op == '&' || op == '|') {         /* 'and', 'or': the right side only when it decides */
                int t;
                if (acc.k == V_ERR || !mrbl_truth(e, spine[k]->a, &acc, &t)) {
                    acc = err_value;
                    continue;
                }
                if ((op == '&' && !t) || (op == '|' && t)) {
                    acc = mrbl_numw(t);
                    continue;
                }
                value b = mrbl_eval(e, spine[k]->b);
                acc = b.k != V_ERR && mrbl_truth(e, spine[k]->b, &b, &t) ? mrbl_numw(t) : err_value;
                continue;
            }
            value b = mrbl_eval(e, spine[k]->b);
            acc = strchr("ENLG<>", op) ? compare(e, op, acc, b, spine[k]->loc) : mrbl_arith(e, op, acc, b, spine[k]->loc);
        }
        if (spine != small)
            free(spine);
        return acc;
    }
    case N_TUPLE: {
        value r = {.k = V_TUPLE, .n = n->n, .it = mrb_arena_alloc(&e->tmp, (size_t)n->n * sizeof *r.it)};
        int i = 0, bad = 0;
        for (const mrb_node *x = n->list; x; x = x->next, i++) {
            r.it[i] = mrbl_eval(e, x);
            if (r.it[i].k == V_ERR)
                bad = 1;
            else if (r.it[i].k != V_NUM && r.it[i].k != V_TUPLE) {
                mrb_error(e->d, x->loc, "a vector holds numbers, not %s", mrbl_kind_name(&r.it[i]));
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
        value v = mrbl_eval(e, n->a);
        if (v.k != V_NUM && v.k != V_TUPLE) {
            if (v.k != V_ERR)
                mrb_error(e->d, n->loc2, "a unit can follow a number or a vector, not %s", mrbl_kind_name(&v));
            return err_value;
        }
        return mrbl_arith(e, '*', v, mrbl_num(f, d), n->loc2);
    }
    case N_ARG:
        mrb_error(e->d, n->loc, "named argument '%s = ...' is not accepted here: give the values in order", n->s);
        return err_value;
    case N_NOT: {
        value v = mrbl_eval(e, n->a);
        int t;
        return v.k != V_ERR && mrbl_truth(e, n->a, &v, &t) ? mrbl_numw(!t) : err_value;
    }
    case N_COND: {
        value c = mrbl_eval(e, n->a);
        int t;
        if (c.k == V_ERR || !mrbl_truth(e, n->a, &c, &t))
            return err_value;
        return mrbl_eval(e, t ? n->b : n->c);
    }
    default:
        mrb_error(e->d, n->loc, "this is not an expression");
        return err_value;
    }
}

/* A finite vector of k numbers of dimension d, or a number meaning the same
 * value on every axis when scalar_ok. */
int mrbl_want_vec(ev *e, const mrb_node *n, const value *v, int k, mrb_dim d, const char *what,
                    int scalar_ok, double *out)
{
    char b1[48], b2[48];
    if (v->k == V_ERR)
        return 0;
    if (v->k == V_NUM && scalar_ok) {
        if (!mrbl_want_num(e, n, v, d, what))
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
                      mrbl_dstr(d, b1), mrbl_kind_name(v));
        return 0;
    }
    for (int i = 0; i < k; i++) {
        if (v->it[i].k != V_NUM) {
            mrb_error(e->d, n->loc, "%s: component %d is %s", what, i + 1, mrbl_kind_name(&v->it[i]));
            return 0;
        }
        if (!mrbl_dim_ok(&v->it[i], d)) {
            mrb_error(e->d, n->loc, "%s expects %s, got %s%s", what, mrbl_dstr(d, b1), mrbl_dstr(v->it[i].d, b2),
                      mrbl_dim_hint(d, v->it[i].d));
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

int mrbl_want_point(ev *e, const mrb_node *n, double p[3])
{
    if (n->kind == N_MEMBER) {       /* a body's point, straight into p: counted as mrbl_eval counts it */
        if (!may_evaluate(e, n))
            return 0;
        e->depth++;
        int r = body_point(e, n, p);
        e->depth--;
        if (r == 1 && !(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]))) {
            mrb_error(e->d, n->loc, "the value is not a finite number (it overflows)");
            return 0;
        }
        if (r >= 0)
            return r;
        e->evaluations--;            /* v.x of a vector: evaluated, and counted, below */
    }
    value v = mrbl_eval(e, n);
    return mrbl_want_vec(e, n, &v, 3, mrb_dim_length, "a point", 0, p);
}

int mrbl_orientation(ev *e, const mrb_node *n, double T[9])
{
    if (n->kind == N_CALL && !mrb_euler_valid(n->s) && strcmp(n->s, "axes")) {
        mrb_error(e->d, n->loc, "unknown Euler sequence '%s': use three of x, y, z with no axis twice in a "
                  "row (xyz, xzy, yxz, yzx, zxy, zyx, xyx, xzx, yxy, yzy, zxz, zyz), or axes(P = ..., R = ...)", n->s);
        return 0;
    }
    value v = mrbl_eval(e, n);
    if (v.k == V_ERR)
        return 0;
    if (v.k != V_ROT) {
        mrb_error(e->d, n->loc, "orient expects an orientation: an Euler sequence such as xyz(a1, a2, a3), "
                  "axes(P = ..., R = ...), or a 'let' that holds one; got %s", mrbl_kind_name(&v));
        return 0;
    }
    memcpy(T, v.rot, 9 * sizeof *T);
    return 1;
}
