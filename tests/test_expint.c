/* test_expint.c -- the exponential integrator ('method exponential',
 * solve/expint.c) against independent references: a two-body model's
 * response to a rect pulse, a ramp, a half sine, a sine far above its
 * frequencies and a base shock against
 * the dense exp() of the first-order system augmented with the exact
 * generator of each time function (dense_ref.h), at every output time to
 * 1e-9 of the peak; a damped 1-DOF oscillator's step response against its
 * closed form; IDA at rtol 1e-10 on a prism chain and on a model with a
 * joint; and the automatic choice: IDA for a stiff model, the exponential
 * for the prism chain. */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "check.h"
#include "solve/dense.h"

#include <cholmod.h>
#include <stdlib.h>
#include <string.h>

#include "record.h"
#include "trun.h"
#include "dense_ref.h"


static int simulate(run *r, const char *src, mrb_define *def, int ndef)
{
    memset(r, 0, sizeof *r);
    r->d = mrb_diag_new(stdout);
    r->m = strchr(src, '\n') ? mrb_parse_string("expint.mrb", src, def, ndef, r->d)
                             : mrb_parse_file(src, def, ndef, r->d);
    if (!TRUE("model parses", r->m != NULL) || !TRUE("model assembles", mrb_assemble(r->m, &r->sys, r->d) == 0))
        return 0;
    r->rec.n = r->sys.nfull;
    const mrb_analysis *a = &r->m->analysis[r->m->nanalysis - 1];
    return TRUE("transient runs", mrb_transient_direct(r->m, &r->sys, a, keep, &r->rec, &r->st, r->d) == 0);
}


/* ---- against the dense exponential --------------------------------------------- */

/* The time function of a reference as a generator z' = G z, g = z[0]:
 * value and slope on a line, or sin and cos of a sine; zero outside. */
typedef struct gen {
    int sine;                /* 0: a line z = (g, g'); 1: z = (sin, cos) of w (t - t0) */
    double t0, t1, w;        /* active on [t0, t1) */
    double g0, slope;        /* the line: g(t0), g' */
    double after;            /* the value held after t1 (a line's end) */
} gen;

static void gen_state(const gen *g, double t, double z[2], int *sine)
{
    *sine = g->sine;
    if (t < g->t0 - 1e-12 || t >= g->t1 - 1e-12) {
        *sine = 0;
        z[0] = t < g->t0 - 1e-12 ? 0 : g->after;
        z[1] = 0;
    } else if (g->sine) {
        z[0] = sin(g->w * (t - g->t0));
        z[1] = cos(g->w * (t - g->t0));
    } else {
        z[0] = g->g0 + g->slope * (t - g->t0);
        z[1] = g->slope;
    }
}

/* Max |q - q_ref| over the outputs of r against exp() of [A, M^-1 F e1'; 0, G]
 * stepped over each output interval (the generator's edges on the grid);
 * the peak in *peak.  F: the load shape of g, nfull values. */
static double dense_error(const run *r, const gen *g, const double *F, double *peak)
{
    int n = (int)r->sys.n, N = 2 * n + 2;
    double *K = mrb_dense_sym(r->sys.K, n), *C = mrb_dense_sym(r->sys.C, n), *M = mrb_dense_sym(r->sys.M, n);
    double *Mi = calloc((size_t)(n * n), sizeof *Mi), *MiK = malloc((size_t)(n * n) * sizeof *MiK),
           *MiC = malloc((size_t)(n * n) * sizeof *MiC), *Aa = malloc((size_t)(N * N) * sizeof *Aa),
           *E = malloc((size_t)(N * N) * sizeof *E), *x = calloc((size_t)N, sizeof *x),
           *xn = malloc((size_t)N * sizeof *xn), *mf = calloc((size_t)n, sizeof *mf), err = 0;
    inverse(n, M, Mi);
    matmul(n, Mi, K, MiK);
    matmul(n, Mi, C, MiC);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            mf[i] += Mi[i * n + j] * F[j];
    *peak = 0;
    for (long k = 1; k < r->rec.k; k++) {
        double t0 = r->rec.t[k - 1], h = r->rec.t[k] - t0, z[2];
        int sine;
        gen_state(g, t0, z, &sine);
        x[2 * n] = z[0];
        x[2 * n + 1] = z[1];
        first_order(n, MiK, MiC, mf, N, Aa);
        Aa[2 * n * N + 2 * n + 1] = sine ? g->w : 1;
        Aa[(2 * n + 1) * N + 2 * n] = sine ? -g->w : 0;
        for (int i = 0; i < N * N; i++)
            Aa[i] *= h;
        expm(N, Aa, E);
        for (int i = 0; i < N; i++) {
            xn[i] = 0;
            for (int j = 0; j < N; j++)
                xn[i] += E[i * N + j] * x[j];
        }
        memcpy(x, xn, (size_t)N * sizeof *x);
        for (int i = 0; i < n; i++) {
            *peak = fmax(*peak, fabs(x[i]));
            err = fmax(err, fabs(r->rec.q[k * r->rec.n + i] - x[i]));
        }
    }
    free(K), free(C), free(M), free(Mi), free(MiK), free(MiC), free(Aa), free(E), free(x), free(xn), free(mf);
    return err;
}

