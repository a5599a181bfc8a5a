/* test_random.c -- the random vibration analysis against independent
 * computations: a force PSD on an SDOF (closed form and a fine numerical
 * integral of |H|^2 S), the force balance of a base-driven body (the force
 * on the ground is m times its acceleration at every frequency), relative
 * displacement against the SDOF's closed-form transfer function, two
 * correlated forces on a 2-DOF bounce-pitch body against the
 * cross-spectral formula with an independent 2 x 2 complex solve, and
 * fully correlated equal forces against one force of the sum; the modal
 * method against the direct one; the grid's convergence; the 3-sigma
 * travel warning. */
#include "config.h"
#include "mrb.h"
#include "check.h"
#include "fixture.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The column of output label in r, or -1. */
static int column(const mrb_random_result *r, const char *label)
{
    for (int i = 0; i < r->ncol; i++)
        if (!strcmp(r->label[i], label))
            return i;
    return -1;
}

/* The RMS of output label, or -1. */
static double rms_of(const mrb_random_result *r, const char *label)
{
    int i = column(r, label);
    TRUE(label, i >= 0);
    return i >= 0 ? r->rms[i] : -1;
}

/* Run the first random analysis of src into r; 0 on failure. */
static int run(const char *src, fixture *fx, mrb_random_result *r)
{
    memset(r, 0, sizeof *r);
    if (!setup(fx, src, stdout))
        return 0;
    for (int i = 0; i < fx->m->nanalysis; i++)
        if (fx->m->analysis[i].kind == MRB_AN_RANDOM)
            return TRUE("random runs", mrb_random(fx->m, &fx->sys, &fx->m->analysis[i], r, fx->d) == 0);
    TRUE("has a random analysis", 0);
    return 0;
}

/* sqrt of the integral of g over [a, b] by composite Simpson, n even */
static double simpson_rms(double (*g)(double, const void *), const void *p, double a, double b, long n)
{
    double h = (b - a) / (double)n, s = 0;
    for (long i = 0; i <= n; i++)
        s += (i == 0 || i == n ? 1 : i % 2 ? 4 : 2) * g(a + (double)i * h, p);
    return sqrt(s * h / 3);
}

typedef struct sdof { double m, k, c, S; } sdof;

/* |X/F|^2 S of an SDOF under a force */
static double force_disp(double f, const void *p)
{
    const sdof *s = p;
    double w = 2 * M_PI * f;
    double complex H = 1 / (s->k - s->m * w * w + I * s->c * w);
    return creal(H * conj(H)) * s->S;
}

/* |F_ground / F|^2 S: the mount passes (k + i c w) X */
static double force_ground(double f, const void *p)
{
    const sdof *s = p;
    double w = 2 * M_PI * f;
    double complex H = (s->k + I * s->c * w) / (s->k - s->m * w * w + I * s->c * w);
    return creal(H * conj(H)) * s->S;
}

/* |Z / A|^2 S of the deflection Z under a base acceleration A */
static double base_rel(double f, const void *p)
{
    const sdof *s = p;
    double w = 2 * M_PI * f;
    double complex H = -s->m / (s->k - s->m * w * w + I * s->c * w);
    return creal(H * conj(H)) * s->S;
}

/* A force PSD S0 N^2/Hz, white from 1 to 1000 Hz, on a 10 kg body on one
 * mount at its centre (k = 4e5 N/m, c = 200 N s/m vertically: f_n = 31.8
 * Hz, zeta = 0.05).  The displacement's RMS against the infinite-band
 * closed form S0 / (4 k c) (Crandall and Mark, Random Vibration in
 * Mechanical Systems, 1963: the integral of |H|^2 over all w is
 * pi / (k c)) and a fine Simpson integral over the band; the force on the
 * ground against (k + i c w) H. */
