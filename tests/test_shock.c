/* test_shock.c -- shock response spectra against closed forms and a
 * second method: Smallwood's filter against a direct integration of the
 * SDOF, the spectra of a rectangular and of a half-sine pulse against
 * their closed forms (maximax 2 of a long rectangle, residual zeros at
 * f tau = 1, 2, 3; the half sine's residual 4 f tau |cos(pi f tau)| /
 * |1 - 4 f^2 tau^2|), and the spectra a transient writes of its base. */
#include "config.h"
#include "mrb.h"
#include "check.h"
#include "fixture.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The absolute acceleration of a base-driven SDOF (f, zeta), the base
 * acceleration x linear between samples, by classical RK4 with 200 steps
 * a sample: its largest magnitude, over every RK4 step or (at_samples)
 * over the sample times only. */
static double direct_peak(const double *x, long n, double dt, double f, double zeta, int at_samples)
{
    double w = 2 * M_PI * f, z = 0, v = 0, peak = 0;
    const int sub = 200;
    double h = dt / sub;
    for (long i = 0; i + 1 < n + 4000; i++) {
        double x0 = i < n ? x[i] : 0, x1 = i + 1 < n ? x[i + 1] : 0;
        for (int s = 0; s < sub; s++) {
            /* z'' = -2 zeta w z' - w^2 z - u, z relative; absolute = z'' + u */
            double u0 = x0 + (x1 - x0) * s / sub, um = x0 + (x1 - x0) * (s + 0.5) / sub,
                   u1 = x0 + (x1 - x0) * (s + 1.0) / sub;
            double k1z = v, k1v = -2 * zeta * w * v - w * w * z - u0;
            double k2z = v + h / 2 * k1v, k2v = -2 * zeta * w * k2z - w * w * (z + h / 2 * k1z) - um;
            double k3z = v + h / 2 * k2v, k3v = -2 * zeta * w * k3z - w * w * (z + h / 2 * k2z) - um;
            double k4z = v + h * k3v, k4v = -2 * zeta * w * k4z - w * w * (z + h * k3z) - u1;
            z += h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z);
            v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
            if (!at_samples)
                peak = fmax(peak, fabs(-2 * zeta * w * v - w * w * z));
        }
        peak = fmax(peak, fabs(-2 * zeta * w * v - w * w * z));
    }
    return peak;
}

/* The filter against the direct integration, on a record of no
 * particular shape (a decaying chirp with a step in it), at five
 * frequencies and two dampings. */
static void test_filter(void)
{
    const double dt = 1e-4;
    const long n = 3000;
    double *x = malloc((size_t)n * sizeof *x);
    for (long i = 0; i < n; i++) {
        double t = (double)i * dt;
        x[i] = exp(-8 * t) * sin(2 * M_PI * (20 + 400 * t) * t) + (t > 0.1 && t < 0.15 ? 0.3 : 0);
    }
    const double f[5] = {7, 33, 120, 400, 900}, q[2] = {10, 50};
    double worst = 0, miss = 0;
    for (int j = 0; j < 2; j++) {
        double out[25];
        mrb_srs(x, n, 1, dt, n, q[j], f, 5, out);
        for (int k = 0; k < 5; k++) {
            /* the filter is exact at the samples: its peak over them is the
               direct one's over them; the continuous peak between samples
               is at most (pi f dt)^2 / 2 above it */
            double at = direct_peak(x, n, dt, f[k], 1 / (2 * q[j]), 1);
            double cont = direct_peak(x, n, dt, f[k], 1 / (2 * q[j]), 0);
            CLOSE("srs: Smallwood's filter against RK4 at the samples", out[5 * k], at, 1e-6, 0);
            TRUE("srs: the peak between samples within (pi f dt)^2 / 2",
                 cont >= out[5 * k] * (1 - 1e-9) && cont <= out[5 * k] * (1 + 0.5 * pow(M_PI * f[k] * dt, 2) + 1e-9));
            worst = fmax(worst, fabs(out[5 * k] - at) / at);
            miss = fmax(miss, (cont - out[5 * k]) / cont);
        }
    }
    printf("srs filter: against RK4 at the samples within %.1e (7 to 900 Hz, Q 10 and 50); the peak between samples "
           "at most %.1e above\n", worst, miss);
    free(x);
}

