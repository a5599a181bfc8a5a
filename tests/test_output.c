/* test_output.c -- the functions that make model text inert where it meets
 * another language: a CSV field a spreadsheet would run as a formula, a
 * gnuplot string with quotes, back-quotes and line breaks, and control
 * characters on a terminal (issue 17, item 1); the torque-roll report's
 * choice of the mode most like a roll about the TRA; and the flat API of
 * flat.c, its handle, matrices, modes, rows and messages (under ASan, with
 * no leak); mrb_fmt_g against glibc's printf, which rounds exactly; and
 * mrb_csv_rows, whose rows formatted on threads must be one thread's text. */
#include "config.h"
#include "mrb.h"
#include "mrb_handle.h"
#include "base/util.h"
#include "output/out.h"
#include "check.h"
#include "fixture.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void (*writer)(FILE *f, const char *s);

/* what w writes for s */
static char *written(writer w, const char *s)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    w(f, s);
    fclose(f);
    return buf;
}

static void expect(const char *what, writer w, const char *in, const char *want)
{
    char *got = written(w, in);
    int ok = !strcmp(got, want);
    if (!ok)
        printf("  %s: wrote [%s], want [%s]\n", what, got, want);
    TRUE(what, ok);
    free(got);
}

/* A body on four mounts below its centre: its x and y translations couple
 * with small pitch and roll, so the lowest mode turns a little exactly about
 * the TRA (Y) while moving mostly along X (its angle 0, its rotation 0.6 %);
 * the roll about Y is mode 4 at 15.6 Hz.  The report must name the roll mode, not the translation
 * whose small rotation lies on the axis. */
static void test_tra_choice(void)
{
    const char *src = "body e { mass 100 kg; inertia (10, 12, 14) kg*m^2 }\n"
                      "for i in 0..1 { for j in 0..1 {\n"
                      "  mount m[i, j] { connect ground to e at ((2 * i - 1) * 0.3, (2 * j - 1) * 0.3, -0.3) m; "
                      "stiffness (2e4, 3e4, 3e5) N/m }\n"
                      "} }\n"
                      "analysis modal { torque_roll e = (0, 1, 0) }\n";
    fixture fx;
    if (!setup(&fx, src, stdout))
        return;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    TRUE("tra: modal runs", mrb_run_modal(f, fx.m, &fx.sys, &fx.m->analysis[0], NULL, fx.d) == 0);
    fclose(f);
    /* the mode whose rotation about Y carries most of its energy */
    mrb_modal r;
    int want = -1;
    double best = 0;
    if (mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0) {
        for (int k = 0; k < r.nmodes; k++) {
            double ey = r.energy[(size_t)k * 6 + 4];
            if (ey > best) {
                best = ey;
                want = k + 1;
            }
        }
        mrb_modal_free(&r);
    }
    char line[64];
    snprintf(line, sizeof line, "most like a roll about the TRA: mode %d ", want);
    TRUE("tra: the roll mode is named, not a translation with a little rotation on the axis",
         buf && strstr(buf, line) != NULL);
    const char *rep = buf ? strstr(buf, "torque-roll axis") : NULL, *l1 = rep ? strstr(rep, "\n     1 ") : NULL;
    double f1 = 0, ang1 = -1, rot1 = -1;
    TRUE("tra: mode 1 turns about the TRA (angle 0, little rotation) and is not named",
         l1 && sscanf(l1 + 1, "%*d %lf %lf %lf", &f1, &ang1, &rot1) == 3 && ang1 == 0 && rot1 < 5 && want != 1);
    free(buf);
    teardown(&fx);
}

/* The flat API on a block on one mount: a -D override, M and K with both
 * triangles, the modes, the rows of a transient and a frequency response,
 * and the messages of calls that fail. */
