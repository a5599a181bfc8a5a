/* test_frequency.c -- the frequency response and damped modes against
 * closed forms: SDOF steady-state amplitude and phase (viscous, and with a
 * loss factor), a two-mass chain under a harmonic force (Cramer's rule),
 * the damped frequencies and ratios of a body with Rayleigh damping, and
 * the frequency-domain amplitude against the amplitude of a long transient
 * run at the same frequency. */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "check.h"

#include <complex.h>
#include <stdlib.h>
#include <string.h>

typedef struct sweep {
    int n, cap;
    long dofs;
    double *hz, *base;
    double complex *X;
} sweep;

static int keep(void *user, double hz, const double *Xr, const double *Xi, double base)
{
    sweep *s = user;
    if (s->n == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 64;
        s->hz = realloc(s->hz, (size_t)s->cap * sizeof *s->hz);
        s->base = realloc(s->base, (size_t)s->cap * sizeof *s->base);
        s->X = realloc(s->X, (size_t)s->cap * (size_t)s->dofs * sizeof *s->X);
    }
    s->hz[s->n] = hz;
    s->base[s->n] = base;
    for (long i = 0; i < s->dofs; i++)
        s->X[(size_t)s->n * (size_t)s->dofs + (size_t)i] = Xr[i] + I * Xi[i];
    s->n++;
    return 0;
}

typedef struct run {
    mrb_diag *d;
    mrb_model *m;
    mrb_system sys;
    sweep sw;
} run;

static int sweep_model(run *r, const char *src)
{
    memset(r, 0, sizeof *r);
    r->d = mrb_diag_new(stdout);
    r->m = mrb_parse_string("freq.mrb", src, NULL, 0, r->d);
    if (!TRUE("model parses", r->m != NULL))
        return 0;
    TRUE("assembles", mrb_assemble(r->m, &r->sys, r->d) == 0);
    r->sw.dofs = r->sys.n;
    const mrb_analysis *a = NULL;
    for (int i = 0; i < r->m->nanalysis; i++)
        if (r->m->analysis[i].kind == MRB_AN_FREQUENCY)
            a = &r->m->analysis[i];
    return a && TRUE("frequency sweep runs", mrb_frequency(r->m, &r->sys, a, keep, &r->sw, r->d) == 0);
}

static void finish(run *r)
{
    free(r->sw.hz);
    free(r->sw.base);
    free(r->sw.X);
    mrb_system_free(&r->sys);
    mrb_model_free(&r->m);
    mrb_diag_free(&r->d);
}

/* A coarse sweep of a damped two-mass chain computes the response at its
 * two natural frequencies too, where the lightly damped peaks are, and an
 * 'at' list gives exactly its frequencies. */