/* Closed forms of an undamped oscillator (Q = 1e6): a rectangular pulse of
 * duration tau has the residual 2 |sin(pi f tau)| and a maximax of 2 for
 * f tau >= 1/2; with Q = 10 a long one peaks at 1 + exp(-pi zeta /
 * sqrt(1 - zeta^2)); a half sine's residual is 4 f tau |cos(pi f tau)| /
 * |1 - 4 f^2 tau^2| (Harris' Shock and Vibration Handbook, chapter 23). */
static void test_closed_forms(void)
{
    const double dt = 1e-5, tau = 0.01;
    const long n = 40000, np = (long)(tau / dt + 0.5);
    double *rect = calloc((size_t)n, sizeof *rect), *hs = calloc((size_t)n, sizeof *hs);
    for (long i = 0; i < np; i++) {
        rect[i] = 1;
        hs[i] = sin(M_PI * (double)i / (double)np);
    }
    rect[np] = 0;                             /* the edge: linear over one sample, both ways */
    const double ft[7] = {0.3, 0.5, 1, 1.5, 2, 2.5, 3};
    double f[7], out[35];
    for (int k = 0; k < 7; k++)
        f[k] = ft[k] / tau;
    mrb_srs(rect, n, 1, dt, np + 1, 1e6, f, 7, out);
    double worst = 0;
    for (int k = 0; k < 7; k++) {
        double res = 2 * fabs(sin(M_PI * ft[k]));
        CLOSE("srs: rectangle's residual 2 |sin(pi f tau)|", out[5 * k + 3], res, 0, 2e-3 * 2);
        worst = fmax(worst, fabs(out[5 * k + 3] - res) / 2);
        if (ft[k] >= 0.5)
            CLOSE("srs: a rectangle's maximax is 2 for f tau >= 1/2", out[5 * k], 2, 2e-3, 0);
    }
    printf("srs: rectangle's residual within %.1e of 2 |sin(pi f tau)|, zeros at f tau = 1, 2, 3: %.1e %.1e %.1e\n",
           worst, out[5 * 2 + 3], out[5 * 4 + 3], out[5 * 6 + 3]);
    /* with damping (Q = 10) a long rectangle's primary peak is the step's:
       the absolute acceleration 1 - exp(-zeta w t) (cos w_d t - zeta' sin
       w_d t), zeta' = zeta / sqrt(1 - zeta^2), largest in its first half
       period (found on 1e6 points of that closed form) */
    double zeta = 0.05, zp = zeta / sqrt(1 - zeta * zeta), o1[5], f1 = 10 / tau, best = 0;
    for (long i = 0; i <= 1000000; i++) {
        double th = M_PI * 1.5 * (double)i / 1e6;  /* w_d t */
        best = fmax(best, 1 - exp(-zp * th) * (cos(th) - zp * sin(th)));
    }
    mrb_srs(rect, n, 1, dt, np + 1, 10, &f1, 1, o1);
    CLOSE("srs: a long rectangle at Q = 10 peaks as the step's absolute acceleration", o1[1], best, 2e-3, 0);
    printf("srs: a long rectangle at Q = 10: primary peak %.6f, the step's %.6f (1 + exp(-pi zeta') = %.6f is the "
           "relative motion's)\n", o1[1], best, 1 + exp(-M_PI * zp));
    mrb_srs(hs, n, 1, dt, np, 1e6, f, 7, out);
    worst = 0;
    for (int k = 0; k < 7; k++) {
        double x = ft[k], res = fabs(1 - 4 * x * x) > 1e-9 ? 4 * x * fabs(cos(M_PI * x)) / fabs(1 - 4 * x * x) : M_PI / 2;
        CLOSE("srs: half sine's residual 4 f tau |cos(pi f tau)| / |1 - 4 f^2 tau^2|", out[5 * k + 3], res, 0, 1e-4);
        worst = fmax(worst, fabs(out[5 * k + 3] - res));
    }
    printf("srs: half sine's residual within %.1e of its closed form (f tau = 0.5 is pi / 2)\n", worst);
    free(rect);
    free(hs);
}

