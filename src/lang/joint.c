/* joint.c -- the joint and constraint statements: a joint's ends, point,
 * kind and axis; a constraint's linear equation in the bodies'
 * coordinates, written as an expression (a.x == b.x, 2 * a.x - b.y). */
#include "config.h"
#include "lang/eval.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

static const char *const kind_names[4] = {"rigid", "ball", "hinge", "slider"};

void mrbl_do_joint(ev *e, const mrb_node *blk)
{
    static const int allowed[] = {-2, K_JKIND};
    mrb_model *m = e->m;
    int bad = !mrbl_check_items(e, blk, allowed, 2, "joint");
    if (!mrbl_new_name(e, &e->joints, blk->s, blk->loc, "joint", m->joint, sizeof *m->joint,
                       offsetof(mrb_joint, loc)))
        bad = 1;
    mrb_joint jt;
    memset(&jt, 0, sizeof jt);
    jt.loc = blk->loc;
    double p[2][3];
    int two = 0;
    if (!mrbl_read_connect(e, blk, "joint", jt.body, p, &two))
        bad = 1;
    else if (two && (p[0][0] != p[1][0] || p[0][1] != p[1][1] || p[0][2] != p[1][2])) {
        const mrb_node *cn = NULL;
        for (const mrb_node *it = blk->list; it; it = it->next)
            if (it->kind == N_CONNECT)
                cn = it;
        mrb_error(e->d, cn->loc, "joint '%s' holds its two bodies together at one point: write 'connect A to B "
                  "at P' (a link or a mount joins two different points)", blk->s);
        bad = 1;
    }
    memcpy(jt.p, p[1], sizeof jt.p);
    const mrb_node *it = mrbl_find_item(blk, K_JKIND);
    if (!it) {
        if (!blk->broken)
            mrb_error(e->d, blk->loc, "joint '%s' has no kind: give 'rigid', 'ball', 'hinge AXIS' or 'slider AXIS'",
                      blk->s);
        bad = 1;
    } else {
        jt.kind = (int)it->x;
        int axial = jt.kind == MRB_JOINT_HINGE || jt.kind == MRB_JOINT_SLIDER;
        if (axial && !it->a) {
            mrb_error(e->d, it->loc, "a %s turns or slides about an axis: write '%s (X, Y, Z)', its direction in "
                      "global axes", kind_names[jt.kind], kind_names[jt.kind]);
            bad = 1;
        } else if (!axial && it->a) {
            mrb_error(e->d, it->a->loc, "a %s joint has no axis: it holds %s", kind_names[jt.kind],
                      jt.kind == MRB_JOINT_RIGID ? "all six relative motions" : "the three translations at its point");
            bad = 1;
        } else if (axial) {
            value v = mrbl_eval(e, it->a);
            if (!mrbl_want_vec(e, it->a, &v, 3, mrb_dim_none, "axis", 0, jt.axis))
                bad = 1;
            else {
                double l = sqrt(jt.axis[0] * jt.axis[0] + jt.axis[1] * jt.axis[1] + jt.axis[2] * jt.axis[2]);
                if (!(l > 0) || !isfinite(l)) {
                    mrb_error(e->d, it->a->loc, "the axis of a %s is a direction: it must not be zero",
                              kind_names[jt.kind]);
                    bad = 1;
                } else
                    for (int k = 0; k < 3; k++)
                        jt.axis[k] /= l;
            }
        }
    }
    if (bad)
        return;
    if (jt.body[1] == MRB_GROUND) {          /* ground at end i */
        jt.body[1] = jt.body[0];
        jt.body[0] = MRB_GROUND;
    }
    m->joint = mrbl_grow(m->joint, m->njoint, &e->capjoint, sizeof *m->joint);
    jt.name = mrbl_name(e, blk->s);
    m->joint[m->njoint] = jt;
    mrb_tab_put(&e->joints, m->joint[m->njoint].name, m->njoint);
    m->njoint++;
}

