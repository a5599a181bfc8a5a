/* regress.c -- 'mrb regress': the reference files NAME.ref of a model
 * library read, each quantity they name computed through the library and
 * compared with its reference value within its tolerance, the differences
 * reported, and with MRB_REGRESS_UPDATE the reference values rewritten in
 * place (doc/regress.md has the format). */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "base/linalg.h"
#include "base/util.h"
#include "output/out.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- a reference file in memory ----------------------------------------------- */

typedef struct edit {          /* a word of a line that --update replaces */
    int off, len;
    char text[40];
} edit;

typedef struct refline {
    char *raw;                 /* as read, without its line break */
    int nedit;
    edit ed[3];
} refline;

typedef struct reffile {
    const char *where;         /* the path, for messages */
    char *dir;                 /* its folder: model paths are relative to it */
    char *stem;                /* NAME of NAME.ref: the model of a file without 'model' */
    refline *line;
    int nline;
    int bad;                   /* failures: the file is not rewritten */
    FILE *out;
    int flags;
    mrb_regress_stats *st;
    mrb_diag *d;
} reffile;

/* ---- one case: a model, its defines and what has been computed ---------------- */

typedef struct rows {          /* the transient's output rows */
    long n, k, cap;
    double *t, *q;
} rows;

#define MAXDEF 32

typedef struct kase {
    char *path;                /* resolved: the ref's folder joined */
    char *label;               /* the path and its defines, for messages */
    int line;                  /* of its 'model' line, 0 without one */
    int ndef;
    mrb_define def[MAXDEF];
    char *defval[MAXDEF];
    int nchecks;
    int loaded;                /* 1 ok, -1 failed */
    mrb_diag *d;
    mrb_model *m;
    mrb_system sys;
    int have_modal, have_static, have_transient, have_random, have_spectrum;   /* 1 ok, -1 failed */
    mrb_random_result rnd;
    mrb_spectrum_result spc;
    mrb_modal modal;
    double *q;
    rows tr;
} kase;

/* A line of the file being checked: its words (w[i] points into copy, at
 * the same offset as in the raw line) and where it stands. */
typedef struct lctx {
    reffile *rf;
    kase *c;
    int line;
    refline *L;
    const char *copy;
    char **w;
    int nw;
} lctx;

/* ---- reporting ----------------------------------------------------------------- */