/* Through a transient: the spectra written for a base half sine are the
 * filter's of the same pulse, and the response of a stiff isolator is
 * the input (its spectrum follows the input's). */
static void test_transient_srs(void)
{
    char dir[] = "/tmp/mrb-srs-XXXXXX";
    if (!TRUE("srs: a folder", mkdtemp(dir) != NULL))
        return;
    const char *src =
        "body box { mass 20 kg; inertia (0.3, 0.3, 0.3) }\n"
        "mount m { connect ground to box at box.cg; stiffness 2e5 N/m; damping 60 N*s/m; rotational stiffness 1e3 }\n"
        "base shock { acceleration (0, 0, 20 gn) * halfsine(start = 5 ms, width = 10 ms) }\n"
        "analysis transient { end 0.3 s; step 0.01 ms; srs 5 Hz to 2000 Hz; srs_points 25; srs_q 1e6; output mounts }\n";
    fixture fx;
    if (setup(&fx, src, stdout)) {
        FILE *null = fopen("/dev/null", "w");
        TRUE("srs: the transient runs", mrb_run_transient(null, fx.m, &fx.sys, &fx.m->analysis[0], dir, fx.d) == 0);
        fclose(null);
        char path[300];
        snprintf(path, sizeof path, "%s/srs.csv", dir);
        FILE *f = fopen(path, "r");
        TRUE("srs: srs.csv written", f != NULL);
        char line[8192];
        int rows = 0;
        double worst = 0, ratio = 0;
        while (f && fgets(line, sizeof line, f)) {
            if (rows++ == 0)
                continue;
            /* f, base.z'' (5), box.x'' box.y'' box.z'' (5 each), m.FP m.FQ m.FR (5 each) */
            double fr = strtod(line, NULL), v[35];
            char *p = strchr(line, ',');
            for (int k = 0; k < 35 && p; k++) {
                v[k] = strtod(p + 1, NULL);
                p = strchr(p + 1, ',');
            }
            /* the mount is the only force on the box: m.FR = -m box.z'', so
               its spectrum is the mass times the box's */
            ratio = fmax(ratio, fabs(v[30] / (20 * v[15]) - 1));
            double x = fr * 0.01, res = fabs(1 - 4 * x * x) > 1e-9 ? 4 * x * fabs(cos(M_PI * x)) / fabs(1 - 4 * x * x)
                                                                   : M_PI / 2;
            worst = fmax(worst, fabs(v[3] / (20 * 9.80665) - res));
        }
        if (f)
            fclose(f);
        TRUE("srs: 25 frequencies and a header", rows == 26);
        CLOSE("srs: the base's residual spectrum through the transient", worst, 0, 0, 2e-3);
        printf("srs: a transient's base half sine, residual within %.1e of the closed form (the 0.01 ms step)\n", worst);
        CLOSE("srs: the mount's force spectrum is the box's mass times its acceleration's", ratio, 0, 0, 1e-9);
    }
    teardown(&fx);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    TRUE("srs: folder removed", system(cmd) == 0);
}

/* The same pulse as a half sine and as a table read from a CSV file (in
 * ms and gn, by column names): the same spectra, and the record's net
 * velocity change is named. */
