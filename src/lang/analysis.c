/* analysis.c -- the analysis statement and its settings: static, modal,
 * transient, frequency, random and spectrum, each setting checked for its
 * dimension and range (the random and spectrum inputs: inputs.c; the
 * optimisation's problem: optimize.c). */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The body a point expression is on: the first body named in it. */
static int body_of(ev *e, const mrb_node *n)
{
    if (!n)
        return -1;
    if (n->kind == N_MEMBER && n->a && n->a->kind == N_ID && (n->a->ix || !mrbl_lookup(e, n->a->s))) {
        const char *bn = mrbl_ident(e, n->a);
        int b = bn ? mrbl_find_body(e, bn) : -1;
        int pi = b < 0 && bn ? mrb_tab_get(&e->partnames, bn) : -1;
        if (pi >= 0)
            b = e->partused[pi];                 /* a part's point is on its body */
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


static const char *const setting_names[8][24] = {
    {"time", "loads"},
    {"modes", "torque_roll", "output"},
    {"end", "step", "rtol", "atol", "initial", "displacement", "velocity", "output", "point", "bodies",
     "loss_frequency", "mounts", "method", "modes", "loads", "srs", "srs_q", "srs_points", "fragility", "units",
     "window"},
    {"from", "points", "log", "linear", "output", "point", "bodies", "mounts", "at", "resonances", "loads", "units"},
    {"from", "points", "input", "correlation", "point", "bodies", "mounts", "output", "method", "modes"},
    {"input", "combine", "modes", "zeta", "point", "bodies", "mounts", "output"},
    {"parameters", "modes", "loads"},
    {"vary", "window", "decouple", "roll", "method", "tolerance", "evaluations"},
};

/* 'parameters "k* tilt"': the lets a sensitivity analysis differentiates
 * by, each word matching a number-valued let defined before it.  Returns 0
 * after an error. */
static int sensitivity_parameters(ev *e, mrb_analysis *a, const mrb_node *s)
{
    value v = s->a->kind == N_STRING ? mrbl_eval(e, s->a) : err_value;
    if (v.k != V_STRING || s->b || s->op) {
        mrb_error(e->d, s->a->loc, "parameters expects names of lets in quotes, such as \"k*\" or \"kz tilt\"");
        return 0;
    }
    const char *p = v.s;
    char w[256];
    size_t len;
    int nw = 0;
    while ((len = mrb_next_word(&p, w, sizeof w)) > 0) {
        nw++;
        int found = 0;
        for (int i = 0; !found && i < e->m->nlet; i++)
            found = mrb_name_match(w, e->m->let[i].name);
        if (found)
            continue;
        const value *other = len < sizeof w ? mrbl_lookup(e, w) : NULL;
        if (other && other->k != V_NUM)
            mrb_error(e->d, s->a->loc, "parameter '%s' is %s: a sensitivity is to a number", w,
                      mrbl_kind_name(other));
        else
            mrb_error(e->d, s->a->loc, "\"%s\" matches no 'let' of a number defined before this analysis (patterns "
                      "use * and ?)", w);
        return 0;
    }
    if (!nw) {
        mrb_error(e->d, s->a->loc, "parameters names no let: write the names of lets in quotes, such as \"k*\"");
        return 0;
    }
    a->params = mrb_xstrdup(v.s);
    a->params_loc = s->a->loc;
    return 1;
}

/* 'units "mm gn kN deg"': the units a frequency analysis writes its
 * quantities in, each word a unit of displacement, velocity, acceleration,
 * angle, force or moment (mrb_unit_parse).  A displacement's unit carries
 * to velocities and accelerations (mm: mm/s, mm/s^2) and an angle's to
 * rotations' unless their own are given.  Returns 0 after an error. */
static int output_units(ev *e, mrb_analysis *a, const mrb_node *s)
{
    value v = s->a && s->a->kind == N_STRING ? mrbl_eval(e, s->a) : err_value;
    if (v.k != V_STRING) {
        mrb_error(e->d, s->a ? s->a->loc : s->loc, "units expects unit names in quotes, such as \"mm gn kN\"");
        return 0;
    }
    static const mrb_dim dims[MRB_NQ] = {{{0, 1, 0}}, {{0, 1, -1}}, {{0, 1, -2}}, {{0, 0, 0}}, {{0, 0, -1}},
                                         {{0, 0, -2}}, {{1, 1, -2}}, {{1, 2, -2}}};
    int given[MRB_NQ] = {0};
    const char *p = v.s;
    char w[24], bad[64];
    size_t len;
    while ((len = mrb_next_word(&p, w, sizeof w)) > 0) {
        const char *hint = NULL;
        double f;
        mrb_dim dm;
        if (len >= sizeof w || mrb_unit_parse(w, &f, &dm, bad, sizeof bad, &hint)) {
            mrb_error(e->d, s->a->loc, "units: '%s' is not a unit%s%s%s", w, hint ? " (did you mean '" : "",
                      hint ? hint : "", hint ? "'?)" : "");
            return 0;
        }
        int q = -1;
        for (int k = 0; k < MRB_NQ && q < 0; k++)
            if (mrb_dim_eq(dm, dims[k]) && k != MRB_Q_AVEL && k != MRB_Q_AACC)
                q = k;
        if (q < 0) {
            mrb_error(e->d, s->a->loc, "units: '%s' is not a unit of displacement, velocity, acceleration, angle, "
                      "force or moment", w);
            return 0;
        }
        if (given[q]) {
            mrb_error(e->d, s->a->loc, "units: '%s' and another unit are both of %s", w,
                      (const char *const[]){"displacement", "velocity", "acceleration", "angle", "", "", "force",
                                            "moment"}[q]);
            return 0;
        }
        given[q] = 1;
        a->uscale[q] = f;
        snprintf(a->uname[q], sizeof a->uname[q], "%s", w);
    }
    /* a displacement's or an angle's unit carries to its rates */
    for (int base = MRB_Q_DISP; base <= MRB_Q_ANGLE; base += 3)
        for (int r = 1; r <= 2; r++)
            if (given[base] && !given[base + r]) {
                char u[sizeof a->uname[0]];   /* a copy: the compiler cannot see the rows differ */
                memcpy(u, a->uname[base], sizeof u);
                a->uscale[base + r] = a->uscale[base];
                snprintf(a->uname[base + r], sizeof a->uname[0], "%.16s/s%s", u, r == 2 ? "^2" : "");
            }
    return 1;
}

/* 'srs F1 to F2', 'srs_q Q', 'srs_points N', 'fragility ((f, A), ...)':
 * the shock response spectra of a transient's accelerations (Q 10 and
 * twelve frequencies an octave unless given).  Returns 0 after an error. */
static int srs_setting(ev *e, mrb_analysis *a, const mrb_node *s)
{
    const char *k = s->s;
    if (!strcmp(k, "srs")) {
        value v1 = mrbl_eval(e, s->a), v2 = s->op == 1 ? mrbl_eval(e, s->b) : err_value;
        if (s->op != 1) {
            mrb_error(e->d, s->loc, "write 'srs F1 to F2': the band of the shock response spectra");
            return 0;
        }
        if (!mrbl_want_hz(e, s->a, &v1, "srs") || !mrbl_want_hz(e, s->b, &v2, "srs"))
            return 0;
        if (!(v1.x > 0) || !(v2.x > v1.x)) {
            mrb_error(e->d, s->loc, "the band of the spectra runs from a frequency above 0 to a higher one, got %g Hz "
                      "to %g Hz", v1.x, v2.x);
            return 0;
        }
        if (!(v1.x >= 1e-3) || !(v2.x <= 1e8 * v1.x)) {
            mrb_error(e->d, s->loc, "the band of the spectra is from 0.001 Hz, and its top at most 1e8 times its "
                      "bottom; got %g Hz to %g Hz", v1.x, v2.x);
            return 0;
        }
        a->srs_from = v1.x;
        a->srs_to = v2.x;
        return 1;
    }
    if (!strcmp(k, "fragility")) {
        if (!s->a || s->a->kind != N_TUPLE) {
            mrb_error(e->d, s->a ? s->a->loc : s->loc, "fragility is a curve: ((f1, A1), (f2, A2), ...), A the peak "
                      "acceleration the equipment survives, in gn or m/s^2");
            return 0;
        }
        free(a->frag_f);
        free(a->frag_a);
        a->frag_f = a->frag_a = NULL;
        a->nfrag = mrbl_read_breakpoints(e, s->a, "fragility", mrb_dim_accel, "a fragility", "gn or m/s^2", &a->frag_f,
                                    &a->frag_a);
        return a->nfrag > 0;
    }
    value v = mrbl_eval(e, s->a);
    if (!mrbl_want_num(e, s->a, &v, mrb_dim_none, k))
        return 0;
    if (!strcmp(k, "srs_q")) {
        if (!(v.x >= 0.5) || !(v.x <= 1e6)) {
            mrb_error(e->d, s->a->loc, "srs_q is the quality factor 1 / (2 zeta), from 0.5 (critical damping) to 1e6; "
                      "got %g (the usual value is 10)", v.x);
            return 0;
        }
        a->srs_q = v.x;
        return 1;
    }
    if (!(v.x >= 2) || v.x > 10000 || v.x != floor(v.x)) {
        mrb_error(e->d, s->a->loc, "srs_points is a whole number from 2 to 10000, got %g", v.x);
        return 0;
    }
    a->srs_n = (int)v.x;
    return 1;
}

/* 'NAME on' (1) or 'NAME off' (0) of setting s; -1 after an error, whose
 * text says what on means. */
static int on_off(ev *e, const mrb_node *s, const char *meaning)
{
    const char *w = s->a->kind == N_ID ? s->a->s : "";
    if (!strcmp(w, "on") || !strcmp(w, "off"))
        return w[1] == 'n';
    mrb_error(e->d, s->a->loc, "write '%s on' or '%s off' (%s)", s->s, s->s, meaning);
    return -1;
}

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
        else if (w && !strcmp(w, "exponential"))
            a->method = MRB_TR_EXPONENTIAL;
        else {
            static const char *const methods[] = {"direct", "exponential", "modal", "ritz"};
            const char *hint = w ? mrb_suggest(w, methods, 4) : NULL;
            mrb_error(e->d, s->loc, "method expects 'direct' (IDA on every DOF), 'exponential' (the exact "
                      "exponential integrator on every DOF), 'modal' (superposition of the lowest modes) or 'ritz' "
                      "(of load-dependent Ritz vectors); without one mrb picks direct or exponential%s%s%s",
                      hint ? " (did you mean '" : "", hint ? hint : "", hint ? "'?)" : "");
            return 0;
        }
        return 1;
    }
    if (!strcmp(k, "modes")) {
        value v = s->a ? mrbl_eval(e, s->a) : err_value;
        if (v.k == V_ERR && s->a)
            return 0;
        if (v.k != V_NUM || v.x < 1 || v.x != floor(v.x) || v.x > 1e6 || !mrbl_dim_ok(&v, mrb_dim_none)) {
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
        else if (w && !strcmp(w, "complex") && a->kind == MRB_AN_FREQUENCY)
            a->out_complex = 1;
        else if (w && !strcmp(w, "vtk") && a->kind == MRB_AN_TRANSIENT)
            a->out_vtk = 1;
        else {
            mrb_error(e->d, s->loc, a->kind == MRB_AN_FREQUENCY ? "output expects velocity, acceleration, mounts or "
                      "complex (real and imaginary parts)" : "output expects velocity, acceleration, mounts or vtk "
                      "(the motion as a ParaView series)");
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
        const char *bn = mrbl_ident(e, s->b);
        if (!bn)
            return 0;
        int b = mrbl_find_body(e, bn);
        if (b < 0) {
            mrbl_unknown_body(e, bn, s->b->loc);
            return 0;
        }
        value v = mrbl_eval(e, s->a);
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
        if (!mrbl_want_vec(e, s->a, &lin, 3, dl, k, 0, t3) || !mrbl_want_vec(e, s->a, &ang, 3, da, k, 0, r3))
            return 0;
        for (int i = 0; vel && i < 3; i++)
            if (ang.it[i].d.e[MRB_DIM_CYCLE]) {
                mrb_error(e->d, s->a->loc, "an angular velocity is in rad/s or deg/s, not in cycles: %g rpm is "
                          "%g rad/s (2 pi / 60 rad/s per rpm)", ang.it[i].x * 60, ang.it[i].x * 2 * M_PI);
                return 0;
            }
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
        if (!mrbl_want_point(e, s->a, p))
            return 0;
        if (b < 0) {
            mrb_error(e->d, s->a->loc, "say which body the point is on: name one of its points, such as "
                      "BODY.corner(1, 1, 1) or BODY.cg + (0, 0, 0.1)");
            return 0;
        }
        if (mrbl_find_body(e, s->b->s) >= 0) {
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
        value v = s->a && s->a->kind == N_STRING ? mrbl_eval(e, s->a) : err_value;
        if (v.k != V_STRING) {
            mrb_error(e->d, s->a ? s->a->loc : s->loc, "%s expects name patterns in quotes, such as \"car*\" or "
                      "\"car[1] car[2?]\"", k);
            return 0;
        }
        int mounts = k[0] == 'm', found = 0;
        for (int i = 0; !found && i < (mounts ? e->m->nmount : e->m->nbody); i++)
            found = mrb_name_match(v.s, mounts ? e->m->mount[i].name : e->m->body[i].name);
        for (int i = 0; !found && mounts && i < e->m->nlink; i++)
            found = mrb_name_match(v.s, e->m->link[i].name);
        if (!found) {
            mrb_error(e->d, s->a->loc, "\"%s\" matches no %s defined before this analysis (patterns use * and ?)",
                      v.s, mounts ? "mount or link" : "body");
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
        value v = mrbl_eval(e, s->a);
        if (!mrbl_want_hz(e, s->a, &v, k))
            return 0;
        if (!(v.x > 0)) {
            mrb_error(e->d, s->a->loc, "loss_frequency must be positive, got %g Hz", v.x);
            return 0;
        }
        a->loss_freq = v.x;
        return 1;
    }
    value v = mrbl_eval(e, s->a);                 /* end, step, rtol, atol */
    int is_time = !strcmp(k, "end") || !strcmp(k, "step");
    mrb_dim want = is_time ? mrb_dim_time : !strcmp(k, "atol") ? mrb_dim_length : mrb_dim_none;
    if (!mrbl_want_num(e, s->a, &v, want, k))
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
    int b = mrbl_find_body(e, s->b->s);
    if (b < 0) {
        mrbl_unknown_body(e, s->b->s, s->b->loc);
        return 0;
    }
    value v = mrbl_eval(e, s->a);
    double ax[3];
    if (!mrbl_want_vec(e, s->a, &v, 3, mrb_dim_none, "torque_roll", 0, ax))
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

void mrbl_do_analysis(ev *e, const mrb_node *blk)
{
    static const char *const kinds[] = {"static", "modal", "transient", "frequency", "random", "spectrum",
                                        "sensitivity", "optimize"};
    static const char *const later[] = {"harmonic"};
    if (!strcmp(blk->s, "statespace")) {
        mrb_error(e->d, blk->loc, "the state-space form is a command, not an analysis: run 'mrb statespace FILE'");
        return;
    }
    mrb_analysis a;
    memset(&a, 0, sizeof a);
    a.loc = blk->loc;
    a.kind = -1;
    a.resonances = 1;
    static const char *const si[MRB_NQ] = {"m", "m/s", "m/s^2", "rad", "rad/s", "rad/s^2", "N", "N*m"};
    for (int q = 0; q < MRB_NQ; q++) {
        a.uscale[q] = 1;
        snprintf(a.uname[q], sizeof a.uname[q], "%s", si[q]);
    }
    for (int i = 0; i < 8; i++)
        if (!strcmp(blk->s, kinds[i]))
            a.kind = i;
    if (a.kind < 0) {
        for (int i = 0; i < 1; i++)
            if (!strcmp(blk->s, later[i])) {
                mrb_error(e->d, blk->loc, "analysis '%s' is not available in this version of mrb "
                          "(available: static, modal, transient, frequency, random, spectrum, sensitivity, "
                          "optimize)", blk->s);
                return;
            }
        const char *hint = mrb_suggest(blk->s, kinds, 8);
        mrb_error(e->d, blk->loc, "unknown analysis '%s'%s%s%s (expected static, modal, transient, frequency, random, "
                  "spectrum, sensitivity or optimize)", blk->s,
                  hint ? " (did you mean '" : "", hint ? hint : "", hint ? "'?)" : "");
        return;
    }
    a.rtol = 1e-8;
    a.atol = 1e-12;
    a.method = MRB_TR_AUTO;
    a.tra_body = -1;
    int bad = 0;
    const char *const *names = setting_names[a.kind];
    size_t nn = 0;
    while (nn < 24 && names[nn])
        nn++;
    const mrb_node *given[24] = {0}, *spacing = NULL;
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
                      !strcmp(s->s, "point") || !strcmp(s->s, "input") || !strcmp(s->s, "correlation") ||
                      (a.kind == MRB_AN_OPTIMIZE && s->s[0] != 'm' && s->s[0] != 't' && s->s[0] != 'e');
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
        if (a.kind == MRB_AN_OPTIMIZE) {
            if (!mrbl_optimize_setting(e, &a, s))
                bad = 1;
            continue;
        }
        if (!s->a) {
            mrb_error(e->d, s->loc, "'%s' needs a value", s->s);
            bad = 1;
            continue;
        }
        if ((a.kind == MRB_AN_FREQUENCY || a.kind == MRB_AN_TRANSIENT) && !strcmp(s->s, "units")) {
            if (!output_units(e, &a, s))
                bad = 1;
            continue;
        }
        if (!strcmp(s->s, "loads")) {
            /* the loads and base motions applied: name patterns, or none */
            value v = s->a->kind == N_STRING ? mrbl_eval(e, s->a) : err_value;
            if (s->a->kind == N_ID && !strcmp(s->a->s, "none") && !s->a->ix)
                v = (value){.k = V_STRING, .s = "none"};
            if (v.k != V_STRING || s->b || s->op) {
                mrb_error(e->d, s->a->loc, "loads expects names of loads and base motions in quotes, such as "
                          "\"unbalance*\" or \"shock gravity_pull\", or 'none'");
                bad = 1;
            } else {
                a.loads = mrb_xstrdup(v.s);
                a.loads_loc = s->a->loc;
            }
            continue;
        }
        if (a.kind == MRB_AN_SENSITIVITY && !strcmp(s->s, "parameters")) {
            if (!sensitivity_parameters(e, &a, s))
                bad = 1;
            continue;
        }
        if (a.kind == MRB_AN_SPECTRUM && (!strcmp(s->s, "input") || !strcmp(s->s, "combine") ||
                                          !strcmp(s->s, "zeta"))) {
            if (!mrbl_spectrum_setting(e, &a, s))
                bad = 1;
            continue;
        }
        if (a.kind == MRB_AN_TRANSIENT && (!strcmp(s->s, "srs") || !strcmp(s->s, "srs_q") ||
                                           !strcmp(s->s, "srs_points") || !strcmp(s->s, "fragility"))) {
            if (!srs_setting(e, &a, s))
                bad = 1;
            continue;
        }
        if ((a.kind == MRB_AN_FREQUENCY || a.kind == MRB_AN_RANDOM) && !strcmp(s->s, "from")) {
            value v1 = mrbl_eval(e, s->a), v2 = s->op ? mrbl_eval(e, s->b) : err_value;
            if (!s->op) {
                mrb_error(e->d, s->loc, "write 'from F1 to F2'");
                bad = 1;
            } else if (!mrbl_want_hz(e, s->a, &v1, "from") || !mrbl_want_hz(e, s->b, &v2, "to"))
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
        if ((a.kind == MRB_AN_TRANSIENT && !strcmp(s->s, "window")) ||
            (a.kind == MRB_AN_FREQUENCY && !strcmp(s->s, "resonances"))) {
            int win = s->s[0] == 'w', on = on_off(e, s, win ? "on, the default: the direct method integrates only "
                                                  "the DOFs the response has reached" : "on: the sweep adds the "
                                                  "natural frequencies inside it");
            if (on < 0)
                bad = 1;
            else if (win)
                a.no_window = !on;
            else
                a.resonances = on;
            continue;
        }
        if (a.kind == MRB_AN_FREQUENCY && !strcmp(s->s, "at")) {
            /* a list of frequencies: a number or a tuple of them */
            value v = mrbl_eval(e, s->a);
            int nv = v.k == V_TUPLE ? v.n : 1;
            if (v.k == V_ERR) {
                bad = 1;
                continue;
            }
            a.list = mrb_xmalloc((size_t)nv * sizeof *a.list);
            for (int i = 0; i < nv && !bad; i++) {
                value x = v.k == V_TUPLE ? v.it[i] : v;
                if (x.k == V_NUM && x.free)
                    x.d = mrb_dim_hz;             /* a plain list in Hz */
                if (!mrbl_want_hz(e, s->a, &x, "at"))
                    bad = 1;
                else if (!(x.x > 0) || (i > 0 && !(x.x > a.list[i - 1]))) {
                    mrb_error(e->d, s->a->loc, "the frequencies of 'at' are above 0 Hz and increasing; number %d is "
                              "%g Hz", i + 1, x.x);
                    bad = 1;
                } else
                    a.list[i] = x.x;
            }
            a.nlist = bad ? 0 : nv;
            continue;
        }
        if (a.kind == MRB_AN_RANDOM && !strcmp(s->s, "input")) {
            if (!mrbl_random_input(e, &a, s))
                bad = 1;
            continue;
        }
        if (a.kind == MRB_AN_RANDOM && (!strcmp(s->s, "method") || !strcmp(s->s, "output"))) {
            const char *w = s->a->kind == N_ID && !s->a->ix ? s->a->s : "";
            if (s->s[0] == 'm' && (!strcmp(w, "direct") || !strcmp(w, "modal")))
                a.rmethod = w[0] == 'd' ? MRB_RANDOM_DIRECT : MRB_RANDOM_MODAL;
            else if (s->s[0] == 'o' && !strcmp(w, "mounts"))
                a.out_mounts = 1;
            else {
                mrb_error(e->d, s->a->loc, s->s[0] == 'm' ? "method expects 'direct' (the complex frequency response "
                          "of every DOF) or 'modal' (the modes in the band and a static residual)"
                          : "output expects mounts (their force and deflection PSDs)");
                bad = 1;
            }
            continue;
        }
        if (a.kind == MRB_AN_RANDOM && !strcmp(s->s, "correlation")) {
            if (!mrbl_random_correlation(e, &a, s))
                bad = 1;
            continue;
        }
        if (s->op == 2) {
            mrb_error(e->d, s->loc, "'%s (...) = ...' is the form of 'correlation' in analysis random", s->s);
            bad = 1;
            continue;
        }
        if ((a.kind == MRB_AN_FREQUENCY || a.kind == MRB_AN_RANDOM) && !strcmp(s->s, "points")) {
            value v = mrbl_eval(e, s->a);
            if (!mrbl_want_num(e, s->a, &v, mrb_dim_none, "points"))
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
        if (a.kind == MRB_AN_TRANSIENT || a.kind == MRB_AN_FREQUENCY || a.kind == MRB_AN_RANDOM ||
            a.kind == MRB_AN_SPECTRUM) {
            if (a.kind == MRB_AN_SPECTRUM && !strcmp(s->s, "output") &&
                !(s->a->kind == N_ID && !strcmp(s->a->s, "mounts"))) {
                mrb_error(e->d, s->a->loc, "output expects mounts (their peak forces and deflections)");
                bad = 1;
                continue;
            }
            if (!transient_setting(e, &a, s))
                bad = 1;
            continue;
        }
        if (!strcmp(s->s, "torque_roll")) {
            if (!modal_torque_roll(e, &a, s))
                bad = 1;
            continue;
        }
        if (!strcmp(s->s, "output")) {          /* modal: 'output vtk' */
            if (s->a && s->a->kind == N_ID && !s->a->ix && !strcmp(s->a->s, "vtk"))
                a.out_vtk = 1;
            else {
                mrb_error(e->d, s->a ? s->a->loc : s->loc, "output expects vtk (the mode shapes as a ParaView series)");
                bad = 1;
            }
            continue;
        }
        value v = mrbl_eval(e, s->a);
        if (a.kind == MRB_AN_STATIC) {
            if (!mrbl_want_num(e, s->a, &v, mrb_dim_time, "time"))
                bad = 1;
            else
                a.time = v.x;
        } else {
            if (!mrbl_want_num(e, s->a, &v, mrb_dim_none, "modes"))
                bad = 1;
            else if (v.x < 1 || v.x != floor(v.x) || v.x > 1e6) {
                mrb_error(e->d, s->a->loc, "modes must be a whole number of at least 1, got %g", v.x);
                bad = 1;
            } else
                a.nmodes = (int)v.x;
        }
    }
    if (a.kind == MRB_AN_FREQUENCY && !bad) {
        if (a.nlist && a.f_to) {
            mrb_error(e->d, blk->loc, "analysis frequency takes either a sweep, 'from F1 to F2', or a list, "
                      "'at (f1, f2, ...)', not both");
            bad = 1;
        } else if (a.nlist) {
            a.f_from = a.list[0];
            a.f_to = a.list[a.nlist - 1];
            a.npoints = a.nlist;
            a.resonances = 0;
        } else if (!a.f_to && !bad) {
            mrb_error(e->d, blk->loc, "analysis frequency needs 'from F1 to F2' (a sweep) or 'at (f1, f2, ...)' "
                      "(a list)");
            bad = 1;
        }
        if (!a.npoints)
            a.npoints = 200;
        if (a.logspace && !(a.f_from > 0) && !bad) {
            mrb_error(e->d, blk->loc, "a log sweep must start above 0 Hz");
            bad = 1;
        }
    }
    if (a.kind == MRB_AN_RANDOM && !bad) {
        if (!a.f_to || !(a.f_from > 0)) {
            mrb_error(e->d, blk->loc, "analysis random needs its band, 'from F1 to F2', F1 above 0 Hz");
            bad = 1;
        } else if (!a.nrin) {
            mrb_error(e->d, blk->loc, "analysis random needs an input: 'input z = psd((f1, S1), (f2, S2), ...)', "
                      "a base acceleration PSD along x, y or z, or 'input LOAD = psd(...)'");
            bad = 1;
        } else if (!mrbl_correlations_valid(&a)) {
            mrb_error(e->d, blk->loc, "the correlations of the inputs cannot all hold at once (their matrix is "
                      "not positive semidefinite): a covariance of real signals cannot be like that");
            bad = 1;
        }
        if (!a.npoints)
            a.npoints = 200;
        a.logspace = 1;
        a.resonances = 1;
    }
    if (a.kind == MRB_AN_SPECTRUM && !bad && !a.nrin) {
        mrb_error(e->d, blk->loc, "analysis spectrum needs an input: 'input z = spectrum((f1, A1), (f2, A2), ...)', "
                  "the design shock spectrum along x, y or z");
        bad = 1;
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
    if (a.kind == MRB_AN_OPTIMIZE && !bad && !mrbl_optimize_check(e, &a, blk))
        bad = 1;
    if (bad) {
        mrb_analysis_clear(&a);
        return;
    }
    mrb_model *m = e->m;
    a.ordinal = 1;
    for (int i = 0; i < m->nanalysis; i++)
        a.ordinal += m->analysis[i].kind == a.kind;
    m->analysis = mrbl_grow(m->analysis, m->nanalysis, &e->capan, sizeof *m->analysis);
    m->analysis[m->nanalysis++] = a;
}