static void test_force_sdof(void)
{
    const sdof s = {10, 4e5, 200, 50};
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
        "mount m { connect ground to b at (0, 0, 0); stiffness (1e5, 1e5, 4e5) N/m; damping (40, 40, 200) N*s/m\n"
        "  rotational stiffness 1e4; rotational damping 5 }\n"
        "load shaker { on b; force (0, 0, -1) N }\n"
        "analysis random { from 1 Hz to 1000 Hz; points 300; output mounts; point p at b.cg\n"
        "  input shaker = psd((1 Hz, 50 N^2/Hz), (1000 Hz, 50 N^2/Hz)) }\n";
    fixture fx;
    mrb_random_result r;
    if (run(src, &fx, &r)) {
        double got = rms_of(&r, "m.dR"), want = simpson_rms(force_disp, &s, 1, 1000, 2000000);
        double closed = sqrt(s.S / (4 * s.k * s.c));
        CLOSE("force PSD: SDOF deflection RMS against the integral of |H|^2 S", got, want, 1e-4, 0);
        CLOSE("force PSD: near the infinite-band closed form S0 / (4 k c)", got, closed, 5e-3, 0);
        CLOSE("force PSD: the point's displacement is the deflection", rms_of(&r, "p.z"), got, 1e-12, 0);
        double fg = rms_of(&r, "ground.Fz"), fw = simpson_rms(force_ground, &s, 1, 1000, 2000000);
        CLOSE("force PSD: the force on the ground against (k + i c w) H", fg, fw, 1e-4, 0);
        CLOSE("force PSD: the mount's force is the ground's", rms_of(&r, "m.FR"), fg, 1e-12, 0);
        CLOSE("force PSD: the input's RMS", r.input_rms[0], sqrt(50 * 999.0), 1e-12, 0);
        printf("force PSD: deflection RMS %.7g m, integral %.7g (%.1e), closed form %.7g; ground %.7g N (%.1e)\n",
               got, want, fabs(got - want) / want, closed, fg, fabs(fg - fw) / fw);
    }
    mrb_random_free(&r);
    teardown(&fx);
}

/* A base acceleration PSD on an SDOF: the deflection against the
 * closed-form -m / (k - m w^2 + i c w) per unit of base acceleration, the
 * relative displacement of a point on the body equal to it, and at every
 * frequency the force balance of the body: the force it puts on the ground
 * is m times its absolute acceleration, so their PSDs differ by m^2. */
static void test_base_sdof(void)
{
    const sdof s = {10, 4e5, 200, 0.02 * 9.80665 * 9.80665};
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
        "mount m { connect ground to b at (0, 0, 0); stiffness (1e5, 1e5, 4e5) N/m; damping (40, 40, 200) N*s/m\n"
        "  rotational stiffness 1e4; rotational damping 5 }\n"
        "analysis random { from 5 Hz to 500 Hz; output mounts; point p at b.cg\n"
        "  input z = psd((5 Hz, 0.02 gn^2/Hz), (500 Hz, 0.02 gn^2/Hz)) }\n";
    fixture fx;
    mrb_random_result r;
    if (run(src, &fx, &r)) {
        double want = simpson_rms(base_rel, &s, 5, 500, 2000000);
        CLOSE("base PSD: SDOF deflection RMS against the closed-form transfer", rms_of(&r, "m.dR"), want, 1e-4, 0);
        CLOSE("base PSD: the point's relative displacement is the deflection", rms_of(&r, "p.z relative"),
              rms_of(&r, "m.dR"), 1e-12, 0);
        int g = column(&r, "ground.Fz"), a = column(&r, "b.z''");
        double worst = 0;
        for (int i = 0; g >= 0 && a >= 0 && i < r.nrow; i++) {
            double sg = r.S[(size_t)i * (size_t)r.ncol + (size_t)g], sa = r.S[(size_t)i * (size_t)r.ncol + (size_t)a];
            worst = fmax(worst, fabs(sg - 100 * sa) / (100 * sa));
        }
        TRUE("base PSD: ground and acceleration columns", g >= 0 && a >= 0);
        CLOSE("base PSD: S_ground = m^2 S_acceleration at every frequency", worst, 0, 0, 1e-10);
        printf("base PSD: deflection RMS %.7g m against %.7g; force balance to %.1e\n", rms_of(&r, "m.dR"), want,
               worst);
    }
    mrb_random_free(&r);
    teardown(&fx);
}

