/* test_window.c -- the moving window of the direct transient
 * (src/solve/window.c): its load shapes against mrb_load_vector_q, its
 * submatrices against the system's matrices, and transients with it
 * against the same without it ('window off') and against IDA at tight
 * tolerance: a chain of box prisms under a local pulse (the window must
 * stay smaller than the model; again with ball joints, which reduce the
 * system to q = T u; and the writer's range, outside which every row is
 * exactly zero), the same under gravity from the static state (the window
 * integrates the motion from it and stays as small), a base shock on a
 * long chain (the window is the whole model, and the answers are the
 * same), and a stiff oscillator (1e9 N/m on 1 kg) against its closed form. */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "check.h"
#include "fixture.h"
#include "model/model.h"
#include "solve/window.h"
#include "solve/tbase.h"
#include "base/sparse.h"

#include <cholmod.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- what a transient keeps of its rows --------------------------------- */

/* The history of the first nhist DOFs, the peak |q| of every DOF and its
 * largest motion from the first row, |q(t) - q(0)|. */
typedef struct hist {
    long nfull, nhist, k, cap;
    double *t, *h, *peak, *q0, *dev;
    long lo, hi;             /* the range the integrator last gave (mrb_tdirect) */
    long ranges, outside;    /* how many it gave; coordinates outside it that moved */
    double *v0;              /* the first row's velocities */
} hist;

static void on_range(void *user, long lo, long hi)
{
    hist *r = user;
    r->lo = lo;
    r->hi = hi;
    r->ranges++;
}

static int on_row(void *user, double t, const double *q, const double *v, const double *a)
{
    (void)a;
    hist *r = user;
    if (r->k == r->cap) {
        r->cap = r->cap ? 2 * r->cap : 1024;
        r->t = realloc(r->t, (size_t)r->cap * sizeof *r->t);
        r->h = realloc(r->h, (size_t)(r->cap * r->nhist) * sizeof *r->h);
    }
    r->t[r->k] = t;
    memcpy(r->h + r->k * r->nhist, q, (size_t)r->nhist * sizeof *q);
    r->k++;
    if (r->k == 1) {
        memcpy(r->q0, q, (size_t)r->nfull * sizeof *q);
        memcpy(r->v0, v, (size_t)r->nfull * sizeof *v);
    }
    for (long i = 0; i < r->nfull; i++) {
        if (fabs(q[i]) > r->peak[i])
            r->peak[i] = fabs(q[i]);
        r->dev[i] = fmax(r->dev[i], fabs(q[i] - r->q0[i]));
        r->outside += (i < r->lo || i >= r->hi) && (q[i] != r->q0[i] || v[i] != r->v0[i]);
    }
    return 0;
}

static void hist_free(hist *r)
{
    free(r->t);
    free(r->h);
    free(r->peak);
    free(r->q0);
    free(r->v0);
    free(r->dev);
}

/* Run the model's last analysis, with "%s" in src replaced by extra (its
 * window and tolerance settings), keeping nhist DOFs. */
static int run(const char *src, const char *extra, long nhist, hist *r, mrb_transient_stats *st, long *ndof)
{
    size_t len = strlen(src) + strlen(extra) + 1;
    char *text = malloc(len);
    snprintf(text, len, src, extra);
    fixture f;
    memset(r, 0, sizeof *r);
    int ok = setup(&f, text, stdout);
    free(text);
    if (!ok)
        return 0;
    r->nfull = f.sys.nfull;
    r->nhist = nhist;
    r->peak = calloc((size_t)r->nfull, sizeof *r->peak);
    r->q0 = calloc((size_t)r->nfull, sizeof *r->q0);
    r->v0 = calloc((size_t)r->nfull, sizeof *r->v0);
    r->dev = calloc((size_t)r->nfull, sizeof *r->dev);
    *ndof = f.sys.n;
    r->hi = r->nfull;
    mrb_tdirect opt = {.range = on_range, .range_user = r};
    ok = TRUE("transient runs", mrb_transient_direct_with(f.m, &f.sys, &f.m->analysis[f.m->nanalysis - 1], on_row,
                                                          r, st, f.d, &opt) == 0);
    /* after the first row the writer visits only the range it is given:
       every coordinate outside it must be exactly as in the first row */
    TRUE("the integrator gives the range of the coordinates it moves", r->ranges >= 1);
    TRUE("every row is exactly the first outside the range given", r->outside == 0);
    teardown(&f);
    return ok;
}