static void fail(const lctx *x, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void fail(const lctx *x, const char *fmt, ...)
{
    x->rf->st->failures++;
    x->rf->bad = 1;
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fprintf(x->rf->out, "FAIL %s", x->rf->where);
    if (x->line)
        fprintf(x->rf->out, ":%d", x->line);
    if (x->c && x->c->path)
        fprintf(x->rf->out, ": %s", x->c->label ? x->c->label : x->c->path);
    fprintf(x->rf->out, ": %s\n", msg);
}

/* The key and its arguments: the words of the line but those in skip (a
 * bit mask of their indices: the reference values and the tolerance). */
static void quantity(const lctx *x, unsigned long long skip, char *q, size_t len)
{
    q[0] = 0;
    for (int i = 0; i < x->nw; i++)
        if (!(skip >> i & 1ull))
            snprintf(q + strlen(q), len - strlen(q), "%s%s", q[0] ? " " : "", x->w[i]);
}

/* One check: counted, and printed when it differs (or always with
 * MRB_REGRESS_ALL).  err is "relative error 1e-3, tolerance 1e-9" or such. */
static void report(const lctx *x, int ok, const char *what, const char *ref, const char *val, const char *err)
{
    mrb_regress_stats *st = x->rf->st;
    st->checks++;
    if (!ok)
        st->differences++;
    if (ok && !(x->rf->flags & MRB_REGRESS_ALL))
        return;
    fprintf(x->rf->out, "%s %s:%d: %s: %s: reference %s, value %s, %s\n", ok ? "ok  " : "DIFF", x->rf->where, x->line,
            x->c->label, what, ref, val, err);
}

/* %.12g, with -0 as 0 */
static void fmt(char *s, size_t len, double v)
{
    snprintf(s, len, "%.12g", mrb_nz(v));
}

/* --update: word i of the line becomes v (unchanged when it reads as v). */
static void put(const lctx *x, int i, double v)
{
    char text[40];
    fmt(text, sizeof text, v);
    if (!isfinite(v) || strtod(x->w[i], NULL) == strtod(text, NULL) || x->L->nedit == 3)
        return;
    edit *e = &x->L->ed[x->L->nedit++];
    e->off = (int)(x->w[i] - x->copy);
    e->len = (int)strlen(x->w[i]);
    strcpy(e->text, text);
}

/* |got - want| <= tol |want|, or |got| <= tol for want = 0; the reference
 * value is word iref of the line, which --update rewrites (a 0 that holds
 * stays 0: it states an exact zero). */
static void compare(const lctx *x, unsigned long long skip, int iref, double got, double want, double tol)
{
    char what[512], ref[40], val[40], err[120];
    double e = want != 0 ? fabs(got - want) / fabs(want) : fabs(got);
    int ok = isfinite(got) && e <= tol;
    quantity(x, skip, what, sizeof what);
    fmt(ref, sizeof ref, want);
    fmt(val, sizeof val, got);
    snprintf(err, sizeof err, "%s error %.3g, tolerance %g", want != 0 ? "relative" : "absolute", e, tol);
    report(x, ok, what, ref, val, err);
    if ((x->rf->flags & MRB_REGRESS_UPDATE) && !(want == 0 && ok))
        put(x, iref, got);
}

/* ---- computing what the checks need -------------------------------------------- */

static int keep_row(void *user, double t, const double *q, const double *v, const double *a)
{
    (void)v;
    (void)a;
    rows *r = user;
    if (r->k == r->cap) {
        r->cap = r->cap ? 2 * r->cap : 1024;
        r->t = mrb_xrealloc(r->t, (size_t)r->cap * sizeof *r->t);
        r->q = mrb_xrealloc(r->q, (size_t)(r->cap * r->n) * sizeof *r->q);
    }
    r->t[r->k] = t;
    memcpy(r->q + r->k * r->n, q, (size_t)r->n * sizeof *q);
    r->k++;
    return 0;
}

static const mrb_analysis *first(const mrb_model *m, int kind)
{
    for (int i = 0; i < m->nanalysis; i++)
        if (m->analysis[i].kind == kind)
            return &m->analysis[i];
    return NULL;
}

/* s, quoted for a shell when it needs it */
static void shell_word(mrb_buf *b, const char *s)
{
    if (s[strspn(s, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.,=/+-:")] == 0) {
        mrb_buf_add(b, s);
        return;
    }
    mrb_buf_add(b, "'");
    for (; *s; s++)
        mrb_buf_add(b, *s == '\'' ? "'\\''" : (char[]){*s, 0});
    mrb_buf_add(b, "'");
}

static int load(const lctx *x)
{
    kase *c = x->c;
    if (c->loaded)
        return c->loaded > 0;
    c->d = mrb_diag_new_like(x->rf->d);
    c->m = mrb_parse_file(c->path, c->def, c->ndef, c->d);
    c->loaded = -1;
    lctx at = *x;
    at.line = c->line;
    if (!c->m)
        fail(&at, "the model does not parse");
    else if (mrb_assemble(c->m, &c->sys, c->d))
        fail(&at, "the model does not assemble");
    else
        c->loaded = 1;
    for (int i = 0; i < c->ndef && c->loaded > 0; i++)
        if (!c->def[i].used) {
            fail(&at, "'define %s' names no 'let' of the model", c->def[i].name);
            c->loaded = -1;
        }
    return c->loaded > 0;
}

static int need_modal(const lctx *x)
{
    kase *c = x->c;
    if (!c->have_modal) {
        c->have_modal = mrb_modal_solve(&c->sys, 0, &c->modal, c->d) == 0 ? 1 : -1;
        if (c->have_modal < 0)
            fail(x, "the modal analysis fails");
    }
    return c->have_modal > 0;
}

static int need_static(const lctx *x)
{
    kase *c = x->c;
    if (!c->have_static) {
        const mrb_analysis *a = first(c->m, MRB_AN_STATIC);
        mrb_model v;                          /* the loads that analysis applies */
        c->q = mrb_xcalloc((size_t)c->sys.nfull, sizeof *c->q);
        c->have_static = mrb_static(mrb_model_case(c->m, a, &v), &c->sys, a ? a->time : 0, c->q, c->d) == 0 ? 1 : -1;
        mrb_model_case_free(&v);
        if (c->have_static < 0)
            fail(x, "the static analysis fails");
    }
    return c->have_static > 0;
}

static int need_transient(const lctx *x)
{
    kase *c = x->c;
    if (!c->have_transient) {
        const mrb_analysis *a = first(c->m, MRB_AN_TRANSIENT);
        mrb_transient_stats st;
        mrb_model v;
        c->have_transient = -1;
        c->tr.n = c->sys.nfull;
        if (!a)
            fail(x, "the model has no 'analysis transient'");
        else if (mrb_transient_direct(mrb_model_case(c->m, a, &v), &c->sys, a, keep_row, &c->tr, &st, c->d))
            fail(x, "the transient fails");
        else
            c->have_transient = 1;
        if (a)
            mrb_model_case_free(&v);
    }
    return c->have_transient > 0;
}

/* The result of the first random (kind MRB_AN_RANDOM) or spectrum analysis. */
static int need_combined(const lctx *x, int kind)
{
    kase *c = x->c;
    int *have = kind == MRB_AN_RANDOM ? &c->have_random : &c->have_spectrum;
    const char *name = kind == MRB_AN_RANDOM ? "random" : "spectrum";
    if (!*have) {
        const mrb_analysis *a = first(c->m, kind);
        *have = -1;
        if (!a)
            fail(x, "the model has no 'analysis %s'", name);
        else if (kind == MRB_AN_RANDOM ? mrb_random(c->m, &c->sys, a, &c->rnd, c->d)
                                       : mrb_spectrum(c->m, &c->sys, a, &c->spc, c->d))
            fail(x, "the %s analysis fails", name);
        else
            *have = 1;
    }
    return *have > 0;
}

/* The maximax SRS at hz of the base acceleration along axis j of the first
 * transient with 'srs', sampled at its output step; -1 without one. */
static double base_srs(const lctx *x, int j, double hz)
{
    const mrb_model *m = x->c->m;
    const mrb_analysis *a = NULL;
    for (int i = 0; i < m->nanalysis && !a; i++)
        if (m->analysis[i].kind == MRB_AN_TRANSIENT && m->analysis[i].srs_to > 0)
            a = &m->analysis[i];
    if (!a) {
        fail(x, "no 'analysis transient' has 'srs'");
        return -1;
    }
    mrb_model v;
    const mrb_model *vm = mrb_model_case(m, a, &v);
    long n = (long)floor(a->t_end / a->dt + 0.5) + 1;
    double *s = mrb_xcalloc((size_t)n, sizeof *s), out[5];
    for (long i = 0; i < n; i++)
        for (int k = 0; k < vm->nbase; k++)
            s[i] += vm->base_term[k].amp[j] * mrb_tfunc_eval(&vm->base_term[k].f, (double)i * a->dt);
    mrb_srs(s, n, 1, a->dt, n, a->srs_q > 0 ? a->srs_q : 10, &hz, 1, out);
    free(s);
    mrb_model_case_free(&v);
    return out[0];
}

static void finish(kase *c, reffile *rf)
{
    if (c->path && !c->nchecks) {
        lctx x = {.rf = rf, .c = c, .line = c->line};
        fail(&x, "this model has no check");
    }
    if (c->have_modal > 0)
        mrb_modal_free(&c->modal);
    if (c->have_random > 0)
        mrb_random_free(&c->rnd);
    if (c->have_spectrum > 0)
        mrb_spectrum_free(&c->spc);
    free(c->q);
    free(c->tr.t);
    free(c->tr.q);
    mrb_system_free(&c->sys);
    mrb_model_free(&c->m);
    mrb_diag_free(&c->d);
    for (int i = 0; i < c->ndef; i++)
        free(c->defval[i]);
    free(c->path);
    free(c->label);
    memset(c, 0, sizeof *c);
}

/* dir/name, or name in the current folder */
static char *in_dir(const char *dir, const char *name)
{
    return strcmp(dir, ".") ? mrb_path_join(dir, name) : mrb_xstrdup(name);
}

/* Start a case of the model at path (relative to the file's folder). */
static void start(kase *c, reffile *rf, const char *path, int line)
{
    finish(c, rf);
    c->path = path[0] == '/' ? mrb_xstrdup(path) : in_dir(rf->dir, path);
    c->line = line;
    rf->st->models++;
}

/* The model's name in messages: its path, and its defines as -D options. */
static void name_case(kase *c)
{
    mrb_buf b = {0};
    mrb_buf_add(&b, c->path);
    for (int i = 0; i < c->ndef; i++) {
        size_t n = strlen(c->def[i].name) + strlen(c->def[i].value) + 2;
        char *o = mrb_xmalloc(n);
        snprintf(o, n, "%s=%s", c->def[i].name, c->def[i].value);
        mrb_buf_add(&b, " -D ");
        shell_word(&b, o);
        free(o);
    }
    c->label = mrb_xstrdup(b.s);
    mrb_buf_free(&b);
}

/* ---- the checks ------------------------------------------------------------------ */

/* The DOF of BODY and NAME, or -1 with a FAIL line. */
static long body_dof(const lctx *x, const char *body, const char *dof)
{
    int k = -1;
    for (int i = 0; i < 6; i++)
        if (!strcmp(dof, mrb_dof_names[i]))
            k = i;
    for (int b = 0; k >= 0 && b < x->c->m->nbody; b++)
        if (!strcmp(x->c->m->body[b].name, body))
            return 6L * b + k;
    fail(x, "no DOF %s.%s in the model", body, dof);
    return -1;
}

static int closest_mode(const mrb_modal *r, double hz)
{
    int best = 0;
    for (int k = 1; k < r->nmodes; k++)
        if (fabs(r->freq[k] - hz) < fabs(r->freq[best] - hz))
            best = k;
    return best;
}

static int num(const char *s, double *v)
{
    char *end;
    *v = strtod(s, &end);
    return end != s && *end == 0;
}

/* The column of label in a result's labels, or -1 with a FAIL line. */
static int column(const lctx *x, char *const *label, int ncol, const char *lab, const char *analysis)
{
    for (int i = 0; i < ncol; i++)
        if (!strcmp(label[i], lab))
            return i;
    fail(x, "the %s analysis has no output '%s'", analysis, lab);
    return -1;
}

static void check_energy(const lctx *x, const double *v)
{
    kase *c = x->c;
    char **w = x->w;
    int mode = closest_mode(&c->modal, v[0]);
    double sum = 0;
    for (int i = 3; i < x->nw; i++) {
        char *dot = strrchr(w[i], '.');
        long dof = -1;
        if (!dot) {
            fail(x, "energy names DOFs as BODY.x ... BODY.gamma");
            return;
        }
        *dot = 0;
        dof = body_dof(x, w[i], dot + 1);
        *dot = '.';
        if (dof < 0)
            return;
        sum += c->modal.energy[(size_t)mode * (size_t)c->modal.n + (size_t)dof];
    }
    char what[512], ref[60], val[60], err[120];
    quantity(x, 1u << 2, what, sizeof what);
    snprintf(ref, sizeof ref, "at least %.12g %%", v[1]);
    snprintf(val, sizeof val, "%.12g %% in mode %d (%.6g Hz)", sum, mode + 1, c->modal.freq[mode]);
    snprintf(err, sizeof err, "a lower bound");
    report(x, sum >= v[1], what, ref, val, err);
    if ((x->rf->flags & MRB_REGRESS_UPDATE) && sum < v[1])
        put(x, 2, floor(sum * 1000) / 1000);  /* a bound below the share */
}

static void check_tra(const lctx *x, const double *v)
{
    const mrb_model *m = x->c->m;
    const mrb_analysis *a = NULL;
    for (int i = 0; i < m->nanalysis && !a; i++)
        if (m->analysis[i].kind == MRB_AN_MODAL && m->analysis[i].tra_body >= 0 &&
            !strcmp(m->body[m->analysis[i].tra_body].name, x->w[1]))
            a = &m->analysis[i];
    if (!a) {
        fail(x, "no modal analysis has 'torque_roll' for %s", x->w[1]);
        return;
    }
    double tra[3], cr[3];
    mrb_torque_roll_axis(&m->body[a->tra_body], a->tra_axis, tra);
    mrb_cross(tra, v, cr);               /* the angle, accurate when small */
    double ang = atan2(sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]), tra[0] * v[0] + tra[1] * v[1] + tra[2] * v[2]);
    char what[512], ref[140], val[140], err[120];
    quantity(x, 0x3cu, what, sizeof what);
    snprintf(ref, sizeof ref, "(%.12g, %.12g, %.12g)", v[0], v[1], v[2]);
    snprintf(val, sizeof val, "(%.12g, %.12g, %.12g)", mrb_nz(tra[0]), mrb_nz(tra[1]), mrb_nz(tra[2]));
    snprintf(err, sizeof err, "angle %.3g rad, tolerance %g", ang, v[3]);
    report(x, isfinite(ang) && ang <= v[3], what, ref, val, err);
    if ((x->rf->flags & MRB_REGRESS_UPDATE) && !(ang <= v[3]))
        for (int i = 0; i < 3; i++)
            put(x, 2 + i, tra[i]);
}

static void check_roll(const lctx *x, const double *v)
{
    const mrb_model *m = x->c->m;
    const mrb_analysis *a = NULL;
    for (int i = 0; i < m->nanalysis && !a; i++)
        if (m->analysis[i].kind == MRB_AN_MODAL && m->analysis[i].tra_body >= 0)
            a = &m->analysis[i];
    if (!a) {
        fail(x, "no modal analysis has 'torque_roll'");
        return;
    }
    if (!need_modal(x))
        return;
    double tra[3];
    mrb_torque_roll_axis(&m->body[a->tra_body], a->tra_axis, tra);
    int mode = closest_mode(&x->c->modal, v[0]);
    compare(x, 0xcu, 2, mrb_mode_axis_angle(&x->c->modal, mode, a->tra_body, tra) * 180 / M_PI, v[1], v[2]);
}

static void check_at(const lctx *x, const double *v)
{
    long dof = body_dof(x, x->w[2], x->w[3]);
    if (dof < 0 || !need_transient(x))
        return;
    const rows *tr = &x->c->tr;
    long row = -1;
    for (long i = 0; i < tr->k; i++)
        if (fabs(tr->t[i] - v[0]) <= 1e-9 * (1 + fabs(v[0])))
            row = i;
    if (row < 0) {
        fail(x, "the transient has no output row at %s s", x->w[1]);
        return;
    }
    compare(x, 0x30u, 4, tr->q[row * tr->n + dof], v[1], v[2]);
}

static void check_static_peak(const lctx *x, const double *v)
{
    long dof = body_dof(x, x->w[1], x->w[2]);
    if (dof < 0)
        return;
    if (x->w[0][0] == 's') {
        if (need_static(x))
            compare(x, 0x18u, 3, x->c->q[dof], v[0], v[1]);
        return;
    }
    if (!need_transient(x))
        return;
    const rows *tr = &x->c->tr;
    double peak = 0;
    for (long i = 0; i < tr->k; i++)
        peak = fmax(peak, fabs(tr->q[i * tr->n + dof]));
    compare(x, 0x18u, 3, peak, v[0], v[1]);
}

/* A check line of the current case; 0 when it cannot be read. */
static int check_line(const lctx *x)
{
    kase *c = x->c;
    char **w = x->w;
    const char *k = w[0];
    int nw = x->nw;
    double v[4] = {0, 0, 0, 0};      /* set by num() for the words of each kind */
    int known = (!strcmp(k, "mode") && nw == 3 && num(w[1], v) && num(w[2], v + 1)) ||
                (!strcmp(k, "zero") && nw == 2 && num(w[1], v)) ||
                (!strcmp(k, "energy") && nw >= 4 && num(w[1], v) && num(w[2], v + 1)) ||
                ((!strcmp(k, "static") || !strcmp(k, "peak")) && nw == 5 && num(w[3], v) && num(w[4], v + 1)) ||
                (!strcmp(k, "at") && nw == 6 && num(w[1], v) && num(w[4], v + 1) && num(w[5], v + 2)) ||
                (!strcmp(k, "tra") && nw == 6 && num(w[2], v) && num(w[3], v + 1) && num(w[4], v + 2) &&
                 num(w[5], v + 3)) ||
                (!strcmp(k, "roll") && nw == 4 && num(w[1], v) && num(w[2], v + 1) && num(w[3], v + 2)) ||
                (!strcmp(k, "random") && nw >= 4 && num(w[nw - 2], v) && num(w[nw - 1], v + 1)) ||
                (!strcmp(k, "spectrum") && nw == 4 && num(w[2], v) && num(w[3], v + 1)) ||
                (!strcmp(k, "srs") && nw == 5 && num(w[2], v) && num(w[3], v + 1) && num(w[4], v + 2));
    if (!known)
        return 0;
    c->nchecks++;
    if (!load(x))
        return 1;
    if (!strcmp(k, "mode")) {
        if (need_modal(x))
            compare(x, 1u << 2, 1, c->modal.freq[closest_mode(&c->modal, v[0])], v[0], v[1]);
    } else if (!strcmp(k, "zero")) {
        if (!need_modal(x))
            return 1;
        char what[16], ref[40], val[40];
        quantity(x, 1u << 1, what, sizeof what);
        fmt(ref, sizeof ref, v[0]);
        snprintf(val, sizeof val, "%d", c->modal.nrigid);
        report(x, c->modal.nrigid == v[0], what, ref, val, "exact");
        if (x->rf->flags & MRB_REGRESS_UPDATE)
            put(x, 1, c->modal.nrigid);
    } else if (!strcmp(k, "energy")) {
        if (need_modal(x))
            check_energy(x, v);
    } else if (!strcmp(k, "static") || !strcmp(k, "peak")) {
        check_static_peak(x, v);
    } else if (!strcmp(k, "at")) {
        check_at(x, v);
    } else if (!strcmp(k, "tra")) {
        check_tra(x, v);
    } else if (!strcmp(k, "roll")) {
        check_roll(x, v);
    } else if (!strcmp(k, "random")) {
        char lab[256] = "";
        for (int i = 1; i < nw - 2; i++)
            snprintf(lab + strlen(lab), sizeof lab - strlen(lab), "%s%s", i > 1 ? " " : "", w[i]);
        int col;
        if (need_combined(x, MRB_AN_RANDOM) && (col = column(x, c->rnd.label, c->rnd.ncol, lab, "random")) >= 0)
            compare(x, 3ull << (nw - 2), nw - 2, c->rnd.rms[col], v[0], v[1]);
    } else if (!strcmp(k, "spectrum")) {
        int col;
        if (need_combined(x, MRB_AN_SPECTRUM) && (col = column(x, c->spc.label, c->spc.ncol, w[1], "spectrum")) >= 0)
            compare(x, 0xcu, 2, c->spc.peak[col], v[0], v[1]);
    } else {                                 /* srs */
        int j = !strcmp(w[1], "base.x''") ? 0 : !strcmp(w[1], "base.y''") ? 1 : !strcmp(w[1], "base.z''") ? 2 : -1;
        if (j < 0) {
            fail(x, "srs checks the base's acceleration: base.x'', base.y'' or base.z''");
            return 1;
        }
        double got = base_srs(x, j, v[0]);
        if (got >= 0)
            compare(x, 0x18u, 3, got, v[1], v[2]);
    }
    return 1;
}

/* 'define NAME VALUE': VALUE is the rest of the line after NAME. */
static void define(const lctx *x, const char *rest)
{
    kase *c = x->c;
    if (x->nw < 3 || c->ndef == MAXDEF || c->nchecks) {
        fail(x, "write 'define NAME VALUE' after 'model', before the checks (at most %d)", MAXDEF);
        return;
    }
    char *s = mrb_xstrdup(rest + strspn(rest, " \t"));
    c->defval[c->ndef] = s;
    c->def[c->ndef].name = s;
    char *sp = s + strcspn(s, " \t");
    *sp++ = 0;
    c->def[c->ndef].value = sp + strspn(sp, " \t");
    c->ndef++;
}

/* ---- a file ---------------------------------------------------------------------- */

static int read_lines(reffile *rf, FILE *f)
{
    char *buf = NULL;
    size_t cap = 0;
    ssize_t n;
    while ((n = getline(&buf, &cap, f)) >= 0) {
        while (n && (buf[n - 1] == '\n'))
            buf[--n] = 0;
        rf->line = mrb_xrealloc(rf->line, (size_t)(rf->nline + 1) * sizeof *rf->line);
        rf->line[rf->nline++] = (refline){.raw = mrb_xstrdup(buf)};
    }
    free(buf);
    return ferror(f) ? -1 : 0;
}

/* Write the lines back with their edits, through a temporary file. */
static int rewrite(reffile *rf, const char *path)
{
    int nedit = 0;
    for (int i = 0; i < rf->nline; i++)
        nedit += rf->line[i].nedit;
    if (!nedit)
        return 0;
    mrb_out o;
    if (mrb_out_open(&o, path, rf->d))
        return MRB_EOUTPUT;
    for (int i = 0; i < rf->nline; i++) {
        refline *L = &rf->line[i];
        int at = 0;
        for (int e = 0; e < L->nedit; e++) {     /* in the order of the words */
            int best = e;
            for (int j = e + 1; j < L->nedit; j++)
                if (L->ed[j].off < L->ed[best].off)
                    best = j;
            edit t = L->ed[e];
            L->ed[e] = L->ed[best];
            L->ed[best] = t;
            fprintf(o.f, "%.*s%s", L->ed[e].off - at, L->raw + at, L->ed[e].text);
            at = L->ed[e].off + L->ed[e].len;
        }
        fprintf(o.f, "%s\n", L->raw + at);
    }
    if (mrb_out_commit(&o, rf->d))
        return MRB_EOUTPUT;
    rf->st->updated++;
    rf->st->values += nedit;
    if (!(rf->flags & MRB_REGRESS_QUIET))
        fprintf(rf->out, "updated %s: %d reference value%s\n", path, nedit, nedit == 1 ? "" : "s");
    return 0;
}

int mrb_regress_file(FILE *out, const char *path, int flags, mrb_regress_stats *st, mrb_diag *d)
{
    mrb_regress_stats before = *st;
    reffile rf = {.where = path, .out = out, .flags = flags, .st = st, .d = d};
    const char *slash = strrchr(path, '/');
    rf.dir = slash ? mrb_xstrndup(path, slash == path ? 1 : (size_t)(slash - path)) : mrb_xstrdup(".");
    const char *base = slash ? slash + 1 : path;
    size_t lb = strlen(base);
    rf.stem = mrb_xstrndup(base, lb > 4 && !strcmp(base + lb - 4, ".ref") ? lb - 4 : lb);
    st->files++;
    lctx x = {.rf = &rf};
    FILE *f = fopen(path, "r");
    if (!f || read_lines(&rf, f)) {
        fail(&x, "cannot read the reference file: %s", strerror(errno));
        if (f)
            fclose(f);
    } else {
        fclose(f);
        kase c;
        memset(&c, 0, sizeof c);
        x.c = &c;
        for (int i = 0; i < rf.nline; i++) {
            x.line = i + 1;
            x.L = &rf.line[i];
            char *buf = mrb_xstrdup(x.L->raw);
            char *hash = strchr(buf, '#');
            if (hash)
                *hash = 0;
            for (char *e = buf + strlen(buf); e > buf && isspace((unsigned char)e[-1]);)
                *--e = 0;
            char *copy = mrb_xstrdup(buf), *w[64], *save = NULL;
            int nw = 0;
            for (char *t = strtok_r(copy, " \t\r", &save); t && nw < 64; t = strtok_r(NULL, " \t\r", &save))
                w[nw++] = t;
            x.copy = copy;
            x.w = w;
            x.nw = nw;
            const char *rest = buf + strspn(buf, " \t");
            rest += strcspn(rest, " \t");             /* the text after the keyword */
            if (!nw)
                ;
            else if (!strcmp(w[0], "model")) {
                if (nw != 2) {
                    finish(&c, &rf);
                    fail(&x, "write 'model PATH'");
                } else
                    start(&c, &rf, w[1], x.line);
            } else {
                if (!c.path) {                          /* the model of the same name beside it */
                    char *p = mrb_xmalloc(strlen(rf.stem) + 5);
                    sprintf(p, "%s.mrb", rf.stem);
                    start(&c, &rf, p, 0);
                    free(p);
                }
                if (!strcmp(w[0], "define"))
                    define(&x, rest);
                else {
                    if (!c.label)
                        name_case(&c);
                    if (!check_line(&x))
                        fail(&x, "cannot read this line (a '%s' with %d words; doc/regress.md has the format)", w[0],
                             nw);
                }
            }
            free(copy);
            free(buf);
        }
        if (!c.path) {
            x.line = 0;
            fail(&x, "the reference file names no model and no check");
        }
        finish(&c, &rf);
    }
    int rc = 0;
    if ((flags & MRB_REGRESS_UPDATE) && rf.bad && rf.nline)
        fprintf(out, "FAIL %s: not updated: it has failures\n", path);
    else if ((flags & MRB_REGRESS_UPDATE) && rewrite(&rf, path))
        rc = MRB_EOUTPUT;
    if (!rc && (st->failures > before.failures ||
                (!(flags & MRB_REGRESS_UPDATE) && st->differences > before.differences)))
        rc = 1;
    for (int i = 0; i < rf.nline; i++)
        free(rf.line[i].raw);
    free(rf.line);
    free(rf.dir);
    free(rf.stem);
    return rc;
}

/* ---- a folder -------------------------------------------------------------------- */

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int ends(const char *s, const char *ext)
{
    size_t l = strlen(s), le = strlen(ext);
    return l > le && !strcmp(s + l - le, ext);
}

int mrb_regress_dir(FILE *out, const char *dir, int flags, mrb_regress_stats *st, mrb_diag *d)
{
    DIR *dd = opendir(dir);
    if (!dd) {
        mrb_error(d, mrb_noloc, "cannot read the folder '%s': %s", dir, strerror(errno));
        st->failures++;
        return 1;
    }
    char *top = mrb_xstrdup(dir);
    for (size_t l = strlen(top); l > 1 && top[l - 1] == '/';)
        top[--l] = 0;
    char **name = NULL;
    int n = 0;
    for (struct dirent *e; (e = readdir(dd));) {
        if (e->d_name[0] == '.' || !(ends(e->d_name, ".mrb") || ends(e->d_name, ".ref")))
            continue;
        char *p = in_dir(top, e->d_name);
        struct stat sb;
        if (stat(p, &sb) == 0 && S_ISREG(sb.st_mode)) {
            name = mrb_xrealloc(name, (size_t)(n + 1) * sizeof *name);
            name[n++] = mrb_xstrdup(e->d_name);
        }
        free(p);
    }
    closedir(dd);
    if (n)
        qsort(name, (size_t)n, sizeof *name, by_name);
    int rc = 0, nref = 0;
    for (int i = 0; i < n; i++) {
        size_t l = strlen(name[i]);
        int has = 0;
        for (int j = 0; j < n && ends(name[i], ".mrb") && !has; j++)
            has = strlen(name[j]) == l && !strncmp(name[i], name[j], l - 4) && ends(name[j], ".ref");
        if (ends(name[i], ".mrb") && !has) {
            char *p = in_dir(top, name[i]);
            if (!(flags & MRB_REGRESS_QUIET))
                fprintf(out, "no reference: %s (no %.*s.ref beside it)\n", p, (int)(l - 4), name[i]);
            free(p);
            st->missing++;
        }
    }
    for (int i = 0; i < n; i++) {
        if (ends(name[i], ".ref") && !mrb_was_interrupted()) {
            char *p = in_dir(top, name[i]);
            int r = mrb_regress_file(out, p, flags, st, d);
            if (r == MRB_EOUTPUT || (r && !rc))
                rc = r;
            nref++;
            free(p);
        }
        free(name[i]);
    }
    free(name);
    if (!nref) {
        fprintf(out, "FAIL %s: no reference file (NAME.ref beside NAME.mrb) to compare with\n", top);
        st->failures++;
        rc = rc ? rc : 1;
    }
    free(top);
    return rc;
}

void mrb_regress_summary(FILE *out, const mrb_regress_stats *st)
{
    fprintf(out, "regress: %d model%s, %d quantit%s checked, %d difference%s, %d failure%s", st->models,
            st->models == 1 ? "" : "s", st->checks, st->checks == 1 ? "y" : "ies", st->differences,
            st->differences == 1 ? "" : "s", st->failures, st->failures == 1 ? "" : "s");
    if (st->missing)
        fprintf(out, ", %d model%s without a reference", st->missing, st->missing == 1 ? "" : "s");
    if (st->updated)
        fprintf(out, "; %d value%s rewritten in %d file%s", st->values, st->values == 1 ? "" : "s", st->updated,
                st->updated == 1 ? "" : "s");
    fputc('\n', out);
}
