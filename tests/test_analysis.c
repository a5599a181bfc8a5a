/* test_analysis.c -- static and modal results against closed forms: the
 * vertical mode of a box on four corner mounts, a two-body chain against
 * its characteristic equation, six zero frequencies free-free, an SDOF
 * static deflection, the named report of an unrestrained model, and the
 * switch to the sparse solver above the dense limit. */
#include "config.h"
#include "mrb.h"
#include "check.h"
#include "fixture.h"

#include <stdlib.h>
#include <string.h>

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Energy of mode k on DOF d is 100 phi_d (M phi)_d: rebuild M phi from the
 * bodies' mass and inertia, not from the solver's M. */
static void check_energy(const mrb_model *m, const mrb_modal *r)
{
    for (int k = 0; k < r->nmodes; k++) {
        const double *phi = r->phi + (size_t)k * r->n, *en = r->energy + (size_t)k * r->n;
        for (int b = 0; b < m->nbody; b++) {
            const mrb_body *bd = &m->body[b];
            const double *p = phi + 6 * b;
            for (int i = 0; i < 6; i++) {
                double Mp = i < 3 ? bd->mass * p[i]
                                  : bd->pr->J[3 * (i - 3)] * p[3] + bd->pr->J[3 * (i - 3) + 1] * p[4] + bd->pr->J[3 * (i - 3) + 2] * p[5];
                CLOSE("energy = 100 phi (M phi)", en[6 * b + i], 100 * p[i] * Mp, 1e-9, 1e-9);
            }
        }
    }
}

static void test_box_vertical(void)
{
    /* box 0.6 x 0.4 x 0.3 steel on four corner mounts; f_z = sqrt(4 kz / m) / 2 pi */
    const char *src =
        "let kz = 400 kN/m\n"
        "body box {\n shape box(0.6, 0.4, 0.3)\n density 7850 kg/m^3\n}\n"
        "mount m1 {\n connect ground to box at box.corner(0,0,0)\n stiffness (50 kN/m, 70 kN/m, kz)\n}\n"
        "mount m2 {\n connect ground to box at box.corner(1,0,0)\n stiffness (50 kN/m, 70 kN/m, kz)\n}\n"
        "mount m3 {\n connect ground to box at box.corner(1,1,0)\n stiffness (50 kN/m, 70 kN/m, kz)\n}\n"
        "mount m4 {\n connect ground to box at box.corner(0,1,0)\n stiffness (50 kN/m, 70 kN/m, kz)\n}\n";
    fixture fx;
    int ok = setup(&fx, src, stdout);
    if (!ok)
        return;
    mrb_diag *d = fx.d;
    mrb_model *m = fx.m;
    mrb_system *sys = &fx.sys;
    mrb_modal r;
    TRUE("modal solves", mrb_modal_solve(sys, 0, &r, d) == 0);
    double mass = 7850 * 0.6 * 0.4 * 0.3, fz = sqrt(4 * 400e3 / mass) / (2 * M_PI);
    int found = 0;
    for (int k = 0; k < r.nmodes; k++) {
        double ez = r.energy[(size_t)k * r.n + 2];
        if (ez > 99.999) {
            found++;
            CLOSE("box vertical mode sqrt(4 kz / m) / 2 pi", r.freq[k], fz, 1e-10, 0);
        }
    }
    TRUE("exactly one pure vertical mode", found == 1);
    TRUE("no rigid-body modes", r.nrigid == 0 && mrb_rigid_modes(m, sys, NULL) == 0);
    /* mass normalisation: phi^T M phi = 1 (M is diagonal here) */
    for (int k = 0; k < r.nmodes; k++) {
        const double *phi = r.phi + (size_t)k * r.n;
        double s = 0;
        for (int i = 0; i < 3; i++)
            s += mass * phi[i] * phi[i];
        const double *J = m->body[0].pr->J;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                s += phi[3 + i] * J[3 * i + j] * phi[3 + j];
        CLOSE("phi^T M phi = 1", s, 1, 1e-12, 0);
    }
    check_energy(m, &r);
    mrb_modal_free(&r);
    teardown(&fx);
}

