/* test_modaltrans.c -- the transient by modal superposition ('method
 * modal', src/modaltrans.c): with every mode kept it is exact for loads
 * linear between samples, so it meets the closed forms (an SDOF
 * rectangular pulse, a two-body chain under a step, a half-sine floor
 * shock) to roundoff and IDA's direct integration of the prism to IDA's own
 * error; with few modes and the static correction it follows a slow load. */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "check.h"

#include <stdlib.h>
#include <string.h>

#include "record.h"

typedef struct run {
    mrb_diag *d;
    mrb_model *m;
    mrb_system sys;
    record rec;
    double *bpeak;
    mrb_modal_transient_info info;
    mrb_transient_stats st;
} run;

/* the last analysis of src, by the method it names (all DOFs read) */
static int simulate(run *r, const char *src, const mrb_define *def, int ndef)
{
    memset(r, 0, sizeof *r);
    r->d = mrb_diag_new(stdout);
    r->m = mrb_parse_string("modal.mrb", src, (mrb_define *)def, ndef, r->d);
    if (!TRUE("model parses", r->m != NULL))
        return 0;
    if (!TRUE("model assembles", mrb_assemble(r->m, &r->sys, r->d) == 0))
        return 0;
    r->rec.n = r->sys.n;
    const mrb_analysis *a = &r->m->analysis[r->m->nanalysis - 1];
    if (a->method == MRB_TR_DIRECT || a->method == MRB_TR_AUTO)   /* the reference: IDA */
        return TRUE("direct transient runs", mrb_transient(r->m, &r->sys, a, keep, &r->rec, &r->st, r->d) == 0);
    unsigned char *need = malloc((size_t)r->sys.n);
    memset(need, 1, (size_t)r->sys.n);
    r->bpeak = calloc(2 * (size_t)r->sys.n, sizeof *r->bpeak);
    int rc = mrb_transient_modal(r->m, &r->sys, a, need, keep, &r->rec, r->bpeak, &r->info, &r->st, r->d);
    free(need);
    return TRUE("modal transient runs", rc == 0);
}

/* the largest difference between the histories of two runs, and the peak of the first */
static double max_diff(const run *a, const run *b, double *peak)
{
    double err = 0;
    *peak = 0;
    for (long i = 0; i < a->rec.k * a->rec.n; i++) {
        *peak = fmax(*peak, fabs(a->rec.q[i]));
        err = fmax(err, fabs(a->rec.q[i] - b->rec.q[i]));
    }
    return err;
}

static void finish(run *r)
{
    record_free(&r->rec);
    free(r->bpeak);
    mrb_system_free(&r->sys);
    mrb_model_free(&r->m);
    mrb_diag_free(&r->d);
}

static void test_floor_shock(void)
{
    /* z'' + w^2 z = -A sin(W t) during tau, then free: relative coordinates */
    const char *src =
        "body b { mass 2 kg; inertia (1, 1, 1) }\n"
        "mount g { connect ground to b at b.cg; stiffness 8e4 N/m; rotational stiffness 100 }\n"
        "base { acceleration (0, 0, 147.1 m/s^2) * halfsine(start = 0, width = 11 ms) }\n"
        "analysis transient { end 0.1 s; step 0.25 ms; method modal; modes 6 }\n";
    run r;
    if (!simulate(&r, src, NULL, 0))
        return;
    double w = sqrt(8e4 / 2), A = 147.1, tau = 0.011, W = M_PI / tau, peak = 0, err = 0, pk = 0;
    double zt = -A / (w * w - W * W) * (sin(W * tau) - W / w * sin(w * tau));
    double vt = -A / (w * w - W * W) * (W * cos(W * tau) - W * cos(w * tau));
    for (long k = 0; k < r.rec.k; k++) {
        double t = r.rec.t[k], z;
        if (t <= tau)
            z = -A / (w * w - W * W) * (sin(W * t) - W / w * sin(w * t));
        else
            z = zt * cos(w * (t - tau)) + vt / w * sin(w * (t - tau));
        peak = fmax(peak, fabs(z));
        err = fmax(err, fabs(r.rec.q[k * r.rec.n + 2] - z));
        pk = fmax(pk, fabs(r.rec.q[k * r.rec.n + 2]));
    }
    CLOSE("modal floor shock: the peak of z from the blocked product is that of the output rows", r.bpeak[2 * 2], pk,
          1e-12, 0);
    printf("modal, half-sine floor shock: max error %.3g of peak %.3g (%.2g)\n", err, peak, err / peak);
    TRUE("modal floor shock: the linear sampling of the half sine costs below 3e-7 of the peak",
         err <= 3e-7 * peak);
    finish(&r);
}