static void test_flat(void)
{
    static const char src[] =
        "let k = 10 kN/m\n"
        "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
        "mount m { connect ground to b at (0, 0, 0); stiffness (k, k, k); damping (20 N*s/m, 20 N*s/m, 20 N*s/m) }\n"
        "load push { on b at (0, 0, 0); force (0, 0, 10 N) * step(0 s) }\n"
        "load shake { on b at (0, 0, 0); force (0, 0, 1 N) * sine(5 Hz) }\n"
        "analysis modal\n"
        "analysis transient { loads \"push\"; end 0.1 s; step 10 ms }\n"
        "analysis frequency { loads \"shake\"; from 1 Hz to 10 Hz; points 5 }\n";
    const char *names[1] = {"k"}, *values[1] = {"40 kN/m"};
    mrb_handle *h = mrb_handle_open("flat.mrb", src, names, values, 1, NULL);
    if (!TRUE("flat: the model opens", mrb_handle_ok(h))) {
        printf("%s", mrb_handle_messages(h));
        mrb_handle_close(&h);
        return;
    }
    TRUE("flat: 6 DOFs", mrb_handle_ndof(h, 0) == 6 && mrb_handle_ndof(h, 1) == 6);
    TRUE("flat: DOF labels", !strcmp(mrb_handle_dof(h, 0, 2), "b.z") && !mrb_handle_dof(h, 0, 6));
    long nr, nc;
    const long *p, *i;
    const double *x;
    TRUE("flat: K", mrb_handle_matrix(h, 'K', &nr, &nc, &p, &i, &x) == 0 && nr == 6 && nc == 6);
    CLOSE("flat: K_zz is the overridden k", x[p[2]], 4e4, 1e-15, 0);
    TRUE("flat: M", mrb_handle_matrix(h, 'M', &nr, &nc, &p, &i, &x) == 0 && p[6] == 6);
    CLOSE("flat: M_xx", x[0], 10, 1e-15, 0);
    TRUE("flat: T is the identity", mrb_handle_matrix(h, 'T', &nr, &nc, &p, &i, &x) == 0 && p[6] == 6 && x[5] == 1);
    TRUE("flat: no matrix Q", mrb_handle_matrix(h, 'Q', &nr, &nc, &p, &i, &x) == -1 &&
                                  strstr(mrb_handle_messages(h), "no matrix 'Q'"));
    int ord, nm, nrig;
    long nd;
    const double *f, *phi, *en;
    TRUE("flat: three analyses", mrb_handle_nanalysis(h) == 3 && mrb_handle_analysis(h, 1, &ord) == MRB_AN_TRANSIENT &&
                                     ord == 1 && mrb_handle_analysis(h, 3, &ord) == -1);
    TRUE("flat: modes", mrb_handle_modes(h, -1, 0, &nm, &nrig, &nd, &f, &phi, &en) == 0 && nm == 6 && nd == 6);
    CLOSE("flat: the highest mode is sqrt(k / m)", f[5], sqrt(4e4 / 10) / (2 * M_PI), 1e-10, 0);
    int ncol;
    const double *v;
    TRUE("flat: a transient", mrb_handle_run(h, -1, MRB_AN_TRANSIENT, &nr, &ncol, &v) == 0 && nr == 11 && ncol == 7);
    TRUE("flat: its columns",
         !strcmp(mrb_handle_column(h, 0), "time [s]") && !strcmp(mrb_handle_column(h, 3), "b.z [m]"));
    CLOSE("flat: its last time", v[10 * 7], 0.1, 1e-12, 0);
    TRUE("flat: its report", strstr(mrb_handle_report(h), "transient response") != NULL);
    TRUE("flat: a frequency response", mrb_handle_run(h, 2, MRB_AN_FREQUENCY, &nr, &ncol, &v) == 0 && nr == 5 &&
                                           !strcmp(mrb_handle_column(h, 0), "f [Hz]"));
    TRUE("flat: the transient is not a frequency response",
         mrb_handle_run(h, 1, MRB_AN_FREQUENCY, &nr, &ncol, &v) == -1 &&
             strstr(mrb_handle_messages(h), "is not an 'analysis frequency'"));
    TRUE("flat: no static rows", mrb_handle_run(h, 0, MRB_AN_STATIC, &nr, &ncol, &v) == -1);
    mrb_handle_close(&h);
    TRUE("flat: closed", h == NULL);
    h = mrb_handle_open("bad.mrb", "body b { mass 1 kg; inertia (1, 1, 1) kg*m^2; color red }\n", NULL, NULL, 0, NULL);
    TRUE("flat: a bad model gives a located error", h && !mrb_handle_ok(h) &&
                                                       strstr(mrb_handle_messages(h), "bad.mrb:1:") &&
                                                       mrb_handle_ndof(h, 0) == 0);
    TRUE("flat: and refuses matrices", mrb_handle_matrix(h, 'K', &nr, &nc, &p, &i, &x) == -1);
    mrb_handle_close(&h);
    mrb_handle_close(&h);
}

