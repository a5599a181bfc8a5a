/* test_models.c -- the model library as a regression suite: every model in
 * models/ is run through the library and compared with the independent
 * reference values of its tests/models/NAME.ref.
 *
 * A .ref file is a list of lines; '#' starts a comment, blank lines are
 * ignored, words are separated by blanks.  (tests/models/README.md has the
 * same table, with where the values come from.)
 *
 *   model PATH                 start a case: the model file, relative to the
 *                              top of the source tree; a file may hold several
 *   define NAME VALUE          a -D override of 'let NAME' for this case (VALUE
 *                              is the rest of the line, an expression)
 *   mode HZ TOL                a natural frequency: the mode closest to HZ
 *   zero N                     exactly N zero-frequency (rigid-body) modes
 *   energy HZ PCT DOF...       the mode closest to HZ has at least PCT % of its
 *                              kinetic energy in the DOFs named (BODY.z ...)
 *   static BODY DOF VALUE TOL  the static displacement (m or rad) of the first
 *                              'analysis static' (at its time; t = 0 without one)
 *   peak BODY DOF VALUE TOL    the largest |q| over the output rows of the first
 *                              'analysis transient'
 *   at T BODY DOF VALUE TOL    q at the output row at time T of that transient
 *   tra BODY EX EY EZ TOL      the torque-roll axis of the modal analysis'
 *                              'torque_roll BODY = e': the angle (rad) between
 *                              mrb's direction and (EX, EY, EZ) is at most TOL
 *   roll HZ DEG TOL            the angle (deg) between the body's rotation axis
 *                              in the mode closest to HZ and the torque-roll axis
 *   random LABEL VALUE TOL     the RMS of output LABEL ("b.z''", "top.z relative",
 *                              "m.FR": its words) of the first 'analysis random'
 *   spectrum LABEL VALUE TOL   the combined peak of output LABEL of the first
 *                              'analysis spectrum'
 *   srs base.AXIS'' HZ VALUE TOL  the maximax shock response spectrum at HZ of the
 *                              base acceleration of the first transient with 'srs'
 *                              (its loads, sampled at its step, its Q)
 *
 * DOF is x, y, z, alpha, beta or gamma.  A check passes when
 * |got - want| <= TOL |want|, or |got| <= TOL when want is 0 (TOL is then
 * absolute, in SI units); 'zero' is exact and 'energy' a lower bound.  Each
 * check prints one line: PASS or FAIL, where, what, the value, the
 * reference, the error and the tolerance.  The runner fails a model of
 * models/ without a .ref, a .ref with an unknown line, and a case with no
 * check.
 *
 * Usage: test_models [FILE.ref ...]; without arguments every .ref file of
 * $top_srcdir/tests/models, after checking that every .mrb file of
 * $top_srcdir/models has one. */
#include "config.h"
#include "mrb.h"
#include "check.h"
#include "base/linalg.h"

#include <ctype.h>
#include <dirent.h>
#include <stdlib.h>
#include <string.h>

static const char *top = ".";

/* one check's line, counted */
static void report(int ok, const char *where, int line, const char *what, double got, double want, double err,
                   double tol)
{
    if (ok)
        check_pass++;
    else
        check_fail++;
    printf("%s %s:%d: %-36s %18.12g ref %18.12g err %9.3g tol %g\n", ok ? "PASS" : "FAIL", where, line, what, got,
           want, err, tol);
}

static void fail(const char *where, int line, const char *msg)
{
    check_fail++;
    if (line)
        printf("FAIL %s:%d: %s\n", where, line, msg);
    else
        printf("FAIL %s: %s\n", where, msg);
}

/* |got - want| <= tol |want|, or |got| <= tol for want = 0 */
static void compare(const char *where, int line, const char *what, double got, double want, double tol)
{
    double err = want != 0 ? fabs(got - want) / fabs(want) : fabs(got);
    report(isfinite(got) && err <= tol, where, line, what, got, want, err, tol);
}

/* ---- one case: a model, its defines and what has been computed ---------------- */

typedef struct rows {          /* the transient's output rows */
    long n, k, cap;
    double *t, *q;
} rows;

