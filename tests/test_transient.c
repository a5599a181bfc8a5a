/* test_transient.c -- the IDA transient against exact solutions: an SDOF
 * rectangular pulse (closed form, before, during and after), the prism's
 * 12-state response (matrix exponential of the first-order system, built
 * here from M, C, K), energy conservation of an undamped model after the
 * load ends, and a two-body chain under a step (modal superposition); the
 * pulse and the chain again by 'method modal' (src/modaltrans.c), which
 * must meet the closed forms to roundoff. */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "check.h"
#include "solve/dense.h"

#include <cholmod.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "record.h"
#include "trun.h"
#include "dense_ref.h"


static int simulate(run *r, const char *src)
{
    memset(r, 0, sizeof *r);
    r->d = mrb_diag_new(stdout);
    r->m = mrb_parse_string("transient.mrb", src, NULL, 0, r->d);
    if (!TRUE("model parses", r->m != NULL))
        return 0;
    mrb_assemble(r->m, &r->sys, r->d);
    r->rec.n = r->sys.n;
    const mrb_analysis *a = &r->m->analysis[r->m->nanalysis - 1];
    if (a->method == MRB_TR_MODAL) {          /* every DOF read */
        unsigned char *need = malloc((size_t)r->sys.n);
        memset(need, 1, (size_t)r->sys.n);
        mrb_modal_transient_info info;
        int rc = mrb_transient_modal(r->m, &r->sys, a, need, keep, &r->rec, NULL, &info, &r->st, r->d);
        free(need);
        return TRUE("modal transient runs", rc == 0);
    }
    return TRUE("transient runs", mrb_transient(r->m, &r->sys, a, keep, &r->rec, &r->st, r->d) == 0);
}

/* simulate src with 'METHOD' in its analysis replaced by the method's settings */
static int simulate_by(run *r, const char *src, int modal)
{
    const char *at = strstr(src, "METHOD");
    const char *put = modal ? "method modal; modes 12" : "method direct";
    char *text = malloc(strlen(src) + strlen(put) + 1);
    memcpy(text, src, (size_t)(at - src));
    strcpy(text + (at - src), put);
    strcat(text, at + 6);
    int ok = simulate(r, text);
    free(text);
    return ok;
}



/* ---- SDOF rectangular pulse ------------------------------------------------ */

/* With modal, the same by modal superposition ('method modal'), which is
 * exact for loads piecewise linear between samples: the pulse's edges fall
 * between output times, and the error must be roundoff. */
static void test_sdof_pulse(int modal)
{
    /* k = 4e4 N/m, m = 10 kg: w = 63.25 rad/s; pulse F0 = 100 N from 10.5 ms for 25.25 ms */
    const char *text =
        "body b {\n mass 10 kg\n inertia (1, 1, 1)\n}\n"
        "mount g {\n connect ground to b at b.cg\n stiffness 4e4 N/m\n rotational stiffness 100\n}\n"
        "load p {\n on b\n force (0, 0, 100 N) * rect(start = 10.5 ms, width = 25.25 ms)\n}\n"
        "analysis transient { end 0.3 s; step 1 ms; METHOD }\n";
    run r;
    if (!simulate_by(&r, text, modal))
        return;
    double k = 4e4, m = 10, w = sqrt(k / m), F0 = 100, t0 = 0.0105, td = 0.02525, peak = 0, err = 0;
    for (long i = 0; i < r.rec.k; i++) {
        double t = r.rec.t[i], s = t - t0, x;
        if (t < t0)
            x = 0;
        else if (t < t0 + td)
            x = F0 / k * (1 - cos(w * s));
        else
            x = F0 / k * (cos(w * (s - td)) - cos(w * s));
        peak = fmax(peak, fabs(x));
        err = fmax(err, fabs(r.rec.q[i * r.rec.n + 2] - x));
        CLOSE("SDOF: x and y stay at rest", r.rec.q[i * r.rec.n + 0], 0, 0, 1e-15);
    }
    printf("SDOF rectangular pulse (%s): max error %.3g of peak %.3g (%.2g relative), %ld steps\n",
           modal ? "modal" : "IDA", err, peak, err / peak, r.st.steps);
    if (modal)
        TRUE("SDOF pulse, modal: exact to 1e-12 of the peak", err <= 1e-12 * peak);
    else {
        TRUE("SDOF pulse: error below 1e-6 of the peak", err <= 1e-6 * peak);
        TRUE("SDOF pulse: two restarts at the pulse edges", r.st.restarts == 2);
    }
    TRUE("SDOF pulse: 301 outputs", r.rec.k == 301);
    finish(&r);
}