/* mrb_fmt_g(x, p) must be the text of snprintf's "%.*g" (C11 7.21.6.1,
 * glibc rounds the exact binary value, ties to even) for every x and p:
 * random bit patterns over the whole range, random values of each decade
 * from 1e-40 to 1e40, decimal ties that are exact in binary (k + 1/2 at
 * every precision, 1234567890125 at 12 digits, 0.125, 2.5), and the
 * neighbours of the powers of ten and of 9.99..95, where the exponent of
 * the rounded value changes. */
static void check_fmt(double x, int p, long *bad)
{
    char want[64], got[MRB_FMT_G_SIZE];
    int nw = snprintf(want, sizeof want, "%.*g", p, x), ng = mrb_fmt_g(got, x, p);
    if (ng != nw || strcmp(got, want)) {
        if (*bad < 5)
            printf("  mrb_fmt_g(%a, %d) = [%s], printf [%s]\n", x, p, got, want);
        ++*bad;
    }
}

static void test_fmt_g(void)
{
    long bad = 0, n = 0;
    uint64_t s = 0x243f6a8885a308d3ULL;
    for (int i = 0; i < 300000; i++, n++) {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        uint64_t bits = s;
        double x;
        memcpy(&x, &bits, sizeof x);
        check_fmt(x, 1 + i % 17, &bad);
        double u = (double)(s >> 11) / 9007199254740992.0;  /* [0, 1) */
        check_fmt((i & 1 ? -1 : 1) * (1 + 9 * u) * pow(10, i % 81 - 40), 1 + i % 17, &bad);
        check_fmt((1 + 9 * u) * pow(10, i % 31 - 15), 12, &bad);
    }
    static const double fixed[] = {0.0, -0.0, 0.5, 1.5, 2.5, 0.125, 1234567890125.0, 1e-5, 1e-4, 9.5, 0.0001,
                                   99999999999.5, 999999999999.5, 9.9999999999995, 0.00099999999999995,
                                   1e22, 1e23, DBL_MAX, DBL_MIN, 5e-324, INFINITY, -INFINITY, NAN};
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
        for (int p = 0; p <= 18; p++, n++)
            check_fmt(fixed[i], p, &bad);
    for (int e = -30; e <= 30; e++)
        for (int p = 1; p <= 17; p++) {
            double t = pow(10, e);
            for (int k = -3; k <= 3; k++, n++) {
                double x = t;
                for (int j = 0; j < abs(k); j++)
                    x = nextafter(x, k < 0 ? 0 : INFINITY);
                check_fmt(x, p, &bad);
            }
            for (int k = 1; k <= 19; k += 2, n++) {             /* the ties (k + 1/2) 10^e, exact for e >= 0 */
                double x = (k / 2 + 0.5) * t;
                check_fmt(x, p, &bad);
                check_fmt(nextafter(x, 0), p, &bad);
            }
        }
    if (bad)
        printf("  %ld of %ld values differ from printf\n", bad, n);
    TRUE("mrb_fmt_g writes what printf's %.*g writes", bad == 0);
}

