/* body.c -- the body statement: mass and inertia given or computed from a
 * shape and density, its placement and orientation, and its points. */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The names a body or a part (key: read from blk->s) may not take; 0
 * after an error. */
static int free_name(ev *e, const mrb_node *blk, const mrb_tab_key *key, const char *kind)
{
    int ok = 1;
    if (!strcmp(blk->s, "ground")) {
        mrb_error(e->d, blk->loc, "'ground' is reserved for the fixed frame and cannot name a %s", kind);
        ok = 0;
    }
    int li = mrb_tab_find(&e->lets, key);
    if (li >= 0) {
        mrb_error(e->d, blk->loc, "'%s' is already the name of a parameter (let at line %d)", blk->s,
                  e->letloc[li].line);
        ok = 0;
    }
    int part = !strcmp(kind, "part");
    int other = mrb_tab_find(part ? &e->bodies : &e->partnames, key);     /* a part's name, a body's */
    if (part && other >= 0) {
        mrb_error(e->d, blk->loc, "'%s' is already a body (line %d)", blk->s, e->m->body[other].loc.line);
        ok = 0;
    } else if (!part && other >= 0) {
        mrb_error(e->d, blk->loc, "'%s' is already a part (line %d)", blk->s, e->parts[other].loc.line);
        ok = 0;
    }
    return ok;
}

/* The model's copy of a body's or part's inertia, axes and shape. */
static const mrb_body_props *kept_props(ev *e, const mrb_body_props *P)
{
    const mrb_body_props *k = mrb_model_body_props(e->m, P);
    if (!k)
        mrb_oom();
    return k;
}

/* A solid's mass properties from the items of a body or part block (orient,
 * shape, density, mass, inertia): its axes, shape and inertia about its
 * centre of mass in its own axes into bp, its mass, and the centre in its
 * own frame; a part may be a point mass (a mass without inertia).  Returns
 * 0 after an error, with what was read so far given all the same. */