static void test_csv_pulse(void)
{
    char dir[] = "/tmp/mrb-csv-XXXXXX";
    if (!TRUE("csv: a folder", mkdtemp(dir) != NULL))
        return;
    char path[300], model[300];
    snprintf(path, sizeof path, "%s/shock.csv", dir);
    snprintf(model, sizeof model, "%s/m.mrb", dir);
    FILE *f = fopen(path, "w");
    fprintf(f, "# a half sine of 20 gn for 11 ms from 5 ms, every 0.01 ms\nt [ms],a [g]\n");
    for (int i = 0; i <= 3000; i++) {
        double t = 0.01 * i;
        fprintf(f, "%.4f,%.15g\n", t, t >= 5 && t < 16 ? 20 * sin(M_PI * (t - 5) / 11) : 0.0);
    }
    fclose(f);
    const char *src =
        "body box { mass 20 kg; inertia (0.3, 0.3, 0.3) }\n"
        "mount m { connect ground to box at box.cg; stiffness 2e5 N/m; damping 60 N*s/m; rotational stiffness 1e3 }\n"
        "base rec { acceleration (0, 0, 1 gn) * table(\"shock.csv\", time = \"t [ms]\", value = \"a [g]\", "
        "time_unit = 1 ms) }\n"
        "base hs { acceleration (0, 0, 20 gn) * halfsine(start = 5 ms, width = 11 ms) }\n"
        "analysis transient { loads \"rec\"; end 0.2 s; step 0.05 ms; srs 5 Hz to 2000 Hz; srs_points 40 }\n"
        "analysis transient { loads \"hs\"; end 0.2 s; step 0.05 ms; srs 5 Hz to 2000 Hz; srs_points 40 }\n";
    mrb_diag *d = mrb_diag_new(NULL);
    mrb_model *m = mrb_parse_string(model, src, NULL, 0, d);
    TRUE("csv: the model with a table read from a file parses", m != NULL);
    TRUE("csv: the record's net velocity change is named", strstr(mrb_diag_text(d), "changes the base's velocity by 1.37") != NULL);
    mrb_system sys;
    memset(&sys, 0, sizeof sys);
    if (m && mrb_assemble(m, &sys, d) == 0) {
        FILE *null = fopen("/dev/null", "w");
        for (int k = 0; k < 2; k++)
            TRUE("csv: the transients run", mrb_run_transient(null, m, &sys, &m->analysis[k], dir, d) == 0);
        fclose(null);
        double worst = 0;
        char p1[320], p2[320], l1[8192], l2[8192];
        snprintf(p1, sizeof p1, "%s/srs.csv", dir);
        snprintf(p2, sizeof p2, "%s/srs_2.csv", dir);
        FILE *a = fopen(p1, "r"), *b = fopen(p2, "r");
        int rows = 0;
        while (a && b && fgets(l1, sizeof l1, a) && fgets(l2, sizeof l2, b)) {
            if (rows++ == 0)
                continue;
            char *x = l1, *y = l2;
            for (int c = 0; c < 21; c++) {            /* f, then base and box's 3 axes: maximax is each fifth */
                double u = strtod(x, &x), v = strtod(y, &y);
                if (c > 0 && (c - 1) % 5 == 0 && fabs(v) > 0)
                    worst = fmax(worst, fabs(u - v) / fabs(v));
                x += *x == ',';
                y += *y == ',';
            }
        }
        if (a)
            fclose(a);
        if (b)
            fclose(b);
        TRUE("csv: 40 frequencies each", rows == 41);
        /* the table is the half sine linear between its 0.01 ms points: the
           box's motion differs by that interpolation, (pi 0.01 / 11)^2 / 8 ~ 1e-7 */
        CLOSE("csv: the maximax spectra of the CSV pulse and the half sine", worst, 0, 0, 5e-6);
        printf("csv: the same pulse from a CSV file and as halfsine(): maximax spectra within %.1e\n", worst);
    }
    mrb_system_free(&sys);
    mrb_model_free(&m);
    mrb_diag_free(&d);
    /* what spreadsheets write: a byte-order mark, CRLF, a trailing comma,
       no newline at the end; and one line of 300000 fields read in one pass */
    char bom[320], lng[320], m2[320];
    snprintf(bom, sizeof bom, "%s/bom.csv", dir);
    snprintf(lng, sizeof lng, "%s/long.csv", dir);
    snprintf(m2, sizeof m2, "%s/m2.mrb", dir);
    f = fopen(bom, "w");
    fputs("\xef\xbb\xbft,a,\r\n0,0,\r\n0.001,1,\r\n0.002,0,", f);
    fclose(f);
    f = fopen(lng, "w");
    for (int i = 0; i < 300000; i++)
        fputs(i ? ",1" : "0,1", f);
    fputs("\n1,0\n", f);
    fclose(f);
    d = mrb_diag_new(NULL);
    m = mrb_parse_string(m2, "body b { mass 1; inertia (1, 1, 1) }\n"
                             "load p { on b; force (0, 0, 1) * table(\"bom.csv\") }\n"
                             "load q { on b; force (0, 0, 1) * table(\"long.csv\") }\n", NULL, 0, d);
    TRUE("csv: a spreadsheet's file and a long line are read", m != NULL);
    if (m) {
        TRUE("csv: three rows, the header after the byte-order mark", m->load[0].term[0].f.n == 3 &&
             m->load[0].term[0].f.t[2] == 0.002 && m->load[0].term[0].f.v[1] == 1);
        TRUE("csv: two rows of the long file", m->load[1].term[0].f.n == 2);
    }
    mrb_model_free(&m);
    mrb_diag_free(&d);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    TRUE("csv: folder removed", system(cmd) == 0);
}