/* max |a - b| over the histories, and over the peaks of every DOF */
static double hist_diff(const hist *a, const hist *b, double *peakdiff)
{
    double d = 0;
    for (long i = 0; i < a->k * a->nhist && a->k == b->k; i++)
        d = fmax(d, fabs(a->h[i] - b->h[i]));
    *peakdiff = 0;
    for (long i = 0; i < a->nfull; i++)
        *peakdiff = fmax(*peakdiff, fabs(a->peak[i] - b->peak[i]));
    return a->k == b->k ? d : INFINITY;
}

/* How many of the n coordinates have w[i] == 0 (a run's peak or motion:
 * never moved), and in *outside the largest ref[i] among them. */
static long still(const double *w, const double *ref, long n, double *outside)
{
    long k = 0;
    *outside = 0;
    for (long i = 0; i < n; i++)
        if (w[i] == 0) {
            k++;
            *outside = fmax(*outside, ref[i]);
        }
    return k;
}

static double hist_peak(const hist *a)
{
    double p = 0;
    for (long i = 0; i < a->k * a->nhist; i++)
        p = fmax(p, fabs(a->h[i]));
    return p;
}

/* ---- the chain of box prisms (bench/prism_chain.mrb) ---------------------- */

#define PRISMS(N, LOAD, END) \
    "let N = " #N "\n" \
    "let a = 600 mm;  let b = 400 mm;  let h = 250 mm;  let gap = 100 mm\n" \
    "let kz = 500 kN/m;  let cz = 500 N*s/m;  let tilt = 15 deg;  let kc = 200 kN/m;  let cc = 200 N*s/m\n" \
    "body type block { shape box(a, b, h); density 7850 kg/m^3 }\n" \
    "mount type foot { stiffness (0.4*kz, 0.4*kz, kz); damping (0.4*cz, 0.4*cz, cz) }\n" \
    "mount type joint { stiffness (kc, kc, kc); damping (cc, cc, cc) }\n" \
    "for i in 1..N {\n" \
    "  body p[i] : block { place corner(0, 0, 0) at ((a + gap) * (i - 1), 0, 0) }\n" \
    "  mount f1[i] : foot { connect ground to p[i] at p[i].corner(0, 0, 0); orient xyz(0, tilt, 0) }\n" \
    "  mount f2[i] : foot { connect ground to p[i] at p[i].corner(1, 0, 0); orient xyz(0, -tilt, 0) }\n" \
    "  mount f3[i] : foot { connect ground to p[i] at p[i].corner(1, 1, 0); orient xyz(0, -tilt, 0) }\n" \
    "  mount f4[i] : foot { connect ground to p[i] at p[i].corner(0, 1, 0); orient xyz(0, tilt, 0) }\n" \
    "  if i > 1 {\n" \
    "    mount j1[i] : joint { connect p[i-1] at p[i-1].corner(1, 0, 0) to p[i] at p[i].corner(0, 0, 0) }\n" \
    "    mount j2[i] : joint { connect p[i-1] at p[i-1].corner(1, 1, 0) to p[i] at p[i].corner(0, 1, 0) }\n" \
    "    mount j3[i] : joint { connect p[i-1] at p[i-1].corner(1, 0, 1) to p[i] at p[i].corner(0, 0, 1) }\n" \
    "    mount j4[i] : joint { connect p[i-1] at p[i-1].corner(1, 1, 1) to p[i] at p[i].corner(0, 1, 1) }\n" \
    "  }\n" \
    "}\n" LOAD \
    "analysis transient { end " END "; step 1 ms; %s }\n"

/* A pulse on a corner of the first prism of 300: the wave reaches a few
 * dozen prisms in 0.3 s.  The window's answer and the whole model's, both
 * at rtol 1e-6 and atol 1e-9, must agree with IDA on the whole model at
 * rtol 1e-11 and atol 1e-15 to 1e-4 of the peak (100 rtol: the accumulated
 * global error of a local test at 1e-6 over ~300 steps, measured 1.6e-5 for
 * the window, 1.2e-4 for the whole model at 10^4 prisms, which is why the
 * whole model gets 5e-4); and every DOF the window left at rest must have
 * stayed below 10^-2 atol = 1e-11 m in the reference (its edge test is
 * 1e-3 atol). */
#define SHOCK "load shock { on p[1] at p[1].corner(1, 1, 1); force (0, 0, -5 kN) * rect(start = 10 ms, width = 5 ms) }\n"
/* every third pair of prisms also held by a ball joint: the window grows
   in the reduced coordinates q = T u */