/* ---- constraints ---------------------------------------------------------- */

typedef struct {
    long dof;
    double c;
    mrb_dim d;                   /* of c times the coordinate */
    int free;                    /* c is a plain number: it fits any dimension */
    mrb_loc loc;
} lterm;

typedef struct {
    lterm *t;
    int n, cap;
    const char *name;
} lform;

/* Is n a coordinate of a body, BODY.x ... BODY.gamma?  Its DOF, or -1. */
static long coordinate(ev *e, const mrb_node *n)
{
    if (n->kind != N_MEMBER || n->op || n->a->kind != N_ID)
        return -1;
    int k = -1;
    for (int i = 0; i < 6; i++)
        if (!strcmp(n->s, mrb_dof_names[i]))
            k = i;
    if (k < 0)
        return -1;
    if (!n->a->ix && mrbl_lookup(e, n->a->s))
        return -1;                       /* a value's member */
    const char *b = mrbl_ident(e, n->a);
    int bi = b ? mrbl_find_body(e, b) : -1;
    return bi < 0 ? -1 : 6L * bi + k;
}

static int has_coordinate(ev *e, const mrb_node *n)
{
    if (!n)
        return 0;
    if (coordinate(e, n) >= 0)
        return 1;
    if (n->kind == N_BIN || n->kind == N_NEG || n->kind == N_COND)
        return has_coordinate(e, n->a) || has_coordinate(e, n->b) || has_coordinate(e, n->c);
    if (n->kind == N_CALL || n->kind == N_TUPLE)
        for (const mrb_node *a = n->list; a; a = a->next)
            if (has_coordinate(e, a) || has_coordinate(e, a->a))
                return 1;
    return 0;
}

/* Add s times the linear form n to f; 0 after an error. */
static int linear(ev *e, const mrb_node *n, double s, mrb_dim sd, int sfree, lform *f)
{
    long dof = coordinate(e, n);
    if (dof >= 0) {
        if (f->n == f->cap) {
            f->cap = f->cap ? 2 * f->cap : 8;
            f->t = mrb_xrealloc(f->t, (size_t)f->cap * sizeof *f->t);
        }
        lterm *t = &f->t[f->n++];
        t->dof = dof;
        t->c = s;
        t->d = dof % 6 < 3 ? mrb_dim_mul(sd, mrb_dim_length) : sd;
        t->free = sfree;
        t->loc = n->loc;
        return 1;
    }
    if (n->kind == N_NEG)
        return linear(e, n->a, -s, sd, sfree, f);
    if (n->kind == N_BIN && (n->op == '+' || n->op == '-'))
        return linear(e, n->a, s, sd, sfree, f) && linear(e, n->b, n->op == '-' ? -s : s, sd, sfree, f);
    int in = has_coordinate(e, n);
    if (n->kind == N_BIN && (n->op == '*' || n->op == '/') && in) {
        int left = has_coordinate(e, n->a), right = has_coordinate(e, n->b);
        if ((left && right) || (n->op == '/' && right)) {
            mrb_error(e->d, n->loc, "constraint '%s' must be linear in the coordinates: %s", f->name,
                      n->op == '*' ? "a product of two coordinates" : "a coordinate divides");
            return 0;
        }
        const mrb_node *cn = left ? n->b : n->a;
        value v = mrbl_eval(e, cn);
        if (v.k == V_ERR)
            return 0;
        if (v.k != V_NUM) {
            mrb_error(e->d, cn->loc, "a coefficient of constraint '%s' is a number, got %s", f->name,
                      mrbl_kind_name(&v));
            return 0;
        }
        if (n->op == '/' && v.x == 0) {
            mrb_error(e->d, cn->loc, "constraint '%s' divides by zero", f->name);
            return 0;
        }
        double c = n->op == '*' ? s * v.x : s / v.x;
        mrb_dim d = n->op == '*' ? mrb_dim_mul(sd, v.d) : mrb_dim_div(sd, v.d);
        return linear(e, left ? n->a : n->b, c, d, sfree && v.free, f);
    }
    if (in) {
        mrb_error(e->d, n->loc, "constraint '%s' must be a sum of coefficients times coordinates (BODY.x ... "
                  "BODY.gamma); this term is not", f->name);
        return 0;
    }
    value v = mrbl_eval(e, n);
    if (v.k == V_ERR)
        return 0;
    if (v.k != V_NUM || v.x != 0) {
        mrb_error(e->d, n->loc, "constraint '%s' has a term without a coordinate: a constraint holds a sum of "
                  "coefficients times coordinates (BODY.x ... BODY.gamma) at zero, with no constant", f->name);
        return 0;
    }
    return 1;
}