/* Response spectrum analysis of a cabinet on four isolators: the bounce
 * mode alone answers a vertical spectrum, so its acceleration is the
 * spectrum's value at its frequency (Gamma phi_z = 1) and its
 * displacement that over w^2; the effective masses of all modes sum to
 * the mass along each axis; for the lateral input two modes answer, and
 * SRSS, CQC and the absolute sum obey CQC^2 - SRSS^2 = rho (ABS^2 - SRSS^2)
 * with Der Kiureghian's rho (Der Kiureghian, Earthquake Engineering and
 * Structural Dynamics 9, 1981), close to SRSS for these well-separated
 * modes. */
static void test_spectrum(void)
{
    static const char *const how[3] = {"srss", "cqc", "abs"};
    double peak[3][2] = {{0}};
    for (int c = 0; c < 3; c++) {
        char src[2048];
        snprintf(src, sizeof src,
                 "body cab { shape box(0.6, 0.5, 1.2); density 800 kg/m^3; place corner(0, 0, 0) at (0, 0, 0) }\n"
                 "for i in 0..1 { for j in 0..1 {\n"
                 "  mount iso[i, j] { connect ground to cab at cab.corner(i, j, 0); stiffness (120, 120, 200) kN/m; loss 0.15 }\n"
                 "} }\n"
                 "analysis spectrum { combine %s; output mounts\n"
                 "  input z = spectrum((1 Hz, 2 gn), (10 Hz, 20 gn), (100 Hz, 50 gn))\n"
                 "  input y = spectrum((1 Hz, 1 gn), (10 Hz, 10 gn), (100 Hz, 25 gn)) }\n", how[c]);
        fixture fx;
        if (!setup(&fx, src, stdout))
            continue;
        mrb_spectrum_result r;
        if (TRUE("spectrum runs", mrb_spectrum(fx.m, &fx.sys, &fx.m->analysis[0], &r, fx.d) == 0)) {
            double mass = fx.m->body[0].mass, sum[3] = {0, 0, 0};
            for (int i = 0; i < r.nmodes; i++)
                for (int j = 0; j < 3; j++)
                    sum[j] += r.meff[3L * i + j];
            for (int j = 0; j < 3 && c == 0; j++)
                CLOSE("spectrum: the effective masses sum to the mass", sum[j], mass, 1e-12, 0);
            /* the bounce mode: the one with the whole vertical mass */
            int b = 0;
            for (int i = 0; i < r.nmodes; i++)
                if (r.meff[3L * i + 2] > r.meff[3L * b + 2])
                    b = i;
            CLOSE("spectrum: the bounce mode carries the whole mass", r.meff[3L * b + 2], mass, 1e-12, 0);
            double f = r.freq[b], sa = 2 * f * 9.80665, w = 2 * M_PI * f;   /* 2 gn at 1 Hz rising as f: log-log */
            for (int i = 0; i < r.ncol; i++) {
                if (!strcmp(r.label[i], "cab.z''"))
                    CLOSE("spectrum: one mode's acceleration is the spectrum at its frequency", r.peak[i], sa, 1e-12, 0);
                if (!strcmp(r.label[i], "cab.z"))
                    CLOSE("spectrum: its displacement is that over w^2", r.peak[i], sa / (w * w), 1e-12, 0);
                if (!strcmp(r.label[i], "cab.y"))
                    peak[c][0] = r.peak[i];
            }
            /* the two lateral modes, for rho */
            int m1 = -1, m2 = -1;
            for (int i = 0; i < r.nmodes; i++)
                if (r.meff[3L * i + 1] > 1e-9 * mass)
                    m1 < 0 ? (m1 = i) : (m2 = i);
            if (TRUE("spectrum: two modes answer the lateral input", m1 >= 0 && m2 >= 0))
                peak[c][1] = mrb_cqc_rho(2 * M_PI * r.freq[m1], 2 * M_PI * r.freq[m2], r.zeta[m1], r.zeta[m2]);
            mrb_spectrum_free(&r);
        }
        teardown(&fx);
    }
    /* cab.y answers the lateral input only (the vertical one moves it not) */
    double S = peak[0][0], C = peak[1][0], A = peak[2][0], rho = peak[1][1];
    CLOSE("spectrum: CQC^2 - SRSS^2 = rho (ABS^2 - SRSS^2)", fabs(C * C - S * S), rho * (A * A - S * S), 1e-9, 1e-30);
    CLOSE("spectrum: CQC near SRSS for well-separated modes", C, S, 0.02, 0);
    TRUE("spectrum: SRSS <= CQC here (the modes in phase) <= ABS", S <= C * (1 + 1e-12) && C <= A);
    /* rho: 1 for one mode, symmetric, small for separated modes */
    CLOSE("cqc: rho(w, w) = 1", mrb_cqc_rho(10, 10, 0.05, 0.05), 1, 1e-14, 0);
    CLOSE("cqc: rho is symmetric", mrb_cqc_rho(10, 12, 0.05, 0.02), mrb_cqc_rho(12, 10, 0.02, 0.05), 1e-12, 0);
    /* r = 2, zeta = 0.05: 8 zeta^2 (1 + r) r^1.5 / ((1 - r^2)^2 + 4 zeta^2 r (1 + r^2) + 8 zeta^2 r^2) */
    CLOSE("cqc: rho at a frequency ratio 2, zeta 5 %", mrb_cqc_rho(10, 20, 0.05, 0.05),
          8 * 0.0025 * 3 * pow(2, 1.5) / (9 + 4 * 0.0025 * 2 * 5 + 8 * 0.0025 * 4), 1e-12, 0);
    printf("spectrum: SRSS %.6g, CQC %.6g, ABS %.6g m; rho %.4g; CQC/SRSS - 1 = %.2e\n", S, C, A, rho, C / S - 1);
    /* one mode kept of the two the lateral input excites: 79 % of the mass,
       and a warning that says so */
    const char *src1 =
        "body cab { shape box(0.6, 0.5, 1.2); density 800 kg/m^3; place corner(0, 0, 0) at (0, 0, 0) }\n"
        "for i in 0..1 { for j in 0..1 {\n"
        "  mount iso[i, j] { connect ground to cab at cab.corner(i, j, 0); stiffness (120, 120, 200) kN/m; loss 0.15 }\n"
        "} }\n"
        "analysis spectrum { modes 1; input y = spectrum((1 Hz, 1 gn), (100 Hz, 25 gn)) }\n";
    fixture fx;
    if (!setup(&fx, src1, NULL))
        return;
    FILE *null = fopen("/dev/null", "w");
    TRUE("spectrum: one mode runs", mrb_run_spectrum(null, fx.m, &fx.sys, &fx.m->analysis[0], NULL, fx.d) == 0);
    fclose(null);
    TRUE("spectrum: less than 90 % of the mass along y is named",
         strstr(mrb_diag_text(fx.d), "carry 79.2 % of the mass along y") != NULL);
    teardown(&fx);
}

int main(void)
{
    test_spectrum();
    test_filter();
    test_closed_forms();
    test_transient_srs();
    test_csv_pulse();
    return check_done("test_shock");
}