/* two bodies on damped mounts and a mount between them, 12 DOFs */
#define TWO_BODIES                                                                                       \
    "body a {\n shape box(0.6, 0.4, 0.25)\n density 7850\n}\n"                                            \
    "body b {\n shape box(0.4, 0.3, 0.2)\n density 2700\n place center at (0.8, 0.1, 0)\n}\n"             \
    "mount f1 { connect ground to a at (-0.3, -0.2, -0.125); stiffness (2e5, 3e5, 5e5); damping (50, 80, 200) }\n" \
    "mount f2 { connect ground to a at (0.3, 0.2, -0.125); stiffness (2e5, 2e5, 4e5); damping (50, 50, 150) }\n"   \
    "mount f3 { connect ground to b at (0.8, 0.1, -0.1); stiffness (1e5, 1e5, 3e5); damping (20, 20, 60) }\n"      \
    "mount j { connect a at (0.3, 0, 0) to b at (0.6, 0.1, 0); stiffness (4e5, 2e5, 2e5); damping (40, 40, 40) }\n"

/* step: the output step in ms, a divisor of 120; rtol 1e-10 unless step > 1 (1e-8) */
static void dense_case(const char *what, const char *load, const gen *g, const double dir[3], int base, int step)
{
    char text[4096];
    snprintf(text, sizeof text, "%s%s\nanalysis transient { end 0.12 s; step %d ms; rtol %s; method exponential }\n",
             TWO_BODIES, load, step, step > 1 ? "1e-8" : "1e-10");
    run r;
    if (!simulate(&r, text, NULL, 0)) {
        finish(&r);
        return;
    }
    /* the load's shape by hand: a force dir at a's point (0.3, 0.2, 0.125)
       about a's centre, or the base's -m_b dir on each body's translations */
    double F[12] = {0};
    if (base)
        for (int b = 0; b < 2; b++)
            for (int i = 0; i < 3; i++)
                F[6 * b + i] = -r.m->body[b].mass * dir[i];
    else {
        double p[3] = {0.3 - r.m->body[0].c[0], 0.2 - r.m->body[0].c[1], 0.125 - r.m->body[0].c[2]};
        memcpy(F, dir, 3 * sizeof *F);
        F[3] = p[1] * dir[2] - p[2] * dir[1];
        F[4] = p[2] * dir[0] - p[0] * dir[2];
        F[5] = p[0] * dir[1] - p[1] * dir[0];
    }
    double peak, err = dense_error(&r, g, F, &peak);
    printf("%s vs dense exp(): max error %.3g of peak %.3g (%.2g relative); %ld products, up to %d terms, "
           "degree %d\n", what, err, peak, err / peak, r.st.matvecs, r.st.mmax, r.st.degmax);
    TRUE("exponential: every output", r.rec.k == 120 / step + 1);
    TRUE("exponential ran", r.st.method == MRB_TR_EXPONENTIAL);
    TRUE("exponential: within 1e-9 of the peak of the dense exp()", peak > 0 && err <= 1e-9 * peak);
    finish(&r);
}

static void test_dense(void)
{
    double fz[3] = {0, 0, -5000}, fy[3] = {0, 2000, 0}, ag[3] = {0, 0, 100};
    gen rect = {0, 0.01, 0.015, 0, 1, 0, 0};
    dense_case("rect pulse", "load l { on a at (0.3, 0.2, 0.125); force (0, 0, -5 kN) * rect(start = 10 ms, width = 5 ms) }",
               &rect, fz, 0, 1);
    gen ramp = {0, 0.02, 0.05, 0, 0, 1 / 0.03, 1};
    dense_case("ramp", "load l { on a at (0.3, 0.2, 0.125); force (0, 2 kN, 0) * ramp(start = 20 ms, duration = 30 ms) }",
               &ramp, fy, 0, 1);
    gen hs = {1, 0.005, 0.016, M_PI / 0.011, 0, 0, 0};
    dense_case("half sine", "load l { on a at (0.3, 0.2, 0.125); force (0, 0, -5 kN) * halfsine(start = 5 ms, width = 11 ms) }",
               &hs, fz, 0, 1);
    /* far above the model's frequencies the response is 1e-4 of the load's
       static one, and the series must be exact relative to the response:
       on pieces of 10 ms, 2.3 periods, split for the load's polynomial,
       at rtol 1e-8: tol 1e-10 of the response, not of the load (the
       state and the load's polynomial stopped on one test reached 3.7e-9) */
    gen sine = {1, 0, INFINITY, 2 * M_PI * 230, 0, 0, 0};
    dense_case("sine at 230 Hz", "load l { on a at (0.3, 0.2, 0.125); force (0, 0, -5 kN) * sine(freq = 230 Hz) }",
               &sine, fz, 0, 10);
    dense_case("base shock", "base shock { acceleration (0, 0, 100) * halfsine(start = 5 ms, width = 11 ms) }", &hs,
               ag, 1, 1);
}