/* the prism: every mode against IDA (its damping is proportional to K) */
static void test_prism(void)
{
    const char *top = getenv("top_srcdir");
    char path[4096];
    snprintf(path, sizeof path, "%s/models/prism.mrb", top ? top : ".");
    FILE *f = fopen(path, "r");
    if (!TRUE("prism.mrb opens", f != NULL))
        return;
    char *src = calloc(1, 65536);
    size_t len = fread(src, 1, 65535, f);
    fclose(f);
    src[len] = '\0';
    char *both = malloc(len + 400);
    strcpy(both, src);
    run d, mo;
    int ok = simulate(&d, src, NULL, 0);
    sprintf(both + len, "analysis transient { end 0.5 s; step 1 ms; initial static; method modal; modes 6 }\n");
    ok = simulate(&mo, both, NULL, 0) && ok;
    if (ok && TRUE("prism: the same output rows", d.rec.k == mo.rec.k)) {
        double peak, err = max_diff(&d, &mo, &peak);
        printf("modal against IDA, prism (6 modes): max difference %.3g of peak %.3g (%.2g)\n", err, peak,
               err / peak);
        TRUE("prism: modal and direct agree to 1e-6 of the peak", err <= 1e-6 * peak);
    }
    finish(&d);
    finish(&mo);
    free(src);
    free(both);
}

/* a slow load on a chain: a few modes and the static correction follow it.
 * The 12 lowest modes are the x, y, z families up to 9.6 Hz and the
 * rotations from 11.4 Hz; the modes left out start at 12.7 Hz, far above
 * the 0.25 Hz of the load, so the static correction stands for them to
 * about (0.25 / 12.7)^2. */
static void test_truncated(void)
{
    const char *src =
        "let N = 30\n"
        "let method = 0\n"
        "let nm = 12\n"
        "for i in 1..N {\n"
        "  body b[i] { mass 5 kg; inertia (0.1, 0.1, 0.1); at (i, 0, 0) }\n"
        "  mount c[i] { connect if i == 1 then ground else b[i-1] at (i - 1, 0, 0) to b[i] at b[i].cg\n"
        "               stiffness (2e5, 2e5, 2e5); rotational stiffness (5e4, 5e4, 5e4); damping (20, 20, 20)\n"
        "               rotational damping (5, 5, 5) }\n"
        "}\n"
        "mount c[N+1] { connect b[N] at b[N].cg to ground at (N + 1, 0, 0); stiffness (2e5, 2e5, 2e5)\n"
        "               rotational stiffness (5e4, 5e4, 5e4); damping (20, 20, 20); rotational damping (5, 5, 5) }\n"
        "load slow { on b[10]; force (300 N, 0, 100 N) * halfsine(start = 0.1 s, width = 2 s) }\n"
        "if method == 0 { analysis transient { end 2.5 s; step 5 ms } }\n"
        "else { analysis transient { end 2.5 s; step 5 ms; method modal; modes nm } }\n";
    mrb_define modal[2] = {{.name = "method", .value = "1"}, {.name = "nm", .value = "36"}};
    run d, mo, m36;
    int ok = simulate(&d, src, NULL, 0);
    ok = simulate(&mo, src, modal, 1) && ok;
    ok = simulate(&m36, src, modal, 2) && ok;
    if (ok && TRUE("truncated: the same output rows", d.rec.k == mo.rec.k && d.rec.k == m36.rec.k)) {
        double peak = 0, err = 0, err36 = 0;
        for (long i = 0; i < d.rec.k * d.rec.n; i++) {
            peak = fmax(peak, fabs(d.rec.q[i]));
            err = fmax(err, fabs(d.rec.q[i] - mo.rec.q[i]));
            err36 = fmax(err36, fabs(d.rec.q[i] - m36.rec.q[i]));
        }
        printf("modal with the static correction against IDA, chain of 30 under a 2 s half sine: max difference "
               "%.3g of peak %.3g (%.2g) with 12 of 180 modes, %.2g with 36\n", err, peak, err / peak, err36 / peak);
        TRUE("truncated: static correction of the load shape", mo.info.corrected == 1);
        printf("  the 12 modes carry %.4g of the static response of the load, 36 carry %.4g\n", mo.info.share,
               m36.info.share);
        TRUE("truncated: the kept modes carry most of the static response, more with more modes",
             mo.info.share > 0.8 && m36.info.share > mo.info.share && m36.info.share < 1 + 1e-12);
        TRUE("truncated: 12 modes and the correction follow the slow load to 3e-3 of the peak",
             err <= 3e-3 * peak);
        TRUE("truncated: 36 modes do at least three times better", err36 <= err / 3);
    }
    finish(&d);
    finish(&mo);
    finish(&m36);
}