/* mrb_csv_rows: a table's rows formatted in chunks on threads and written
 * in order must be the text one thread writes, whatever the number of
 * threads and wherever the last chunk ends. */
static void csv_row(FILE *f, long i, void *user)
{
    const double *scale = user;
    fprintf(f, "r%ld", i);
    mrb_csv_g(f, *scale * (double)i * (double)i, 12);
    fputc('\n', f);
}

static char *rows_text(long n, const char *threads)
{
    char *buf = NULL;
    size_t len = 0;
    double scale = 0.37;
    setenv("MRB_THREADS", threads, 1);
    FILE *f = open_memstream(&buf, &len);
    int rc = mrb_csv_rows(f, n, csv_row, &scale);
    fclose(f);
    unsetenv("MRB_THREADS");
    TRUE("csv rows: written", rc == 0);
    return buf;
}

static void test_csv_rows(void)
{
    static const long sizes[] = {0, 1, 5000, 32768, 100003, 262144};
    for (size_t k = 0; k < sizeof sizes / sizeof *sizes; k++) {
        char *one = rows_text(sizes[k], "1");
        for (int t = 2; t <= 5; t += 3) {
            char th[4];
            snprintf(th, sizeof th, "%d", t);
            char *many = rows_text(sizes[k], th), label[120];
            snprintf(label, sizeof label, "csv rows: %ld rows on %d threads are those of one", sizes[k], t);
            TRUE(label, !strcmp(one, many));
            free(many);
        }
        free(one);
    }
}

int main(void)
{
    test_fmt_g();
    test_csv_rows();
    test_tra_choice();
    test_flat();
    /* CSV (RFC 4180; OWASP's advice on formula injection) */
    expect("csv: a plain field", mrb_csv_field, "b.x [m]", "b.x [m]");
    expect("csv: a comma quotes", mrb_csv_field, "c[3,4].x", "\"c[3,4].x\"");
    expect("csv: a quote doubles", mrb_csv_field, "a\"b", "\"a\"\"b\"");
    expect("csv: = starts no formula", mrb_csv_field, "=HYPERLINK(\"x\")", "\"'=HYPERLINK(\"\"x\"\")\"");
    expect("csv: + starts no formula", mrb_csv_field, "+1", "\"'+1\"");
    expect("csv: - starts no formula", mrb_csv_field, "-2+3", "\"'-2+3\"");
    expect("csv: @ starts no formula", mrb_csv_field, "@SUM(A1)", "\"'@SUM(A1)\"");
    expect("csv: a tab starts no formula", mrb_csv_field, "\t=1", "\"'\t=1\"");
    /* gnuplot: single quotes run nothing; ' becomes U+2019 (gnuplot 5.4
       misreads two doubled quotes in a row); a line break would end the
       command */
    expect("gnuplot: plain", mrb_gp_string, "prism", "'prism'");
    expect("gnuplot: a quote", mrb_gp_string, "x' . system('id') . '",
           "'x\xe2\x80\x99 . system(\xe2\x80\x99id\xe2\x80\x99) . \xe2\x80\x99'");
    expect("gnuplot: an acceleration's two primes", mrb_gp_string, "b.z''", "'b.z\xe2\x80\x99\xe2\x80\x99'");
    expect("gnuplot: back-quotes stay text", mrb_gp_string, "a `touch p` b", "'a `touch p` b'");
    expect("gnuplot: a line break", mrb_gp_string, "x\nsystem 'id'\n#", "'x system \xe2\x80\x99id\xe2\x80\x99 #'");
    expect("gnuplot: a double quote and a backslash", mrb_gp_string, "a\"b\\", "'a\"b\\'");
    /* the terminal */
    expect("terminal: ESC and BEL", mrb_fputs_printable, "bell\a esc\033[31m", "bell? esc?[31m");
    expect("terminal: UTF-8 stays", mrb_fputs_printable, "Pumpe \xc3\xa4", "Pumpe \xc3\xa4");
    return check_done("test_output");
}