static void test_resonances(void)
{
    const char *src =
        "body a { mass 10 kg; inertia (1, 1, 1) }\n"
        "body b { mass 5 kg; inertia (1, 1, 1); at (1, 0, 0) }\n"
        "mount g { connect ground to a at a.cg; stiffness (1e5, 1e6, 1e6); damping (10, 0, 0); rotational stiffness 1e4 }\n"
        "mount c { connect a to b at (0.5, 0, 0); stiffness (5e4, 1e6, 1e6); damping (5, 0, 0); rotational stiffness 1e4 }\n"
        "load f { on b; force (10 N, 0, 0) * sine(freq = 5 Hz) }\n"
        "analysis frequency { from 1 Hz to 40 Hz; points 5 }\n";
    run r;
    if (!sweep_model(&r, src))
        return;
    /* the x modes: w^2 of [k1 + k2, -k2; -k2, k2] against diag(m1, m2) */
    double m1 = 10, m2 = 5, k1 = 1e5, k2 = 5e4, b = -((k1 + k2) / m1 + k2 / m2), c = k1 * k2 / (m1 * m2);
    double f[2] = {sqrt((-b - sqrt(b * b - 4 * c)) / 2) / (2 * M_PI), sqrt((-b + sqrt(b * b - 4 * c)) / 2) / (2 * M_PI)};
    int found = 0;
    for (int k = 0; k < 2; k++)
        for (int i = 0; i < r.sw.n; i++)
            found += fabs(r.sw.hz[i] - f[k]) <= 1e-9 * f[k];
    TRUE("resonances: both x natural frequencies are computed", found == 2);
    int increasing = 1;
    for (int i = 1; i < r.sw.n; i++)
        increasing &= r.sw.hz[i] > r.sw.hz[i - 1];
    TRUE("resonances: the rows increase in frequency", increasing);
    printf("resonances: %d rows for 5 points; the x modes at %.6g and %.6g Hz are among them\n", r.sw.n, f[0], f[1]);
    finish(&r);
    const char *at = "body b { mass 10 kg; inertia (1, 1, 1) }\n"
                     "mount g { connect ground to b at b.cg; stiffness 6e4; damping 40; rotational stiffness 100 }\n"
                     "load f { on b; force (0, 0, 100 N) * sine(freq = 5 Hz) }\n"
                     "analysis frequency { at (2, 12.5, 31.4 rad/s * 10) }\n";
    if (!sweep_model(&r, at))
        return;
    TRUE("at: three frequencies", r.sw.n == 3);
    if (r.sw.n == 3) {
        CLOSE("at: 2 Hz", r.sw.hz[0], 2, 1e-15, 0);
        CLOSE("at: 12.5 Hz", r.sw.hz[1], 12.5, 1e-15, 0);
        CLOSE("at: 314 rad/s", r.sw.hz[2], 314 / (2 * M_PI), 1e-14, 0);
    }
    finish(&r);
}

/* The RMS of b.z'' in dir/random_rms.csv, or -1. */
static double rms_of(const char *dir, const char *name)
{
    char path[256], line[512];
    snprintf(path, sizeof path, "%s/random_rms.csv", dir);
    FILE *f = fopen(path, "r");
    double r = -1;
    size_t n = strlen(name);
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, name, n) && line[n] == ',') {
            const char *p = strchr(line + n + 1, ',');
            if (p)
                r = atof(p + 1);
        }
    if (f)
        fclose(f);
    return r;
}

/* |T|^2 of an SDOF's absolute acceleration to its base's */
static double sdof_t2(double f, double m, double k, double c)
{
    double w = 2 * M_PI * f;
    return (k * k + (c * w) * (c * w)) / ((k - m * w * w) * (k - m * w * w) + (c * w) * (c * w));
}

/* Random vibration: an SDOF (f_n = 50 Hz, zeta = 0.05) on a white base
 * acceleration W = 0.01 gn^2/Hz from 5 to 2000 Hz.  Its RMS acceleration
 * against the integral of |T|^2 W by composite Simpson with 4e6 intervals
 * (independent of mrb's grid), and against Miles' equation
 * Grms^2 = pi/2 f_n Q W (1 + 4 zeta^2) for the infinite band; the grid
 * converges (200 and 800 points agree); and a sloped input's RMS against
 * the area of its log-log segments integrated numerically. */