/* damping that is not diagonal in the modes (mounts damped out of
 * proportion to their stiffness) and a floor shock: the modes are stepped
 * coupled, and with all of them the result is IDA's */
static void test_coupled(void)
{
    const char *src =
        "let method = 0\n"
        "body raft { shape box(2 m, 1 m, 0.2 m); mass 300 kg; at (1 m, 0.5 m, 0.1 m) }\n"
        "body box { shape box(0.6 m, 0.6 m, 0.8 m); mass 80 kg; at (0.6 m, 0.5 m, 0.7 m) }\n"
        "for cx in 0..1 { for cy in 0..1 {\n"
        "  mount up[cx, cy] { connect raft at box.corner(cx, cy, 0) to box at box.corner(cx, cy, 0)\n"
        "                     stiffness (60, 60, 100) kN/m; damping (50, 50, 80) N*s/m }\n"
        "  mount down[cx, cy] { connect ground at raft.corner(cx, cy, 0) to raft at raft.corner(cx, cy, 0)\n"
        "                       stiffness (200, 200, 400) kN/m; damping (3, 3, 4) kN*s/m }\n"
        "} }\n"
        "base { acceleration (2 m/s^2, 0, 20 m/s^2) * halfsine(start = 5 ms, width = 11 ms) }\n"
        "if method == 0 { analysis transient { end 0.4 s; step 1 ms } }\n"
        "else { analysis transient { end 0.4 s; step 1 ms; method modal; modes 12 } }\n";
    mrb_define modal = {.name = "method", .value = "1"};
    run d, mo;
    int ok = simulate(&d, src, NULL, 0);
    ok = simulate(&mo, src, &modal, 1) && ok;
    if (ok && TRUE("coupled: the same output rows", d.rec.k == mo.rec.k)) {
        double peak, err = max_diff(&d, &mo, &peak);
        printf("modal, coupled damping (off-diagonal up to %.2g of the diagonal), every mode, against IDA: max "
               "difference %.3g of peak %.3g (%.2g)\n", mo.info.coupling, err, peak, err / peak);
        TRUE("coupled: the damping couples the modes and they are stepped together",
             mo.info.coupled == 1 && mo.info.coupling > 0.01);
        TRUE("coupled: modal and direct agree to 1e-6 of the peak", err <= 1e-6 * peak);
    }
    finish(&d);
    finish(&mo);
}

/* machines on isolators, the lowest modes all rocking: a vertical floor
 * shock reaches none of them, and mrb says so */
