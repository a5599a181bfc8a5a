/* load.c -- the load and base statements: forces and moments at points with
 * their time functions, and the motion of the ground. */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The room an array of n terms has: the next power of two at or above n
 * (every term is added through more_terms). */
static size_t term_room(int n)
{
    size_t r = 1;
    while (r < (size_t)n)
        r <<= 1;
    return r;
}

/* Room for k more terms after the nterm of *terms, and where they go: the
 * array doubles, so that a load of 40000 forces is not copied at each. */
static mrb_term *more_terms(mrb_term **terms, int nterm, int k)
{
    if (!*terms || term_room(nterm + k) > term_room(nterm))
        *terms = mrb_xrealloc(*terms, term_room(nterm + k) * sizeof **terms);
    return *terms + nterm;
}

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
        mrb_term *t = more_terms(terms, (*nterm)++, 1);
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

/* base [NAME] { acceleration (ax, ay, az) * halfsine(...) }: a motion of
 * the ground; each analysis applies the one its 'loads' names, or the
 * model's only one. */
void mrbl_do_base(ev *e, const mrb_node *blk)
{
    static const char *const kinds[] = {"displacement", "velocity", "acceleration"};
    static const char *const units[] = {"m", "m/s", "m/s^2"};
    const mrb_dim dims[3] = {mrb_dim_length, {{0, 1, -1}}, mrb_dim_accel};
    mrb_model *m = e->m;
    const char *name = blk->x ? mrbl_ident(e, blk) : "base";
    if (!name)
        return;
    for (int i = 0; i < m->nbases; i++) {
        if (!blk->x || !strcmp(m->bases[i].name, "base")) {
            mrb_error(e->d, blk->loc, "the model already has a base motion ('%s', line %d): name each one, "
                      "'base shock { ... }', and choose it in each analysis with 'loads \"shock\"'",
                      m->bases[i].name, m->bases[i].loc.line);
            return;
        }
        if (!strcmp(m->bases[i].name, name)) {
            mrb_error(e->d, blk->loc, "base motion '%s' is already defined at line %d", name, m->bases[i].loc.line);
            return;
        }
    }
    int li = mrb_tab_get(&e->loads, name);
    if (li >= 0) {
        mrb_error(e->d, blk->loc, "'%s' is already a load (line %d): a base motion and a load need different "
                  "names, since 'loads' chooses among both", name, m->load[li].loc.line);
        return;
    }
    int kind = -1, nterm = 0;
    mrb_term *term = NULL;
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
        if (!signal_terms(e, s->a, MRB_LOAD_FORCE, dims[k], kinds[k], units[k], &term, &nterm))
            kind = -2;
    }
    if (kind == -1 && !blk->broken)
        mrb_error(e->d, blk->loc, "base has no motion: give 'acceleration (x, y, z) * halfsine(...)' or "
                  "a displacement or velocity");
    if (kind < 0) {
        for (int i = 0; i < nterm; i++) {
            free(term[i].f.t);
            free(term[i].f.v);
        }
        free(term);
        return;
    }
    /* a measured acceleration record that drifts: its net velocity change
       against what its magnitude would give, and a last value that the
       table would hold for ever */
    for (int i = 0; kind == 2 && i < nterm; i++) {
        const mrb_tfunc *f = &term[i].f;
        if (f->kind != MRB_TF_TABLE || !f->measured)
            continue;
        double net = 0, abs = 0, big = 0, amp = sqrt(term[i].amp[0] * term[i].amp[0] + term[i].amp[1] * term[i].amp[1] +
                                                    term[i].amp[2] * term[i].amp[2]);
        for (int k = 0; k + 1 < f->n; k++) {
            double h = f->t[k + 1] - f->t[k];
            net += 0.5 * h * (f->v[k] + f->v[k + 1]);
            abs += 0.5 * h * (fabs(f->v[k]) + fabs(f->v[k + 1]));
        }
        for (int k = 0; k < f->n; k++)
            big = fmax(big, fabs(f->v[k]));
        if (fabs(net) > 0.05 * abs)
            mrb_warning(e->d, blk->loc, "base motion '%s': the acceleration record changes the base's velocity by %.4g "
                        "m/s over its %.4g s (%.0f %% of its area): a measured shock that drifts (baseline-correct it), "
                        "unless it is the impact velocity of a drop", name, amp * net, f->t[f->n - 1] - f->t[0],
                        100 * fabs(net) / abs);
        if (fabs(f->v[f->n - 1]) > 1e-3 * big)
            mrb_warning(e->d, blk->loc, "base motion '%s': the record ends at %.3g of its peak, and a table holds its "
                        "last value after its end: the base goes on accelerating", name, f->v[f->n - 1] / big);
    }
    m->bases = mrb_xrealloc(m->bases, (size_t)(m->nbases + 1) * sizeof *m->bases);
    mrb_basemotion *b = &m->bases[m->nbases++];
    b->name = mrb_xstrdup(name);
    b->kind = MRB_BASE_DISPLACEMENT + kind;
    b->nterm = nterm;
    b->term = term;
    b->loc = blk->loc;
}