/* ---- the shock pulses of MIL-STD-810 method 516 --------------------------- */

/* The undamped SDOF's response to F0 times each pulse.  A piecewise-linear
 * pulse is a sum of steps dF_i and ramps ds_i at its corners t_i, each with
 * its closed form, (1 - cos w tau) / k and (tau - sin(w tau) / w) / k
 * (Harris' Shock and Vibration Handbook, chapter 8); a haversine of width
 * T is g(tau) H(tau) - g(tau - T) H(tau - T) with the T-periodic
 * g = (1 - cos(2 pi tau / T)) / 2, whose response from rest is
 * ((1 - cos w tau) - (cos W tau - cos w tau) / (1 - r^2)) / (2 k), r = W / w. */
typedef struct corner { double t, dF, ds; } corner;

static double pl_response(const corner *c, int nc, double k, double w, double t)
{
    double x = 0;
    for (int i = 0; i < nc; i++) {
        double tau = t - c[i].t;
        if (tau <= 0)
            continue;
        x += c[i].dF * (1 - cos(w * tau)) / k + c[i].ds * (tau - sin(w * tau) / w) / k;
    }
    return x;
}

static double hv_from_rest(double tau, double T, double k, double w)
{
    if (tau <= 0)
        return 0;
    double W = 2 * M_PI / T, r = W / w;
    return ((1 - cos(w * tau)) - (cos(W * tau) - cos(w * tau)) / (1 - r * r)) / (2 * k);
}

static void test_shock_pulses(int modal)
{
    const double k = 4e4, m = 10, w = sqrt(k / m), F0 = 100, s0 = 0.0105;
    static const char *const pulse[5] = {
        "sawtooth(start = 10.5 ms, width = 18 ms)", "sawtooth(start = 10.5 ms, width = 18 ms, fall = 1.8 ms)",
        "isawtooth(start = 10.5 ms, width = 18 ms)", "trapezoid(start = 10.5 ms, rise = 2 ms, width = 9 ms, fall = 3 ms)",
        "haversine(start = 10.5 ms, width = 14 ms)"};
    for (int p = 0; p < 5; p++) {
        char text[1024];
        snprintf(text, sizeof text,
                 "body b { mass 10 kg; inertia (1, 1, 1) }\n"
                 "mount g { connect ground to b at b.cg; stiffness 4e4 N/m; rotational stiffness 100 }\n"
                 "load p { on b; force (0, 0, 100 N) * %s }\n"
                 "analysis transient { end 0.2 s; step 0.5 ms; rtol 1e-10; atol 1e-14; METHOD }\n", pulse[p]);
        corner c[4];
        int nc = 0;
        double T = 0.018;
        switch (p) {
        case 0:
            c[nc++] = (corner){s0, 0, F0 / T};
            c[nc++] = (corner){s0 + T, -F0, -F0 / T};
            break;
        case 1:
            c[nc++] = (corner){s0, 0, F0 / T};
            c[nc++] = (corner){s0 + T, 0, -F0 / T - F0 / 0.0018};
            c[nc++] = (corner){s0 + T + 0.0018, 0, F0 / 0.0018};
            break;
        case 2:
            c[nc++] = (corner){s0, F0, -F0 / T};
            c[nc++] = (corner){s0 + T, 0, F0 / T};
            break;
        case 3:
            c[nc++] = (corner){s0, 0, F0 / 0.002};
            c[nc++] = (corner){s0 + 0.002, 0, -F0 / 0.002};
            c[nc++] = (corner){s0 + 0.011, 0, -F0 / 0.003};
            c[nc++] = (corner){s0 + 0.014, 0, F0 / 0.003};
            break;
        }
        run r;
        if (!simulate_by(&r, text, modal))
            continue;
        double peak = 0, err = 0;
        for (long i = 0; i < r.rec.k; i++) {
            double t = r.rec.t[i], x;
            if (p < 4)
                x = pl_response(c, nc, k, w, t);
            else
                x = F0 * (hv_from_rest(t - s0, 0.014, k, w) - hv_from_rest(t - s0 - 0.014, 0.014, k, w));
            peak = fmax(peak, fabs(x));
            err = fmax(err, fabs(r.rec.q[i * r.rec.n + 2] - x));
        }
        printf("SDOF %s (%s): max error %.3g of peak %.4g (%.2g relative)\n", pulse[p], modal ? "modal" : "IDA", err,
               peak, err / peak);
        CLOSE("shock pulse: the SDOF against its closed form", err / peak, 0, 0, modal && p < 4 ? 1e-12 : 1e-6);
        (void)m;
        finish(&r);
    }
}

