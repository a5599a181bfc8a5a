/* test_lanczos.c -- the sparse eigensolver (mrb_modal_lanczos): against the
 * dense one on chains of 300 and 200 bodies (six-fold and two-fold
 * frequencies, free-free) and on a small model, against the closed form of a
 * fixed-fixed chain of 20000 bodies, the rigid-body modes of a free model
 * and of a mechanism above the dense limit, modes that ARPACK missed
 * (dropped on purpose) found again, mass normalisation and residuals of
 * every mode, and its refusals; and mrb_sym_add, which forms the pattern
 * of K + M it factors, against the dense sum and cholmod_l_add. */
#include "config.h"
#include "mrb.h"
#include "check.h"
#include "fixture.h"
#include "solve/dense.h"
#include "solve/modal.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A chain of N bodies of mass 1 and inertia (J, J, J).  Mounts of
 * stiffness (k, k, k) and rotational stiffness (kr, kr, kr) (none when kr
 * is 0) join neighbours.  point 1: the bodies at (i, 0, 0), the mounts at
 * the one point midway between them (y and z couple with the rotations).
 * point 0: every body's centre at the origin and every mount there, so no
 * mount has an arm and the six directions are independent chains (each
 * the closed form of the uniform fixed chain).  With ground, the same
 * mounts hold the two end bodies at their centres. */
static char *chain(long N, double k, double kr, double J, int ground, int point)
{
    char *s = malloc((size_t)N * 260 + 600), rot[128] = "";
    size_t o = 0;
    if (kr > 0)
        snprintf(rot, sizeof rot, " rotational stiffness (%.17g, %.17g, %.17g)\n", kr, kr, kr);
    for (long i = 1; i <= N; i++) {
        o += (size_t)sprintf(s + o, "body b%ld {\n mass 1\n inertia (%.17g, %.17g, %.17g)\n at (%ld, 0, 0)\n}\n", i, J,
                             J, J, point ? i : 0);
        if (i == 1)
            continue;
        if (point)
            o += (size_t)sprintf(s + o, "mount l%ld {\n connect b%ld to b%ld at (%ld.5, 0, 0)\n", i, i - 1, i, i - 1);
        else
            o += (size_t)sprintf(s + o, "mount l%ld {\n connect b%ld to b%ld at (0, 0, 0)\n", i, i - 1, i);
        o += (size_t)sprintf(s + o, " stiffness (%.17g, %.17g, %.17g)\n%s}\n", k, k, k, rot);
    }
    for (int e = 0; ground && e < 2; e++) {
        long b = e ? N : 1;
        o += (size_t)sprintf(s + o, "mount g%d {\n connect ground to b%ld at b%ld.cg\n stiffness (%.17g, %.17g, %.17g)\n%s}\n",
                             e, b, b, k, k, k, rot);
    }
    return s;
}

static int setup_chain(fixture *fx, long N, double k, double kr, double J, int ground, int point)
{
    char *src = chain(N, k, kr, J, ground, point);
    int ok = setup(fx, src, stdout);
    free(src);
    return ok;
}