/* After the whole model: the one base motion is the model's own, and each
 * analysis's 'loads' names loads or base motions that exist, of one kind. */
void mrbl_check_cases(ev *e)
{
    mrb_model *m = e->m;
    if (m->nbases == 1) {
        m->base = m->bases[0].kind;
        m->nbase = m->bases[0].nterm;
        m->base_term = mrb_xcalloc((size_t)m->nbase + 1, sizeof *m->base_term);
        memcpy(m->base_term, m->bases[0].term, (size_t)m->nbase * sizeof *m->base_term);
    }
    for (int i = 0; i < m->nanalysis; i++) {
        mrb_analysis *a = &m->analysis[i];
        int applies = a->kind == MRB_AN_STATIC || a->kind == MRB_AN_TRANSIENT || a->kind == MRB_AN_FREQUENCY ||
                      a->kind == MRB_AN_SENSITIVITY;
        if (!applies)
            continue;
        if (!a->loads) {
            if (m->nbases > 1) {
                mrb_buf l = {0};
                for (int k = 0; k < m->nbases; k++) {
                    mrb_buf_add(&l, k ? ", " : "");
                    mrb_buf_add(&l, m->bases[k].name);
                }
                mrb_error(e->d, a->loc, "the model has %d base motions (%s): say which this analysis applies, "
                          "with 'loads \"NAME\"'", m->nbases, l.s);
                mrb_buf_free(&l);
            }
            continue;
        }
        /* every word of the list matches something */
        const char *p = a->loads;
        char w[256];
        while (mrb_next_word(&p, w, sizeof w) > 0) {
            int found = 0;
            for (int k = 0; !found && k < m->nload; k++)
                found = mrb_name_match(w, m->load[k].name);
            for (int k = 0; !found && k < m->nbases; k++)
                found = mrb_name_match(w, m->bases[k].name);
            if (!found && strcmp(w, "none"))
                mrb_error(e->d, a->loads_loc, "'%s' matches no load or base motion of the model (patterns use * "
                          "and ?; 'none' applies nothing)", w);
        }
        int kind = 0;
        const char *first = NULL;
        for (int k = 0; k < m->nbases; k++)
            if (mrb_name_match(a->loads, m->bases[k].name)) {
                if (kind && kind != m->bases[k].kind) {
                    static const char *const kw[] = {"", "displacement", "velocity", "acceleration"};
                    mrb_error(e->d, a->loads_loc, "base motions '%s' (%s) and '%s' (%s) cannot act together: "
                              "give them as one kind", first, kw[kind], m->bases[k].name, kw[m->bases[k].kind]);
                    break;
                }
                kind = m->bases[k].kind;
                first = m->bases[k].name;
            }
    }
}

/* 'unbalance ME about AXIS', 'speed W', 'phase P': a rotating unbalance
 * m e turning about AXIS (right hand) at the load's point.  Its direction
 * at t = 0 is the global axis least along AXIS, made square to it, turned
 * by P about AXIS.  With a speed it adds the two terms of its force at that
 * speed.  Returns 0 after an error. */