#define BALLS "for i in 1..100 { joint jb[i] { connect p[3*i-1] to p[3*i] at p[3*i].corner(0, 0, 0); ball } }\n"

/* Each method on the window and on the whole model against one reference,
 * IDA at rtol 1e-11 on the whole model.  IDA's bounds are those above; the
 * exponential integrator (exptrans.c) is exact to rtol / 100 on its
 * sub-system, so its error is the window's alone, what the DOFs left at
 * rest would have moved (below 1e-11 m against a peak of 5e-4 m) and their
 * pull on the window: asserted 1e-7 of the peak, with the reference's own
 * error about 1e-9 (test_expint). */
static void test_chain(const char *src, const char *what)
{
    static const struct {
        const char *name, *setting;
        int method;
        double window, whole, between;   /* against the reference, and window against window off */
    } meth[] = {
        {"IDA", "method direct", MRB_TR_DIRECT, 1e-4, 5e-4, 6e-4},
        {"exponential", "method exponential", MRB_TR_EXPONENTIAL, 1e-7, 1e-7, 1e-7},
    };
    hist ref;
    mrb_transient_stats sref;
    long n = 0;
    if (!run(src, "method direct; rtol 1e-11; atol 1e-15; window off", 12, &ref, &sref, &n)) {
        hist_free(&ref);
        return;
    }
    double pk = hist_peak(&ref);
    for (size_t k = 0; k < sizeof meth / sizeof *meth; k++) {
        hist w = {0}, off = {0};
        mrb_transient_stats sw, soff;
        char label[160], set[2][80];
        snprintf(set[0], sizeof set[0], "%s; rtol 1e-6; atol 1e-9", meth[k].setting);
        snprintf(set[1], sizeof set[1], "%s; rtol 1e-6; atol 1e-9; window off", meth[k].setting);
        if (!run(src, set[0], 12, &w, &sw, &n) || !run(src, set[1], 12, &off, &soff, &n)) {
            hist_free(&w);               /* what a failed run allocated, too */
            hist_free(&off);
            continue;
        }
#define L(s) (snprintf(label, sizeof label, "%s, %s: %s", what, meth[k].name, s), label)
        TRUE(L("the method asked for ran"), sw.method == meth[k].method && soff.method == meth[k].method);
        TRUE(L("the window is smaller than the model"), sw.window > 0 && sw.window < n / 4);
        TRUE(L("the window grew"), sw.growths >= 1);
        TRUE(L("window off integrates every DOF"), soff.window == n && soff.growths == 0);
        double dp, d = hist_diff(&w, &ref, &dp), dw = d;
        CLOSE(L("window against IDA at rtol 1e-11 (history)"), d / pk, 0, 0, meth[k].window);
        CLOSE(L("window against IDA at rtol 1e-11 (every DOF's peak)"), dp / pk, 0, 0, meth[k].window);
        double dwhole = hist_diff(&off, &ref, &dp);
        CLOSE(L("whole model against IDA at rtol 1e-11 (history)"), dwhole / pk, 0, 0, meth[k].whole);
        d = hist_diff(&w, &off, &dp);
        CLOSE(L("window against window off"), d / pk, 0, 0, meth[k].between);
        double outside;
        long atrest = still(w.peak, ref.peak, w.nfull, &outside);
        TRUE(L("bodies' coordinates outside the window are at rest"), atrest > 0 && atrest <= w.nfull - sw.window);
        CLOSE(L("what the reference moves them by (m or rad)"), outside, 0, 0, 1e-11);
#undef L
        printf("%s, %s: window %ld of %ld DOFs after %d growths; error %.2g (window), %.2g (whole), "
               "reference outside the window %.2g\n", what, meth[k].name, sw.window, n, sw.growths, dw / pk,
               dwhole / pk, outside);
        hist_free(&w);
        hist_free(&off);
    }
    hist_free(&ref);
}

/* Gravity and 'initial static': every DOF sags, but the window integrates
 * the motion from the static state (window.h), so the pulse's response is
 * as local as without gravity, and the DOFs it has not reached stay exactly
 * at their static deflection.  The reference is IDA at rtol 1e-11 on the
 * whole model from the same static state ('window off' integrates q
 * itself, sag included: an independent formulation).  Bounds as in
 * test_chain, relative to the largest motion from the static state (a
 * sag of 2.4 mm, a motion of 4.2 mm or mrad). */