static void test_random(void)
{
    char dir[] = "/tmp/mrb-random-XXXXXX";
    if (!TRUE("random: a folder", mkdtemp(dir) != NULL))
        return;
    const double m = 10, k = 9.8696044010893586e5, fn = 50, zeta = 0.05, c = 2 * zeta * sqrt(k * m);
    const double W = 0.01 * 9.80665 * 9.80665;
    FILE *null = fopen("/dev/null", "w");
    double got[2] = {-1, -1};
    for (int pass = 0; pass < 2; pass++) {
        char src[1024];
        snprintf(src, sizeof src,
                 "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
                 "mount m { connect ground to b at (0, 0, 0); stiffness (1e5, 1e5, %.17g) N/m; damping (50, 50, %.17g) N*s/m; "
                 "rotational stiffness 1e4; rotational damping 5 }\n"
                 "analysis random { from 5 Hz to 2000 Hz; points %d\n"
                 "  input z = psd((5 Hz, 0.01 gn^2/Hz), (2000 Hz, 0.01 gn^2/Hz)) }\n",
                 k, c, pass ? 800 : 200);
        run r;
        memset(&r, 0, sizeof r);
        r.d = mrb_diag_new(stdout);
        r.m = mrb_parse_string("random.mrb", src, NULL, 0, r.d);
        if (TRUE("random: parses", r.m != NULL) && TRUE("random: assembles", mrb_assemble(r.m, &r.sys, r.d) == 0)) {
            TRUE("random: runs", mrb_run_random(null, r.m, &r.sys, &r.m->analysis[0], dir, r.d) == 0);
            got[pass] = rms_of(dir, "b.z''");
        }
        finish(&r);
    }
    double sum = 0, a = 5, b = 2000;
    long nsteps = 4000000;
    double h = (b - a) / nsteps;
    for (long i = 0; i <= nsteps; i++) {
        double wgt = i == 0 || i == nsteps ? 1 : i % 2 ? 4 : 2;
        sum += wgt * sdof_t2(a + i * h, m, k, c);
    }
    double exact = sqrt(W * sum * h / 3);
    double miles = sqrt(M_PI / 2 * fn * (1 / (2 * zeta)) * W * (1 + 4 * zeta * zeta));
    CLOSE("random: SDOF RMS against the integral of |T|^2 W", got[0], exact, 2e-4, 0);
    CLOSE("random: 800 points as 200 (the grid has converged)", got[1], got[0], 2e-4, 0);
    CLOSE("random: SDOF RMS near Miles' equation (infinite band)", got[0], miles, 5e-3, 0);
    printf("random: SDOF Grms %.7g m/s^2, integral %.7g (%.1e), Miles %.7g (%.1e); 800 points %.7g\n", got[0], exact,
           fabs(got[0] - exact) / exact, miles, fabs(got[0] - miles) / miles, got[1]);
    /* a test profile with slopes: the input RMS from the breakpoints against
       a numerical integral of the log-log interpolation */
    const char *prof = "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
                       "mount m { connect ground to b at (0, 0, 0); stiffness 1e6 N/m; damping 300 N*s/m; "
                       "rotational stiffness 1e4; rotational damping 5 }\n"
                       "analysis random { from 20 Hz to 2000 Hz\n"
                       "  input z = psd((20 Hz, 0.01 gn^2/Hz), (80 Hz, 0.04 gn^2/Hz), (350 Hz, 0.04 gn^2/Hz), "
                       "(2000 Hz, 0.007 gn^2/Hz)) }\n";
    run r;
    memset(&r, 0, sizeof r);
    r.d = mrb_diag_new(stdout);
    r.m = mrb_parse_string("profile.mrb", prof, NULL, 0, r.d);
    if (TRUE("random: a profile parses", r.m != NULL)) {
        const double bf[4] = {20, 80, 350, 2000}, bs[4] = {0.01, 0.04, 0.04, 0.007};
        double area = 0;
        for (int seg = 0; seg < 3; seg++) {
            long ns = 200000;
            double lo = log(bf[seg]), hi = log(bf[seg + 1]), hh = (hi - lo) / ns, acc = 0;
            for (long i = 0; i <= ns; i++) {
                double u = lo + i * hh, t = (u - lo) / (hi - lo);
                double sv = exp(log(bs[seg]) + t * (log(bs[seg + 1]) - log(bs[seg])));
                double wgt = i == 0 || i == ns ? 1 : i % 2 ? 4 : 2;
                acc += wgt * sv * exp(u);             /* df = f du */
            }
            area += acc * hh / 3;
        }
        double want = sqrt(area) * 9.80665, have = sqrt(mrb_psd_area(&r.m->analysis[0], 0, 20, 2000));
        CLOSE("random: a profile's Grms from its breakpoints", have, want, 1e-9, 0);
        printf("random: profile 20-2000 Hz, %.6g gn RMS (numerical %.6g)\n", have / 9.80665, want / 9.80665);
    }
    finish(&r);
    fclose(null);
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    TRUE("random: folder removed", system(cmd) == 0);
}