static void test_share_warning(void)
{
    const char *src =
        "for i in 1..20 {\n"
        "  body mc[i] { shape box(0.8 m, 0.6 m, 0.5 m); mass 200 kg; at (1.0 m * i, 0, 0.25 m) }\n"
        "  mount iso[i] { connect ground at (1.0 m * i, 0, 0) to mc[i] at mc[i].bottom\n"
        "                 stiffness (150, 150, 300) kN/m; rotational stiffness (5, 5, 5) kN*m/rad }\n"
        "}\n"
        "base { acceleration (0, 0, 98 m/s^2) * halfsine(start = 5 ms, width = 11 ms) }\n"
        "analysis transient { end 0.1 s; step 1 ms; method modal; modes 20 }\n";
    run r;
    if (simulate(&r, src, NULL, 0)) {
        printf("machines on isolators, 20 lowest modes under a vertical shock: they carry %.3g of its static "
               "response\n", r.info.share);
        TRUE("share: the rocking modes carry almost none of the vertical response", r.info.share < 0.01);
        TRUE("share: a warning says so", strstr(mrb_diag_text(r.d), "carry only") != NULL);
    }
    finish(&r);
}

/* load-dependent Ritz vectors: a buff on a chain (the wave needs the
 * vectors its Krylov space reaches) and a uniform floor shock on a row of
 * isolated machines (one vector spans it), against IDA */
static void test_ritz(void)
{
    const char *chain =
        "let method = 0\n"
        "for i in 1..60 {\n"
        "  body car[i] { shape box(1.2 m, 0.8 m, 0.6 m); mass 250 kg; at (1.5 m * i, 0, 0) }\n"
        "  mount c[i] { connect if i == 1 then ground else car[i-1] at (1.5 m * (i - 1), 0, 0) to car[i] at car[i].cg\n"
        "               stiffness (400, 400, 400) kN/m; rotational stiffness (2e4, 2e4, 2e4) N*m/rad }\n"
        "}\n"
        "mount c[61] { connect car[60] at car[60].cg to ground at (91.5 m, 0, 0); stiffness (400, 400, 400) kN/m\n"
        "              rotational stiffness (2e4, 2e4, 2e4) N*m/rad }\n"
        "load buff { on car[1]; force (20 kN, 0, 0) * rect(start = 0, width = 50 ms) }\n"
        "if method == 0 { analysis transient { end 1 s; step 5 ms } }\n"
        "else { analysis transient { end 1 s; step 5 ms; method ritz; modes 60 } }\n";
    mrb_define ritz = {.name = "method", .value = "1"};
    run d, ri;
    int ok = simulate(&d, chain, NULL, 0);
    ok = simulate(&ri, chain, &ritz, 1) && ok;
    if (ok && TRUE("ritz chain: the same output rows", d.rec.k == ri.rec.k)) {
        double peak, err = max_diff(&d, &ri, &peak);
        printf("Ritz, buff on a chain of 60 (360 DOFs), %d vectors, against IDA: max difference %.3g of peak %.3g "
               "(%.2g)\n", ri.info.nmodes, err, peak, err / peak);
        TRUE("ritz chain: the axial Krylov space is the 60 axial modes", ri.info.nmodes == 60);
        TRUE("ritz chain: agrees with IDA to 1e-6 of the peak", err <= 1e-6 * peak);
    }
    finish(&d);
    finish(&ri);

    const char *row =
        "let method = 0\n"
        "for i in 1..50 {\n"
        "  body mc[i] { shape box(0.8 m, 0.6 m, 0.5 m); mass 200 kg; at (1.0 m * i, 0, 0.25 m) }\n"
        "  mount iso[i] { connect ground at (1.0 m * i, 0, 0) to mc[i] at mc[i].bottom\n"
        "                 stiffness (150, 150, 300) kN/m; damping (600, 600, 1200) N*s/m\n"
        "                 rotational stiffness (5, 5, 5) kN*m/rad }\n"
        "  if i > 1 { mount link[i] { connect mc[i-1] at mc[i-1].center to mc[i] at mc[i].center\n"
        "                             stiffness (50, 20, 20) kN/m; rotational stiffness (1, 1, 1) kN*m/rad } }\n"
        "}\n"
        "base { acceleration (0, 0, 98 m/s^2) * halfsine(start = 5 ms, width = 11 ms) }\n"
        "if method == 0 { analysis transient { end 0.3 s; step 1 ms } }\n"
        "else { analysis transient { end 0.3 s; step 1 ms; method ritz; modes 10 } }\n";
    ok = simulate(&d, row, NULL, 0);
    ok = simulate(&ri, row, &ritz, 1) && ok;
    if (ok && TRUE("ritz row: the same output rows", d.rec.k == ri.rec.k)) {
        double peak, err = max_diff(&d, &ri, &peak);
        printf("Ritz, vertical floor shock on 50 machines on isolators: %d vector(s), against IDA: max difference "
               "%.3g of peak %.3g (%.2g)\n", ri.info.nmodes, err, peak, err / peak);
        TRUE("ritz row: the uniform shock is one vector (the Krylov space stops)", ri.info.nmodes == 1);
        TRUE("ritz row: agrees with IDA to 1e-6 of the peak", err <= 1e-6 * peak);
    }
    finish(&d);
    finish(&ri);
}