/* ---- rattle space ------------------------------------------------------------ */

/* A step force F on an undamped SDOF deflects its mount to 2 F / k at
 * t = pi / w (and every odd multiple): the rattle-space table says so,
 * against the travel. */
static void test_rattle_space(void)
{
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) }\n"
        "mount g { connect ground to b at b.cg; stiffness 4e4 N/m; rotational stiffness 100; travel (5, 5, 4) mm }\n"
        "load p { on b; force (0, 0, 100 N) * step() }\n"
        "analysis transient { end 0.2 s; step 0.01 ms; rtol 1e-10; atol 1e-14 }\n";
    run r;
    memset(&r, 0, sizeof r);
    r.d = mrb_diag_new(NULL);
    r.m = mrb_parse_string("rattle.mrb", src, NULL, 0, r.d);
    char *buf = NULL, dir[] = "/tmp/mrb-rattle-XXXXXX";
    size_t len = 0;
    FILE *mem = open_memstream(&buf, &len);
    /* a folder of its own: without one the CSV would go to the current one */
    if (TRUE("rattle: a folder", mkdtemp(dir) != NULL) && r.m && mrb_assemble(r.m, &r.sys, r.d) == 0)
        TRUE("rattle: the transient runs", mrb_run_transient(mem, r.m, &r.sys, &r.m->analysis[0], dir, r.d) == 0);
    fflush(mem);
    const char *row = buf ? strstr(buf, "rattle space") : NULL;
    row = row ? strstr(row, "\n                          R ") : NULL;
    double dmm = 0, tr = 0, use = 0, t = 0;
    TRUE("rattle: the table has the R axis", row && sscanf(row + 29, "%lf %lf %lf %lf", &dmm, &tr, &use, &t) == 4);
    double k = 4e4, w = sqrt(k / 10);
    CLOSE("rattle: the peak deflection is 2 F / k", dmm, 1e3 * 2 * 100 / k, 1e-5, 0);
    /* undamped, every odd multiple of pi / w is the same peak to roundoff */
    CLOSE("rattle: at a time where cos(w t) = -1", cos(w * t), -1, 0, 1e-6);
    CLOSE("rattle: its use of the 4 mm travel", use, 100 * 5.0 / 4, 1e-3, 0);
    TRUE("rattle: over its travel, flagged", row && strstr(row, "OVER") && strstr(row, "OVER") < strchr(row + 1, '\n') + 1);
    TRUE("rattle: and warned", strstr(mrb_diag_text(r.d), "beyond its travel of 4 mm") != NULL);
    fclose(mem);
    free(buf);
    finish(&r);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    TRUE("rattle: folder removed", system(cmd) == 0);
}

/* ---- the prism against exp(A h) -------------------------------------------------- */