/* The bounce-pitch body: z and beta of a body of mass m, inertia J about
 * y, on vertical springs k1, k2 (dampers c1, c2) at x1, x2; two vertical
 * forces at xa and xb. */
typedef struct bp {
    double m, J, k[2], c[2], x[2], xa, xb, rho;
} bp;

static double S1(double f) { (void)f; return 20.0; }
static double S2(double f) { return 5.0 * pow(f / 2, 1.0); }  /* rising 3 dB/octave from 2 Hz */

/* z'' of the 2 x 2 model under a unit force at x (solved by Cramer's rule) */
static double complex bp_acc(const bp *p, double f, double x)
{
    double w = 2 * M_PI * f;
    double complex a11 = 0, a12 = 0, a22 = 0;
    for (int i = 0; i < 2; i++) {
        double complex kc = p->k[i] + I * w * p->c[i];
        a11 += kc;
        a12 -= kc * p->x[i];                  /* the point moves by z - x beta */
        a22 += kc * p->x[i] * p->x[i];
    }
    a11 -= p->m * w * w;
    a22 -= p->J * w * w;
    double complex b1 = 1, b2 = -x;           /* r x F about y: -x */
    double complex det = a11 * a22 - a12 * a12, z = (b1 * a22 - a12 * b2) / det;
    return -w * w * z;
}

static double bp_psd(double f, const void *v)
{
    const bp *p = v;
    double complex A1 = bp_acc(p, f, p->xa), A2 = bp_acc(p, f, p->xb);
    double s1 = S1(f), s2 = S2(f);
    return creal(A1 * conj(A1)) * s1 + creal(A2 * conj(A2)) * s2 + 2 * p->rho * sqrt(s1 * s2) * creal(A1 * conj(A2));
}

static void test_correlated(void)
{
    const bp p = {80, 6, {3e5, 2e5}, {300, 250}, {-0.4, 0.5}, -0.3, 0.45, 0.6};
    static const char *const body =
        "body b { mass 80 kg; inertia (5, 6, 7) kg*m^2 }\n"
        "mount front { connect ground to b at (-0.4, 0, 0); stiffness (0, 0, 3e5) N/m; damping (0, 0, 300) N*s/m }\n"
        "mount rear { connect ground to b at (0.5, 0, 0); stiffness (0, 0, 2e5) N/m; damping (0, 0, 250) N*s/m }\n"
        "mount hold { connect ground to b at (0, 0, 0); stiffness (1e5, 1e5, 0) N/m; damping (50, 50, 0) N*s/m\n"
        "  rotational stiffness (1e4, 0, 1e4); rotational damping (5, 0, 5) }\n";
    char src[2048];
    snprintf(src, sizeof src,
             "%sload l1 { on b at (-0.3, 0, 0); force (0, 0, 1) }\nload l2 { on b at (0.45, 0, 0); force (0, 0, 1) }\n"
             "analysis random { from 2 Hz to 200 Hz\n"
             "  input l1 = psd((2 Hz, 20 N^2/Hz), (200 Hz, 20 N^2/Hz))\n"
             "  input l2 = psd((2 Hz, 5 N^2/Hz), (200 Hz, 500 N^2/Hz))\n"
             "  correlation (l1, l2) = 0.6 }\n", body);
    fixture fx;
    mrb_random_result r;
    if (run(src, &fx, &r)) {
        double got = rms_of(&r, "b.z''"), want = simpson_rms(bp_psd, &p, 2, 200, 4000000);
        CLOSE("correlated forces: z'' RMS against the cross-spectral formula", got, want, 2e-4, 0);
        bp q = p;
        q.rho = 0;
        double un = simpson_rms(bp_psd, &q, 2, 200, 4000000);
        TRUE("correlated forces: the correlation matters here (more than 5 %)", fabs(want - un) > 0.05 * un);
        printf("correlated forces: z'' RMS %.7g m/s^2, formula %.7g (%.1e); uncorrelated it would be %.7g\n", got,
               want, fabs(got - want) / want, un);
    }
    mrb_random_free(&r);
    teardown(&fx);
    /* fully correlated equal forces at xa and xb are one force of twice
       the signal at their midpoint: PSD 4 S */
    double S[2][64];
    int nrow[2] = {0, 0};
    const char *labels[4] = {"b.z''", "b.beta''", "front.FR", "rear.dR"};
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 0)
            snprintf(src, sizeof src,
                     "%sload l1 { on b at (-0.3, 0, 0); force (0, 0, 1) }\nload l2 { on b at (0.45, 0, 0); force (0, 0, 1) }\n"
                     "analysis random { from 2 Hz to 200 Hz; output mounts\n"
                     "  input l1 = psd((2 Hz, 20 N^2/Hz), (200 Hz, 80 N^2/Hz))\n"
                     "  input l2 = psd((2 Hz, 20 N^2/Hz), (200 Hz, 80 N^2/Hz))\n"
                     "  correlation (l1, l2) = 1 }\n", body);
        else
            snprintf(src, sizeof src,
                     "%sload mid { on b at (0.075, 0, 0); force (0, 0, 2) }\n"
                     "analysis random { from 2 Hz to 200 Hz; output mounts\n"
                     "  input mid = psd((2 Hz, 80 N^2/Hz), (200 Hz, 320 N^2/Hz)) }\n", body);
        if (run(src, &fx, &r))
            for (int k = 0; k < 4; k++) {
                S[pass][k] = rms_of(&r, labels[k]);
                nrow[pass] = r.nrow;
            }
        mrb_random_free(&r);
        teardown(&fx);
    }
    TRUE("one force of the sum: the same grid", nrow[0] == nrow[1]);
    for (int k = 0; k < 4; k++)
        CLOSE("fully correlated equal forces are one force of their sum", S[0][k], S[1][k], 1e-9, 0);
}