static int mass_props(ev *e, const mrb_node *blk, const char *kind, mrb_body_props *P, double *mass_out,
                      double clocal[3])
{
    int point_mass = !strcmp(kind, "part");
    int bad = 0;
    mrb_body_props bp;
    memset(&bp, 0, sizeof bp);
    mrb_m3_eye(bp.T);
    const mrb_node *it;
    double Jl[9] = {0}, rho = 0, mass = 0, vol = 0;
    clocal[0] = clocal[1] = clocal[2] = 0;
    if ((it = mrbl_find_item(blk, K_ORIENT)) && !mrbl_orientation(e, it->a, bp.T))
        bad = 1;
    if ((it = mrbl_find_item(blk, K_SHAPE))) {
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
                value v = mrbl_eval(e, x);
                double ed[3];
                if (!mrbl_want_vec(e, x, &v, 3, mrb_dim_length, "an edge", 0, ed))
                    okk = 0;
                else
                    for (int r = 0; r < 3; r++)
                        bp.E[3 * r + i] = ed[r];
            }
            bp.shape = MRB_SHAPE_PARALLELEPIPED;
            if (!okk)
                bad = 1;
            else {
                double n0 = 1;
                for (int c = 0; c < 3; c++)
                    n0 *= sqrt(bp.E[c] * bp.E[c] + bp.E[3 + c] * bp.E[3 + c] + bp.E[6 + c] * bp.E[6 + c]);
                if (!(fabs(mrb_m3_det(bp.E)) > 1e-9 * n0)) {
                    mrb_error(e->d, s->loc, "the edges of the parallelepiped are coplanar: it has no volume");
                    bad = 1;
                }
            }
        } else {
            int cyl = s->s[0] == 'c', want = cyl ? 2 : 3;
            if (!mrbl_int_args(e, s, want, a, mrb_dim_length))
                bad = 1;
            else {
                for (int i = 0; i < want; i++)
                    if (!(a[i] > 0)) {
                        mrb_error(e->d, s->loc, "%s dimensions must be positive, got %g m", s->s, a[i]);
                        bad = 1;
                        break;
                    }
                if (cyl) {
                    bp.shape = MRB_SHAPE_CYLINDER;
                    bp.E[0] = a[0];
                    bp.E[1] = a[1];
                } else {
                    bp.shape = MRB_SHAPE_BOX;
                    bp.E[0] = a[0];
                    bp.E[4] = a[1];
                    bp.E[8] = a[2];
                }
            }
        }
    }
    const mrb_node *dn = mrbl_find_item(blk, K_DENSITY), *mn = mrbl_find_item(blk, K_MASS);
    const mrb_node *jn = mrbl_find_item(blk, K_INERTIA);
    if (dn) {
        value v = mrbl_eval(e, dn->a);
        if (!mrbl_want_num(e, dn->a, &v, mrb_dim_density, "density"))
            bad = 1;
        else if (!(v.x > 0) || !isfinite(v.x)) {
            mrb_error(e->d, dn->a->loc, "density must be positive, got %g kg/m^3", v.x);
            bad = 1;
        } else
            rho = v.x;
        if (!bp.shape && !mrbl_find_item(blk, K_SHAPE)) {
            mrb_error(e->d, dn->loc, "density needs a shape to give a mass");
            bad = 1;
        }
    }
    if (mn) {
        value v = mrbl_eval(e, mn->a);
        if (!mrbl_want_num(e, mn->a, &v, mrb_dim_mass, "mass"))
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
        mrb_error(e->d, blk->loc, "%s '%s' has no mass: give 'mass' (kg), or a 'shape' with 'density'", kind, blk->s);
        bad = 1;
    }
    if (!bad && bp.shape) {
        double unit_m;
        if (bp.shape == MRB_SHAPE_CYLINDER)
            vol = mrb_cylinder(bp.E[0], bp.E[1], 1, &unit_m, clocal, Jl);
        else
            vol = mrb_parallelepiped(bp.E, 1, &unit_m, clocal, Jl);
        if (!rho)
            rho = mass / vol;
        for (int i = 0; i < 9; i++)
            Jl[i] *= rho;
        mass = rho * vol;
        int finite = isfinite(mass) && mass > 0;
        for (int i = 0; i < 9; i++)
            finite &= isfinite(Jl[i]);
        if (!finite || !(Jl[0] > 0 && Jl[4] > 0 && Jl[8] > 0)) {
            const mrb_node *where = mrbl_find_item(blk, K_SHAPE);
            mrb_error(e->d, where ? where->loc : blk->loc, "the mass or inertia of %s '%s' is out of the range "
                      "of floating point (mass %g kg): check the size of the shape and the density", kind, blk->s,
                      mass);
            bad = 1;
        }
    }
    if (jn) {
        value v = mrbl_eval(e, jn->a);
        double j6[6] = {0};
        int k = v.k == V_TUPLE ? v.n : 0;
        if (k != 3 && k != 6) {
            if (v.k != V_ERR)
                mrb_error(e->d, jn->a->loc, "inertia expects (Jxx, Jyy, Jzz) or (Jxx, Jyy, Jzz, Jxy, Jyz, Jzx) in kg*m^2");
            bad = 1;
        } else if (!mrbl_want_vec(e, jn->a, &v, k, mrb_dim_inertia, "inertia", 0, j6))
            bad = 1;
        else {
            double J[9] = {j6[0], j6[3], j6[5], j6[3], j6[1], j6[4], j6[5], j6[4], j6[2]};
            if (!mrbl_valid_inertia(e, jn->a, J))
                bad = 1;
            memcpy(Jl, J, sizeof J);
        }
    } else if (!bp.shape && !bad && !blk->broken && !point_mass) {
        mrb_error(e->d, blk->loc, "body '%s' has no inertia: give 'inertia (Jxx, Jyy, Jzz)' or a 'shape'", blk->s);
        bad = 1;
    }
    memcpy(bp.Jbody, Jl, sizeof Jl);
    mrb_m3_rotate(bp.T, Jl, bp.J);
    *P = bp;                          /* after an error too: the place is still read, for its errors */
    *mass_out = mass;
    return !bad;
}

/* A body's plan (plan.c): what mass_props made of its items, kept. */
typedef struct body_plan {
    mrbl_plan p;
    const mrb_body_props *pr;
    double mass, clocal[3];
} body_plan;

static int body_reads(const ev *e, const mrb_node *it)
{
    if (it->kind != N_ITEM || it->op == K_PART)
        return -1;
    if (it->op == K_AT || it->op == K_PLACE || it->op == K_POINT)
        return 0;                                  /* read in each pass */
    const mrb_node *s = it->a;
    if (!s || it->b)
        return -1;
    if (it->op != K_SHAPE)
        return mrbl_steady(e, s) ? 1 : -1;
    if (s->kind != N_CALL)
        return -1;
    int n = 0, edges = !strcmp(s->s, "parallelepiped");
    for (const mrb_node *x = s->list; x; x = x->next) {
        if (!edges && x->kind == N_NUM && isfinite(x->x))
            continue;                              /* mrbl_int_args takes it as written */
        if (!mrbl_steady(e, x))
            return -1;
        n++;
    }
    return n;
}