void mrbl_do_mpc(ev *e, const mrb_node *n)
{
    mrb_model *m = e->m;
    const char *name = mrbl_ident(e, n->b);
    if (!name)
        return;
    if (!mrbl_new_name(e, &e->mpcs, name, n->loc, "constraint", m->mpc, sizeof *m->mpc, offsetof(mrb_mpc, loc)))
        return;
    lform f = {NULL, 0, 0, name};
    const mrb_node *x = n->a;
    int ok = x->kind == N_BIN && x->op == 'E'
                 ? linear(e, x->a, 1, mrb_dim_none, 1, &f) && linear(e, x->b, -1, mrb_dim_none, 1, &f)
                 : linear(e, x, 1, mrb_dim_none, 1, &f);
    /* one dimension for every term whose coefficient has one */
    const lterm *ref = NULL;
    for (int i = 0; ok && i < f.n; i++) {
        if (f.t[i].free)
            continue;
        if (!ref)
            ref = &f.t[i];
        else if (!mrb_dim_eq(ref->d, f.t[i].d)) {
            char a[64], b[64];
            mrb_error(e->d, f.t[i].loc, "the terms of constraint '%s' differ in dimension: this one is %s, an "
                      "earlier one %s (a rotation's coefficient against translations is a length: 0.5 m * "
                      "b.alpha)", name, mrbl_dstr(f.t[i].d, a), mrbl_dstr(ref->d, b));
            ok = 0;
        }
    }
    /* the same coordinate twice: one term */
    int nt = 0;
    for (int i = 0; ok && i < f.n; i++) {
        int j = 0;
        while (j < nt && f.t[j].dof != f.t[i].dof)
            j++;
        if (j < nt)
            f.t[j].c += f.t[i].c;
        else
            f.t[nt++] = f.t[i];
    }
    int nz = 0;
    for (int i = 0; i < nt; i++)
        if (f.t[i].c != 0 && isfinite(f.t[i].c))
            f.t[nz++] = f.t[i];
        else if (!isfinite(f.t[i].c)) {
            mrb_error(e->d, f.t[i].loc, "a coefficient of constraint '%s' is not a finite number", name);
            ok = 0;
        }
    if (ok && nz == 0) {
        mrb_error(e->d, n->a->loc, "constraint '%s' holds nothing: its coefficients sum to zero on every "
                  "coordinate", name);
        ok = 0;
    }
    if (!ok) {
        free(f.t);
        return;
    }
    mrb_mpc mp;
    memset(&mp, 0, sizeof mp);
    mp.name = mrb_xstrdup(name);
    mp.loc = n->loc;
    mp.nterm = nz;
    mp.dof = mrb_xmalloc((size_t)nz * sizeof *mp.dof);
    mp.c = mrb_xmalloc((size_t)nz * sizeof *mp.c);
    for (int i = 0; i < nz; i++) {
        mp.dof[i] = f.t[i].dof;
        mp.c[i] = f.t[i].c;
    }
    free(f.t);
    m->mpc = mrbl_grow(m->mpc, m->nmpc, &e->capmpc, sizeof *m->mpc);
    m->mpc[m->nmpc] = mp;
    mrb_tab_put(&e->mpcs, m->mpc[m->nmpc].name, m->nmpc);
    m->nmpc++;
}