/* The modal method: on a damped chain with Rayleigh (proportional)
 * damping it is exact with every mode, and close with the modes of the
 * band and the static residual; with joints it goes through T. */
static void test_modal(void)
{
    char src[4096], model[3000];
    snprintf(model, sizeof model,
             "let n = 8\n"
             "for i in 1..n { body c[i] { mass 20 kg; inertia (1, 1, 1) kg*m^2; at (i, 0, 0) m } }\n"
             "mount g { connect ground to c[1] at c[1].cg; stiffness (4e5, 3e5, 2e5) N/m; rotational stiffness 1e4 }\n"
             "for i in 1..n-1 { mount k[i] { connect c[i] to c[i+1] at (i + 0.5, 0, 0) m; stiffness (4e5, 3e5, 2e5) N/m;\n"
             "  rotational stiffness 1e4 } }\n"
             "damping rayleigh(2, 1e-4)\n"
             "load tip { on c[n]; force (0, 0.6, 0.8) }\n");
    double got[3][4];
    const char *labels[4] = {"c[1].y''", "c[8].z''", "k[3].FQ", "ground.Fz"};
    const char *how[3] = {"method direct", "method modal; modes 48", "method modal"};
    int nmodes[3] = {0, 0, 0};
    for (int pass = 0; pass < 3; pass++) {
        snprintf(src, sizeof src,
                 "%sanalysis random { from 1 Hz to 40 Hz; %s; output mounts; bodies \"c[1] c[8]\"\n"
                 "  input y = psd((1 Hz, 0.01 gn^2/Hz), (40 Hz, 0.01 gn^2/Hz))\n"
                 "  input tip = psd((1 Hz, 100 N^2/Hz), (40 Hz, 10 N^2/Hz))\n"
                 "  correlation (y, tip) = -0.3 }\n", model, how[pass]);
        fixture fx;
        mrb_random_result r;
        if (run(src, &fx, &r)) {
            for (int k = 0; k < 4; k++)
                got[pass][k] = rms_of(&r, labels[k]);
            nmodes[pass] = r.nmodes;
            TRUE("modal: says which method ran", r.method == (pass ? MRB_RANDOM_MODAL : MRB_RANDOM_DIRECT));
            if (pass == 2)
                TRUE("modal: the band's modes with a residual", r.residual == 1 && r.nmodes < 48);
        }
        mrb_random_free(&r);
        teardown(&fx);
    }
    double worst = 0;
    for (int k = 0; k < 4; k++) {
        CLOSE("modal with every mode equals direct (proportional damping)", got[1][k], got[0][k], 1e-9, 0);
        CLOSE("modal: the band's modes and the residual are close to direct", got[2][k], got[0][k], 2e-3, 0);
        worst = fmax(worst, fabs(got[2][k] - got[0][k]) / got[0][k]);
    }
    printf("modal random: every mode to direct %.1e; %d modes up to 1.5 x the band, residual: %.1e\n",
           fabs(got[1][0] - got[0][0]) / got[0][0], nmodes[2], worst);
}