/* a free body under a rect whose end, 0.01 + 0.05 s, is not exactly an
 * output time 60 x 1 ms: the limits of the load are taken at the break */
static void test_break_on_output(void)
{
    const char *src =
        "body a { mass 10; inertia (1, 1, 1) }\n"
        "load f { on a; force (10 N, 0, 0) * rect(start = 0.01 s, width = 0.05 s) }\n"
        "analysis transient { end 0.2 s; step 1 ms; method modal; modes 6 }\n";
    run r;
    if (simulate(&r, src, NULL, 0)) {
        long last = r.rec.k - 1;
        /* a = 1 m/s^2 for 50 ms: x = 0.5 * 0.05^2 + 0.05 * (0.2 - 0.06) */
        CLOSE("break on an output time: x(0.2 s) of the free body", r.rec.q[last * r.rec.n], 0.00825, 1e-12, 0);
        TRUE("break on an output time: rigid modes, no static correction", r.info.corrected == 0);
    }
    finish(&r);
}

/* A mode far stiffer than the output step resolves (w h = 10 to 1e11): the
 * exact step must stay exact.  A 1 kg body on a mount of 1e8 N/m (w = 1e4
 * rad/s, 1 ms steps) under a step force F0 = 1e8 N, against the closed form
 * of the SDOF step response (any vibration text, e.g. Rao, Mechanical
 * Vibrations, sec. 4.4), undamped, underdamped (zeta 0.05) and overdamped
 * (zeta 2); and one on 1e28 N/m, whose response must stay below 2 F0 / k
 * (before the fix: 1e236 m). */
static double step_response(double w, double z, double t)
{
    if (z < 1) {
        double wd = w * sqrt(1 - z * z);
        return 1 - exp(-z * w * t) * (cos(wd * t) + z / sqrt(1 - z * z) * sin(wd * t));
    }
    double r1 = -z * w + w * sqrt(z * z - 1), r2 = -z * w - w * sqrt(z * z - 1);
    return 1 - (r2 * exp(r1 * t) - r1 * exp(r2 * t)) / (r2 - r1);
}