/* A solid's mass properties, frame and shape from the items of a body or
 * part block into b (its name not set), the mass properties taken from
 * the plan of stmt where one holds (NULL: none).  Returns 0 after an
 * error. */
static int solid(ev *e, const mrb_node *blk, const char *kind, const mrb_node *stmt, mrb_body *out)
{
    int bad = 0;
    mrb_body b;
    mrb_body_props bp;                    /* kept in the model at the end (kept_props) */
    memset(&b, 0, sizeof b);
    b.loc = blk->loc;
    double clocal[3], mass;
    const body_plan *plan = (const body_plan *)mrbl_plan_for(e, stmt, blk, body_reads);
    mrbl_plan_mark mk = {-1, 0, 0, 0};
    if (plan && mrbl_plan_count(e, &plan->p)) {
        b.pr = plan->pr;
        mass = plan->mass;
        memcpy(clocal, plan->clocal, sizeof clocal);
    } else {
        plan = NULL;
        mk = mrbl_plan_start(e, blk, body_reads);
        if (!mass_props(e, blk, kind, &bp, &mass, clocal))
            bad = 1;
        mrbl_plan_read(e, &mk);
        b.pr = &bp;
    }
    const mrb_node *an = mrbl_find_item(blk, K_AT), *pn = mrbl_find_item(blk, K_PLACE);
    if (an && pn) {
        mrb_error(e->d, pn->loc, "give either 'at' (the centre of mass) or 'place', not both");
        bad = 1;
    }
    b.name = (char *)blk->s;
    double org[3] = {0, 0, 0};
    if (an) {
        double P[3], tc[3];
        if (!mrbl_want_point(e, an->a, P))
            bad = 1;
        mrb_m3_vec(b.pr->T, clocal, tc);
        for (int i = 0; i < 3; i++)
            org[i] = P[i] - tc[i];
    } else if (pn) {
        double P[3], local[3], tl[3];
        const mrb_node *x = pn->a;
        int okp = 1;
        if (x->kind != N_ID && x->kind != N_CALL) {
            mrb_error(e->d, x->loc, "place expects a point of the shape, such as corner(0, 0, 0) or center");
            okp = 0;
        } else if (!mrbl_shape_point(e, &b, x, x->kind == N_CALL, local))
            okp = 0;
        if (!mrbl_want_point(e, pn->b, P))
            okp = 0;
        if (!okp)
            bad = 1;
        else {
            mrb_m3_vec(b.pr->T, local, tl);
            for (int i = 0; i < 3; i++)
                org[i] = P[i] - tl[i];
        }
    }                                /* else a body given by mass: its frame origin is the centre of mass */
    if (bad)
        return 0;
    b.mass = mass;
    memcpy(b.origin, org, sizeof org);
    if (!plan) {
        b.pr = kept_props(e, &bp);
        body_plan *kept = mrbl_plan_keep(e, stmt, blk, mk, sizeof *kept);
        if (kept) {
            kept->pr = b.pr;
            kept->mass = mass;
            memcpy(kept->clocal, clocal, sizeof clocal);
        }
    }
    mrbl_to_global(&b, clocal, b.c);
    *out = b;
    return 1;
}

/* A body made of parts: their mass, their centre of mass and the tensor
 * about it, J = sum of J_i + m_i (|d_i|^2 I - d_i d_i^T), d_i = c_i - c, in
 * global axes (the body's axes). */