/* The grid converges: the RMS of a lightly damped SDOF (zeta = 0.01) on a
 * white base input, from 25 to 800 logarithmic points besides the 59
 * placed across its resonance, against a Simpson integral with 4e6
 * intervals. */
static void test_convergence(void)
{
    const sdof s = {10, 4e5, 40, 1.0};
    double want = simpson_rms(base_rel, &s, 2, 2000, 4000000), err[6];
    const int pts[6] = {25, 50, 100, 200, 400, 800};
    printf("random grid convergence (zeta = 0.01):");
    for (int q = 0; q < 6; q++) {
        char src[1024];
        snprintf(src, sizeof src,
                 "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
                 "mount m { connect ground to b at (0, 0, 0); stiffness (1e5, 1e5, 4e5) N/m; damping (40, 40, 40) N*s/m\n"
                 "  rotational stiffness 1e4; rotational damping 5; travel (10, 10, 0.05) mm }\n"
                 "analysis random { from 2 Hz to 2000 Hz; points %d; output mounts\n"
                 "  input z = psd((2 Hz, 1 m^2/s^4/Hz), (2000 Hz, 1 m^2/s^4/Hz)) }\n", pts[q]);
        fixture fx;
        mrb_random_result r;
        err[q] = 1;
        if (run(src, &fx, &r))
            err[q] = fabs(rms_of(&r, "m.dR") - want) / want;
        printf(" %d points %.1e;", pts[q], err[q]);
        mrb_random_free(&r);
        teardown(&fx);
    }
    printf("\n");
    CLOSE("convergence: 200 points", err[3], 0, 0, 1e-4);
    CLOSE("convergence: 800 points", err[5], 0, 0, 1e-5);
    TRUE("convergence: the error falls with the points", err[5] < err[0]);
}

/* A mount whose 3-sigma deflection passes its travel is named. */
static void test_travel(void)
{
    const char *src =
        "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
        "mount m { connect ground to b at (0, 0, 0); stiffness (1e5, 1e5, 4e5) N/m; damping (40, 40, 200) N*s/m\n"
        "  rotational stiffness 1e4; rotational damping 5; travel (10, 10, 0.2) mm }\n"
        "analysis random { from 5 Hz to 500 Hz; output mounts\n"
        "  input z = psd((5 Hz, 0.02 gn^2/Hz), (500 Hz, 0.02 gn^2/Hz)) }\n";
    fixture fx;
    if (!setup(&fx, src, NULL))
        return;
    FILE *null = fopen("/dev/null", "w");
    TRUE("travel: runs", mrb_run_random(null, fx.m, &fx.sys, &fx.m->analysis[0], NULL, fx.d) == 0);
    fclose(null);
    const char *msg = mrb_diag_text(fx.d);
    TRUE("travel: the 3-sigma deflection passes 0.2 mm and is named",
         strstr(msg, "mount 'm' deflects") && strstr(msg, "along R at 3 sigma"));
    teardown(&fx);
}

int main(void)
{
    test_force_sdof();
    test_base_sdof();
    test_correlated();
    test_modal();
    test_convergence();
    test_travel();
    return check_done("test_random");
}