/* ---- a damped 1-DOF oscillator ------------------------------------------------------ */

static void test_sdof(void)
{
    /* m = 10 kg, k = 4e4 N/m, c = 60 N s/m: w = 63.2456 rad/s, zeta = 0.0474;
       a step of 100 N at 10.5 ms, off the output grid */
    const char *text =
            "body b {\n mass 10 kg\n inertia (1, 1, 1)\n}\n"
            "mount g {\n connect ground to b at b.cg\n stiffness 4e4 N/m\n damping 60 N*s/m\n rotational stiffness 100\n}\n"
            "load p {\n on b\n force (0, 0, 100 N) * step(start = 10.5 ms)\n}\n"
            "analysis transient { end 0.3 s; step 1 ms; rtol 1e-10; method exponential }\n";
    run r;
    if (!simulate(&r, text, NULL, 0)) {
        finish(&r);
        return;
    }
    double k = 4e4, m = 10, c = 60, w = sqrt(k / m), z = c / (2 * sqrt(k * m)), wd = w * sqrt(1 - z * z);
    double t0 = 0.0105, peak = 0, err = 0;
    for (long i = 0; i < r.rec.k; i++) {
        double s = r.rec.t[i] - t0, x = 0;
        /* Chopra, Dynamics of Structures, eq. 4.3.3 (step force on a damped SDOF) */
        if (s > 0)
            x = 100 / k * (1 - exp(-z * w * s) * (cos(wd * s) + z / sqrt(1 - z * z) * sin(wd * s)));
        peak = fmax(peak, fabs(x));
        err = fmax(err, fabs(r.rec.q[i * r.rec.n + 2] - x));
    }
    printf("damped SDOF step: max error %.3g of peak %.3g (%.2g relative)\n", err, peak, err / peak);
    TRUE("damped SDOF step: within 1e-9 of the peak of the closed form", err <= 1e-9 * peak);
    finish(&r);
}

/* ---- against IDA at rtol 1e-10 ------------------------------------------------------ */

static double max_diff(const run *a, const run *b, double *peak)
{
    double e = 0;
    *peak = 0;
    for (long i = 0; i < a->rec.k * a->rec.n && a->rec.k == b->rec.k; i++) {
        e = fmax(e, fabs(a->rec.q[i] - b->rec.q[i]));
        *peak = fmax(*peak, fabs(b->rec.q[i]));
    }
    return a->rec.k == b->rec.k ? e : INFINITY;
}

static void versus_ida(const char *what, const char *src, mrb_define *def, int ndef, const char *meth)
{
    run x, ref;
    const char *sub = strstr(src, "METHOD");
    char text[8192];
    snprintf(text, sizeof text, "%.*s%s%s", (int)(sub - src), src, meth, sub + 6);
    int ok = simulate(&x, text, def, ndef);
    snprintf(text, sizeof text, "%.*smethod direct; rtol 1e-10; atol 1e-16%s", (int)(sub - src), src, sub + 6);
    if (ok && simulate(&ref, text, def, ndef)) {
        double peak, e = max_diff(&x, &ref, &peak);
        printf("%s: exponential vs IDA at rtol 1e-10: max difference %.3g of peak %.3g (%.2g relative)\n", what, e,
               peak, e / peak);
        TRUE("exponential ran", x.st.method == MRB_TR_EXPONENTIAL);
        TRUE("exponential: within 1e-7 of the peak of IDA at rtol 1e-10", peak > 0 && e <= 1e-7 * peak);
        finish(&ref);
    }
    finish(&x);
}