/* Roots w^2 of m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0, the
 * chain ground -k1- m1 -k2- m2. */
static void chain_roots(double m1, double m2, double k1, double k2, double f[2])
{
    double a = m1 * m2, b = -(m1 * k2 + m2 * (k1 + k2)), c = k1 * k2;
    double disc = sqrt(b * b - 4 * a * c);
    f[0] = sqrt((-b - disc) / (2 * a)) / (2 * M_PI);
    f[1] = sqrt((-b + disc) / (2 * a)) / (2 * M_PI);
}

static void test_chain(void)
{
    /* two bodies given by mass and diagonal inertia with one centre of
       mass (a mass held inside a housing); the springs act there, so each
       axis is an independent two-mass chain */
    const char *src =
        "body b1 {\n mass 10 kg\n inertia (0.2, 0.3, 0.4)\n at (0, 0, 0.5)\n}\n"
        "body b2 {\n mass 4 kg\n inertia (0.05, 0.06, 0.07)\n at (0, 0, 0.5)\n}\n"
        "mount g {\n connect ground to b1 at b1.cg\n stiffness (1e4, 2e4, 3e4)\n"
        " rotational stiffness (100, 200, 300) N*m/rad\n}\n"
        "mount l {\n connect b1 to b2 at b1.cg\n stiffness (5e3, 7e3, 9e3)\n"
        " rotational stiffness (20, 30, 40) N*m/rad\n}\n";
    fixture fx;
    int ok = setup(&fx, src, stdout);
    if (!ok)
        return;
    mrb_diag *d = fx.d;
    mrb_system *sys = &fx.sys;
    mrb_modal r;
    TRUE("chain modal solves", mrb_modal_solve(sys, 0, &r, d) == 0);
    double want[12], m1[6] = {10, 10, 10, 0.2, 0.3, 0.4}, m2[6] = {4, 4, 4, 0.05, 0.06, 0.07};
    double k1[6] = {1e4, 2e4, 3e4, 100, 200, 300}, k2[6] = {5e3, 7e3, 9e3, 20, 30, 40};
    for (int a = 0; a < 6; a++)
        chain_roots(m1[a], m2[a], k1[a], k2[a], want + 2 * a);
    qsort(want, 12, sizeof *want, cmp);
    TRUE("12 modes", r.nmodes == 12);
    for (int k = 0; k < 12 && k < r.nmodes; k++)
        CLOSE("two-body chain vs characteristic equation", r.freq[k], want[k], 1e-10, 0);
    mrb_modal_free(&r);
    teardown(&fx);
}

static void test_free_free(void)
{
    const char *src =
        "body a {\n shape box(0.4, 0.3, 0.2)\n density 7850\n orient zyx(10 deg, 5 deg, -3 deg)\n}\n"
        "body b {\n shape parallelepiped((0.5,0,0), (0.1,0.3,0), (0,0.05,0.25))\n mass 40 kg\n at (0.9, 0.2, 0.3)\n}\n"
        "mount ab {\n connect a to b at a.corner(1,0,1)\n stiffness (2e5, 2e5, 6e5)\n"
        " orient yzx(15 deg, -25 deg, 35 deg)\n}\n"
        "mount ab3 {\n connect a to b at (0.6, 0.5, 0.2)\n stiffness (1e5, 1e5, 1e5)\n}\n"
        "mount ab2 {\n connect a to b at b.corner(0,1,0)\n stiffness (1e5, 3e5, 2e5)\n}\n";
    fixture fx;
    int ok = setup(&fx, src, stdout);
    if (!ok)
        return;
    mrb_diag *d = fx.d;
    mrb_model *m = fx.m;
    mrb_system *sys = &fx.sys;
    mrb_modal r;
    TRUE("free-free modal solves", mrb_modal_solve(sys, 0, &r, d) == 0);
    TRUE("exactly six zero frequencies", r.nrigid == 6);
    for (int k = 0; k < 6; k++)
        CLOSE("rigid mode frequency", r.freq[k], 0, 0, 0);
    TRUE("seventh mode is elastic", r.freq[6] > 1);
    TRUE("rigid count from mrb_rigid_modes", mrb_rigid_modes(m, sys, NULL) == 6);
    /* static of a free model fails with a message, not a NaN */
    double q[12];
    TRUE("static of a free model fails", mrb_static(m, sys, 0, q, d) < 0);
    TRUE("and says it is not restrained", strstr(mrb_diag_text(d), "not restrained") != NULL);
    TRUE("and that nothing holds it to ground", strstr(mrb_diag_text(d), "no mount joins the model to ground") != NULL);
    mrb_modal_free(&r);
    teardown(&fx);
}