static void test_preloaded(const char *src, const char *what)
{
    static const struct {
        const char *setting;
        int method;
        double tol;
    } meth[] = {
        {"initial static; method direct; rtol 1e-6; atol 1e-9", MRB_TR_DIRECT, 1e-4},
        {"initial static; method exponential; rtol 1e-6; atol 1e-9", MRB_TR_EXPONENTIAL, 1e-7},
    };
    hist ref;
    mrb_transient_stats sref;
    long n = 0;
    if (!run(src, "initial static; method direct; rtol 1e-11; atol 1e-15; window off", 12, &ref, &sref, &n)) {
        hist_free(&ref);
        return;
    }
    double pk = 0, sag = 0;
    for (long k = 0; k < ref.k; k++)
        for (long i = 0; i < ref.nhist; i++) {
            pk = fmax(pk, fabs(ref.h[k * ref.nhist + i] - ref.h[i]));
            sag = fmax(sag, fabs(ref.h[i]));
        }
    char label[200];
    snprintf(label, sizeof label, "%s: the static sag is of the order of the pulse's motion", what);
    TRUE(label, sag > 1e-3 && pk > 1e-4);
    for (size_t k = 0; k < sizeof meth / sizeof *meth; k++) {
        hist w = {0};
        mrb_transient_stats sw;
        if (!run(src, meth[k].setting, 12, &w, &sw, &n)) {
            hist_free(&w);
            continue;
        }
#define L(s) (snprintf(label, sizeof label, "%s, %s: %s", what, meth[k].setting, s), label)
        TRUE(L("the method asked for ran"), sw.method == meth[k].method);
        TRUE(L("the window is smaller than the model"), sw.window > 0 && sw.window < n / 4);
        TRUE(L("the window grew"), sw.growths >= 1);
        TRUE(L("the stats say the motion is measured from the static state"), sw.from_static == 1);
        double dp, d = hist_diff(&w, &ref, &dp);
        CLOSE(L("window against IDA at rtol 1e-11 (history)"), d / pk, 0, 0, meth[k].tol);
        CLOSE(L("window against IDA at rtol 1e-11 (every DOF's peak)"), dp / pk, 0, 0, meth[k].tol);
        /* every DOF outside the window is exactly at its static deflection
           at every row (so are a few inside, whose motion is below half an
           ulp of their sag), and the reference leaves them within 1e-11 m
           of it */
        double outside;
        long atrest = still(w.dev, ref.dev, w.nfull, &outside);
        /* outside: n - window DOFs, in the bodies' coordinates as many
           without joints and at least half as many with ball joints (each
           holds one body's three of its six) */
        TRUE(L("bodies' coordinates outside the window stay at the static state"),
             atrest >= (w.nfull == n ? 1 : 0.5) * (n - sw.window) && w.dev[2] > 0);
        CLOSE(L("what the reference moves them by (m or rad)"), outside, 0, 0, 1e-11);
        printf("%s, %s: window %ld of %ld DOFs after %d growths; error %.2g, sag %.3g m, motion %.3g m\n",
               what, meth[k].setting, sw.window, n, sw.growths, d / pk, sag, pk);
#undef L
        hist_free(&w);
    }
    hist_free(&ref);
}

/* A half-sine base shock reaches every DOF at once: the window is the whole
 * model from the start, and the answer is the one without it to roundoff
 * (the same sub-system, the same steps). */
static void test_base_shock(void)
{
    const char *src = PRISMS(2000, "base { acceleration (0, 0, 5 gn) * halfsine(start = 2 ms, width = 11 ms) }\n",
                             "50 ms");
    hist w, off;
    mrb_transient_stats sw, soff;
    long n = 0;
    if (!run(src, "method direct; rtol 1e-6; atol 1e-9", 12, &w, &sw, &n) ||
        !run(src, "method direct; rtol 1e-6; atol 1e-9; window off", 12, &off, &soff, &n))
        return;
    TRUE("base shock: the window is the whole model", sw.window == n && sw.growths == 0);
    TRUE("base shock: from rest, not from a static state", sw.from_static == 0);
    double dp, d = hist_diff(&w, &off, &dp), pk = hist_peak(&off);
    CLOSE("base shock: window against window off (history)", d / pk, 0, 0, 1e-12);
    CLOSE("base shock: window against window off (every DOF's peak)", dp / pk, 0, 0, 1e-12);
    TRUE("base shock: the same steps", sw.steps == soff.steps);
    hist_free(&w);
    hist_free(&off);
}