static double dot(const double *a, const double *b, long n)
{
    double s = 0;
    for (long i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* Every mode: phi^T M phi = 1 and M-orthogonal to the others, a backward
 * error ||K phi - lambda M phi|| / || |K||phi| + lambda |M||phi| || at
 * roundoff, the energy summing to 100 and the largest component positive. */
static void check_modes(const mrb_system *sys, const mrb_modal *r, const char *what)
{
    long n = r->n;
    int nm = r->nmodes;
    double *Mphi = malloc((size_t)n * (size_t)nm * sizeof *Mphi), *Kphi = malloc((size_t)n * sizeof *Kphi);
    double *a = malloc((size_t)n * sizeof *a), *b = malloc((size_t)n * sizeof *b);
    double worst_norm = 0, worst_orth = 0, worst_res = 0;
    for (int k = 0; k < nm; k++) {
        const double *phi = r->phi + (size_t)k * (size_t)n;
        double *mp = Mphi + (size_t)k * (size_t)n;
        mrb_sym_mult_abs(sys->M, phi, mp, b);
        mrb_sym_mult_abs(sys->K, phi, Kphi, a);
        double rr = 0, aa = 0, lam = r->lambda[k], en = 0;
        for (long i = 0; i < n; i++) {
            double t = Kphi[i] - lam * mp[i], u = a[i] + lam * b[i];
            rr += t * t;
            aa += u * u;
            en += r->energy[(size_t)k * (size_t)n + (size_t)i];
        }
        worst_res = fmax(worst_res, sqrt(rr / aa));
        worst_norm = fmax(worst_norm, fabs(dot(phi, mp, n) - 1));
        CLOSE("energy sums to 100", en, 100, 1e-9, 0);
        long big = 0;
        for (long i = 1; i < n; i++)
            if (fabs(phi[i]) > fabs(phi[big]) * (1 + 1e-9))
                big = i;
        TRUE("largest component positive", phi[big] > 0);
        for (int j = 0; j < k; j++)
            worst_orth = fmax(worst_orth, fabs(dot(r->phi + (size_t)j * (size_t)n, mp, n)));
    }
    printf("%s: |phi^T M phi - 1| <= %.2g, |phi_i^T M phi_j| <= %.2g, backward error <= %.2g (solver's %.2g)\n", what,
           worst_norm, worst_orth, worst_res, r->resid);
    CLOSE("phi^T M phi = 1", worst_norm, 0, 0, 1e-12);
    CLOSE("phi_i^T M phi_j = 0", worst_orth, 0, 0, 1e-10);
    CLOSE("backward error at roundoff", worst_res, 0, 0, 1e-13);
    TRUE("the solver's backward error agrees", r->resid <= 1e-13);
    free(Mphi);
    free(Kphi);
    free(a);
    free(b);
}

/* The sparse solver's nm lowest modes against the dense solver's: the
 * frequencies, the shape of each simple mode, and for each group of equal
 * frequencies that nm does not cut, the span (each dense shape lies in the
 * span of the sparse shapes of its group). */
static void against_dense(const mrb_system *sys, int nm, const char *what)
{
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_modal dn, sp;
    int ok = TRUE("dense modal solves", sys->n <= MRB_DENSE_LIMIT && mrb_modal_solve(sys, 0, &dn, d) == 0 && !dn.sparse);
    ok &= TRUE("sparse modal solves", mrb_modal_lanczos(sys, nm, 0, &sp, d) == 0 && sp.sparse);
    if (!ok) {
        mrb_diag_free(&d);
        return;
    }
    long n = sys->n;
    TRUE("as many modes as asked", sp.nmodes == nm);
    TRUE("the same rigid-body modes", sp.nrigid == dn.nrigid);
    /* the dense solver's eigenvalues are good to a few eps x the largest:
       that is the floor of the comparison */
    double lmax = dn.lambda[dn.nmodes - 1], floor = 1e-14 * lmax, worst_f = 0, worst_shape = 0, worst_span = 0;
    for (int k = 0; k < nm; k++) {
        worst_f = fmax(worst_f, fabs(sp.lambda[k] - dn.lambda[k]) / (dn.lambda[k] + floor));
        CLOSE("sparse omega^2 = dense omega^2", sp.lambda[k], dn.lambda[k], 1e-8, floor);
    }
    double *Mphi = malloc((size_t)n * sizeof *Mphi), *wa = malloc((size_t)n * sizeof *wa);
    for (int a = 0; a < nm;) {
        int b = a;                                   /* the group [a, b] */
        while (b + 1 < (int)n && dn.lambda[b + 1] - dn.lambda[b] <= 1e-6 * dn.lambda[b + 1] + 10 * floor)
            b++;
        if (b >= nm)
            break;
        for (int k = a; k <= b; k++) {
            const double *pd = dn.phi + (size_t)k * (size_t)n;
            if (a == b) {
                const double *ps = sp.phi + (size_t)k * (size_t)n;
                double e = 0, m = 0;
                for (long i = 0; i < n; i++) {
                    e = fmax(e, fabs(ps[i] - pd[i]));
                    m = fmax(m, fabs(pd[i]));
                }
                worst_shape = fmax(worst_shape, e / m);
            } else {
                mrb_sym_mult_abs(sys->M, pd, Mphi, wa);
                double in = 0;                       /* squared M-norm of the projection on the sparse group */
                for (int j = a; j <= b; j++) {
                    double c = dot(sp.phi + (size_t)j * (size_t)n, Mphi, n);
                    in += c * c;
                }
                worst_span = fmax(worst_span, fabs(1 - in));
            }
        }
        a = b + 1;
    }
    printf("%s: %d modes, omega^2 agree to %.2g (relative, floor 1e-14 of the largest), simple shapes to %.2g, "
           "groups' spans to %.2g\n",
           what, nm, worst_f, worst_shape, worst_span);
    CLOSE("simple mode shapes agree", worst_shape, 0, 0, 1e-6);
    CLOSE("spans of equal-frequency groups agree", worst_span, 0, 0, 1e-10);
    check_modes(sys, &sp, what);
    free(Mphi);
    free(wa);
    mrb_modal_free(&dn);
    mrb_modal_free(&sp);
    mrb_diag_free(&d);
}

static void test_against_dense(void)
{
    fixture fx;
    /* centre-to-centre mounts with kr / J = k / m: each frequency six times */
    if (setup_chain(&fx, 300, 1e4, 100, 0.01, 1, 0)) {
        against_dense(&fx.sys, 30, "300 bodies, six-fold");
        teardown(&fx);
    }
    /* one point between neighbours: x, the twist, and y and z twice (a
       shorter chain: the dense solver calls a mode rigid below 1e-10 of the
       largest omega^2, and the bending of a long chain of ball joints held
       only by kr goes below that) */
    if (setup_chain(&fx, 200, 1e4, 3000, 0.02, 1, 1)) {
        against_dense(&fx.sys, 30, "200 bodies, one point each");
        teardown(&fx);
    }
    /* the same without ground: six rigid-body modes */
    if (setup_chain(&fx, 200, 1e4, 3000, 0.02, 0, 1)) {
        against_dense(&fx.sys, 30, "200 bodies, free-free");
        teardown(&fx);
    }
    /* a small model: ARPACK's basis is then nearly the whole space */
    if (setup_chain(&fx, 3, 1e4, 30, 0.02, 1, 1)) {
        against_dense(&fx.sys, 10, "3 bodies");
        teardown(&fx);
    }
}

/* a A + b B by mrb_sym_add: every entry the dense a A + b B to the
 * roundoff of one sum (2 eps of the largest term; exact unless the
 * compiler fuses a product into the sum), the pattern the union of the
 * two, as cholmod_l_add's, each column sorted. */
static void check_sym_add(const mrb_system *sys, const cholmod_sparse *A, const cholmod_sparse *B, double a,
                          double b, const char *what)
{
    long n = sys->n;
    cholmod_sparse *S = mrb_sym_add(A, B, a, b, sys->cc);
    double ca[2] = {a, 0}, cb[2] = {b, 0};
    cholmod_sparse *R = cholmod_l_add((cholmod_sparse *)A, (cholmod_sparse *)B, ca, cb, 1, 1, sys->cc);
    if (!TRUE(what, S && R))
        return;
    const SuiteSparse_long *sp = S->p, *si = S->i, *rp = R->p, *ri = R->i;
    int same = sp[n] == rp[n] && S->stype == A->stype && S->sorted && S->packed;
    for (long k = 0; same && k < sp[n]; k++)
        same = si[k] == ri[k];
    for (long j = 0; same && j <= n; j++)
        same = sp[j] == rp[j];
    TRUE(what, same);
    double *Sd = mrb_dense_sym(S, n), *Ad = mrb_dense_sym(A, n), *Bd = mrb_dense_sym(B, n);
    double worst = 0, big = 0;
    for (long i = 0; i < n * n; i++) {
        worst = fmax(worst, fabs(Sd[i] - (a * Ad[i] + b * Bd[i])));
        big = fmax(big, fabs(a * Ad[i]) + fabs(b * Bd[i]));
    }
    CLOSE(what, worst, 0, 0, 2 * DBL_EPSILON * big);
    free(Sd);
    free(Ad);
    free(Bd);
    cholmod_l_free_sparse(&S, sys->cc);
    cholmod_l_free_sparse(&R, sys->cc);
}

static void test_sym_add(void)
{
    fixture fx;
    if (setup_chain(&fx, 40, 1e4, 3000, 0.02, 1, 1)) {
        check_sym_add(&fx.sys, fx.sys.K, fx.sys.M, 1, 1, "K + M by mrb_sym_add");
        check_sym_add(&fx.sys, fx.sys.M, fx.sys.K, -0.25, 3, "-M / 4 + 3 K by mrb_sym_add");
        teardown(&fx);
    }
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_long_chain(void)
{
    /* fixed-fixed, m = 1, k = 1e4, J = 0.01, kr = 300:
       omega_j = 2 sqrt(k / m) sin(j pi / (2 (N + 1))) three times (x, y, z)
       and the same with sqrt(kr / J) = sqrt(3) sqrt(k / m) three times */
    const long N = 20000;
    const double k = 1e4, kr = 300, J = 0.01;
    fixture fx;
    if (!setup_chain(&fx, N, k, kr, J, 1, 0))
        return;
    enum { NM = 30 };
    double want[6 * NM];
    int c = 0;
    for (int j = 1; j <= NM; j++)
        for (int t = 0; t < 3; t++) {
            want[c++] = 2 * sqrt(k) * sin(j * M_PI / (2.0 * (N + 1))) / (2 * M_PI);
            want[c++] = 2 * sqrt(kr / J) * sin(j * M_PI / (2.0 * (N + 1))) / (2 * M_PI);
        }
    qsort(want, (size_t)c, sizeof *want, cmp);
    mrb_modal r;
    if (TRUE("long chain: sparse modal solves", mrb_modal_solve(&fx.sys, NM, &r, fx.d) == 0 && r.sparse)) {
        double worst = 0;
        for (int i = 0; i < NM; i++) {
            worst = fmax(worst, fabs(r.freq[i] - want[i]) / want[i]);
            CLOSE("chain frequency = 2 sqrt(k/m) sin(j pi / 2(N+1)) / 2 pi", r.freq[i], want[i], 1e-9, 0);
        }
        printf("%ld-body chain: %d modes, frequencies within %.2g (relative) of the closed form; omega_1^2 = %.3g "
               "of max K_ii/M_ii; shift %.3g, %d ARPACK run(s), %ld solves, %.2f s\n", N, NM, worst,
               r.lambda[0] / r.scale, r.shift, r.rounds, r.nsolve, r.wall);
        TRUE("no rigid-body modes", r.nrigid == 0);
        check_modes(&fx.sys, &r, "20000-body chain");
    }
    mrb_modal_free(&r);
    teardown(&fx);
}

static void test_free(void)
{
    fixture fx;
    mrb_modal r;
    /* 600 bodies (over the dense limit) on one-point mounts with rotational
       stiffness and no ground: exactly six rigid-body modes */
    if (setup_chain(&fx, 600, 1e4, 3000, 0.02, 0, 1)) {
        int ok = TRUE("free-free: modal solves", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0 && r.sparse);
        ok = ok && TRUE("six rigid-body modes", r.nrigid == 6 && r.nmodes == 20);
        for (int k = 0; k < 6 && ok; k++)
            CLOSE("rigid mode frequency", r.freq[k], 0, 0, 0);
        if (ok && TRUE("the seventh is elastic", r.freq[6] > 0))
            check_modes(&fx.sys, &r, "600 bodies, free-free");
        mrb_modal_free(&r);
        teardown(&fx);
    }
    /* the same without rotational stiffness: a chain of ball joints, free to
       turn at every joint: 3 x 600 - 3 x 599 = 1803 zero frequencies */
    if (setup_chain(&fx, 600, 1e4, 0, 0.02, 0, 1)) {
        int ok = TRUE("mechanism: modal solves", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0);
        ok = ok && TRUE("every mode asked for is rigid", r.nrigid == 20 && r.nmodes == 20);
        TRUE("and the note counts them",
             strstr(mrb_diag_text(fx.d), "mode 20 is one of 1803 modes at 0 Hz") != NULL);
        if (ok)
            check_modes(&fx.sys, &r, "600 ball joints");
        mrb_modal_free(&r);
        teardown(&fx);
    }
}

/* Modes the first ARPACK run misses (here dropped on purpose, every third
 * of them, from inside the groups of six) are found by the Sturm check and
 * looked for again with the modes found deflated. */
static void test_missed(void)
{
    fixture fx;
    if (!setup_chain(&fx, 300, 1e4, 100, 0.01, 1, 0))
        return;
    mrb_lanczos_drop = 3;
    mrb_modal r;
    int ok = TRUE("with missed modes: solves", mrb_modal_lanczos(&fx.sys, 30, 0, &r, fx.d) == 0);
    mrb_lanczos_drop = 0;
    if (ok) {
        /* kr / J = k / m: omega_j = 2 sqrt(k / m) sin(j pi / 2(N + 1)) six times */
        double worst = 0;
        for (int i = 0; i < 30; i++) {
            double want = 2 * sqrt(1e4) * sin((i / 6 + 1) * M_PI / (2.0 * 301)) / (2 * M_PI);
            worst = fmax(worst, fabs(r.freq[i] - want) / want);
            CLOSE("missed modes found: closed form", r.freq[i], want, 1e-10, 0);
        }
        printf("missed modes: %d ARPACK runs, %ld solves, frequencies within %.2g of the closed form\n", r.rounds,
               r.nsolve, worst);
        TRUE("a second, deflated ARPACK run", r.rounds >= 2);
        check_modes(&fx.sys, &r, "300 bodies, missed modes found again");
        mrb_modal_free(&r);
    }
    teardown(&fx);
    /* missed for good (every later run finds nothing): an error that says
       so, and no modes */
    if (!setup_chain(&fx, 50, 1e4, 100, 0.01, 1, 0))
        return;
    mrb_diag *quiet = mrb_diag_new(NULL);
    mrb_lanczos_drop = -5;
    TRUE("modes missed every time: refused", mrb_modal_lanczos(&fx.sys, 20, 0, &r, quiet) < 0 && !r.phi);
    mrb_lanczos_drop = 0;
    TRUE("and says the Sturm count found more", strstr(mrb_diag_text(quiet), "the sparse eigensolver missed") != NULL &&
                                                 strstr(mrb_diag_text(quiet), "the modes are not reported") != NULL);
    mrb_modal_free(&r);
    mrb_diag_free(&quiet);
    teardown(&fx);
}

static void test_refusals(void)
{
    fixture fx;
    if (!setup_chain(&fx, 50, 1e4, 30, 0.02, 1, 1))
        return;
    mrb_modal r;
    mrb_diag *quiet = mrb_diag_new(NULL);
    TRUE("no modes is refused", mrb_modal_lanczos(&fx.sys, 0, 0, &r, quiet) < 0);
    TRUE("all modes is refused", mrb_modal_lanczos(&fx.sys, (int)fx.sys.n, 0, &r, quiet) < 0);
    TRUE("and says how many it can do", strstr(mrb_diag_text(quiet), "from 1 to 298 modes") != NULL);
    TRUE("the default shift solves", mrb_modal_lanczos(&fx.sys, 5, 0, &r, quiet) == 0);
    double above = 2 * r.lambda[0];
    mrb_modal_free(&r);
    TRUE("a given shift below the lowest eigenvalue solves", mrb_modal_lanczos(&fx.sys, 5, -1, &r, quiet) == 0);
    mrb_modal_free(&r);
    TRUE("a shift above the lowest eigenvalue is refused", mrb_modal_lanczos(&fx.sys, 5, above, &r, quiet) < 0);
    TRUE("and says why", strstr(mrb_diag_text(quiet), "the shift must lie below the lowest eigenvalue") != NULL);
    mrb_diag_free(&quiet);
    teardown(&fx);
}

/* A 2-D deck of cabinets, each on two tilted isolators at opposite corners
 * and tied to its neighbours by pads at its top corners: a factor dense
 * enough (flops over 50 times its entries) for the supernodal LL' of K -
 * sigma M, which then gives the shift, the positive-definite tests and
 * every solve.  The modes agree with the dense solver's as the chains'
 * do; so do those of the same deck without its isolators (six rigid-body
 * modes, the shift's factor then an LDL'). */
static void test_dense_factor(void)
{
    const char *src =
        "let NX = 16\nlet NY = 12\nlet g = 1\n"
        "body type cab { shape box(0.6 m, 0.6 m, 1.8 m); mass 180 kg }\n"
        "mount type iso { stiffness (100, 100, 200) kN/m }\n"
        "mount type pad { stiffness (25, 25, 12) kN/m; rotational stiffness (2, 2, 2) kN*m/rad }\n"
        "for i in 1..NX {\n  for j in 1..NY {\n"
        "    body c[i, j] : cab { place corner(0, 0, 0) at (0.8 m * i, 0.8 m * j, 0) }\n"
        "    if g == 1 {\n"
        "      mount f[i, j] : iso { connect ground to c[i, j] at c[i, j].corner(0, 0, 0);\n"
        "                            orient xyz(0, 12 deg, 0) }\n"
        "      mount h[i, j] : iso { connect ground to c[i, j] at c[i, j].corner(1, 1, 0);\n"
        "                            orient xyz(0, -12 deg, 0) }\n"
        "    }\n"
        "    if i > 1 { mount px[i, j] : pad { connect c[i-1, j] at c[i-1, j].corner(1, 0, 1) to c[i, j] at "
        "c[i, j].corner(0, 0, 1) } }\n"
        "    if j > 1 { mount py[i, j] : pad { connect c[i, j-1] at c[i, j-1].corner(0, 1, 1) to c[i, j] at "
        "c[i, j].corner(0, 0, 1) } }\n"
        "  }\n}\n";
    static const char *const ground[2] = {"1", "0"};
    static const char *const what[2] = {"deck of 16 x 12 on isolators", "deck of 16 x 12, free-free"};
    for (int v = 0; v < 2; v++) {
        mrb_diag *d = mrb_diag_new(stdout);
        mrb_define def = {.name = "g", .value = ground[v]};
        mrb_model *m = mrb_parse_string("deck.mrb", src, &def, 1, d);
        mrb_system sys;
        if (!TRUE("deck: parses and assembles", m && mrb_assemble(m, &sys, d) == 0)) {
            mrb_model_free(&m);
            mrb_diag_free(&d);
            return;
        }
        against_dense(&sys, 20, what[v]);
        TRUE("deck: the solver took the supernodal factor", mrb_lanczos_supernodal == 1);
        mrb_system_free(&sys);
        mrb_model_free(&m);
        mrb_diag_free(&d);
    }
}

int main(void)
{
    test_refusals();
    test_sym_add();
    test_against_dense();
    TRUE("a chain's sparse factor stays LDL'", mrb_lanczos_supernodal == 0);
    test_dense_factor();
    test_missed();
    test_free();
    test_long_chain();
    return check_done("test_lanczos");
}