static void test_static(void)
{
    /* SDOF: spring at the centre of mass, x = F / k on each axis */
    const char *src =
        "body b {\n mass 3 kg\n inertia (0.1, 0.1, 0.1)\n}\n"
        "mount g {\n connect ground to b at b.cg\n stiffness (1e4, 2e4, 4e4)\n"
        " rotational stiffness (10, 20, 40)\n}\n"
        "load f {\n on b\n force (100 N, 200 N, -300 N)\n moment (1, 2, 3) N*m\n}\n"
        "gravity 9.81 m/s^2\n";
    fixture fx;
    int ok = setup(&fx, src, stdout);
    if (!ok)
        return;
    mrb_diag *d = fx.d;
    mrb_model *m = fx.m;
    mrb_system *sys = &fx.sys;
    double q[6];
    TRUE("static solves", mrb_static(m, sys, 0, q, d) == 0);
    CLOSE("x = F / k", q[0], 100 / 1e4, 1e-13, 0);
    CLOSE("y = F / k", q[1], 200 / 2e4, 1e-13, 0);
    CLOSE("z = (F - m g) / k", q[2], (-300 - 3 * 9.81) / 4e4, 1e-13, 0);
    CLOSE("alpha = M / kr", q[3], 1.0 / 10, 1e-13, 0);
    CLOSE("gamma = M / kr", q[5], 3.0 / 40, 1e-13, 0);
    teardown(&fx);
}

/* Load cases: each analysis applies the loads and base motions its
 * 'loads' names.  The static response is linear, so the cases add up to
 * the case of all of them; each one alone is its closed form. */
static void test_cases(void)
{
    const char *src =
        "body b { mass 3 kg; inertia (0.1, 0.1, 0.1) }\n"
        "mount g { connect ground to b at b.cg; stiffness (1e4, 2e4, 4e4); rotational stiffness (10, 20, 40) }\n"
        "load p1 { on b; force (100 N, 0, 0) }\n"
        "load p2 { on b; force (0, 50 N, 0); moment (0, 0, 2) N*m }\n"
        "base shock { acceleration (0, 0, -5) }\n"
        "base sweep { acceleration (0, 0, 1) * sine(freq = 3 Hz) }\n"
        "analysis static { loads \"p1\" }\n"
        "analysis static { loads \"p2, shock\" }\n"
        "analysis static { loads \"p? shock\" }\n"
        "analysis static { loads none }\n"
        "analysis frequency { from 1 Hz to 5 Hz; loads \"sweep\" }\n";
    fixture fx;
    if (!setup(&fx, src, stdout))
        return;
    mrb_model *m = fx.m;
    TRUE("two base motions, none of them the model's own", m->nbases == 2 && m->base == MRB_BASE_NONE);
    double q[5][6];
    for (int i = 0; i < 5; i++) {
        mrb_model v;
        const mrb_model *c = mrb_model_case(m, &m->analysis[i], &v);
        if (i < 4)
            TRUE("static solves", mrb_static(c, &fx.sys, 0, q[i], fx.d) == 0);
        if (i == 0)
            TRUE("p1 applies one load, no base", c->nload == 1 && c->base == MRB_BASE_NONE);
        if (i == 4)
            TRUE("the sweep applies its base alone", c->nload == 0 && c->base == MRB_BASE_ACCELERATION &&
                 c->nbase == 1 && c->base_term[0].f.kind == MRB_TF_SINE);
        mrb_model_case_free(&v);
    }
    CLOSE("p1 alone: x = F / k", q[0][0], 100 / 1e4, 1e-14, 0);
    TRUE("p1 alone: no y", q[0][1] == 0 && q[0][5] == 0);
    CLOSE("p2: y = F / k", q[1][1], 50 / 2e4, 1e-14, 0);
    CLOSE("p2: gamma = M / kr", q[1][5], 2.0 / 40, 1e-14, 0);
    /* relative to a base accelerating at a, the load is -m a */
    CLOSE("shock: z = -m a / k", q[1][2], 3 * 5 / 4e4, 1e-14, 0);
    for (int j = 0; j < 6; j++)
        CLOSE("the cases add up to all of them", q[0][j] + q[1][j], q[2][j], 1e-14, 1e-18);
    for (int j = 0; j < 6; j++)
        TRUE("loads none: at rest", q[3][j] == 0);
    teardown(&fx);
}