/* 1e9 N/m under 1 kg (w = 31623 rad/s) and a step of 1 kN at 0.1 ms:
 * x = F/k (1 - cos w (t - t0)), undamped, 20 periods.  IDA's BDF at the
 * default tolerances (rtol 1e-8) keeps it to 2e-5 of the peak 2 F/k: its
 * phase error grows with the periods (measured 8e-6 here, 4e-5 over 100
 * periods; test_transient.c's slower SDOF 3e-7 over 4). */
static void test_stiff(void)
{
    const char *src = "body b { shape box(0.1, 0.1, 0.1); mass 1 kg; inertia (1e-3, 1e-3, 1e-3) }\n"
                      "mount m { connect ground to b at b.center; stiffness 1e9 N/m; rotational stiffness 1e6 }\n"
                      "load l { on b; force (0, 0, 1 kN) * step(start = 0.1 ms) }\n"
                      "analysis transient { end 4 ms; step 0.01 ms; %s }\n";
    hist w;
    mrb_transient_stats st;
    long n = 0;
    if (!run(src, "method direct", 6, &w, &st, &n))
        return;
    double wn = sqrt(1e9), xs = 1e3 / 1e9, worst = 0;
    for (long k = 0; k < w.k; k++) {
        double t = w.t[k], x = t > 1e-4 ? xs * (1 - cos(wn * (t - 1e-4))) : 0;
        worst = fmax(worst, fabs(w.h[6 * k + 2] - x));
    }
    CLOSE("stiff oscillator against x = F/k (1 - cos w t)", worst / (2 * xs), 0, 0, 2e-5);
    printf("stiff oscillator: %ld steps, %ld factorisations, error %.2g of the peak\n", st.steps, st.nfact,
           worst / (2 * xs));
    hist_free(&w);
}

/* Accelerations reach the callback only when the analysis asks for them
 * (mrb_transient_needs_accel): none without, and with 'output
 * acceleration' the equation of motion's a = (F(t) - c v - k x) / m of a
 * body on one vertical spring and damper, to 1e-9 of its peak. */
typedef struct accrec {
    int nulls, rows;
    double worst, peak;
} accrec;

static int on_accel(void *user, double t, const double *q, const double *v, const double *a)
{
    accrec *r = user;
    r->rows++;
    if (!a) {
        r->nulls++;
        return 0;
    }
    double f = t >= 1e-3 && t < 6e-3 ? 100.0 : 0.0, want = (f - 50 * v[2] - 4e4 * q[2]) / 10;
    r->worst = fmax(r->worst, fabs(a[2] - want));
    r->peak = fmax(r->peak, fabs(want));
    return 0;
}

static void test_accel_contract(void)
{
    const char *src = "body b { shape box(0.1, 0.1, 0.1); mass 10 kg; inertia (1, 1, 1) }\n"
                      "mount m { connect ground to b at b.center; stiffness 4e4; damping 50; rotational stiffness 1e3 }\n"
                      "load l { on b; force (0, 0, 100 N) * rect(start = 1 ms, width = 5 ms) }\n"
                      "analysis transient { end 50 ms; step 1 ms }\n"
                      "analysis transient { end 50 ms; step 1 ms; output acceleration }\n";
    fixture f;
    if (!setup(&f, src, stdout))
        return;
    for (int k = 0; k < 2; k++) {
        accrec r = {0, 0, 0, 0};
        mrb_transient_stats st;
        TRUE("accelerations: transient runs", mrb_transient(f.m, &f.sys, &f.m->analysis[k], on_accel, &r, &st, f.d) == 0);
        TRUE("accelerations: asked for by the analysis", mrb_transient_needs_accel(f.m, &f.m->analysis[k]) == k);
        TRUE(k ? "accelerations: every row has them" : "accelerations: no row has them",
             r.rows == 51 && r.nulls == (k ? 0 : 51));
        if (k)
            CLOSE("accelerations: a = (F - c v - k x) / m", r.worst / r.peak, 0, 0, 1e-9);
    }
    teardown(&f);
}

/* ---- the window's pieces ---------------------------------------------------- */

/* The loads as shapes: on the whole system (every kind, with joints,
 * gravity and a base acceleration) and on a window, against
 * mrb_load_vector_q at times on both sides of the edges. */