static void test_prism_expm(void)
{
    const char *top = getenv("top_srcdir");
    char path[4096];
    snprintf(path, sizeof path, "%s/models/prism.mrb", top ? top : ".");
    run r;
    memset(&r, 0, sizeof r);
    r.d = mrb_diag_new(stdout);
    r.m = mrb_parse_file(path, NULL, 0, r.d);
    if (!TRUE("prism.mrb parses", r.m != NULL))
        return;
    mrb_assemble(r.m, &r.sys, r.d);
    const mrb_analysis *a = NULL;
    for (int i = 0; i < r.m->nanalysis; i++)
        if (r.m->analysis[i].kind == MRB_AN_TRANSIENT)
            a = &r.m->analysis[i];
    if (!TRUE("prism.mrb has a transient analysis", a != NULL)) {
        finish(&r);
        return;
    }
    r.rec.n = 6;
    TRUE("prism transient runs", mrb_transient(r.m, &r.sys, a, keep, &r.rec, &r.st, r.d) == 0);
    /* the first-order system x' = A x + b(t), x = (q, v), augmented with a
       constant 1 so that exp([A b; 0 0] h) carries the load */
    const int n = 6, N = 2 * n + 1;
    double *K = mrb_dense_sym(r.sys.K, n), *C = mrb_dense_sym(r.sys.C, n), *M = mrb_dense_sym(r.sys.M, n), Mi[36];
    inverse(n, M, Mi);
    double MiK[36], MiC[36];
    matmul(n, Mi, K, MiK);
    matmul(n, Mi, C, MiC);
    double x[13], xn[13];
    /* the static start: K q0 = f(0) + gravity, from the test's own solve */
    double f0[6], Ki[36];
    mrb_load_vector(r.m, 0, 1, f0);
    inverse(n, K, Ki);
    for (int i = 0; i < n; i++) {
        x[i] = 0;
        for (int j = 0; j < n; j++)
            x[i] += Ki[i * n + j] * f0[j];
        x[n + i] = 0;
    }
    x[2 * n] = 1;
    double peak = 0, err = 0, *Aa = calloc((size_t)(N * N), sizeof *Aa), *E = malloc((size_t)(N * N) * sizeof *E);
    for (long k = 1; k < r.rec.k; k++) {
        double t0 = r.rec.t[k - 1], t1 = r.rec.t[k], f[6], mf[6] = {0};
        mrb_load_vector(r.m, t0, 1, f);           /* constant over the interval (edges on the grid) */
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                mf[i] += Mi[i * n + j] * f[j];
        first_order(n, MiK, MiC, mf, N, Aa);
        for (int i = 0; i < N * N; i++)
            Aa[i] *= t1 - t0;
        expm(N, Aa, E);
        for (int i = 0; i < N; i++) {
            xn[i] = 0;
            for (int j = 0; j < N; j++)
                xn[i] += E[i * N + j] * x[j];
        }
        memcpy(x, xn, sizeof x);
        for (int i = 0; i < n; i++) {
            peak = fmax(peak, fabs(x[i]));
            err = fmax(err, fabs(r.rec.q[k * 6 + i] - x[i]));
        }
    }
    printf("prism vs matrix exponential: max error %.3g of peak %.3g (%.2g relative), %ld steps, "
           "%ld factorisations\n", err, peak, err / peak, r.st.steps, r.st.nfact);
    TRUE("prism: error below 1e-6 of the peak", err <= 1e-6 * peak);
    free(Aa);
    free(E);
    free(K);
    free(C);
    free(M);
    finish(&r);
}

/* ---- energy of an undamped model after the load ---------------------------------- */

static const char *energy_model =
        "body p {\n shape parallelepiped((0.6, 0, 0), (0.1, 0.38, 0), (0, 0, 0.25))\n density 7850\n}\n"
        "mount m1 {\n connect ground to p at p.corner(0,0,0)\n stiffness (2e5, 2e5, 5e5)\n orient xyz(0, 15 deg, 0)\n}\n"
        "mount m2 {\n connect ground to p at p.corner(1,0,0)\n stiffness (2e5, 2e5, 5e5)\n orient xyz(0, -15 deg, 0)\n}\n"
        "mount m3 {\n connect ground to p at p.corner(1,1,0)\n stiffness (2e5, 2e5, 5e5)\n orient zyx(20 deg, -15 deg, 0)\n}\n"
        "mount m4 {\n connect ground to p at p.corner(0,1,0)\n stiffness (2e5, 2e5, 5e5)\n orient xyz(0, 15 deg, 5 deg)\n}\n"
        "load s {\n on p at p.corner(1,1,1)\n force (1 kN, -2 kN, -5 kN) * rect(start = 10 ms, width = 5 ms)\n}\n";