typedef struct kase {
    char *path;
    int line;                  /* of its 'model' line */
    int ndef;
    mrb_define def[32];
    char *defval[32];
    int nchecks;
    /* computed when first needed */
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

static int keep_row(void *user, double t, const double *q, const double *v, const double *a)
{
    (void)v;
    (void)a;
    rows *r = user;
    if (r->k == r->cap) {
        r->cap = r->cap ? 2 * r->cap : 1024;
        r->t = realloc(r->t, (size_t)r->cap * sizeof *r->t);
        r->q = realloc(r->q, (size_t)(r->cap * r->n) * sizeof *r->q);
        if (!r->t || !r->q)
            return 1;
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

static int load(kase *c, const char *where)
{
    if (c->loaded)
        return c->loaded > 0;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", top, c->path);
    c->d = mrb_diag_new(stdout);
    c->m = mrb_parse_file(path, c->def, c->ndef, c->d);
    c->loaded = -1;
    if (!c->m)
        fail(where, c->line, "the model does not parse");
    else if (mrb_assemble(c->m, &c->sys, c->d))
        fail(where, c->line, "the model does not assemble");
    else
        c->loaded = 1;
    for (int i = 0; i < c->ndef && c->loaded > 0; i++)
        if (!c->def[i].used) {
            fail(where, c->line, "a define names no 'let' of the model");
            c->loaded = -1;
        }
    return c->loaded > 0;
}

static int need_modal(kase *c, const char *where, int line)
{
    if (!c->have_modal) {
        c->have_modal = mrb_modal_solve(&c->sys, 0, &c->modal, c->d) == 0 ? 1 : -1;
        if (c->have_modal < 0)
            fail(where, line, "the modal analysis fails");
    }
    return c->have_modal > 0;
}

static int need_static(kase *c, const char *where, int line)
{
    if (!c->have_static) {
        const mrb_analysis *a = first(c->m, MRB_AN_STATIC);
        mrb_model v;                          /* the loads that analysis applies */
        c->q = calloc((size_t)c->sys.nfull, sizeof *c->q);
        c->have_static = mrb_static(mrb_model_case(c->m, a, &v), &c->sys, a ? a->time : 0, c->q, c->d) == 0 ? 1 : -1;
        mrb_model_case_free(&v);
        if (c->have_static < 0)
            fail(where, line, "the static analysis fails");
    }
    return c->have_static > 0;
}

static int need_transient(kase *c, const char *where, int line)
{
    if (!c->have_transient) {
        const mrb_analysis *a = first(c->m, MRB_AN_TRANSIENT);
        mrb_transient_stats st;
        mrb_model v;
        c->have_transient = -1;
        c->tr.n = c->sys.nfull;
        if (!a)
            fail(where, line, "the model has no 'analysis transient'");
        else if (mrb_transient(mrb_model_case(c->m, a, &v), &c->sys, a, keep_row, &c->tr, &st, c->d))
            fail(where, line, "the transient fails");
        else
            c->have_transient = 1;
        if (a)
            mrb_model_case_free(&v);
    }
    return c->have_transient > 0;
}

static int need_random(kase *c, const char *where, int line)
{
    if (!c->have_random) {
        const mrb_analysis *a = first(c->m, MRB_AN_RANDOM);
        c->have_random = -1;
        if (!a)
            fail(where, line, "the model has no 'analysis random'");
        else if (mrb_random(c->m, &c->sys, a, &c->rnd, c->d))
            fail(where, line, "the random analysis fails");
        else
            c->have_random = 1;
    }
    return c->have_random > 0;
}

static int need_spectrum(kase *c, const char *where, int line)
{
    if (!c->have_spectrum) {
        const mrb_analysis *a = first(c->m, MRB_AN_SPECTRUM);
        c->have_spectrum = -1;
        if (!a)
            fail(where, line, "the model has no 'analysis spectrum'");
        else if (mrb_spectrum(c->m, &c->sys, a, &c->spc, c->d))
            fail(where, line, "the spectrum analysis fails");
        else
            c->have_spectrum = 1;
    }
    return c->have_spectrum > 0;
}

/* The maximax SRS at hz of the base acceleration along axis j of the first
 * transient with 'srs', sampled at its output step; -1 without one. */
static double base_srs(kase *c, int j, double hz, const char *where, int line)
{
    const mrb_analysis *a = NULL;
    for (int i = 0; i < c->m->nanalysis && !a; i++)
        if (c->m->analysis[i].kind == MRB_AN_TRANSIENT && c->m->analysis[i].srs_to > 0)
            a = &c->m->analysis[i];
    if (!a) {
        fail(where, line, "no 'analysis transient' has 'srs'");
        return -1;
    }
    mrb_model v;
    const mrb_model *vm = mrb_model_case(c->m, a, &v);
    long n = (long)floor(a->t_end / a->dt + 0.5) + 1;
    double *x = calloc((size_t)n, sizeof *x), out[5];
    for (long i = 0; i < n; i++)
        for (int k = 0; k < vm->nbase; k++)
            x[i] += vm->base_term[k].amp[j] * mrb_tfunc_eval(&vm->base_term[k].f, (double)i * a->dt);
    mrb_srs(x, n, 1, a->dt, n, a->srs_q > 0 ? a->srs_q : 10, &hz, 1, out);
    free(x);
    mrb_model_case_free(&v);
    return out[0];
}

static void finish(kase *c, const char *where)
{
    if (c->path && !c->nchecks)
        fail(where, c->line, "this case has no check");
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
    memset(c, 0, sizeof *c);
}

/* ---- reading a .ref -------------------------------------------------------------- */

static int dof_index(const char *s)
{
    for (int i = 0; i < 6; i++)
        if (!strcmp(s, mrb_dof_names[i]))
            return i;
    return -1;
}

/* The DOF of BODY and NAME, or -1 with a FAIL line. */
static long body_dof(const kase *c, const char *body, const char *dof, const char *where, int line)
{
    int k = dof_index(dof);
    for (int b = 0; k >= 0 && b < c->m->nbody; b++)
        if (!strcmp(c->m->body[b].name, body))
            return 6L * b + k;
    char msg[600];
    snprintf(msg, sizeof msg, "no DOF %s.%s in the model", body, dof);
    fail(where, line, msg);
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

static int num(const char *s, double *x)
{
    char *end;
    *x = strtod(s, &end);
    return end != s && *end == 0;
}

/* One line of the file, split in w[0..nw-1]; rest is the text after w[1]. */
static void check_line(kase *c, const char *where, int line, char **w, int nw, const char *rest)
{
    const char *k = w[0];
    double x[4];
    char what[400];
    if (!strcmp(k, "define")) {
        if (nw < 3 || c->ndef == 32 || c->loaded) {
            fail(where, line, "write 'define NAME VALUE' after 'model', before the checks");
            return;
        }
        c->defval[c->ndef] = strdup(rest);
        c->def[c->ndef].name = c->defval[c->ndef];
        char *sp = strpbrk(c->defval[c->ndef], " \t");
        *sp = 0;
        for (sp++; isspace((unsigned char)*sp); sp++)
            ;
        c->def[c->ndef].value = sp;
        c->ndef++;
        return;
    }
    c->nchecks++;
    if (!load(c, where))
        return;
    if (!strcmp(k, "mode") && nw == 3 && num(w[1], x) && num(w[2], x + 1)) {
        if (!need_modal(c, where, line))
            return;
        snprintf(what, sizeof what, "mode %s Hz", w[1]);
        compare(where, line, what, c->modal.freq[closest_mode(&c->modal, x[0])], x[0], x[1]);
    } else if (!strcmp(k, "zero") && nw == 2 && num(w[1], x)) {
        if (!need_modal(c, where, line))
            return;
        report(c->modal.nrigid == (int)x[0], where, line, "zero-frequency modes", c->modal.nrigid, x[0],
               fabs(c->modal.nrigid - x[0]), 0);
    } else if (!strcmp(k, "energy") && nw >= 4 && num(w[1], x) && num(w[2], x + 1)) {
        if (!need_modal(c, where, line))
            return;
        int mode = closest_mode(&c->modal, x[0]);
        double sum = 0;
        for (int i = 3; i < nw; i++) {
            char *dot = strrchr(w[i], '.');
            long dof = -1;
            if (dot) {
                *dot = 0;
                dof = body_dof(c, w[i], dot + 1, where, line);
                *dot = '.';
            }
            if (dof < 0) {
                if (!dot)
                    fail(where, line, "energy names DOFs as BODY.x ... BODY.gamma");
                return;
            }
            sum += c->modal.energy[(size_t)mode * (size_t)c->modal.n + (size_t)dof];
        }
        snprintf(what, sizeof what, "energy %% of mode %d (%.6g Hz), %d DOFs", mode + 1, c->modal.freq[mode], nw - 3);
        report(sum >= x[1], where, line, what, sum, x[1], sum >= x[1] ? 0 : x[1] - sum, 0);
    } else if ((!strcmp(k, "static") || !strcmp(k, "peak")) && nw == 5 && num(w[3], x) && num(w[4], x + 1)) {
        long dof = body_dof(c, w[1], w[2], where, line);
        if (dof < 0)
            return;
        snprintf(what, sizeof what, "%s %s.%s", k, w[1], w[2]);
        if (k[0] == 's') {
            if (need_static(c, where, line))
                compare(where, line, what, c->q[dof], x[0], x[1]);
            return;
        }
        if (!need_transient(c, where, line))
            return;
        double peak = 0;
        for (long i = 0; i < c->tr.k; i++)
            peak = fmax(peak, fabs(c->tr.q[i * c->tr.n + dof]));
        compare(where, line, what, peak, x[0], x[1]);
    } else if (!strcmp(k, "at") && nw == 6 && num(w[1], x) && num(w[4], x + 1) && num(w[5], x + 2)) {
        long dof = body_dof(c, w[2], w[3], where, line);
        if (dof < 0 || !need_transient(c, where, line))
            return;
        long row = -1;
        for (long i = 0; i < c->tr.k; i++)
            if (fabs(c->tr.t[i] - x[0]) <= 1e-9 * (1 + fabs(x[0])))
                row = i;
        if (row < 0) {
            fail(where, line, "the transient has no output row at this time");
            return;
        }
        snprintf(what, sizeof what, "%s.%s at %s s", w[2], w[3], w[1]);
        compare(where, line, what, c->tr.q[row * c->tr.n + dof], x[1], x[2]);
    } else if (!strcmp(k, "tra") && nw == 6 && num(w[2], x) && num(w[3], x + 1) && num(w[4], x + 2) &&
               num(w[5], x + 3)) {
        const mrb_analysis *a = NULL;
        for (int i = 0; i < c->m->nanalysis && !a; i++)
            if (c->m->analysis[i].kind == MRB_AN_MODAL && c->m->analysis[i].tra_body >= 0 &&
                !strcmp(c->m->body[c->m->analysis[i].tra_body].name, w[1]))
                a = &c->m->analysis[i];
        if (!a) {
            fail(where, line, "no modal analysis has 'torque_roll' for this body");
            return;
        }
        double tra[3], cr[3];
        mrb_torque_roll_axis(&c->m->body[a->tra_body], a->tra_axis, tra);
        mrb_cross(tra, x, cr);               /* the angle, accurate when small */
        double ang = atan2(sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]), tra[0] * x[0] + tra[1] * x[1] + tra[2] * x[2]);
        snprintf(what, sizeof what, "torque-roll axis of %s (angle, rad)", w[1]);
        compare(where, line, what, ang, 0, x[3]);
    } else if (!strcmp(k, "roll") && nw == 4 && num(w[1], x) && num(w[2], x + 1) && num(w[3], x + 2)) {
        const mrb_analysis *a = NULL;
        for (int i = 0; i < c->m->nanalysis && !a; i++)
            if (c->m->analysis[i].kind == MRB_AN_MODAL && c->m->analysis[i].tra_body >= 0)
                a = &c->m->analysis[i];
        if (!a) {
            fail(where, line, "no modal analysis has 'torque_roll'");
            return;
        }
        if (!need_modal(c, where, line))
            return;
        double tra[3];
        mrb_torque_roll_axis(&c->m->body[a->tra_body], a->tra_axis, tra);
        int mode = closest_mode(&c->modal, x[0]);
        snprintf(what, sizeof what, "mode %d (%.6g Hz) to the TRA, deg", mode + 1, c->modal.freq[mode]);
        compare(where, line, what, mrb_mode_axis_angle(&c->modal, mode, a->tra_body, tra) * 180 / M_PI, x[1], x[2]);
    } else if (!strcmp(k, "random") && nw >= 4 && num(w[nw - 2], x) && num(w[nw - 1], x + 1)) {
        char lab[256] = "";
        for (int i = 1; i < nw - 2; i++)
            snprintf(lab + strlen(lab), sizeof lab - strlen(lab), "%s%s", i > 1 ? " " : "", w[i]);
        if (!need_random(c, where, line))
            return;
        int col = -1;
        for (int i = 0; i < c->rnd.ncol && col < 0; i++)
            if (!strcmp(c->rnd.label[i], lab))
                col = i;
        if (col < 0) {
            fail(where, line, "the random analysis has no output of this label");
            return;
        }
        snprintf(what, sizeof what, "random RMS of %s", lab);
        compare(where, line, what, c->rnd.rms[col], x[0], x[1]);
    } else if (!strcmp(k, "spectrum") && nw == 4 && num(w[2], x) && num(w[3], x + 1)) {
        if (!need_spectrum(c, where, line))
            return;
        int col = -1;
        for (int i = 0; i < c->spc.ncol && col < 0; i++)
            if (!strcmp(c->spc.label[i], w[1]))
                col = i;
        if (col < 0) {
            fail(where, line, "the spectrum analysis has no output of this label");
            return;
        }
        snprintf(what, sizeof what, "spectrum peak of %s", w[1]);
        compare(where, line, what, c->spc.peak[col], x[0], x[1]);
    } else if (!strcmp(k, "srs") && nw == 5 && num(w[2], x) && num(w[3], x + 1) && num(w[4], x + 2)) {
        int j = !strcmp(w[1], "base.x''") ? 0 : !strcmp(w[1], "base.y''") ? 1 : !strcmp(w[1], "base.z''") ? 2 : -1;
        if (j < 0) {
            fail(where, line, "srs checks the base's acceleration: base.x'', base.y'' or base.z''");
            return;
        }
        double got = base_srs(c, j, x[0], where, line);
        if (got < 0)
            return;
        snprintf(what, sizeof what, "input SRS of %s at %.6g Hz", w[1], x[0]);
        compare(where, line, what, got, x[1], x[2]);
    } else {
        c->nchecks--;
        snprintf(what, sizeof what, "cannot read this line (a '%s' with %d words)", k, nw);
        fail(where, line, what);
    }
}

static void run_ref(const char *file)
{
    const char *where = strrchr(file, '/') ? strrchr(file, '/') + 1 : file;
    FILE *f = fopen(file, "r");
    if (!f) {
        fail(where, 0, "cannot open the reference file");
        return;
    }
    kase c;
    memset(&c, 0, sizeof c);
    char buf[4096];
    int line = 0;
    while (fgets(buf, sizeof buf, f)) {
        line++;
        char *hash = strchr(buf, '#');
        if (hash)
            *hash = 0;
        for (char *e = buf + strlen(buf); e > buf && isspace((unsigned char)e[-1]);)
            *--e = 0;
        char copy[4096], *w[64], *save = NULL;
        int nw = 0;
        strcpy(copy, buf);
        for (char *t = strtok_r(copy, " \t", &save); t && nw < 64; t = strtok_r(NULL, " \t", &save))
            w[nw++] = t;
        if (!nw)
            continue;
        const char *rest = buf + strspn(buf, " \t");
        rest += strcspn(rest, " \t");
        rest += strspn(rest, " \t");        /* the text after the keyword */
        if (!strcmp(w[0], "model")) {
            finish(&c, where);
            if (nw != 2) {
                fail(where, line, "write 'model PATH'");
                continue;
            }
            c.path = strdup(w[1]);
            c.line = line;
            continue;
        }
        if (!c.path) {
            fail(where, line, "a check before the first 'model' line");
            continue;
        }
        check_line(&c, where, line, w, nw, rest);
    }
    if (!c.path && !line)
        fail(where, 0, "an empty reference file");
    finish(&c, where);
    fclose(f);
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The names in dir ending in ext, sorted; *n of them (to free). */
static char **list(const char *dir, const char *ext, int *n)
{
    DIR *dd = opendir(dir);
    char **names = NULL;
    *n = 0;
    if (!dd)
        return NULL;
    size_t le = strlen(ext);
    for (struct dirent *e; (e = readdir(dd));) {
        size_t l = strlen(e->d_name);
        if (l > le && !strcmp(e->d_name + l - le, ext)) {
            names = realloc(names, (size_t)(*n + 1) * sizeof *names);
            names[(*n)++] = strdup(e->d_name);
        }
    }
    closedir(dd);
    if (*n)
        qsort(names, (size_t)*n, sizeof *names, by_name);
    return names;
}

int main(int argc, char **argv)
{
    if (getenv("top_srcdir"))
        top = getenv("top_srcdir");
    if (argc > 1) {
        for (int i = 1; i < argc; i++)
            run_ref(argv[i]);
        return check_done("test_models");
    }
    char mdir[4096], rdir[4096], path[8192];
    snprintf(mdir, sizeof mdir, "%s/models", top);
    snprintf(rdir, sizeof rdir, "%s/tests/models", top);
    int nm, nr;
    char **models = list(mdir, ".mrb", &nm), **refs = list(rdir, ".ref", &nr);
    if (!nm)
        fail(mdir, 0, "no models found (is top_srcdir set?)");
    for (int i = 0; i < nm; i++) {
        size_t l = strlen(models[i]);
        snprintf(path, sizeof path, "%s/%.*s.ref", rdir, (int)(l - 4), models[i]);
        FILE *f = fopen(path, "r");
        if (f) {
            check_pass++;
            printf("PASS models/%s has its reference file tests/models/%.*s.ref\n", models[i], (int)(l - 4),
                   models[i]);
            fclose(f);
        } else
            fail(models[i], 0, "this model has no reference file in tests/models");
        free(models[i]);
    }
    for (int i = 0; i < nr; i++) {
        snprintf(path, sizeof path, "%s/%s", rdir, refs[i]);
        run_ref(path);
        free(refs[i]);
    }
    free(models);
    free(refs);
    return check_done("test_models");
}