static void test_unrestrained(void)
{
    /* vertical stiffness only: free in x, y and about a vertical axis
       through the middle of the four mounts */
    const char *src =
        "body p {\n shape box(0.6, 0.4, 0.2)\n density 1000\n}\n"
        "mount m1 {\n connect ground to p at p.corner(0,0,0)\n stiffness (0, 0, 1e5)\n}\n"
        "mount m2 {\n connect ground to p at p.corner(1,0,0)\n stiffness (0, 0, 1e5)\n}\n"
        "mount m3 {\n connect ground to p at p.corner(1,1,0)\n stiffness (0, 0, 1e5)\n}\n"
        "mount m4 {\n connect ground to p at p.corner(0,1,0)\n stiffness (0, 0, 1e5)\n}\n"
        "gravity 9.81\n";
    fixture fx;
    int ok = setup(&fx, src, NULL);
    if (!ok)
        return;
    mrb_diag *d = fx.d;
    mrb_model *m = fx.m;
    mrb_system *sys = &fx.sys;
    double q[6];
    TRUE("unrestrained static fails", mrb_static(m, sys, 0, q, d) < 0);
    const char *t = mrb_diag_text(d);
    TRUE("names translation along X", strstr(t, "body p is free to translate along X") != NULL);
    TRUE("names translation along Y", strstr(t, "body p is free to translate along Y") != NULL);
    TRUE("names rotation about Z", strstr(t, "body p is free to rotate about Z through (0.3, 0.2,") != NULL);
    TRUE("counts three motions", strstr(t, "3 rigid-body motions") != NULL);
    if (check_fail)
        printf("%s", t);
    teardown(&fx);
    /* forty bodies each free to turn about the line through its two point
       mounts: six named, the rest counted */
    const char *many =
        "for i in 1..40 {\n"
        " body b[i] { shape box(0.4, 0.2, 0.1); density 1000; place corner(0, 0, 0) at (i, 0, 0) }\n"
        " mount u[i] { connect ground to b[i] at b[i].corner(0, 0, 0); stiffness 1e5 }\n"
        " mount v[i] { connect ground to b[i] at b[i].corner(1, 1, 0); stiffness 1e5 }\n"
        "}\n";
    if (!setup(&fx, many, NULL))
        return;
    char *desc = NULL;
    TRUE("forty free rotations", mrb_rigid_modes(fx.m, &fx.sys, &desc) == 40 && desc);
    if (desc) {
        int named = 0;
        for (const char *p = desc; (p = strstr(p, "is free to rotate")); p++)
            named++;
        TRUE("six of them named", named == 6 && strstr(desc, "b[6] is free") && !strstr(desc, "b[7] is free"));
        TRUE("the others counted", strstr(desc, "and 34 more, on 34 bodies not named here") != NULL);
        TRUE("an oblique axis without -0.000", !strstr(desc, "-0.000"));
        if (check_fail)
            printf("%s\n", desc);
    }
    free(desc);
    teardown(&fx);
}