/* BDF damps an undamped oscillation by an amount of the order of rtol per
 * period: the drift must shrink with the tolerance. */
static double energy_drift(const char *settings)
{
    char src[4096];
    snprintf(src, sizeof src, "%s%s", energy_model, settings);
    run r;
    if (!simulate(&r, src))
        return 1;
    long n = r.rec.n;
    double *K = mrb_dense_sym(r.sys.K, n), *M = mrb_dense_sym(r.sys.M, n), e0 = -1, dev = 0;
    for (long k = 0; k < r.rec.k; k++) {
        if (r.rec.t[k] < 0.015)
            continue;
        const double *q = r.rec.q + k * n, *v = r.rec.v + k * n;
        double e = 0;
        for (long i = 0; i < n; i++)
            for (long j = 0; j < n; j++)
                e += 0.5 * (v[i] * M[i * n + j] * v[j] + q[i] * K[i * n + j] * q[j]);
        if (e0 < 0)
            e0 = e;
        dev = fmax(dev, fabs(e - e0));
    }
    printf("undamped energy after the pulse (%s): %.6g J, largest drift %.3g (%.2g relative)\n", settings, e0,
           dev, dev / e0);
    free(K);
    free(M);
    finish(&r);
    return e0 > 0 ? dev / e0 : 1;
}

static void test_energy(void)
{
    double d8 = energy_drift("analysis transient { end 1 s; step 1 ms }\n");
    double d10 = energy_drift("analysis transient { end 1 s; step 1 ms; rtol 1e-10; atol 1e-14 }\n");
    TRUE("energy conserved to 1e-5 over 1 s at the default tolerances", d8 <= 1e-5);
    TRUE("energy conserved to 1e-7 with rtol 1e-10", d10 <= 1e-7);
}

/* ---- a two-body chain under a step --------------------------------------------------- */

static void test_chain_step(int modal)
{
    /* z: ground -k1- m1 -k2- m2, force F on m2 from t = 0 (the step at 0 is
       the start), springs at the centres of mass */
    const char *src =
        "body b1 {\n mass 10 kg\n inertia (0.2, 0.3, 0.4)\n at (0, 0, 0.5)\n}\n"
        "body b2 {\n mass 4 kg\n inertia (0.05, 0.06, 0.07)\n at (0, 0, 1.0)\n}\n"
        "mount g {\n connect ground to b1 at b1.cg\n stiffness (1e4, 2e4, 3e4)\n rotational stiffness 100\n}\n"
        "mount l {\n connect b1 at b1.cg to b2 at b2.cg\n stiffness (5e3, 7e3, 9e3)\n rotational stiffness 20\n}\n"
        "load f {\n on b2\n force (0, 0, 50 N) * step(start = 20 ms)\n}\n"
        "analysis transient { end 0.5 s; step 0.5 ms; METHOD }\n";
    run r;
    if (!simulate_by(&r, src, modal))
        return;
    double m1 = 10, m2 = 4, k1 = 3e4, k2 = 9e3, F = 50, ts = 0.02;
    /* modes of [k1+k2, -k2; -k2, k2] x = w^2 diag(m1, m2) x */
    double a = m1 * m2, b = -(m1 * k2 + m2 * (k1 + k2)), c = k1 * k2, disc = sqrt(b * b - 4 * a * c);
    double w2[2] = {(-b - disc) / (2 * a), (-b + disc) / (2 * a)}, ph[2][2];
    for (int r2 = 0; r2 < 2; r2++) {
        double x1 = k2, x2 = k1 + k2 - w2[r2] * m1;      /* from the first row */
        double nrm = sqrt(m1 * x1 * x1 + m2 * x2 * x2);
        ph[r2][0] = x1 / nrm;
        ph[r2][1] = x2 / nrm;
    }
    double peak = 0, err = 0;
    for (long k = 0; k < r.rec.k; k++) {
        double t = r.rec.t[k], z[2] = {0, 0};
        if (t >= ts)
            for (int m = 0; m < 2; m++) {
                double g = ph[m][1] * F / w2[m] * (1 - cos(sqrt(w2[m]) * (t - ts)));
                z[0] += ph[m][0] * g;
                z[1] += ph[m][1] * g;
            }
        for (int i = 0; i < 2; i++) {
            peak = fmax(peak, fabs(z[i]));
            err = fmax(err, fabs(r.rec.q[k * r.rec.n + 6 * i + 2] - z[i]));
        }
    }
    printf("two-body chain under a step (%s): max error %.3g of peak %.3g (%.2g relative)\n",
           modal ? "modal" : "IDA", err, peak, err / peak);
    TRUE("chain step: error below 1e-6 of the peak (modal: 1e-12)", err <= (modal ? 1e-12 : 1e-6) * peak);
    finish(&r);
}