static int composite(ev *e, const mrb_node *blk, mrb_body *out)
{
    int bad = 0;
    for (const mrb_node *it = blk->list; it; it = it->next)
        if (it->kind != N_ITEM || (it->op != K_PART && it->op != K_POINT)) {
            mrb_error(e->d, it->loc, "body '%s' is made of parts, so '%s' belongs to one of them: the body's mass, "
                      "centre and inertia are theirs (a body of parts takes only 'part' and 'point')", blk->s,
                      it->kind == N_CONNECT ? "connect" : mrb_keyword_name[it->op]);
            bad = 1;
        }
    mrb_body b;
    mrb_body_props bp;
    memset(&b, 0, sizeof b);
    memset(&bp, 0, sizeof bp);
    b.loc = blk->loc;
    mrb_m3_eye(bp.T);
    for (const mrb_node *it = blk->list; it; it = it->next) {
        if (it->kind != N_ITEM || it->op != K_PART)
            continue;
        const char *pn = mrbl_ident(e, it->b);
        if (!pn) {
            bad = 1;
            continue;
        }
        int pi = mrb_tab_get(&e->partnames, pn);
        if (pi < 0) {
            if (mrb_tab_get(&e->failed, pn) < 0) {
                const char **cand = mrb_xmalloc((size_t)(e->npart + 1) * sizeof *cand);
                for (int i = 0; i < e->npart; i++)
                    cand[i] = e->parts[i].name;
                const char *hint = mrb_suggest(pn, cand, (size_t)e->npart);
                if (hint)
                    mrb_error(e->d, it->b->loc, "unknown part '%s' (did you mean '%s'?)", pn, hint);
                else
                    mrb_error(e->d, it->b->loc, "unknown part '%s': define it first with 'part %s { ... }'", pn, pn);
                free(cand);
            }
            bad = 1;
            continue;
        }
        if (e->partused[pi] >= 0) {
            mrb_error(e->d, it->b->loc, "part '%s' is already in body '%s': a part is placed once, in one body", pn,
                      e->m->body[e->partused[pi]].name);
            bad = 1;
            continue;
        }
        int twice = 0;
        for (int k = 0; k < b.npart; k++)
            twice |= !strcmp(b.part[k].name, pn);
        if (twice) {
            mrb_error(e->d, it->b->loc, "part '%s' is named twice in body '%s'", pn, blk->s);
            bad = 1;
            continue;
        }
        b.part = mrb_xrealloc(b.part, (size_t)(b.npart + 1) * sizeof *b.part);
        b.part[b.npart] = e->parts[pi];
        b.part[b.npart].name = mrb_xstrdup(pn);
        b.part[b.npart].npoint = 0;
        b.part[b.npart].point = NULL;
        b.npart++;
    }
    double mass = 0, c[3] = {0, 0, 0}, J[9] = {0};
    for (int k = 0; k < b.npart; k++) {
        mass += b.part[k].mass;
        for (int i = 0; i < 3; i++)
            c[i] += b.part[k].mass * b.part[k].c[i];
    }
    for (int i = 0; mass > 0 && i < 3; i++)
        c[i] /= mass;
    for (int k = 0; k < b.npart; k++) {
        const mrb_body *p = &b.part[k];
        double d[3] = {p->c[0] - c[0], p->c[1] - c[1], p->c[2] - c[2]}, dd = mrb_v3_dot(d, d);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                J[3 * i + j] += p->pr->J[3 * i + j] + p->mass * ((i == j) * dd - d[i] * d[j]);
    }
    if (!bad) {
        double w[3], V[9];
        mrb_sym3_eig(J, w, V);
        if (!(w[0] > 1e-12 * (w[2] > 0 ? w[2] : 1)) || !(w[2] > 0)) {
            mrb_error(e->d, blk->loc, "body '%s' has no inertia about an axis: its parts are point masses on one "
                      "line (principal moments %g, %g, %g kg*m^2); give one of them an inertia or a shape", blk->s,
                      w[0], w[1], w[2]);
            bad = 1;
        }
    }
    if (bad) {
        for (int k = 0; k < b.npart; k++)
            free(b.part[k].name);
        free(b.part);
        return 0;
    }
    b.mass = mass;
    memcpy(b.c, c, sizeof c);
    memcpy(b.origin, c, sizeof c);
    memcpy(bp.J, J, sizeof J);
    memcpy(bp.Jbody, J, sizeof J);
    b.pr = kept_props(e, &bp);
    *out = b;
    return 1;
}

const mrb_body *mrbl_find_part(ev *e, const char *name)
{
    int i = mrb_tab_get(&e->partnames, name);
    return i < 0 ? NULL : &e->parts[i];
}