static void test_versus_ida(void)
{
    char path[4096], text[8192];
    const char *top = getenv("top_srcdir");
    snprintf(path, sizeof path, "%s/bench/prism_chain.mrb", top ? top : ".");
    FILE *f = fopen(path, "r");
    if (!TRUE("bench/prism_chain.mrb opens", f != NULL))
        return;
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = 0;
    /* 30 prisms for 0.1 s, and the analysis's method from the test */
    char *an = strstr(text, "analysis transient {");
    if (!TRUE("prism_chain.mrb has its transient", an != NULL))
        return;
    strcpy(an, "analysis transient { end 0.1 s; step 1 ms; METHOD }\n");
    mrb_define def = {.name = "N", .value = "30"};
    versus_ida("prism chain, 30 prisms", text, &def, 1, "method exponential; rtol 1e-8");
    /* a flap hinged to a plate on mounts: 7 coordinates, M = T' M T is not
       block-diagonal, and M^-1 goes through its factor */
    versus_ida("hinged flap",
               "body p { shape box(0.8, 0.5, 0.05); density 7850 }\n"
               "body q { shape box(0.3, 0.5, 0.02); density 2700; place center at (0.55, 0, 0) }\n"
               "joint h { connect p to q at (0.4, 0, 0); hinge (0, 1, 0) }\n"
               "mount s1 { connect ground to p at (-0.4, 0.25, -0.025); stiffness (2e4, 2e4, 8e4); damping (20, 20, 100) }\n"
               "mount s2 { connect ground to p at (-0.4, -0.25, -0.025); stiffness (2e4, 2e4, 8e4); damping (20, 20, 100) }\n"
               "mount s3 { connect ground to p at (0.4, 0.25, -0.025); stiffness (2e4, 2e4, 8e4); damping (20, 20, 100) }\n"
               "mount s4 { connect ground to p at (0.4, -0.25, -0.025); stiffness (2e4, 2e4, 8e4); damping (20, 20, 100) }\n"
               "mount t { connect ground to q at (0.7, 0, -0.01); stiffness (0, 0, 5e3); damping (0, 0, 10) }\n"
               "load l { on q at (0.7, 0.2, 0); force (0, 0, -100 N) * halfsine(start = 5 ms, width = 20 ms) }\n"
               "analysis transient { end 0.3 s; step 1 ms; METHOD }\n",
               NULL, 0, "method exponential; rtol 1e-8");
}

/* ---- the automatic choice ------------------------------------------------------------ */

static void test_choice(void)
{
    /* a 1 kg sensor on 1e9 N/m on a 10 t machine on its mounts (7 Hz): the
       sensor's 5 kHz times 1 s is 3.2e4 radians that the exponential must
       follow, where IDA at rtol 1e-4 steps over the mode the smooth pulse
       leaves unexcited (196 steps when written): IDA */
    run r;
    if (simulate(&r,
                 "body m { mass 10000 kg; inertia (500, 500, 500) }\n"
                 "body s { mass 1 kg; inertia (1e-3, 1e-3, 1e-3); at (0, 0, 0.3) }\n"
                 "mount f { connect ground to m at m.cg; stiffness (1e7, 1e7, 2e7); damping (1e4, 1e4, 2e4); "
                 "rotational stiffness 1e6 }\n"
                 "mount g { connect m at (0, 0, 0.3) to s at s.cg; stiffness 1e9 N/m; damping 100 N*s/m; "
                 "rotational stiffness 1e6 }\n"
                 "load p { on m; force (0, 0, 100 kN) * halfsine(start = 10 ms, width = 20 ms) }\n"
                 "analysis transient { end 1 s; step 1 ms; rtol 1e-4; atol 1e-6 }\n",
                 NULL, 0)) {
        printf("stiff model: %s chosen, estimates %.3g (exponential) and %.3g (IDA) products, response to %.3g Hz\n",
               r.st.method == MRB_TR_DIRECT ? "IDA" : "the exponential", r.st.cost_exp, r.st.cost_ida, r.st.f_excited);
        TRUE("stiff model: the choice is IDA", r.st.chosen && r.st.method == MRB_TR_DIRECT);
        /* the excited frequency: the machine's impulse stretches the stiff
           mount, sqrt(k_g / m) = sqrt(1e9 / 1e4) rad/s, and the machine's
           own vertical mode sqrt(2e7 / 1e4) is below it */
        CLOSE("stiff model: the excited frequency is the impulse's", r.st.f_excited, sqrt(1e9 / 1e4 + 2e7 / 1e4) / (2 * M_PI),
              1e-3, 0);
    }
    finish(&r);
    char path[4096];
    const char *top = getenv("top_srcdir");
    snprintf(path, sizeof path, "%s/bench/prism_chain.mrb", top ? top : ".");
    mrb_define def = {.name = "N", .value = "30"};
    if (simulate(&r, path, &def, 1)) {
        printf("prism chain: %s chosen, estimates %.3g (exponential) and %.3g (IDA) products\n",
               r.st.method == MRB_TR_DIRECT ? "IDA" : "the exponential", r.st.cost_exp, r.st.cost_ida);
        TRUE("prism chain: the choice is the exponential", r.st.chosen && r.st.method == MRB_TR_EXPONENTIAL);
    }
    finish(&r);
}

int main(void)
{
    test_dense();
    test_sdof();
    test_versus_ida();
    test_choice();
    return check_done("test_expint");
}