/* A half-sine floor shock a(t) = A sin(pi t / tau) on an undamped SDOF.
 * Relative to the floor z'' + w^2 z = -a: during the pulse
 * z = -A / (w^2 - W^2) (sin W t - (W / w) sin w t), W = pi / tau, then free
 * vibration; the absolute acceleration written is z'' + a = -w^2 z. */
typedef struct shockrec {
    long k;
    double t[4096], z[4096], acc[4096];
} shockrec;

static int keep_shock(void *user, double t, const double *q, const double *v, const double *a)
{
    (void)v;
    shockrec *r = user;
    if (r->k < 4096) {
        r->t[r->k] = t;
        r->z[r->k] = q[2];
        r->acc[r->k] = a[2];
        r->k++;
    }
    return 0;
}

static void test_floor_shock(void)
{
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) }\n"
        "mount g { connect ground to b at b.cg; stiffness 4e4; rotational stiffness 100 }\n"
        "base { acceleration (0, 0, 15 gn) * halfsine(start = 5 ms, width = 11 ms) }\n"
        "analysis transient { end 0.3 s; step 0.25 ms; output acceleration }\n";
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = mrb_parse_string("shock.mrb", src, NULL, 0, d);
    if (!TRUE("floor shock model parses", m != NULL)) {
        mrb_diag_free(&d);
        return;
    }
    mrb_system sys;
    mrb_assemble(m, &sys, d);
    shockrec *r = calloc(1, sizeof *r);
    mrb_transient_stats st;
    TRUE("floor shock runs", mrb_transient(m, &sys, &m->analysis[0], keep_shock, r, &st, d) == 0);
    double A = 15 * 9.80665, tau = 0.011, t0 = 0.005, w = sqrt(4e4 / 10), W = M_PI / tau;
    double zt = -A / (w * w - W * W) * (sin(W * tau) - W / w * sin(w * tau));
    double vt = -A / (w * w - W * W) * (W * cos(W * tau) - W * cos(w * tau));
    double peak = 0, err = 0, aerr = 0;
    for (long i = 0; i < r->k; i++) {
        double s = r->t[i] - t0, z;
        if (s < 0)
            z = 0;
        else if (s < tau)
            z = -A / (w * w - W * W) * (sin(W * s) - W / w * sin(w * s));
        else
            z = zt * cos(w * (s - tau)) + vt / w * sin(w * (s - tau));
        peak = fmax(peak, fabs(z));
        err = fmax(err, fabs(r->z[i] - z));
        aerr = fmax(aerr, fabs(r->acc[i] + w * w * r->z[i]));
    }
    printf("half-sine floor shock: max error %.3g of peak %.3g (%.2g relative)\n", err, peak, err / peak);
    TRUE("floor shock: relative motion to 1e-6 of its peak", err <= 1e-6 * peak);
    TRUE("floor shock: absolute acceleration = -w^2 z", aerr <= 1e-6 * w * w * peak);
    free(r);
    mrb_system_free(&sys);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

int main(void)
{
    test_floor_shock();
    test_sdof_pulse(0);
    test_sdof_pulse(1);
    test_shock_pulses(0);
    test_shock_pulses(1);
    test_rattle_space();
    test_prism_expm();
    test_energy();
    test_chain_step(0);
    test_chain_step(1);
    return check_done("test_transient");
}