static void test_above_dense_limit(void)
{
    /* one more body than the dense limit allows: the sparse solver, the 20
       lowest modes; every body is alone on its mount, so omega^2 = 1 (the
       rotations) 1503 times */
    long nb = MRB_DENSE_LIMIT / 6 + 1;
    char *src = malloc((size_t)nb * 160);
    size_t o = 0;
    for (long i = 0; i < nb; i++)
        o += (size_t)sprintf(src + o, "body b%ld {\n mass 1\n inertia (1, 1, 1)\n at (%ld, 0, 0)\n}\n"
                                      "mount g%ld {\n connect ground to b%ld at b%ld.cg\n stiffness 1e3\n"
                                      " rotational stiffness 1\n}\n", i, i, i, i, i);
    fixture fx;
    int ok = setup(&fx, src, NULL);
    free(src);
    if (!ok)
        return;
    mrb_diag *d = fx.d;
    mrb_system *sys = &fx.sys;
    mrb_modal r;
    TRUE("modal solves a model over the dense limit", mrb_modal_solve(sys, 0, &r, d) == 0);
    TRUE("with the sparse solver", r.sparse == 1);
    TRUE("the 20 lowest modes by default", r.nmodes == MRB_LANCZOS_MODES && MRB_LANCZOS_MODES == 20);
    for (int k = 0; k < r.nmodes; k++)
        CLOSE("omega = sqrt(kr / J)", r.freq[k], 1 / (2 * M_PI), 1e-12, 0);
    TRUE("and says the 20 are part of a larger group",
         strstr(mrb_diag_text(d), "mode 20 is one of 1503 modes at 0.159155 Hz") != NULL);
    mrb_modal_free(&r);
    teardown(&fx);
}