static void test_loads(void)
{
    const char *src = "gravity 9.81 m/s^2\n"
                      "body A { shape box(1, 0.5, 0.4); mass 200 }\n"
                      "body B { shape box(0.6, 0.5, 0.4); mass 80; place center at (1.2, 0, 0) }\n"
                      "body C { shape box(0.6, 0.5, 0.4); mass 50; place center at (2.4, 0, 0) }\n"
                      "mount a { connect ground to A at A.bottom; stiffness 1e6 }\n"
                      "mount b { connect B to C at C.left; stiffness 1e5 }\n"
                      "joint h { connect A to B at (0.6, 0, 0); hinge (0, 1, 0) }\n"
                      "load p { on B at B.corner(1, 1, 1); force (1 kN, -2 kN, 3 kN) * rect(start = 1 ms, width = 2 ms) }\n"
                      "load s { on C; moment (0, 50, 0) * sine(freq = 30 Hz) }\n"
                      "base { acceleration (0, 1 gn, 2 gn) * halfsine(start = 0, width = 4 ms) }\n"
                      "analysis transient { end 10 ms }\n";
    fixture f;
    if (!setup(&f, src, stdout))
        return;
    long n = f.sys.n;
    double *y0 = calloc(2 * (size_t)n, sizeof *y0), *fq = malloc((size_t)n * sizeof *fq),
           *fw = malloc((size_t)n * sizeof *fw), *work = malloc((size_t)f.sys.nfull * sizeof *work);
    const cholmod_sparse *km[2] = {f.sys.K, f.sys.M};
    mrb_window w;
    TRUE("loads: the system has joints", f.sys.T != NULL);
    for (int enabled = 0; enabled < 2; enabled++) {
        TRUE("loads: window set up", mrb_window_init(&w, f.m, &f.sys, km, 2, y0, NULL, enabled) == 0);
        TRUE("loads: a base and gravity make the window whole", w.whole && w.n == n);
        double worst = 0, big = 0;
        for (int k = 0; k < 40; k++) {
            double t = 1e-3 * (0.25 * k);
            for (int side = -1; side <= 1; side += 2)
                for (int grav = 0; grav < 2; grav++) {
                    mrb_load_vector_q(f.m, &f.sys, t, side, grav, fq, work);
                    mrb_window_loads(&w, t, side, grav, fw);
                    for (long i = 0; i < n; i++) {
                        worst = fmax(worst, fabs(fw[i] - fq[i]));
                        big = fmax(big, fabs(fq[i]));
                    }
                }
        }
        CLOSE("loads: the shapes' sum against mrb_load_vector_q", worst / big, 0, 0, 1e-14);
        mrb_window_free(&w);
    }
    teardown(&f);
    free(y0);
    free(fq);
    free(fw);
    free(work);
}

/* The window's submatrix of mat[0..2], straight from them, against their
 * union U (values kcm) restricted to the window: the union's entries with
 * both ends inside, the same three values, rows sorted. */
static void submatrix_is_union(const mrb_window *w, const cholmod_sparse *const mat[3], const cholmod_sparse *U,
                               const double *kcm, cholmod_common *cc, const char *what)
{
    double *sub3 = NULL;
    cholmod_sparse *S3 = mrb_window_submatrix(w, mat, 3, &sub3, cc);
    long inside = 0, differ = S3 && U ? 0 : 1, n = w->nsys;
    for (long j = 0; S3 && U && j < n; j++) {
        const SuiteSparse_long *up = U->p, *ui = U->i, *s3p = S3->p, *s3i = S3->i;
        for (SuiteSparse_long k = up[j]; k < up[j + 1]; k++) {
            if (w->pos[j] < 0 || w->pos[ui[k]] < 0)
                continue;
            inside++;
            long c = w->pos[j], r = w->pos[ui[k]], e = s3p[c];
            while (e < s3p[c + 1] && s3i[e] != r)
                e++;
            differ += e == s3p[c + 1] || memcmp(sub3 + 3 * e, kcm + 3 * k, 3 * sizeof *kcm) != 0;
        }
    }
    for (long c = 0; S3 && c < w->n; c++)
        for (SuiteSparse_long e = ((SuiteSparse_long *)S3->p)[c] + 1; e < ((SuiteSparse_long *)S3->p)[c + 1]; e++)
            differ += ((SuiteSparse_long *)S3->i)[e] <= ((SuiteSparse_long *)S3->i)[e - 1];
    char label[160];
    snprintf(label, sizeof label, "%s: the window's submatrix of K, C, M is their union restricted to it", what);
    TRUE(label, differ == 0 && S3 && ((SuiteSparse_long *)S3->p)[w->n] == inside);
    cholmod_l_free_sparse(&S3, cc);
    free(sub3);
}

/* setup() on src with its analysis's "%s" left empty. */
static int setup_plain(fixture *f, const char *src)
{
    char *text = malloc(strlen(src) + 8);
    snprintf(text, strlen(src) + 8, src, "");
    int ok = setup(f, text, stdout);
    free(text);
    return ok;
}