static void test_stiff(void)
{
    static const double zeta[3] = {0, 0.05, 2};
    char src[1024];
    for (int c = 0; c < 3; c++) {
        double k = 1e8, w = 1e4, cd = 2 * zeta[c] * w;    /* m = 1 kg: c = 2 zeta w */
        snprintf(src, sizeof src,
                 "body a { mass 1; inertia (1, 1, 1) }\n"
                 "mount m { connect ground to a at a.center; stiffness (%g, %g, %g); damping (%g, %g, %g);\n"
                 "          rotational stiffness (%g, %g, %g) }\n"
                 "load f { on a; force (1e8 N, 0, 0) * step(0) }\n"
                 "analysis transient { end 0.04 s; step 1 ms; method modal; modes 6 }\n",
                 k, k, k, cd, cd, cd, k, k, k);
        run r;
        if (simulate(&r, src, NULL, 0)) {
            double err = 0;
            for (long i = 0; i < r.rec.k; i++)
                err = fmax(err, fabs(r.rec.q[i * r.rec.n] - step_response(w, zeta[c], r.rec.t[i])));
            CLOSE("a stiff mode (w h = 10) follows the closed-form step response", err, 0, 0, 1e-9);
        }
        finish(&r);
    }
    const char *hard =
        "body a { mass 1; inertia (1, 1, 1) }\n"
        "mount m { connect ground to a at a.center; stiffness (1e28, 1e4, 1e4); rotational stiffness (1, 1, 1) }\n"
        "load f { on a; force (1 kN, 1 kN, 0) * rect(0, 10 ms) }\n"
        "analysis transient { end 0.1 s; step 1 ms; method modal; modes 6 }\n";
    run r;
    if (simulate(&r, hard, NULL, 0)) {
        double px = 0, py = 0;
        for (long i = 0; i < r.rec.k; i++) {
            px = fmax(px, fabs(r.rec.q[i * r.rec.n]));
            py = fmax(py, fabs(r.rec.q[i * r.rec.n + 1]));
        }
        TRUE("a 1e28 N/m mode stays within 2 F / k", isfinite(px) && px <= 2.0001 * 1e3 / 1e28);
        /* y: w = 100 rad/s, a 10 ms pulse: peak F/k * 2 sin(w T / 2) = 0.1 m * 2 sin(0.5) */
        CLOSE("beside it, the soft mode's peak", py, 0.1 * 2 * sin(0.5), 1e-3, 0);
    }
    finish(&r);
}

/* The same with damping that couples the modes (one damped mount among
 * stiff ones: the modes are stepped together through one exponential).  A
 * mount of 1e16 N/m along x on a body of 1.9 mg only pins the corner in x:
 * w h = 7e7 over a step, and the y response is the one of a mount of 1e10
 * N/m, to 1e-4 (without the balancing: 1.5e24 m).  The stiffness ratio is
 * kept at 1e11 because beyond about 1e16 / 1e5 the model itself is lost,
 * not the step: K's entries on the DOFs the stiff mount shares with the
 * soft one carry its roundoff, eps k (1e8 N/m at 1e24 N/m) beside the soft
 * 1e5 N/m, and LAPACK's soft modes are whatever that roundoff makes them
 * (a y peak of 0.0016 m on the reference BLAS, 0.0074 m on OpenBLAS). */
static void test_stiff_coupled(void)
{
    const char *fmt =
        "body b { shape box(0.4 m, 0.3 m, 0.2 m); density 7.85e-5 kg/m^3 }\n"
        "mount hard { connect ground to b at b.corner(0, 0, 0); stiffness (%s, 1e5, 1e5) N/m }\n"
        "mount soft { connect ground to b at b.corner(1, 1, 1); stiffness (1e5, 1e5, 1e5) N/m;\n"
        "             damping (5e-6, 5e-7, 5e-8) N*s/m; rotational stiffness (1e3, 1e3, 1e3) }\n"
        "load f { on b; force (0, 1 kN, 0) * rect(0, 10 ms) }\n"
        "analysis transient { end 0.2 s; step 1 ms; method modal; modes 6 }\n";
    double peak[2] = {0, 0};
    const char *k[2] = {"1e10", "1e16"};
    for (int c = 0; c < 2; c++) {
        char src[1024];
        snprintf(src, sizeof src, fmt, k[c]);
        run r;
        if (simulate(&r, src, NULL, 0)) {
            TRUE("a stiff mount among coupled modes: stepped together", r.info.coupled);
            for (long i = 0; i < r.rec.k; i++)
                peak[c] = fmax(peak[c], fabs(r.rec.q[i * r.rec.n + 1]));
        }
        finish(&r);
    }
    CLOSE("a 1e16 N/m mount among coupled modes: the y peak", peak[1], peak[0], 1e-4, 0);
}

int main(void)
{
    test_stiff();
    test_stiff_coupled();
    test_break_on_output();
    test_ritz();
    test_share_warning();
    test_coupled();
    test_floor_shock();
    test_prism();
    test_truncated();
    return check_done("test_modaltrans");
}