static void test_sdof(void)
{
    /* z: m = 10 kg, k = 6e4 N/m, c = 40 N s/m, F = 100 N sin(w t + 30 deg) */
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) }\n"
        "mount g { connect ground to b at b.cg; stiffness (4e4, 5e4, 6e4); damping (20, 30, 40)\n"
        "          rotational stiffness 100 }\n"
        "load f { on b; force (0, 0, 100 N) * sine(freq = 5 Hz, phase = 30 deg) }\n"
        "analysis frequency { from 1 Hz to 30 Hz, points 117, log, resonances off }\n";
    run r;
    if (!sweep_model(&r, src))
        return;
    TRUE("117 frequencies", r.sw.n == 117);
    CLOSE("log sweep ends at 30 Hz", r.sw.hz[116], 30, 1e-14, 0);
    CLOSE("log sweep is geometric", r.sw.hz[1] / r.sw.hz[0], pow(30, 1.0 / 116), 1e-13, 0);
    double m = 10, k = 6e4, c = 40, F = 100, phi = 30 * M_PI / 180;
    for (int i = 0; i < r.sw.n; i++) {
        double w = 2 * M_PI * r.sw.hz[i];
        double complex want = F * cexp(I * phi) / (k - m * w * w + I * c * w);
        double complex got = r.sw.X[(size_t)i * 6 + 2];
        CLOSE("SDOF amplitude", cabs(got), cabs(want), 1e-10, 0);
        CLOSE("SDOF phase", carg(got), carg(want), 0, 1e-9);
        CLOSE("SDOF: x does not move", cabs(r.sw.X[(size_t)i * 6]), 0, 0, 1e-18);
    }
    finish(&r);
}

/* A rotating unbalance m e about z at the centre of a body on an
 * isotropic mount: in a sweep each of x and y is the SDOF's
 * m e w^2 / (k - m w^2 + i c w), x a quarter turn ahead of y (a circular
 * orbit turning with the unbalance, Den Hartog, Mechanical Vibrations,
 * section 2.7); its speed gives the terms of the other analyses, whose
 * static response at time t is m e W^2 (cos W t, sin W t) / k. */
static void test_unbalance(void)
{
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) }\n"
        "mount g { connect ground to b at b.cg; stiffness (5e4, 5e4, 6e4); damping (30, 30, 40)\n"
        "          rotational stiffness 1e5 }\n"
        "load u { on b; unbalance 200 g*mm about (0, 0, 1); speed 600 rpm }\n"
        "analysis frequency { from 60 rpm to 1800 rpm, points 57, log }\n"
        "analysis static { time 12.5 ms }\n";
    run r;
    if (!sweep_model(&r, src))
        return;
    double m = 10, k = 5e4, c = 30, me = 2e-4;
    for (int i = 0; i < r.sw.n; i++) {
        double w = 2 * M_PI * r.sw.hz[i];
        double complex want = me * w * w / (k - m * w * w + I * c * w);
        double complex x = r.sw.X[(size_t)i * 6], y = r.sw.X[(size_t)i * 6 + 1];
        CLOSE("unbalance: |x| is the SDOF's m e w^2 / |k - m w^2 + i c w|", cabs(x), cabs(want), 1e-10, 0);
        CLOSE("unbalance: |y| = |x|", cabs(y), cabs(x), 1e-10, 0);
        CLOSE("unbalance: x leads y by a quarter turn", cabs(x - I * y), 0, 0, 1e-10 * cabs(x));
        CLOSE("unbalance: z does not move", cabs(r.sw.X[(size_t)i * 6 + 2]), 0, 0, 1e-18);
    }
    CLOSE("unbalance: the sweep runs in rpm, 1 to 30 Hz", r.sw.hz[r.sw.n - 1], 30, 1e-12, 0);
    double q[6], W = 2 * M_PI * 10, t = 12.5e-3;
    TRUE("unbalance: static at 12.5 ms", mrb_static(r.m, &r.sys, t, q, r.d) == 0);
    CLOSE("unbalance at its speed: x = m e W^2 cos(W t) / k", q[0], me * W * W * cos(W * t) / k, 1e-12, 1e-18);
    CLOSE("unbalance at its speed: y = m e W^2 sin(W t) / k", q[1], me * W * W * sin(W * t) / k, 1e-12, 1e-18);
    finish(&r);
}