/* A window on a chain: it holds the loaded body's DOFs, is closed under
 * depth layers of the graph, its submatrix is K's entries on it, and its
 * loads are the system's restricted to it. */
static void test_pieces(void)
{
    const char *src = PRISMS(60, "load shock { on p[3] at p[3].corner(1, 1, 1); force (0, 0, -5 kN) * "
                                 "rect(start = 1 ms, width = 5 ms) }\n", "0.1 s");
    fixture f;
    if (!setup_plain(&f, src))
        return;
    long n = f.sys.n;
    double *y0 = calloc(2 * (size_t)n, sizeof *y0), *fq = malloc((size_t)n * sizeof *fq),
           *fw = malloc((size_t)n * sizeof *fw), *work = malloc((size_t)f.sys.nfull * sizeof *work);
    mrb_window w;
    TRUE("pieces: window set up", mrb_window_init(&w, f.m, &f.sys, (const cholmod_sparse *[]){f.sys.K}, 1, y0, NULL, 1) == 0);
    TRUE("pieces: a local load gives a window smaller than the model", !w.whole && w.n < n);
    int has = 1;
    for (int k = 0; k < 6; k++)
        has &= w.pos[6 * 2 + k] >= 0;
    TRUE("pieces: the window holds the loaded body", has);
    /* closed: a DOF within depth - 1 layers has every neighbour inside */
    const SuiteSparse_long *p = f.sys.K->p, *ix = f.sys.K->i;
    int closed = 1, sorted = 1;
    for (long j = 0; j < n; j++)
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
            long i = ix[k];
            if ((w.level[j] < w.depth && w.pos[i] < 0) || (w.level[i] < w.depth && w.pos[j] < 0))
                closed = 0;
        }
    for (long i = 1; i < w.n; i++)
        sorted &= w.idx[i] > w.idx[i - 1];
    TRUE("pieces: the window is closed under its inner layers", closed);
    TRUE("pieces: the window's DOFs are in order", sorted);
    double *sub = NULL;
    cholmod_sparse *S = mrb_window_submatrix(&w, (const cholmod_sparse *[]){f.sys.K}, 1, &sub, f.sys.cc);
    TRUE("pieces: submatrix", S != NULL);
    /* every entry of K with both ends inside, and nothing else */
    long want = 0, bad = 0;
    const SuiteSparse_long *sp = S->p, *si = S->i;
    for (long j = 0; j < n; j++)
        for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++)
            if (w.pos[j] >= 0 && w.pos[ix[k]] >= 0) {
                want++;
                long c = w.pos[j], r = w.pos[ix[k]], e = sp[c];
                while (e < sp[c + 1] && si[e] != r)
                    e++;
                if (e == sp[c + 1] || sub[e] != ((double *)f.sys.K->x)[k])
                    bad++;
            }
    for (long c = 0; c < w.n; c++)
        for (SuiteSparse_long e = sp[c] + 1; e < sp[c + 1]; e++)
            if (si[e] <= si[e - 1])
                bad++;
    TRUE("pieces: the submatrix is K on the window, rows sorted", bad == 0 && sp[w.n] == want);
    double worst = 0;
    for (int k = 0; k < 20; k++) {
        double t = 0.5e-3 * k;
        mrb_load_vector_q(f.m, &f.sys, t, 1, 1, fq, work);
        mrb_window_loads(&w, t, 1, 1, fw);
        double inside = 0, out = 0;
        for (long i = 0; i < n; i++) {
            if (w.pos[i] >= 0)
                inside = fmax(inside, fabs(fw[w.pos[i]] - fq[i]));
            else
                out = fmax(out, fabs(fq[i]));
        }
        worst = fmax(worst, fmax(inside, out));
    }
    CLOSE("pieces: the loads on the window are the system's, none outside", worst, 0, 0, 1e-9);
    /* the union of K, C, M: each one's entries where mrb_pattern_map puts
       them, and every entry of the union one of theirs */
    const cholmod_sparse *mat[3] = {f.sys.K, f.sys.C, f.sys.M};
    double *kcm = NULL;
    cholmod_sparse *U = mrb_pattern_union(mat, 3, &kcm, f.sys.cc);
    long wrong = U ? 0 : 1, seen = 0, nu = U ? ((SuiteSparse_long *)U->p)[n] : 0;
    unsigned char *hit = calloc((size_t)nu + 1, 1);
    for (int k = 0; U && k < 3; k++) {
        SuiteSparse_long *map = mrb_pattern_map(mat[k], U);
        const double *x = mat[k]->x;
        for (long e = 0; map && e < ((SuiteSparse_long *)mat[k]->p)[n]; e++) {
            wrong += kcm[3 * map[e] + k] != x[e];
            seen += !hit[map[e]];
            hit[map[e]] = 1;
        }
        wrong += !map;
        free(map);
    }
    for (long e = 0; e < nu; e++)
        wrong += !hit[e];
    TRUE("pieces: K, C, M on the union of their patterns", wrong == 0 && seen == nu);
    submatrix_is_union(&w, mat, U, kcm, f.sys.cc, "pieces");
    free(hit);
    free(kcm);
    cholmod_l_free_sparse(&U, f.sys.cc);
    long before = w.n;
    mrb_window_grow(&w);
    TRUE("pieces: growing doubles the depth", w.n > before && w.growths == 1);
    cholmod_l_free_sparse(&S, f.sys.cc);
    free(sub);
    mrb_window_free(&w);
    teardown(&f);
    free(y0);
    free(fq);
    free(fw);
    free(work);
}

