/* optimize.c -- the settings of analysis optimize: its design variables
 * ('vary NAME from LO to HI', a let of a number with bounds in its units),
 * its targets on mode families ('window COORD from F1 to F2', 'decouple
 * COORD share S', 'roll BODY within ANGLE'), 'method', 'tolerance' and
 * 'evaluations', each checked and located. */
#include "config.h"
#include "lang/eval.h"
#include "mrb_design.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static mrb_optspec *spec(mrb_analysis *a)
{
    if (!a->opt) {
        a->opt = mrb_xcalloc(1, sizeof *a->opt);
        a->opt->method = MRB_OPT_COBYLA;
        a->opt->tol = 1e-6;
        a->opt->maxeval = 500;
    }
    return a->opt;
}

/* 'BODY.COORD' into its DOF 6 body + j; -1 after an error. */
static long coordinate(ev *e, const mrb_node *n, const char *what)
{
    if (!n || n->kind != N_MEMBER || n->op || !n->a || n->a->kind != N_ID || n->a->ix) {
        mrb_error(e->d, n ? n->loc : mrb_noloc, "%s expects a body's coordinate, such as engine.z or engine.alpha "
                  "(x, y, z, alpha, beta or gamma)", what);
        return -1;
    }
    int b = mrbl_find_body(e, n->a->s);
    if (b < 0) {
        mrbl_unknown_body(e, n->a->s, n->a->loc);
        return -1;
    }
    for (int j = 0; j < 6; j++)
        if (!strcmp(n->s, mrb_dof_names[j]))
            return 6L * b + j;
    const char *hint = mrb_suggest(n->s, mrb_dof_names, 6);
    mrb_error(e->d, n->loc, "body %s has no coordinate '%s', so no mode has it%s%s%s (its coordinates are x, y, z, "
              "alpha, beta and gamma)", n->a->s, n->s, hint ? " (did you mean '" : "", hint ? hint : "",
              hint ? "'?)" : "");
    return -1;
}

static int vary(ev *e, mrb_analysis *a, const mrb_node *s)
{
    const mrb_node *w = s->b;
    if (s->op != 3 || strcmp(w->s, "from") || !w->b || s->a->kind != N_ID || s->a->ix) {
        mrb_error(e->d, s->loc, "write 'vary NAME from LO to HI' (a let of a number, with its bounds in its units)");
        return 0;
    }
    const char *name = s->a->s;
    int li = -1;
    for (int i = 0; i < e->m->nlet; i++)
        if (!strcmp(e->m->let[i].name, name))
            li = i;
    const value *lv = mrbl_lookup(e, name);
    if (li < 0 || !lv || lv->k != V_NUM) {
        if (lv && lv->k != V_NUM)
            mrb_error(e->d, s->a->loc, "'%s' is %s: a design variable is a let of a number", name,
                      mrbl_kind_name(lv));
        else
            mrb_error(e->d, s->a->loc, "vary: '%s' is no 'let' of a number defined before this analysis", name);
        return 0;
    }
    mrb_optspec *o = spec(a);
    for (int i = 0; i < o->nvar; i++)
        if (!strcmp(o->var[i].name, name)) {
            mrb_error(e->d, s->a->loc, "'%s' is varied twice (first at line %d)", name, o->var[i].loc.line);
            return 0;
        }
    value lo = mrbl_eval(e, w->a), hi = mrbl_eval(e, w->b);
    mrb_dim want = lv->free ? lo.d : lv->d;
    if (!mrbl_want_num(e, w->a, &lo, want, "vary's lower bound") ||
        !mrbl_want_num(e, w->b, &hi, want, "vary's upper bound"))
        return 0;
    if (!(lo.x < hi.x)) {
        mrb_error(e->d, w->loc, "the bounds of '%s' are reversed or equal: %g to %g %s (write the lower one first)",
                  name, lo.x, hi.x, e->m->let[li].unit);
        return 0;
    }
    o->var = mrb_xrealloc(o->var, (size_t)(o->nvar + 1) * sizeof *o->var);
    o->var[o->nvar++] = (mrb_optvar){.name = mrb_xstrdup(name), .lo = lo.x, .hi = hi.x, .loc = s->a->loc};
    return 1;
}

static int target(ev *e, mrb_analysis *a, const mrb_node *s)
{
    int win = s->s[0] == 'w';
    const mrb_node *w = s->b;
    if (s->op != 3 || strcmp(w->s, win ? "from" : "share") || (win ? !w->b : w->b != NULL)) {
        mrb_error(e->d, s->loc, win ? "write 'window COORD from F1 to F2', such as 'window engine.z from 8 Hz to "
                  "12 Hz'" : "write 'decouple COORD share S', S the least kinetic-energy share in percent");
        return 0;
    }
    long dof = coordinate(e, s->a, s->s);
    if (dof < 0)
        return 0;
    mrb_opttarget t = {.kind = win ? MRB_OPT_WINDOW : MRB_OPT_DECOUPLE, .dof = dof, .loc = s->a->loc};
    value v1 = mrbl_eval(e, w->a);
    if (win) {
        value v2 = mrbl_eval(e, w->b);
        if (!mrbl_want_hz(e, w->a, &v1, "window") || !mrbl_want_hz(e, w->b, &v2, "window"))
            return 0;
        if (!(v1.x > 0) || !(v2.x > v1.x)) {
            mrb_error(e->d, w->loc, "a window runs from a frequency above 0 to a higher one, got %g Hz to %g Hz",
                      v1.x, v2.x);
            return 0;
        }
        t.lo = v1.x;
        t.hi = v2.x;
    } else {
        if (!mrbl_want_num(e, w->a, &v1, mrb_dim_none, "share"))
            return 0;
        if (!(v1.x > 0 && v1.x < 100)) {
            mrb_error(e->d, w->a->loc, "share is a percent above 0 and below 100, got %g", v1.x);
            return 0;
        }
        t.lo = v1.x;
    }
    mrb_optspec *o = spec(a);
    o->target = mrb_xrealloc(o->target, (size_t)(o->ntarget + 1) * sizeof *o->target);
    o->target[o->ntarget++] = t;
    return 1;
}