static void test_loss_factor(void)
{
    /* structural damping: |X| = F / sqrt((k - m w^2)^2 + (eta k)^2) */
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) }\n"
        "mount g { connect ground to b at b.cg; stiffness 6e4; rotational stiffness 100; loss 0.15 }\n"
        "load f { on b; force (0, 0, 100 N) * sine(freq = 5 Hz) }\n"
        "analysis frequency { from 2 Hz to 20 Hz, points 91 }\n";
    run r;
    if (!sweep_model(&r, src))
        return;
    double m = 10, k = 6e4, eta = 0.15, F = 100;
    for (int i = 0; i < r.sw.n; i++) {
        double w = 2 * M_PI * r.sw.hz[i];
        double complex want = F / (k - m * w * w + I * eta * k);
        CLOSE("loss factor: amplitude", cabs(r.sw.X[(size_t)i * 6 + 2]), cabs(want), 1e-10, 0);
        CLOSE("loss factor: phase", carg(r.sw.X[(size_t)i * 6 + 2]), carg(want), 0, 1e-9);
    }
    CLOSE("linear sweep step", r.sw.hz[1] - r.sw.hz[0], 18.0 / 90, 1e-12, 0);
    finish(&r);
}

static void test_chain(void)
{
    /* z: ground -k1,c1- m1 -k2,c2- m2, F on m2; [Z11 Z12; Z12 Z22] X = (0, F) */
    const char *src =
        "body b1 { mass 10 kg; inertia (0.2, 0.3, 0.4); at (0, 0, 0.5) }\n"
        "body b2 { mass 4 kg; inertia (0.05, 0.06, 0.07); at (0, 0, 1.0) }\n"
        "mount g { connect ground to b1 at b1.cg; stiffness (1e4, 2e4, 3e4); damping 15; rotational stiffness 100 }\n"
        "mount l { connect b1 at b1.cg to b2 at b2.cg; stiffness (5e3, 7e3, 9e3); damping 8\n"
        "          rotational stiffness 20 }\n"
        "load f { on b2; force (0, 0, 50 N) * sine(freq = 1 Hz) }\n"
        "analysis frequency { from 0.5 Hz to 15 Hz, points 300 }\n";
    run r;
    if (!sweep_model(&r, src))
        return;
    double m1 = 10, m2 = 4, k1 = 3e4, k2 = 9e3, c1 = 15, c2 = 8, F = 50;
    for (int i = 0; i < r.sw.n; i++) {
        double w = 2 * M_PI * r.sw.hz[i];
        double complex z11 = k1 + k2 - m1 * w * w + I * w * (c1 + c2), z12 = -(k2 + I * w * c2),
                       z22 = k2 - m2 * w * w + I * w * c2, det = z11 * z22 - z12 * z12;
        double complex x1 = -z12 * F / det, x2 = z11 * F / det;
        CLOSE("chain: x1", cabs(r.sw.X[(size_t)i * 12 + 2] - x1), 0, 0, 1e-10 * cabs(x1) + 1e-18);
        CLOSE("chain: x2", cabs(r.sw.X[(size_t)i * 12 + 8] - x2), 0, 0, 1e-10 * cabs(x2) + 1e-18);
    }
    finish(&r);
}