/* The same on a chain reduced by ball joints (q = T u): the window grows
 * through the patterns of the reduced K, C and M, and its submatrix is
 * their union restricted to it. */
static void test_pieces_joints(void)
{
    const char *src = PRISMS(60, "for i in 1..20 { joint jb[i] { connect p[3*i-1] to p[3*i] at p[3*i].corner(0, 0, 0); "
                                 "ball } }\n"
                                 "load shock { on p[3] at p[3].corner(1, 1, 1); force (0, 0, -5 kN) * "
                                 "rect(start = 1 ms, width = 5 ms) }\n", "0.1 s");
    fixture f;
    if (!setup_plain(&f, src))
        return;
    long n = f.sys.n;
    double *y0 = calloc(2 * (size_t)n, sizeof *y0);
    const cholmod_sparse *mat[3] = {f.sys.K, f.sys.C, f.sys.M};
    TRUE("pieces with joints: the system is reduced by the joints", f.sys.T != NULL && n < f.sys.nfull);
    mrb_window w;
    TRUE("pieces with joints: window set up", mrb_window_init(&w, f.m, &f.sys, mat, 3, y0, NULL, 1) == 0);
    TRUE("pieces with joints: a local load gives a window smaller than the model", !w.whole && w.n < n);
    double *kcm = NULL;
    cholmod_sparse *U = mrb_pattern_union(mat, 3, &kcm, f.sys.cc);
    submatrix_is_union(&w, mat, U, kcm, f.sys.cc, "pieces with joints");
    /* closed under the union's graph: a DOF within depth - 1 layers has
       every neighbour of the union inside */
    int closed = U != NULL;
    for (long j = 0; U && j < n; j++)
        for (SuiteSparse_long k = ((SuiteSparse_long *)U->p)[j]; k < ((SuiteSparse_long *)U->p)[j + 1]; k++) {
            long i = ((SuiteSparse_long *)U->i)[k];
            if ((w.level[j] < w.depth && w.pos[i] < 0) || (w.level[i] < w.depth && w.pos[j] < 0))
                closed = 0;
        }
    TRUE("pieces with joints: the window is closed under the union of K, C and M", closed);
    free(kcm);
    cholmod_l_free_sparse(&U, f.sys.cc);
    mrb_window_free(&w);
    teardown(&f);
    free(y0);
}

int main(void)
{
    test_loads();
    test_pieces();
    test_pieces_joints();
    test_accel_contract();
    test_stiff();
    test_chain(PRISMS(300, SHOCK, "0.3 s"), "chain of 300");
    test_chain(PRISMS(300, BALLS SHOCK, "0.3 s"), "chain of 300 with ball joints");
    test_base_shock();
    test_preloaded(PRISMS(300, "gravity 9.81 m/s^2\n" SHOCK, "0.3 s"), "chain of 300 under gravity");
    test_preloaded(PRISMS(300, "gravity 9.81 m/s^2\n" BALLS SHOCK, "0.3 s"), "the same with ball joints");
    /* a constant base acceleration and a step at 0 on a far prism are
       balanced by the static state too: they seed nothing */
    test_preloaded(PRISMS(300, "gravity 9.81 m/s^2\nbase { acceleration (0, 0.5 gn, 0) }\n"
                               "load pre { on p[150]; force (0, 0, -1 kN) * step(start = 0) }\n" SHOCK, "0.3 s"),
                   "under gravity, a constant base acceleration and a step at 0");
    return check_done("test_window");
}