/* 'roll BODY within ANGLE': the crankshaft is that of a modal analysis
 * before this one with 'torque_roll BODY = e'. */
static int roll(ev *e, mrb_analysis *a, const mrb_node *s)
{
    const mrb_node *w = s->b;
    if (s->op != 3 || strcmp(w->s, "within") || w->b || s->a->kind != N_ID || s->a->ix) {
        mrb_error(e->d, s->loc, "write 'roll BODY within ANGLE' (the mode most like a roll about the body's "
                  "torque-roll axis turns about an axis within ANGLE of it)");
        return 0;
    }
    int b = mrbl_find_body(e, s->a->s);
    if (b < 0) {
        mrbl_unknown_body(e, s->a->s, s->a->loc);
        return 0;
    }
    const mrb_analysis *md = NULL;
    for (int i = 0; i < e->m->nanalysis; i++)
        if (e->m->analysis[i].kind == MRB_AN_MODAL && e->m->analysis[i].tra_body == b)
            md = &e->m->analysis[i];
    if (!md) {
        mrb_error(e->d, s->a->loc, "roll %s needs its crankshaft: give 'torque_roll %s = (ex, ey, ez)' in an "
                  "analysis modal before this one", s->a->s, s->a->s);
        return 0;
    }
    value v = mrbl_eval(e, w->a);
    if (!mrbl_want_num(e, w->a, &v, mrb_dim_none, "within"))
        return 0;
    if (!(v.x > 0 && v.x < M_PI / 2)) {
        mrb_error(e->d, w->a->loc, "within is an angle above 0 and below 90 deg, got %g deg", v.x * 180 / M_PI);
        return 0;
    }
    mrb_optspec *o = spec(a);
    mrb_opttarget t = {.kind = MRB_OPT_ROLL, .dof = b, .lo = v.x, .loc = s->a->loc};
    memcpy(t.axis, md->tra_axis, sizeof t.axis);
    o->target = mrb_xrealloc(o->target, (size_t)(o->ntarget + 1) * sizeof *o->target);
    o->target[o->ntarget++] = t;
    return 1;
}

int mrbl_optimize_setting(ev *e, mrb_analysis *a, const mrb_node *s)
{
    if (!strcmp(s->s, "roll"))
        return s->a ? roll(e, a, s) : (mrb_error(e->d, s->loc, "write 'roll BODY within ANGLE'"), 0);
    if (!strcmp(s->s, "vary"))
        return s->a ? vary(e, a, s) : (mrb_error(e->d, s->loc, "write 'vary NAME from LO to HI'"), 0);
    if (!strcmp(s->s, "window") || !strcmp(s->s, "decouple")) {
        if (s->a)
            return target(e, a, s);
        mrb_error(e->d, s->loc, "'%s' needs a coordinate, such as engine.z", s->s);
        return 0;
    }
    if (!s->a || s->op || s->b) {
        mrb_error(e->d, s->loc, "'%s' takes one value", s->s);
        return 0;
    }
    mrb_optspec *o = spec(a);
    if (!strcmp(s->s, "method")) {
        if (s->a->kind != N_ID || s->a->ix || strcmp(s->a->s, "cobyla")) {
            mrb_error(e->d, s->a->loc, "method expects cobyla (NLopt's derivative-free COBYLA, with the targets as "
                      "inequality constraints)");
            return 0;
        }
        o->method = MRB_OPT_COBYLA;
        return 1;
    }
    value v = mrbl_eval(e, s->a);
    if (!mrbl_want_num(e, s->a, &v, mrb_dim_none, s->s))
        return 0;
    if (s->s[0] == 't') {
        if (!(v.x > 0 && v.x < 1)) {
            mrb_error(e->d, s->a->loc, "tolerance is a relative change of the variables above 0 and below 1, got %g",
                      v.x);
            return 0;
        }
        o->tol = v.x;
    } else {
        if (!(v.x >= 2 && v.x <= 1e6 && v.x == floor(v.x))) {
            mrb_error(e->d, s->a->loc, "evaluations must be a whole number from 2 to 1e6, got %g", v.x);
            return 0;
        }
        o->maxeval = (int)v.x;
    }
    return 1;
}

int mrbl_optimize_check(ev *e, mrb_analysis *a, const mrb_node *blk)
{
    if (!a->opt || !a->opt->nvar) {
        mrb_error(e->d, blk->loc, "analysis optimize needs a design variable: 'vary NAME from LO to HI'");
        return 0;
    }
    if (!a->opt->ntarget) {
        mrb_error(e->d, blk->loc, "analysis optimize needs a target: 'window COORD from F1 to F2' or 'decouple "
                  "COORD share S'");
        return 0;
    }
    return 1;
}
