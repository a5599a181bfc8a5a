/* load.c -- the load and base statements: forces and moments at points with
 * their time functions, and the motion of the ground. */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* A history: a vector of dimension d, optionally times time functions,
 * appended as terms to *terms. */
static int signal_terms(ev *e, const mrb_node *n, int what, mrb_dim d, const char *name, const char *unit,
                        mrb_term **terms, int *nterm)
{
    value v = mrbl_eval(e, n);
    if (v.k == V_ERR)
        return 0;
    if (v.k != V_SIGNAL && v.k != V_TUPLE) {
        mrb_error(e->d, n->loc, "%s expects a vector (x, y, z) in %s, optionally times a time function", name, unit);
        return 0;
    }
    value s = mrbl_signal_of(e, &v);
    for (int i = 0; i < s.n; i++) {
        double amp[3];
        if (!mrbl_want_vec(e, n, s.t[i].amp, 3, d, name, 0, amp))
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
void mrbl_do_base(ev *e, const mrb_node *blk)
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

void mrbl_do_load(ev *e, const mrb_node *blk)
{
    static const int allowed[] = {K_ON, K_FORCE, K_MOMENT};
    mrb_model *m = e->m;
    int bad = !mrbl_check_items(e, blk, allowed, 3, "load");
    if (!mrbl_new_name(e, &e->loads, blk->s, blk->loc, "load", m->load, sizeof *m->load, offsetof(mrb_load, loc)))
        bad = 1;
    mrb_load ld;
    memset(&ld, 0, sizeof ld);
    ld.loc = blk->loc;
    const mrb_node *on = mrbl_find_item(blk, K_ON), *it;
    const char *onname = NULL;
    if (!on) {
        if (!blk->broken)
            mrb_error(e->d, blk->loc, "load '%s' has no 'on BODY at POINT'", blk->s);
        bad = 1;
    } else if (!(onname = mrbl_ident(e, on->b))) {
        bad = 1;
    } else {
        ld.body = mrbl_find_body(e, onname);
        if (ld.body < 0) {
            if (!strcmp(onname, "ground"))
                mrb_error(e->d, on->loc, "a load on ground does nothing: name a body");
            else
                mrbl_unknown_body(e, onname, on->loc);
            bad = 1;
        } else if (on->a) {
            if (!mrbl_want_point(e, on->a, ld.p))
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
    m->load = mrbl_grow(m->load, m->nload, &e->capload, sizeof *m->load);
    ld.name = mrb_xstrdup(blk->s);
    m->load[m->nload] = ld;
    mrb_tab_put(&e->loads, m->load[m->nload].name, m->nload);
    m->nload++;
}