void mrbl_do_part(ev *e, const mrb_node *blk)
{
    static const int allowed[] = {K_SHAPE, K_DENSITY, K_MASS, K_INERTIA, K_AT, K_PLACE, K_ORIENT};
    int bad = !mrbl_check_items(e, blk, allowed, 7, "part");
    mrb_tab_key key = mrb_tab_key_of(blk->s);        /* read once for the tables */
    if (!mrbl_new_key(e, &e->partnames, &key, blk->loc, "part", e->parts, sizeof *e->parts,
                      offsetof(mrb_body, loc)))
        bad = 1;
    if (!free_name(e, blk, &key, "part"))
        bad = 1;
    mrb_body b;
    if (!solid(e, blk, "part", NULL, &b) || bad) {
        mrb_tab_put(&e->failed, mrb_arena_strdup(&e->perm, blk->s, strlen(blk->s)), 1);
        return;
    }
    e->parts = mrbl_grow(e->parts, e->npart, &e->cappart, sizeof *e->parts);
    e->partused = mrb_xrealloc(e->partused, (size_t)e->cappart * sizeof *e->partused);
    b.name = mrb_xstrdup(blk->s);
    e->parts[e->npart] = b;
    e->partused[e->npart] = -1;
    key.s = e->parts[e->npart].name;
    mrb_tab_add(&e->partnames, &key, e->npart);
    e->npart++;
}

void mrbl_do_body(ev *e, const mrb_node *blk, const mrb_node *stmt)
{
    mrb_model *m = e->m;
    int made = mrbl_find_item(blk, K_PART) != NULL, bad = 0;
    if (!made) {
        static const int allowed[] = {K_SHAPE, K_DENSITY, K_MASS, K_INERTIA, K_AT, K_PLACE, K_ORIENT, K_POINT, K_PART};
        bad = !mrbl_check_items(e, blk, allowed, 9, "body");
    }
    mrb_tab_key key = mrb_tab_key_of(blk->s);        /* read once for the tables */
    if (!mrbl_new_key(e, &e->bodies, &key, blk->loc, "body", m->body, sizeof *m->body, offsetof(mrb_body, loc)))
        bad = 1;
    if (!free_name(e, blk, &key, "body"))
        bad = 1;
    mrb_body b;
    const mrb_node *it;
    if (!(made ? composite(e, blk, &b) : solid(e, blk, "body", stmt, &b)))
        bad = 1;
    else if (bad) {
        for (int k = 0; k < b.npart; k++)
            free(b.part[k].name);
        free(b.part);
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
        for (int k = 0; k < b.npart; k++)
            free(b.part[k].name);
        free(b.part);
        return;
    }
    mrb_body *nb;
    m->body = mrbl_grow(m->body, m->nbody, &e->capbody, sizeof *m->body);
    nb = &m->body[m->nbody];
    *nb = b;
    nb->name = mrbl_name(e, blk->s);
    key.s = nb->name;                                /* the model's copy, for the table to keep */
    mrb_tab_add(&e->bodies, &key, m->nbody);
    for (int k = 0; k < nb->npart; k++)            /* each part now belongs to this body */
        e->partused[mrb_tab_get(&e->partnames, nb->part[k].name)] = m->nbody;
    m->nbody++;
    /* user points, evaluated now so that they may name this body's points */
    int bi = m->nbody - 1;
    for (it = blk->list; it; it = it->next) {
        if (it->kind != N_ITEM || it->op != K_POINT)
            continue;
        double p[3];
        if (!mrbl_want_point(e, it->a, p))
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
int mrbl_resolve_end(ev *e, const mrb_node *end, mrb_node *out, int *body)
{
    *out = *end;
    if (body)
        *body = -1;
    const mrb_node *r = end->b;
    while (r && r->kind == N_COND) {
        value c = mrbl_eval(e, r->a);
        int t;
        if (c.k == V_ERR || !mrbl_truth(e, r->a, &c, &t))
            return 0;
        r = t ? r->b : r->c;
    }
    if (!r)
        return 1;                    /* already resolved */
    out->loc = r->loc;
    const char *name = NULL;
    if (body && (*body = mrbl_find_body_ix(e, r, &name)) != -1) {
        out->s = NULL;               /* found by its index (-2: an error); the name when wanted */
        out->b = (mrb_node *)r;      /* the node itself: out is a copy to read */
        return *body >= 0;
    }
    out->s = name ? name : mrbl_ident(e, r);
    out->b = NULL;
    return out->s != NULL;
}

const char *mrbl_end_name(ev *e, const mrb_node *end)
{
    const char *s = end->s ? end->s : mrbl_ident(e, end->b);
    return s ? s : "?";
}

int mrbl_end_body(ev *e, const mrb_node *end)
{
    if (!strcmp(end->s, "ground"))
        return MRB_GROUND;
    int i = mrbl_find_body(e, end->s);
    if (i < 0) {
        mrbl_unknown_body(e, end->s, end->loc);
        return -2;
    }
    return i;
}