static int unbalance_items(ev *e, const mrb_node *blk, mrb_load *ld)
{
    const mrb_node *ub = mrbl_find_item(blk, K_UNBALANCE), *sp = mrbl_find_item(blk, K_SPEED),
                   *ph = mrbl_find_item(blk, K_PHASE);
    if (!ub) {
        const mrb_node *x = sp ? sp : ph;
        if (x)
            mrb_error(e->d, x->loc, "'%s' belongs to a rotating unbalance: give 'unbalance M_E about AXIS' in the "
                      "load too", sp ? "speed" : "phase");
        return !x;
    }
    static const mrb_dim dme = {{1, 1, 0}};          /* kg*m */
    value v = mrbl_eval(e, ub->a);
    if (!mrbl_want_num(e, ub->a, &v, dme, "an unbalance (its mass times its radius, such as 2 g*cm or 0.01 kg*m)"))
        return 0;
    if (!(v.x > 0) || !isfinite(v.x)) {
        mrb_error(e->d, ub->a->loc, "an unbalance m e is above 0, got %g kg*m", v.x);
        return 0;
    }
    if (!ub->b) {
        mrb_error(e->d, ub->loc, "write 'unbalance M_E about (x, y, z)': the axis it turns about, right-handed");
        return 0;
    }
    double ax[3];
    value va = mrbl_eval(e, ub->b);
    if (!mrbl_want_vec(e, ub->b, &va, 3, mrb_dim_none, "the axis of an unbalance", 0, ax))
        return 0;
    double len = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    if (!(len > 0)) {
        mrb_error(e->d, ub->b->loc, "the axis of an unbalance needs a direction, got (0, 0, 0)");
        return 0;
    }
    for (int i = 0; i < 3; i++)
        ax[i] /= len;
    int least = 0;
    for (int i = 1; i < 3; i++)
        if (fabs(ax[i]) < fabs(ax[least]) - 1e-12)
            least = i;
    double u0[3] = {0, 0, 0}, v0[3], phase = 0;
    u0[least] = 1;
    double dot = ax[least], nu = 0;
    for (int i = 0; i < 3; i++) {
        u0[i] -= dot * ax[i];
        nu += u0[i] * u0[i];
    }
    for (int i = 0; i < 3; i++)
        u0[i] /= sqrt(nu);
    v0[0] = ax[1] * u0[2] - ax[2] * u0[1];
    v0[1] = ax[2] * u0[0] - ax[0] * u0[2];
    v0[2] = ax[0] * u0[1] - ax[1] * u0[0];
    if (ph) {
        value p = mrbl_eval(e, ph->a);
        if (!mrbl_want_num(e, ph->a, &p, mrb_dim_none, "a phase (an angle, such as 30 deg)"))
            return 0;
        phase = p.x;
    }
    ld->unbalance = v.x;
    for (int i = 0; i < 3; i++) {
        ld->spin[i] = ax[i];
        ld->ub_u[i] = cos(phase) * u0[i] + sin(phase) * v0[i];
        ld->ub_v[i] = cos(phase) * v0[i] - sin(phase) * u0[i];
    }
    if (sp) {
        value w = mrbl_eval(e, sp->a);
        if (!mrbl_want_hz(e, sp->a, &w, "speed"))
            return 0;
        if (!(w.x > 0)) {
            mrb_error(e->d, sp->a->loc, "a speed is above 0, got %g Hz", w.x);
            return 0;
        }
        ld->speed = 2 * M_PI * w.x;
        /* m e W^2 (u cos W t + v sin W t): cos is sine with phase pi/2 */
        double f = ld->unbalance * ld->speed * ld->speed;
        more_terms(&ld->term, ld->nterm, 2);
        for (int k = 0; k < 2; k++) {
            mrb_term *t = &ld->term[ld->nterm++];
            memset(t, 0, sizeof *t);
            t->what = MRB_LOAD_FORCE;
            t->rotating = 1;
            for (int i = 0; i < 3; i++)
                t->amp[i] = f * (k ? ld->ub_v[i] : ld->ub_u[i]);
            t->f.kind = MRB_TF_SINE;
            t->f.freq = w.x;
            t->f.phase = k ? 0 : M_PI / 2;
            t->f.start = -INFINITY;
        }
    }
    return 1;
}

void mrbl_do_load(ev *e, const mrb_node *blk)
{
    static const int allowed[] = {K_ON, K_FORCE, K_MOMENT, K_UNBALANCE, K_SPEED, K_PHASE};
    mrb_model *m = e->m;
    int bad = !mrbl_check_items(e, blk, allowed, 6, "load");
    if (!mrbl_new_name(e, &e->loads, blk->s, blk->loc, "load", m->load, sizeof *m->load, offsetof(mrb_load, loc)))
        bad = 1;
    for (int i = 0; blk->s && i < m->nbases; i++)
        if (!strcmp(m->bases[i].name, blk->s)) {
            mrb_error(e->d, blk->loc, "'%s' is already a base motion (line %d): a load and a base motion need "
                      "different names, since 'loads' chooses among both", blk->s, m->bases[i].loc.line);
            bad = 1;
        }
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
                if (b->pr->shape == MRB_SHAPE_CYLINDER)
                    R = hypot(b->pr->E[0], b->pr->E[1] / 2);
                if (b->pr->shape && b->pr->shape != MRB_SHAPE_CYLINDER) {
                    /* half the longest diagonal of the parallelepiped */
                    for (int sx = -1; sx <= 1; sx += 2)
                        for (int sy = -1; sy <= 1; sy += 2) {
                            double dgl[3];
                            for (int i = 0; i < 3; i++)
                                dgl[i] = b->pr->E[3 * i] + sx * b->pr->E[3 * i + 1] + sy * b->pr->E[3 * i + 2];
                            R = fmax(R, 0.5 * sqrt(dgl[0] * dgl[0] + dgl[1] * dgl[1] + dgl[2] * dgl[2]));
                        }
                }
                for (int i = 0; i < 3; i++)
                    dist += (ld.p[i] - b->c[i]) * (ld.p[i] - b->c[i]);
                dist = sqrt(dist);
                if (b->pr->shape && dist > 2 * R + 1e-12) {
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
    if (!bad && !unbalance_items(e, blk, &ld))
        bad = 1;
    if (!nf && !ld.unbalance && !bad && !blk->broken) {
        mrb_error(e->d, blk->loc, "load '%s' has no 'force', 'moment' or 'unbalance'", blk->s);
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