static void test_damped_modes(void)
{
    /* Rayleigh damping C = a M + b K: zeta_r = a / (2 w_r) + b w_r / 2,
       fd = fn sqrt(1 - zeta^2), fn the undamped frequency */
    const char *src =
        "body p { shape box(0.6, 0.4, 0.2); density 7850 }\n"
        "mount m1 { connect ground to p at p.corner(0,0,0); stiffness (2e5, 3e5, 5e5); orient xyz(0, 15 deg, 0) }\n"
        "mount m2 { connect ground to p at p.corner(1,0,0); stiffness (2e5, 3e5, 5e5); orient xyz(0, -15 deg, 0) }\n"
        "mount m3 { connect ground to p at p.corner(1,1,0); stiffness (2e5, 3e5, 5e5); orient zyx(20 deg, 0, 0) }\n"
        "mount m4 { connect ground to p at p.corner(0,1,0); stiffness (2e5, 3e5, 5e5) }\n"
        "damping rayleigh(alpha = 2, beta = 1e-4 s)\n";
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = mrb_parse_string("damped.mrb", src, NULL, 0, d);
    if (!TRUE("damped model parses", m != NULL)) {
        mrb_diag_free(&d);
        return;
    }
    mrb_system sys;
    mrb_assemble(m, &sys, d);
    mrb_modal und;
    TRUE("undamped modes", mrb_modal_solve(&sys, 0, &und, d) == 0);
    double *fn, *fd, *zeta;
    int nd;
    TRUE("damped modes", mrb_damped_modes(&sys, &fn, &fd, &zeta, &nd, d) == 0);
    TRUE("six damped modes", nd == 6);
    for (int k = 0; k < nd && k < und.nmodes; k++) {
        double w = 2 * M_PI * und.freq[k], z = 2 / (2 * w) + 1e-4 * w / 2;
        CLOSE("fn = undamped frequency", fn[k], und.freq[k], 1e-9, 0);
        CLOSE("zeta = a / (2 w) + b w / 2", zeta[k], z, 1e-9, 0);
        CLOSE("fd = fn sqrt(1 - zeta^2)", fd[k], und.freq[k] * sqrt(1 - z * z), 1e-9, 0);
    }
    free(fn);
    free(fd);
    free(zeta);
    mrb_modal_free(&und);
    mrb_system_free(&sys);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

/* The same sine load integrated in time for 40 s: the last cycles have the
 * steady amplitude that the frequency response predicts. */
typedef struct peakrec {
    double tmin, amp;
} peakrec;

static int track(void *user, double t, const double *q, const double *v, const double *a)
{
    (void)v;
    (void)a;
    peakrec *p = user;
    if (t >= p->tmin && fabs(q[2]) > p->amp)
        p->amp = fabs(q[2]);
    return 0;
}

static void test_against_transient(void)
{
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) }\n"
        "mount g { connect ground to b at b.cg; stiffness 6e4; damping 60; rotational stiffness 100 }\n"
        "load f { on b; force (0, 0, 100 N) * sine(freq = 9 Hz) }\n"
        "analysis frequency { from 9 Hz to 10 Hz, points 2 }\n"
        "analysis transient { end 40 s; step 0.2 ms; rtol 1e-10; atol 1e-14 }\n";
    run r;
    if (!sweep_model(&r, src))
        return;
    double fr = cabs(r.sw.X[2]);
    peakrec p = {36, 0};
    mrb_transient_stats st;
    const mrb_analysis *a = &r.m->analysis[1];
    TRUE("long transient runs", mrb_transient(r.m, &r.sys, a, track, &p, &st, r.d) == 0);
    printf("frequency response %.9g m, transient steady amplitude %.9g m (%.2g relative)\n", fr, p.amp,
           fabs(p.amp - fr) / fr);
    CLOSE("steady transient amplitude = frequency response", p.amp, fr, 1e-4, 0);
    finish(&r);
}

/* A loss factor in the time domain is the viscous eta k / w_ref: at the
 * reference frequency the transient's steady amplitude is the exact
 * structural-damping response. */
static void test_loss_in_transient(void)
{
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) }\n"
        "mount g { connect ground to b at b.cg; stiffness 6e4; rotational stiffness 100; loss 0.2 }\n"
        "load f { on b; force (0, 0, 100 N) * sine(freq = 9 Hz) }\n"
        "analysis frequency { from 9 Hz to 10 Hz, points 2 }\n"
        "analysis transient { end 30 s; step 0.2 ms; rtol 1e-10; atol 1e-14; loss_frequency 9 Hz }\n";
    run r;
    if (!sweep_model(&r, src))
        return;
    double fr = cabs(r.sw.X[2]);
    peakrec p = {26, 0};
    mrb_transient_stats st;
    TRUE("transient with a loss factor runs", mrb_transient(r.m, &r.sys, &r.m->analysis[1], track, &p, &st, r.d) == 0);
    printf("loss factor: frequency response %.9g m, transient at loss_frequency %.9g m\n", fr, p.amp);
    CLOSE("loss factor as viscous damping at its reference frequency", p.amp, fr, 1e-4, 0);
    finish(&r);
}