/* The hand calculation of doc/theory.md for models/prism.mrb. */
static void test_prism(void)
{
    const char *top = getenv("top_srcdir");
    char path[4096];
    snprintf(path, sizeof path, "%s/models/prism.mrb", top ? top : ".");
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = mrb_parse_file(path, NULL, 0, d);
    TRUE("prism.mrb parses", m != NULL);
    if (!m) {
        mrb_diag_free(&d);
        return;
    }
    double a = 0.6, b = 0.4, h = 0.25, phi = 75 * M_PI / 180, rho = 7850;
    double P = 200e3, R = 500e3, beta = 15 * M_PI / 180, g = 9.81;
    double mass = rho * a * b * sin(phi) * h;
    const mrb_body *bd = &m->body[0];
    CLOSE("prism mass", bd->mass, mass, 1e-12, 0);
    CLOSE("prism Jxx", bd->pr->J[0], mass / 12 * (b * b * sin(phi) * sin(phi) + h * h), 1e-12, 0);
    CLOSE("prism Jyy", bd->pr->J[4], mass / 12 * (a * a + b * b * cos(phi) * cos(phi) + h * h), 1e-12, 0);
    CLOSE("prism Jzz", bd->pr->J[8], mass / 12 * (a * a + b * b), 1e-12, 0);
    CLOSE("prism Jxy", bd->pr->J[1], -mass / 12 * b * b * sin(phi) * cos(phi), 1e-12, 0);
    mrb_system sysv, *sys = &sysv;
    mrb_assemble(m, sys, d);
    double kzz = 4 * (P * sin(beta) * sin(beta) + R * cos(beta) * cos(beta));
    double kxx = P * cos(beta) * cos(beta) + R * sin(beta) * sin(beta), kgam = 0;
    double cx = (a + b * cos(phi)) / 2, cy = b * sin(phi) / 2;
    double cor[4][2] = {{0, 0}, {a, 0}, {a + b * cos(phi), b * sin(phi)}, {b * cos(phi), b * sin(phi)}};
    for (int i = 0; i < 4; i++)
        kgam += P * (cor[i][0] - cx) * (cor[i][0] - cx) + kxx * (cor[i][1] - cy) * (cor[i][1] - cy);
    mrb_modal r;
    TRUE("prism modal", mrb_modal_solve(sys, 0, &r, d) == 0);
    int fz = 0, fg = 0;
    for (int k = 0; k < r.nmodes; k++) {
        if (r.energy[(size_t)k * r.n + 2] > 99.999) {
            fz++;
            CLOSE("prism vertical mode", r.freq[k], sqrt(kzz / mass) / (2 * M_PI), 1e-10, 0);
        }
        if (r.energy[(size_t)k * r.n + 5] > 99.999) {
            fg++;
            CLOSE("prism yaw mode", r.freq[k], sqrt(kgam / bd->pr->J[8]) / (2 * M_PI), 1e-10, 0);
        }
    }
    TRUE("one vertical and one yaw mode", fz == 1 && fg == 1);
    check_energy(m, &r);
    double q[6];
    TRUE("prism static", mrb_static(m, sys, 0, q, d) == 0);
    CLOSE("prism static sag", q[2], -mass * g / kzz, 1e-10, 0);
    for (int i = 0; i < 6; i++)
        if (i != 2)
            CLOSE("prism static: only z moves", q[i], 0, 0, 1e-14);
    mrb_modal_free(&r);
    mrb_system_free(sys);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

/* Stiffnesses of very different size (1e9 N/m and 1e-5 N*m/rad) are a
 * restrained model, not a singular one. */
static void test_badly_scaled(void)
{
    const char *src =
        "body b {\n mass 1000\n inertia (1e-3, 1e-3, 1e-3)\n}\n"
        "mount m {\n connect ground to b at (0, 0, 0)\n stiffness 1e9\n rotational stiffness 1e-5\n}\n"
        "load l {\n on b\n force (1 kN, 0, 0)\n moment (0, 0, 1e-5)\n}\n";
    fixture fx;
    int ok = setup(&fx, src, stdout);
    if (!ok)
        return;
    mrb_diag *d = fx.d;
    mrb_model *m = fx.m;
    mrb_system *sys = &fx.sys;
    double q[6];
    TRUE("badly scaled static solves", mrb_static(m, sys, 0, q, d) == 0);
    CLOSE("x = F / k", q[0], 1e3 / 1e9, 1e-12, 0);
    CLOSE("gamma = M / kr", q[5], 1, 1e-12, 0);
    teardown(&fx);
}

/* Real vibration modes are not rigid-body modes, however far apart the
 * stiffnesses: rigidity is read off K (a rigid motion leaves K phi at
 * roundoff in the DOFs' own stiffness scale), not off a ratio to the largest
 * eigenvalue.  Each case against its closed form. */
static void test_not_rigid(void)
{
    fixture fx;
    mrb_modal r;
    /* 1 kg held by (1e12, 1, 1) N/m: f_y = f_z = 1 / 2 pi Hz, and the
       rotations, held by 1 N*m/rad on 1 kg*m^2, the same */
    if (setup(&fx, "body b { mass 1; inertia (1, 1, 1) }\n"
                   "mount m { connect ground to b at b.center; stiffness (1e12, 1, 1); rotational stiffness (1, 1, 1) }\n",
              stdout)) {
        if (TRUE("(1e12, 1, 1) N/m: modes", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0)) {
            TRUE("(1e12, 1, 1) N/m: no rigid-body mode", r.nrigid == 0);
            CLOSE("(1e12, 1, 1) N/m: the lowest mode", r.freq[0], 1 / (2 * M_PI), 1e-9, 0);
            CLOSE("(1e12, 1, 1) N/m: the stiff mode", r.freq[5], 1e6 / (2 * M_PI), 1e-9, 0);
            mrb_modal_free(&r);
        }
        TRUE("(1e12, 1, 1) N/m: check says no rigid-body motion", mrb_rigid_modes(fx.m, &fx.sys, NULL) == 0);
        teardown(&fx);
    }
    /* a 1e-3 kg link between the ground and a 1e6 kg body: K is positive
       definite, so no mode is rigid */
    if (setup(&fx, "body link { mass 1e-3 kg; inertia (1e-6, 1e-6, 1e-6) }\n"
                   "body big { mass 1e6 kg; inertia (1e6, 1e6, 1e6); at (1, 0, 0) }\n"
                   "mount a { connect ground to link at link.center; stiffness 1e6; rotational stiffness 1e3 }\n"
                   "mount b { connect link to big at link.center; stiffness 1e6; rotational stiffness 1e3 }\n",
              stdout)) {
        if (TRUE("link and big body: modes", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0)) {
            TRUE("link and big body: no rigid-body mode", r.nrigid == 0);
            TRUE("link and big body: the lowest mode is above 0", r.freq[0] > 1e-3);
            mrb_modal_free(&r);
        }
        teardown(&fx);
    }
    /* a free chain of 300 bodies (1800 DOFs, dense): exactly the six rigid
       motions of the whole, though its lowest bending modes sit near zero */
    if (setup(&fx, "mount type coupler { stiffness 1e6; rotational stiffness 1e4 }\n"
                   "for i in 1..300 { body car[i] { mass 1000 kg; inertia (100, 200, 200) kg*m^2; at (2 * i, 0, 0) } }\n"
                   "for i in 2..300 { mount c[i] : coupler { connect car[i-1] at (2 * i - 1, 0, 0) to car[i] "
                   "at (2 * i - 1, 0, 0) } }\n", stdout)) {
        if (TRUE("free chain: modes", mrb_modal_solve(&fx.sys, 12, &r, fx.d) == 0)) {
            TRUE("free chain: six rigid-body modes", r.nrigid == 6);
            TRUE("free chain: the seventh is elastic", r.freq[6] > 0);
            mrb_modal_free(&r);
        }
        TRUE("free chain: check counts six rigid-body motions", mrb_rigid_modes(fx.m, &fx.sys, NULL) == 6);
        teardown(&fx);
    }
    /* a cantilever chain of 600 bodies (3600 DOFs: the sparse solver) with
       tiny inertias, so max K_ii / M_ii is 1e15, each held across and in
       rotation by the ground: its lowest modes are axial, omega_j^2 =
       4 k / m sin^2((2j - 1) pi / (2 (2N + 1))), and not rigid (before: the
       lowest, 6.8 rad^2/s^2, fell below 1e-13 of the scale) */
    char src[1024];
    snprintf(src, sizeof src,
             "mount type link { stiffness 1e6; rotational stiffness 1e6 }\n"
             "for i in 1..600 {\n"
             "  body c[i] { mass 1 kg; inertia (1e-9, 1e-9, 1e-9) kg*m^2; at (i, 0, 0) }\n"
             "  mount k[i] : link { connect if i == 1 then ground else c[i-1] at (i - 0.5, 0, 0) to c[i] at (i - 0.5, 0, 0) }\n"
             "  mount g[i] { connect ground to c[i] at c[i].center; stiffness (0, 1e6, 1e6); rotational stiffness 1e6 }\n"
             "}\n");
    if (setup(&fx, src, stdout)) {
        if (TRUE("cantilever chain: modes", mrb_modal_solve(&fx.sys, 4, &r, fx.d) == 0)) {
            TRUE("cantilever chain: the sparse solver", r.sparse == 1);
            TRUE("cantilever chain: no rigid-body mode", r.nrigid == 0);
            double f1 = 2 * sqrt(1e6) * sin(M_PI / (2 * 1201)) / (2 * M_PI);
            CLOSE("cantilever chain: the lowest mode", r.freq[0], f1, 1e-6, 0);
            mrb_modal_free(&r);
        }
        teardown(&fx);
    }
}

int main(void)
{
    test_not_rigid();
    test_badly_scaled();
    test_prism();
    test_box_vertical();
    test_chain();
    test_free_free();
    test_static();
    test_cases();
    test_unrestrained();
    test_above_dense_limit();
    return check_done("test_analysis");
}