/* Base excitation: an SDOF on a moving floor has the transmissibility
 * T = sqrt((k^2 + (c w)^2) / ((k - m w^2)^2 + (c w)^2)), whether the floor's
 * motion is given as a displacement or as the matching acceleration. */
static void test_transmissibility(void)
{
    static const char *const forms[2] = {
        "base { displacement (0, 0, 2 mm) * sine(freq = 1 Hz, phase = 20 deg) }\n",
        "base { acceleration (0, 0, 1 gn) * sine(freq = 1 Hz) }\n",
    };
    for (int form = 0; form < 2; form++) {
        char src[2048];
        snprintf(src, sizeof src, "body b { mass 10 kg; inertia (1, 1, 1) }\n"
                 "mount g { connect ground to b at b.cg; stiffness 6e4; damping 50; rotational stiffness 100 }\n"
                 "%sanalysis frequency { from 1 Hz to 60 Hz, points 150, log }\n", forms[form]);
        run r;
        if (!sweep_model(&r, src))
            return;
        double m = 10, k = 6e4, c = 50;
        for (int i = 0; i < r.sw.n; i++) {
            double w = 2 * M_PI * r.sw.hz[i];
            double T = sqrt((k * k + c * c * w * w) / ((k - m * w * w) * (k - m * w * w) + c * c * w * w));
            double D = form == 0 ? 2e-3 : 9.80665 / (w * w);
            CLOSE("base displacement magnitude", r.sw.base[i], D, 1e-12, 0);
            CLOSE("transmissibility", cabs(r.sw.X[(size_t)i * 6 + 2]) / r.sw.base[i], T, 1e-10, 0);
            CLOSE("base motion: x stays still", cabs(r.sw.X[(size_t)i * 6]), 0, 0, 1e-18);
        }
        finish(&r);
    }
}

/* Modal damping: every mode has the ratio asked for. */
static void test_modal_damping(void)
{
    const char *src =
        "body p { shape box(0.6, 0.4, 0.2); density 7850 }\n"
        "mount m1 { connect ground to p at p.corner(0,0,0); stiffness (2e5, 3e5, 5e5); orient xyz(0, 15 deg, 0) }\n"
        "mount m2 { connect ground to p at p.corner(1,0,0); stiffness (2e5, 3e5, 5e5); orient xyz(0, -15 deg, 0) }\n"
        "mount m3 { connect ground to p at p.corner(1,1,0); stiffness (2e5, 3e5, 5e5); orient zyx(20 deg, 0, 0) }\n"
        "mount m4 { connect ground to p at p.corner(0,1,0); stiffness (2e5, 3e5, 5e5) }\n"
        "damping modal(zeta = 0.03)\n";
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = mrb_parse_string("modal.mrb", src, NULL, 0, d);
    if (!TRUE("modal-damped model parses", m != NULL)) {
        mrb_diag_free(&d);
        return;
    }
    mrb_system sys;
    TRUE("modal damping assembles", mrb_assemble(m, &sys, d) == 0);
    mrb_modal und;
    mrb_modal_solve(&sys, 0, &und, d);
    double *fn, *fd, *zeta;
    int nd;
    TRUE("damped modes", mrb_damped_modes(&sys, &fn, &fd, &zeta, &nd, d) == 0);
    for (int k = 0; k < nd && k < und.nmodes; k++) {
        CLOSE("modal damping: zeta of every mode", zeta[k], 0.03, 1e-9, 0);
        CLOSE("modal damping: fn", fn[k], und.freq[k], 1e-9, 0);
    }
    TRUE("modal damping: six modes", nd == 6);
    free(fn);
    free(fd);
    free(zeta);
    mrb_modal_free(&und);
    mrb_system_free(&sys);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

int main(void)
{
    test_modal_damping();
    test_transmissibility();
    test_loss_in_transient();
    test_sdof();
    test_unbalance();
    test_resonances();
    test_random();
    test_loss_factor();
    test_chain();
    test_damped_modes();
    test_against_transient();
    return check_done("test_frequency");
}
