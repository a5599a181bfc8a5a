/* test_joints.c -- joints and multipoint constraints against independent
 * references:
 * - two bodies welded by a rigid joint have the modes and the static
 *   deflection of the one body with their combined mass properties
 *   (combined here by the parallel-axis rule, not by mrb);
 * - a body made of parts has their parallel-axis sum, and the modes of the
 *   same parts welded by a rigid joint;
 * - a cart on a slider with a hinged pendulum gives the two-degree-of-
 *   freedom closed form, turned anywhere in space (the results do not depend
 *   on how the model is placed), in modes, frequency response and state space;
 * - a chain held to an oblique line, by slider joints or by written
 *   constraints, has the modes of the chain written along a line
 *   (w_j = 2 sqrt(k/m) sin(j pi / (2 (n + 1))), fixed-fixed);
 * - a free assembly of joined bodies keeps six rigid motions, and its
 *   reduced K vanishes on them;
 * - the reactions balance every body in force and moment;
 * - a door on two hinges reports the dependent equations and keeps one DOF;
 * - an undamped jointed transient keeps its energy. */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "check.h"
#include "fixture.h"
#include "base/linalg.h"
#include "base/sparse.h"
#include "element/element.h"
#include "solve/modal.h"

#include <cholmod.h>
#include <complex.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static char *fmt(const char *f, ...) __attribute__((format(printf, 1, 2)));
static char *fmt(const char *f, ...)
{
    va_list ap;
    va_start(ap, f);
    int n = vsnprintf(NULL, 0, f, ap);
    va_end(ap);
    char *s = malloc((size_t)n + 1);
    va_start(ap, f);
    vsnprintf(s, (size_t)n + 1, f, ap);
    va_end(ap);
    return s;
}

/* ---- rigid joint = one body ---------------------------------------------- */

/* Two boxes, 40 kg and 25 kg, welded at a point between them, on four
 * mounts; and the one body with the same mass, centre and inertia
 * (parallel-axis rule: J = sum J_i + m_i ([r_i]^T [r_i]), r_i = c_i - c). */
static void test_rigid_is_one_body(void)
{
    const double m1 = 40, m2 = 25, c1[3] = {0, 0, 0.2}, c2[3] = {0.9, 0.1, 0.35};
    const double J1[3] = {1.2, 2.5, 3.1}, J2[3] = {0.4, 0.7, 0.9};
    const char *mounts =
        "mount a { connect ground to A at (-0.4, -0.3, 0) m; stiffness (2e5, 3e5, 5e5) N/m; orient xyz(10 deg, 0, 5 deg) }\n"
        "mount b { connect ground to A at (-0.4, 0.3, 0) m; stiffness (2e5, 3e5, 5e5) N/m }\n"
        "mount c { connect ground to %s at (1.2, -0.3, 0.1) m; stiffness (1e5, 2e5, 4e5) N/m; rotational stiffness (1e3, 2e3, 3e3) N*m/rad }\n"
        "mount d { connect ground to %s at (1.2, 0.3, 0.1) m; stiffness (1e5, 2e5, 4e5) N/m }\n"
        "load f { on %s at (1.1, 0, 0.5) m; force (100, -50, 300) N; moment (10, 20, -5) N*m }\n"
        "analysis modal\nanalysis static\n";
    char *mA = fmt(mounts, "B", "B", "B");
    char *two = fmt("body A { mass %g kg; inertia (%g, %g, %g) kg*m^2; at (%g, %g, %g) m }\n"
                    "body B { mass %g kg; inertia (%g, %g, %g) kg*m^2; at (%g, %g, %g) m }\n"
                    "joint weld { connect A to B at (0.5, 0, 0.3) m; rigid }\n%s",
                    m1, J1[0], J1[1], J1[2], c1[0], c1[1], c1[2], m2, J2[0], J2[1], J2[2], c2[0], c2[1], c2[2], mA);
    double M = m1 + m2, c[3], J[9] = {0};
    for (int i = 0; i < 3; i++)
        c[i] = (m1 * c1[i] + m2 * c2[i]) / M;
    const double *cs[2] = {c1, c2}, *Js[2] = {J1, J2}, ms[2] = {m1, m2};
    for (int b = 0; b < 2; b++) {
        double r[3];
        for (int i = 0; i < 3; i++)
            r[i] = cs[b][i] - c[i];
        double rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        for (int i = 0; i < 3; i++) {
            J[4 * i] += Js[b][i];
            for (int j = 0; j < 3; j++)
                J[3 * i + j] += ms[b] * ((i == j) * rr - r[i] * r[j]);
        }
    }
    char *mB = fmt(mounts, "A", "A", "A");
    char *one = fmt("body A { mass %.17g kg; inertia (%.17g, %.17g, %.17g, %.17g, %.17g, %.17g) kg*m^2; "
                    "at (%.17g, %.17g, %.17g) m }\n%s",
                    M, J[0], J[4], J[8], J[1], J[5], J[2], c[0], c[1], c[2], mB);
    fixture a, b;
    int ok = setup(&a, two, stdout) && setup(&b, one, stdout);
    free(mA);
    free(mB);
    free(two);
    free(one);
    if (!ok)
        return;
    TRUE("weld: 6 DOFs left", a.sys.n == 6 && a.sys.nfull == 12);
    mrb_modal ra, rb;
    TRUE("weld: modes", mrb_modal_solve(&a.sys, 0, &ra, a.d) == 0 && mrb_modal_solve(&b.sys, 0, &rb, b.d) == 0);
    double worst = 0;
    for (int k = 0; k < 6; k++) {
        CLOSE("weld: frequency as the one body", ra.freq[k], rb.freq[k], 1e-10, 0);
        worst = fmax(worst, fabs(ra.freq[k] - rb.freq[k]) / rb.freq[k]);
    }
    printf("rigid joint = one body: 6 frequencies agree to %.2g (relative)\n", worst);
    mrb_static_result sa, sb;
    TRUE("weld: static", mrb_static_analysis(a.m, &a.sys, 0, &sa, a.d) == 0 &&
                             mrb_static_analysis(b.m, &b.sys, 0, &sb, b.d) == 0);
    /* the motion of the combined centre: the point c on body A (and on B) */
    for (int w = 0; w < 2; w++) {
        const mrb_body *bd = &a.m->body[w];
        double r[3], u[3], scale = 0;
        for (int i = 0; i < 3; i++)
            r[i] = c[i] - bd->c[i];
        mrb_point_motion(sa.q + 6 * w, r, u);
        for (int i = 0; i < 6; i++)
            scale = fmax(scale, fabs(sb.q[i]));
        for (int i = 0; i < 3; i++)
            CLOSE("weld: static motion of the centre", u[i], sb.q[i], 0, 1e-10 * scale);
        for (int i = 3; i < 6; i++)
            CLOSE("weld: static rotation", sa.q[6 * w + i], sb.q[i], 0, 1e-10 * scale);
    }
    /* the mount forces are the same */
    for (int k = 0; k < 3 * sa.nmount; k++)
        CLOSE("weld: mount forces", sa.force[k], sb.force[k], 1e-9, 1e-9);
    mrb_static_result_free(&sa);
    mrb_static_result_free(&sb);
    mrb_modal_free(&ra);
    mrb_modal_free(&rb);
    teardown(&a);
    teardown(&b);
}

/* ---- a body made of parts ------------------------------------------------------ */

/* A body of three parts (a turned box, a turned cylinder, a point mass) has
 * the mass, centre and tensor of their sum by the parallel-axis rule, taken
 * here from the parts written as bodies; and the body of the first two has
 * the modes of the two joined by a rigid joint. */
static void test_parts(void)
{
    const char *p1 = "{ shape box(0.6 m, 0.4 m, 0.2 m); density 7800 kg/m^3; orient zyx(30 deg, 10 deg, 0); at (0.1, 0.2, 0.3) m }";
    const char *p2 = "{ shape cylinder(0.1 m, 0.5 m); mass 20 kg; orient xyz(90 deg, 0, 0); place bottom at (0.5, 0, 0.3) m }";
    const double m3 = 5, c3[3] = {0.2, -0.4, 0.1};
    const char *mounts =
        "mount a { connect ground to %s at (-0.2, -0.3, 0) m; stiffness (2e5, 3e5, 5e5) N/m }\n"
        "mount b { connect ground to %s at (0.7, -0.3, 0) m; stiffness (2e5, 3e5, 5e5) N/m }\n"
        "mount c { connect ground to %s at (0.7, 0.5, 0) m; stiffness (1e5, 2e5, 4e5) N/m; orient xyz(0, 20 deg, 0) }\n"
        "mount d { connect ground to %s at (-0.2, 0.5, 0) m; stiffness (1e5, 2e5, 4e5) N/m }\n";
    char *bodies = fmt("body p1 %s\nbody p2 %s\n", p1, p2);
    char *three = fmt("part p1 %s\npart p2 %s\npart p3 { mass %g kg; at (%g, %g, %g) m }\nbody s { part p1; part p2; part p3 }\n",
                      p1, p2, m3, c3[0], c3[1], c3[2]);
    char *mt = fmt(mounts, "s", "s", "s", "s");
    char *two = fmt("part p1 %s\npart p2 %s\nbody s { part p1; part p2 }\n%s", p1, p2, mt);
    char *mj = fmt(mounts, "p1", "p1", "p2", "p2");
    char *welded = fmt("body p1 %s\nbody p2 %s\njoint w { connect p1 to p2 at (0.4, 0.1, 0.3) m; rigid }\n%s", p1, p2, mj);
    fixture fb, f3, f2, fw;
    int ok = setup(&fb, bodies, stdout) && setup(&f3, three, stdout) && setup(&f2, two, stdout) &&
             setup(&fw, welded, stdout);
    free(bodies);
    free(three);
    free(mt);
    free(two);
    free(mj);
    free(welded);
    if (!ok)
        return;
    /* the sum, by hand */
    const mrb_body *b1 = &fb.m->body[0], *b2 = &fb.m->body[1], *s = &f3.m->body[0];
    double M = b1->mass + b2->mass + m3, c[3], J[9] = {0};
    for (int i = 0; i < 3; i++)
        c[i] = (b1->mass * b1->c[i] + b2->mass * b2->c[i] + m3 * c3[i]) / M;
    const double *cs[3] = {b1->c, b2->c, c3}, ms[3] = {b1->mass, b2->mass, m3};
    const double *Js[3] = {b1->pr->J, b2->pr->J, NULL};
    for (int k = 0; k < 3; k++) {
        double d[3] = {cs[k][0] - c[0], cs[k][1] - c[1], cs[k][2] - c[2]}, dd = mrb_v3_dot(d, d);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                J[3 * i + j] += (Js[k] ? Js[k][3 * i + j] : 0) + ms[k] * ((i == j) * dd - d[i] * d[j]);
    }
    TRUE("parts: three parts", s->npart == 3);
    CLOSE("parts: mass", s->mass, M, 1e-14, 0);
    double worst = 0;
    for (int i = 0; i < 3; i++)
        CLOSE("parts: centre", s->c[i], c[i], 0, 1e-14);
    for (int i = 0; i < 9; i++) {
        CLOSE("parts: inertia tensor", s->pr->J[i], J[i], 0, 1e-13 * J[0]);
        worst = fmax(worst, fabs(s->pr->J[i] - J[i]) / J[0]);
    }
    mrb_modal r2, rw;
    if (TRUE("parts: modes", mrb_modal_solve(&f2.sys, 0, &r2, f2.d) == 0 && mrb_modal_solve(&fw.sys, 0, &rw, fw.d) == 0)) {
        double wf = 0;
        for (int k = 0; k < 6; k++) {
            CLOSE("parts: the body of parts has the modes of the parts welded", r2.freq[k], rw.freq[k], 1e-10, 0);
            wf = fmax(wf, fabs(r2.freq[k] - rw.freq[k]) / rw.freq[k]);
        }
        printf("body of parts: tensor as the parallel-axis sum to %.2g, modes as the parts welded to %.2g\n", worst, wf);
        mrb_modal_free(&r2);
        mrb_modal_free(&rw);
    }
    teardown(&fb);
    teardown(&f3);
    teardown(&f2);
    teardown(&fw);
}

/* ---- the cart and the pendulum, anywhere in space -------------------------- */

/* Cart m1 on a slider along P held by a spring k1; pendulum m2, J2 (about
 * its centre, hinge axis Q) hinged at the cart's centre, its centre L
 * below along -R, with a torsion spring kt.  A rotation theta about Q moves
 * the pendulum's centre by theta Q x (-L R) = -L theta P, so in (x, theta)
 *   M = [m1 + m2, -m2 L; -m2 L, J2 + m2 L^2],  K = diag(k1, kt),  C = diag(c1, 0),
 * and a force F along P at the pendulum's centre is (F, -L F). */
static const double m1 = 5, m2 = 2, L = 0.5, J2 = 0.03, k1 = 2000, kt = 40, c1 = 5;

static char *cart_model(const double T[9], const double o[3])
{
    /* the frame: P, Q, R the columns of T, origin o */
    double P[3] = {T[0], T[3], T[6]}, Q[3] = {T[1], T[4], T[7]}, R[3] = {T[2], T[5], T[8]}, b[3];
    for (int i = 0; i < 3; i++)
        b[i] = o[i] - L * R[i];
    /* the pendulum's inertia: J2 about Q, 0.02 and 0.04 about P and R, global tensor */
    double Jp[9] = {0};
    const double d[3] = {0.02, J2, 0.04};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                Jp[3 * i + j] += T[3 * i + k] * d[k] * T[3 * j + k];
    return fmt("let P = (%.17g, %.17g, %.17g)\nlet Q = (%.17g, %.17g, %.17g)\nlet O = (%.17g, %.17g, %.17g) m\n"
               "body cart { mass %g kg; inertia (1, 1, 1) kg*m^2; at O }\n"
               "body bob { mass %g kg; inertia (%.17g, %.17g, %.17g, %.17g, %.17g, %.17g) kg*m^2; "
               "at (%.17g, %.17g, %.17g) m }\n"
               "joint rail { connect ground to cart at O; slider P }\n"
               "joint pin { connect cart to bob at O; hinge Q }\n"
               "mount k1 { connect ground to cart at O; stiffness (%g, 0, 0) N/m; damping (%g, 0, 0) N*s/m; "
               "orient axes(P = P, Q = Q) }\n"
               "mount kt { connect cart to bob at O; rotational stiffness (0, %g, 0) N*m/rad; orient axes(P = P, Q = Q) }\n"
               "load push { on bob at (%.17g, %.17g, %.17g) m; force 3 N * P * sine(freq = 2 Hz) }\n"
               "analysis modal\nanalysis frequency { from 1.5 Hz to 2 Hz; points 2 }\n",
               P[0], P[1], P[2], Q[0], Q[1], Q[2], o[0], o[1], o[2], m1, m2, Jp[0], Jp[4], Jp[8], Jp[1], Jp[5], Jp[2],
               b[0], b[1], b[2], k1, c1, kt, b[0], b[1], b[2]);
}

typedef struct fr { double complex X[12]; int rows; } fr;

static int on_freq(void *user, double hz, const double *Xr, const double *Xi, double base)
{
    (void)hz, (void)base;
    fr *c = user;
    for (int i = 0; i < 12; i++)
        c->X[i] = Xr[i] + I * Xi[i];
    c->rows++;
    return 0;
}

static void test_cart_pendulum(void)
{
    /* the 2 x 2 closed form: w^2 from det(K - w^2 M) = 0 */
    double Mx = m1 + m2, Mt = J2 + m2 * L * L, Mc = -m2 * L, a = Mx * Mt - Mc * Mc;
    double bq = -(k1 * Mt + kt * Mx), cq = k1 * kt;
    double w2[2] = {(-bq - sqrt(bq * bq - 4 * a * cq)) / (2 * a), (-bq + sqrt(bq * bq - 4 * a * cq)) / (2 * a)};
    /* the response to 3 N along P at the pendulum's centre at 2 Hz:
       generalised force (3, -3 L), (K - w^2 M + i w C) X = F */
    double w = 2 * M_PI * 2;
    double complex A11 = k1 - w * w * Mx + I * w * c1, A12 = -w * w * Mc, A22 = kt - w * w * Mt;
    double complex F1 = 3, F2 = -3 * L, det = A11 * A22 - A12 * A12;
    double complex X = (F1 * A22 - A12 * F2) / det, TH = (A11 * F2 - A12 * F1) / det;
    const struct { double ang[3]; double o[3]; } place[3] = {
        {{0, 0, 0}, {0, 0, 0}}, {{30, -20, 55}, {1.5, -2, 0.7}}, {{-70, 40, 120}, {-3, 0.2, 5}}};
    for (int p = 0; p < 3; p++) {
        double T[9], ang[3];
        for (int i = 0; i < 3; i++)
            ang[i] = place[p].ang[i] * M_PI / 180;
        mrb_euler("zyx", ang, T);
        char *src = cart_model(T, place[p].o);
        fixture fx;
        int ok = setup(&fx, src, stdout);
        free(src);
        if (!ok)
            continue;
        TRUE("cart: 2 DOFs left", fx.sys.n == 2);
        mrb_modal r;
        if (TRUE("cart: modes", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0 && r.nmodes == 2)) {
            CLOSE("cart: mode 1, closed form", r.lambda[0], w2[0], 1e-10, 0);
            CLOSE("cart: mode 2, closed form", r.lambda[1], w2[1], 1e-10, 0);
            if (p == 1)
                printf("cart and pendulum (turned and moved): %.9f and %.9f Hz, closed form %.9f and %.9f\n",
                       r.freq[0], r.freq[1], sqrt(w2[0]) / (2 * M_PI), sqrt(w2[1]) / (2 * M_PI));
            mrb_modal_free(&r);
        }
        fr c = {{0}, 0};
        TRUE("cart: frequency response", mrb_frequency(fx.m, &fx.sys, &fx.m->analysis[1], on_freq, &c, fx.d) == 0);
        /* the cart's motion along P and the pendulum's rotation about Q */
        double complex xP = 0, tQ = 0;
        for (int i = 0; i < 3; i++) {
            xP += T[3 * i] * c.X[i];
            tQ += T[3 * i + 1] * c.X[6 + 3 + i];
        }
        CLOSE("cart: response x, real", creal(xP), creal(X), 1e-9, 1e-15);
        CLOSE("cart: response x, imaginary", cimag(xP), cimag(X), 1e-9, 1e-15);
        CLOSE("cart: response theta, real", creal(tQ), creal(TH), 1e-9, 1e-15);
        CLOSE("cart: response theta, imaginary", cimag(tQ), cimag(TH), 1e-9, 1e-15);
        /* the state space: A's lower-left block is -M^-1 K of the free
           coordinates: on a mode of them it is -w^2 times the mode */
        mrb_statespace ss;
        mrb_modal rq;
        if (TRUE("cart: state space", mrb_statespace_build(fx.m, &fx.sys, &ss, fx.d) == 0) &&
            TRUE("cart: reduced modes", mrb_modal_solve_q(&fx.sys, 0, &rq, fx.d) == 0)) {
            TRUE("cart: 4 states, 12 body outputs", ss.A->nrow == 4 && ss.C->nrow == 12);
            for (int k = 0; k < 2; k++) {
                double x[4] = {rq.phi[2 * k], rq.phi[2 * k + 1], 0, 0}, y[4] = {0};
                const SuiteSparse_long *ap = ss.A->p, *ai = ss.A->i;
                const double *ax = ss.A->x;
                for (int j = 0; j < 4; j++)
                    for (SuiteSparse_long e = ap[j]; e < ap[j + 1]; e++)
                        y[ai[e]] += ax[e] * x[j];
                for (int i = 0; i < 2; i++)
                    CLOSE("cart: A on a mode", y[2 + i], -rq.lambda[k] * x[i], 1e-9, 1e-12);
            }
            mrb_modal_free(&rq);
            mrb_statespace_free(&ss);
        }
        teardown(&fx);
    }
}

/* ---- a chain on an oblique line ---------------------------------------- */

/* n bodies of mass m on the line through the origin along e = (1, 2, 2) / 3,
 * joined to each other and to the ground at both ends by links of
 * stiffness k along the line; each held to the line by a slider joint or by
 * five written constraints (u x e = 0 and no rotation). */
static void test_oblique_chain(void)
{
    const int n = 6;
    const double m = 3, k = 4e4, e[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3}, h = 0.5;
    for (int form = 0; form < 2; form++) {
        size_t cap = 1 << 16;
        char *src = malloc(cap);
        int len = 0;
#define ADD(...) len += snprintf(src + len, cap - (size_t)len, __VA_ARGS__)
        ADD("let e = (1/3, 2/3, 2/3)\n");
        for (int i = 1; i <= n; i++) {
            ADD("body b%d { mass %g kg; inertia (0.1, 0.2, 0.3) kg*m^2; at %g m * e }\n", i, m, i * h);
            if (form == 0)
                ADD("joint s%d { connect ground to b%d at %g m * e; slider e }\n", i, i, i * h);
            else {
                /* u along e: u_y = 2 u_x, u_z = 2 u_x; no rotation */
                ADD("constraint y%d b%d.y == 2 * b%d.x\nconstraint z%d b%d.z - 2 * b%d.x\n", i, i, i, i, i, i);
                ADD("constraint a%d b%d.alpha\nconstraint p%d 0.5 * b%d.beta == 0\nconstraint g%d -b%d.gamma\n", i, i,
                    i, i, i, i);
            }
        }
        for (int i = 0; i <= n; i++)
            ADD("link k%d { connect %s%.0d at %g m * e to %s%.0d at %g m * e; stiffness %g N/m }\n", i,
                i == 0 ? "ground" : "b", i, (i + 0.01) * h, i == n ? "ground" : "b", i == n ? 0 : i + 1,
                (i + 0.99) * h, k);
#undef ADD
        fixture fx;
        int ok = setup(&fx, src, stdout);
        free(src);
        if (!ok)
            continue;
        TRUE("oblique chain: n DOFs left", fx.sys.n == n);
        mrb_modal r;
        if (TRUE("oblique chain: modes", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0)) {
            double worst = 0;
            for (int j = 1; j <= n; j++) {
                double wj = 2 * sqrt(k / m) * sin(j * M_PI / (2.0 * (n + 1)));
                CLOSE("oblique chain: frequency", 2 * M_PI * r.freq[j - 1], wj, 1e-10, 0);
                worst = fmax(worst, fabs(2 * M_PI * r.freq[j - 1] - wj) / wj);
                /* the motion is along e */
                const double *u = r.phi + (size_t)(j - 1) * (size_t)r.n;
                double cr[3];
                mrb_cross(u, e, cr);
                TRUE("oblique chain: motion along the line", mrb_v3_norm(cr) <= 1e-12 * mrb_v3_norm(u));
            }
            printf("chain on an oblique line by %s: %d frequencies agree with the line's closed form to %.2g\n",
                   form ? "written constraints" : "slider joints", n, worst);
            /* the strain energy of link i in mode j: its stretch squared,
               phi = sin(i j pi / (n + 1)), over the sum (NASTRAN's ESE) */
            int ne = n + 1;
            double *se = malloc((size_t)ne * (size_t)r.nmodes * sizeof *se), sw = 0;
            if (TRUE("oblique chain: strain energy", se && mrb_mode_strain_energy(fx.m, &fx.sys, &r, se) == 0))
                for (int j = 1; j <= n; j++) {
                    double tot = 0, d[16];
                    for (int i = 0; i <= n; i++) {
                        double a = sin(i * j * M_PI / (n + 1)), b = sin((i + 1) * j * M_PI / (n + 1));
                        d[i] = (b - a) * (b - a);
                        tot += d[i];
                    }
                    for (int i = 0; i <= n; i++) {
                        CLOSE("oblique chain: a link's strain energy, closed form", se[(size_t)(j - 1) * (size_t)ne + i],
                              100 * d[i] / tot, 0, 1e-9);
                        sw = fmax(sw, fabs(se[(size_t)(j - 1) * (size_t)ne + i] - 100 * d[i] / tot));
                    }
                }
            if (form == 0)
                printf("strain energy of the links in the chain's modes: within %.2g %% of the closed form\n", sw);
            free(se);
            mrb_modal_free(&r);
        }
        teardown(&fx);
    }
}

/* ---- a free jointed assembly keeps its rigid motions ----------------------- */

static void test_free_assembly(void)
{
    const char *src =
        "body a { shape box(0.4 m, 0.3 m, 0.2 m); density 7800 kg/m^3; at (0.1, 0.2, 0.3) m; orient xyz(10 deg, 20 deg, 30 deg) }\n"
        "body b { mass 12 kg; inertia (0.3, 0.4, 0.5) kg*m^2; at (0.8, -0.1, 0.4) m }\n"
        "body c { mass 7 kg; inertia (0.1, 0.2, 0.25) kg*m^2; at (0.5, 0.6, -0.2) m }\n"
        "body d { mass 3 kg; inertia (0.05, 0.06, 0.07) kg*m^2; at (1.4, 0.3, 0.1) m }\n"
        "joint j1 { connect a to b at (0.5, 0, 0.35) m; hinge (1, 2, 3) }\n"
        "joint j2 { connect a to c at (0.3, 0.4, 0) m; ball }\n"
        "joint j3 { connect b to d at (1.1, 0.1, 0.2) m; slider (0, 1, 1) }\n"
        "mount m1 { connect a to c at (0.2, 0.5, 0.1) m; stiffness (1e4, 2e4, 3e4) N/m; rotational stiffness (10, 20, 30) N*m/rad }\n"
        "mount m2 { connect b at (1.0, 0.2, 0.3) m to d at (1.3, 0.2, 0.2) m; stiffness (5e3, 6e3, 7e3) N/m }\n"
        "link l1 { connect c at (0.5, 0.6, -0.1) m to d at (1.4, 0.3, 0.2) m; stiffness 8e3 N/m }\n"
        "mount m3 { connect a to b at (0.6, 0.1, 0.3) m; rotational stiffness (40, 50, 60) N*m/rad }\n";
    fixture fx;
    if (!setup(&fx, src, stdout))
        return;
    /* 24 DOFs - (5 + 3 + 5) equations */
    TRUE("free assembly: 11 DOFs left", fx.sys.n == 11);
    long n = fx.sys.n, nf = fx.sys.nfull;
    double *q = malloc((size_t)n * sizeof *q), *u = malloc((size_t)nf * sizeof *u), *y = malloc((size_t)n * sizeof *y);
    double o[3] = {0.3, -0.2, 0.5}, worst = 0;
    for (int mode = 0; mode < 6; mode++) {
        /* a rigid motion of the whole: translation or rotation about o */
        for (int b = 0; b < fx.m->nbody; b++) {
            double w[3] = {0}, t[3] = {0}, d[3], v[3];
            (mode < 3 ? t : w)[mode % 3] = 1;
            for (int i = 0; i < 3; i++)
                d[i] = fx.m->body[b].c[i] - o[i];
            mrb_cross(w, d, v);
            for (int i = 0; i < 3; i++) {
                u[6 * b + i] = t[i] + v[i];
                u[6 * b + 3 + i] = w[i];
            }
        }
        for (long i = 0; i < n; i++)
            q[i] = u[fx.sys.master[i]];
        /* it satisfies the constraints: T q = u */
        double *back = malloc((size_t)nf * sizeof *back);
        mrb_system_expand(&fx.sys, q, back);
        double du = 0;
        for (long i = 0; i < nf; i++)
            du = fmax(du, fabs(back[i] - u[i]));
        CLOSE("free assembly: a rigid motion is in range(T)", du, 0, 0, 1e-12);
        free(back);
        mrb_sym_mult(fx.sys.K, q, y);
        double ky = 0, kmax = 0;
        const double *kx = fx.sys.K->x;
        for (long i = 0; i < ((SuiteSparse_long *)fx.sys.K->p)[n]; i++)
            kmax = fmax(kmax, fabs(kx[i]));
        for (long i = 0; i < n; i++)
            ky = fmax(ky, fabs(y[i]));
        CLOSE("free assembly: reduced K on a rigid motion", ky / kmax, 0, 0, 1e-13);
        worst = fmax(worst, ky / kmax);
    }
    mrb_modal r;
    if (TRUE("free assembly: modes", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0))
        TRUE("free assembly: 6 rigid-body modes", r.nrigid == 6);
    printf("free jointed assembly: |K_reduced r| <= %.2g of max|K| on the 6 rigid motions, %d zero modes\n", worst,
           r.nrigid);
    mrb_modal_free(&r);
    free(q);
    free(u);
    free(y);
    teardown(&fx);
}

/* ---- reactions balance each body ------------------------------------------- */

/* A plate on a ball joint and three mounts, a bracket hinged to it; loads
 * and gravity.  On every body: the loads, gravity, the mounts' forces and
 * the joints' reactions sum to zero force and zero moment. */
static void test_reaction_balance(void)
{
    const char *src =
        "gravity (0, 0, -9.81) m/s^2\n"
        "body plate { shape box(1 m, 0.6 m, 0.05 m); density 2700 kg/m^3 }\n"
        "body arm { mass 4 kg; inertia (0.02, 0.3, 0.3) kg*m^2; at (1.3, 0.3, 0.1) m }\n"
        "joint ball { connect ground to plate at (0, 0, 0) m; ball }\n"
        "joint pin { connect plate to arm at (1, 0.3, 0.05) m; hinge (0, 1, 0.2) }\n"
        "mount m1 { connect ground to plate at (1, 0, 0) m; stiffness (1e4, 2e4, 1e5) N/m }\n"
        "mount m2 { connect ground to plate at (1, 0.6, 0) m; stiffness (1e4, 2e4, 1e5) N/m; orient zyx(30 deg, 0, 0) }\n"
        "mount m3 { connect ground to plate at (0, 0.6, 0) m; stiffness (3e4, 2e4, 1e5) N/m }\n"
        "mount spring { connect plate to arm at (1, 0.3, 0.05) m; rotational stiffness (0, 500, 0) N*m/rad }\n"
        "mount prop { connect ground to arm at (1.6, 0.3, 0.1) m; stiffness (0, 0, 2e4) N/m }\n"
        "load f { on arm at (1.6, 0.35, 0.1) m; force (20, -10, -150) N; moment (3, 0, 1) N*m }\n"
        "analysis static\n";
    fixture fx;
    if (!setup(&fx, src, stdout))
        return;
    mrb_static_result r;
    if (!TRUE("reactions: static", mrb_static_analysis(fx.m, &fx.sys, 0, &r, fx.d) == 0)) {
        teardown(&fx);
        return;
    }
    const mrb_model *m = fx.m;
    double worst = 0;
    for (int b = 0; b < m->nbody; b++) {
        double F[3] = {0}, Mo[3] = {0}, scale = 0;
        const double *c = m->body[b].c;
        /* add force f at point p (moment about the centre) */
#define PUSH(f, p)                                                    \
    do {                                                              \
        double rr[3], mm[3];                                          \
        for (int i_ = 0; i_ < 3; i_++)                                \
            rr[i_] = (p)[i_] - c[i_];                                 \
        mrb_cross(rr, (f), mm);                                       \
        for (int i_ = 0; i_ < 3; i_++) {                              \
            F[i_] += (f)[i_];                                         \
            Mo[i_] += mm[i_];                                         \
            scale = fmax(scale, fabs((f)[i_]));                       \
        }                                                             \
    } while (0)
        double g[3];
        for (int i = 0; i < 3; i++)
            g[i] = m->body[b].mass * m->gravity[i];
        PUSH(g, c);
        for (int l = 0; l < m->nload; l++)
            if (m->load[l].body == b)
                for (int t = 0; t < m->load[l].nterm; t++) {
                    const mrb_term *tm = &m->load[l].term[t];
                    if (tm->what == MRB_LOAD_FORCE)
                        PUSH(tm->amp, m->load[l].p);
                    else
                        for (int i = 0; i < 3; i++)
                            Mo[i] += tm->amp[i];
                }
        /* mounts: force on end j in its axes; the moment of the rotational
           spring from its relative rotation */
        for (int k = 0; k < m->nmount; k++) {
            const mrb_mount *mt = &m->mount[k];
            int end = mt->body[1] == b ? 1 : mt->body[0] == b ? 0 : -1;
            if (end < 0)
                continue;
            double fg[3];
            mrb_m3_vec(mt->pr->T, r.force + 3 * k, fg);
            double s = end ? 1 : -1;
            for (int i = 0; i < 3; i++)
                fg[i] *= s;
            double centre[3];
            mrb_mount_centre(m, mt, centre);
            PUSH(fg, centre);
            double th[3], tl[3], ml[3], mg[3];
            for (int i = 0; i < 3; i++)
                th[i] = r.q[6 * mt->body[1] + 3 + i] - (mt->body[0] >= 0 ? r.q[6 * mt->body[0] + 3 + i] : 0);
            for (int i = 0; i < 3; i++)
                tl[i] = mt->pr->T[i] * th[0] + mt->pr->T[3 + i] * th[1] + mt->pr->T[6 + i] * th[2];
            for (int i = 0; i < 3; i++)
                ml[i] = -mt->pr->kr[i] * tl[i];
            mrb_m3_vec(mt->pr->T, ml, mg);
            for (int i = 0; i < 3; i++)
                Mo[i] += s * mg[i];
        }
        /* joints: force and moment (about its point) on end j */
        for (int k = 0; k < m->njoint; k++) {
            const mrb_joint *jt = &m->joint[k];
            int end = jt->body[1] == b ? 1 : jt->body[0] == b ? 0 : -1;
            if (end < 0)
                continue;
            double s = end ? 1 : -1, fj[3];
            for (int i = 0; i < 3; i++)
                fj[i] = s * r.reaction[6 * k + i];
            PUSH(fj, jt->p);
            for (int i = 0; i < 3; i++)
                Mo[i] += s * r.reaction[6 * k + 3 + i];
        }
#undef PUSH
        for (int i = 0; i < 3; i++) {
            CLOSE("reactions: force balance", F[i], 0, 0, 1e-9 * scale);
            CLOSE("reactions: moment balance", Mo[i], 0, 0, 1e-9 * scale);
            worst = fmax(worst, fmax(fabs(F[i]), fabs(Mo[i])) / scale);
        }
    }
    printf("reactions: every body balances to %.2g of its largest force\n", worst);
    mrb_static_result_free(&r);
    teardown(&fx);
}

/* ---- a door on two hinges ---------------------------------------------------- */

/* Two hinges on one axis hold the same motions five times over: of their
 * ten equations five depend on the others, and one DOF is left, the
 * rotation about the axis: w^2 = kt / (J_axis), J_axis = J_c + m d^2. */
static void test_redundant_door(void)
{
    const char *src =
        "body door { shape box(0.8 m, 0.04 m, 2 m); density 600 kg/m^3 }\n"
        "joint top { connect ground to door at (0, 0.02, 1.9) m; hinge (0, 0, 1) }\n"
        "joint bottom { connect ground to door at (0, 0.02, 0.1) m; hinge (0, 0, 1) }\n"
        "mount closer { connect ground to door at (0, 0.02, 1) m; rotational stiffness (0, 0, 300) N*m/rad }\n";
    fixture fx;
    if (!setup(&fx, src, NULL))
        return;
    TRUE("door: 10 equations, 5 dependent", fx.sys.nrows == 10 && fx.sys.nredundant == 5);
    TRUE("door: 1 DOF left", fx.sys.n == 1);
    TRUE("door: the dependent equations are reported", strstr(mrb_diag_text(fx.d), "already held by joint 'top'") != NULL);
    const mrb_body *b = &fx.m->body[0];
    double dx = b->c[0] - 0, dy = b->c[1] - 0.02, Jz = b->pr->J[8] + b->mass * (dx * dx + dy * dy);
    mrb_modal r;
    if (TRUE("door: modes", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0))
        CLOSE("door: swing frequency", r.lambda[0], 300 / Jz, 1e-10, 0);
    mrb_modal_free(&r);
    teardown(&fx);
}

/* ---- energy of an undamped jointed transient ---------------------------------- */

typedef struct en { const mrb_system *sys; double E0, dE; int rows; double *w; } en;

static int on_energy(void *user, double t, const double *q, const double *v, const double *a)
{
    (void)t, (void)a;
    en *c = user;
    long nf = c->sys->nfull;
    double E = 0;
    mrb_sym_mult(c->sys->Mf, v, c->w);
    for (long i = 0; i < nf; i++)
        E += 0.5 * v[i] * c->w[i];
    mrb_sym_mult(c->sys->Kf, q, c->w);
    for (long i = 0; i < nf; i++)
        E += 0.5 * q[i] * c->w[i];
    if (c->rows++ == 0)
        c->E0 = E;
    c->dE = fmax(c->dE, fabs(E - c->E0) / c->E0);
    return 0;
}

/* How many times needle occurs in text. */
static int count_of(const char *text, const char *needle)
{
    int k = 0;
    for (const char *p = text; (p = strstr(p, needle)); p += strlen(needle))
        k++;
    return k;
}

static void test_energy(void)
{
#define ENERGY_MODEL(TOL) \
        "body cart { mass 5 kg; inertia (1, 1, 1) kg*m^2 }\n" \
        "body bob { mass 2 kg; inertia (0.02, 0.03, 0.04) kg*m^2; at (0.1, 0, -0.5) m }\n" \
        "body tip { mass 1 kg; inertia (0.01, 0.01, 0.01) kg*m^2; at (0.1, 0.2, -0.9) m }\n" \
        "joint rail { connect ground to cart at (0, 0, 0) m; slider (1, 1, 0) }\n" \
        "joint pin { connect cart to bob at (0, 0, 0) m; hinge (0.2, 1, 0) }\n" \
        "joint ball { connect bob to tip at (0.1, 0.1, -0.7) m; ball }\n" \
        "mount k1 { connect ground to cart at (0, 0, 0) m; stiffness (2000, 2000, 0) N/m }\n" \
        "mount kt { connect cart to bob at (0, 0, 0) m; rotational stiffness (40, 40, 40) N*m/rad }\n" \
        "mount kb { connect bob to tip at (0.1, 0.1, -0.7) m; rotational stiffness (5, 6, 7) N*m/rad }\n" \
        "analysis transient { end 1 s; step 5 ms; " TOL "\n" \
        "  velocity cart = (0.3, 0.3, 0, 0, 0, 0); displacement tip = (0.01, 0, 0, 0, 0, 0.1) }\n"
    const char *src = ENERGY_MODEL("rtol 1e-10; atol 1e-12");
    fixture fx;
    if (!setup(&fx, src, NULL))
        return;
    en c = {&fx.sys, 0, 0, 0, malloc((size_t)fx.sys.nfull * sizeof(double))};
    mrb_transient_stats st;
    TRUE("energy: transient", mrb_transient(fx.m, &fx.sys, &fx.m->analysis[0], on_energy, &c, &st, fx.d) == 0);
    TRUE("energy: the initial displacement broke the ball joint: warned",
         strstr(mrb_diag_text(fx.d), "breaks the joints") != NULL);
    TRUE("energy: rows", c.rows == 201);
    CLOSE("energy: kept without damping", c.dE, 0, 0, 1e-7);
    printf("undamped jointed transient (3 bodies, 3 joints, 1 s): energy drift %.2g (relative)\n", c.dE);
    int warned = count_of(mrb_diag_text(fx.d), "breaks the joints");
    teardown(&fx);
    /* at rtol 1e-4 the automatic choice takes IDA (1.2e3 products with A
       against 2.4e3 by the exponential), after the exponential's set-up
       made the initial state: IDA starts from it, with the same warnings
       as IDA alone, not twice as many */
    if (setup(&fx, ENERGY_MODEL("rtol 1e-4; atol 1e-6"), NULL)) {
        c.rows = 0;
        TRUE("energy: the automatic choice takes IDA at rtol 1e-4",
             mrb_transient_direct(fx.m, &fx.sys, &fx.m->analysis[0], on_energy, &c, &st, fx.d) == 0 &&
                 st.chosen && st.method == MRB_TR_DIRECT);
        TRUE("energy: the automatic choice warns as often as IDA alone",
             warned == 2 && count_of(mrb_diag_text(fx.d), "breaks the joints") == warned);
        TRUE("energy: the automatic choice's rows", c.rows == 201);
        teardown(&fx);
    }
#undef ENERGY_MODEL
    free(c.w);
}

/* ---- a jointed transient three ways ------------------------------------------ */

typedef struct hist { long nf; int rows, cap; double *q; } hist;

static int on_hist(void *user, double t, const double *q, const double *v, const double *a)
{
    (void)t, (void)v, (void)a;
    hist *h = user;
    if (h->rows == h->cap) {
        h->cap = h->cap ? 2 * h->cap : 256;
        h->q = realloc(h->q, (size_t)h->cap * (size_t)h->nf * sizeof *h->q);
    }
    memcpy(h->q + (size_t)h->rows * (size_t)h->nf, q, (size_t)h->nf * sizeof *q);
    h->rows++;
    return 0;
}

/* The same jointed model under a step and a pulse, integrated directly
 * (IDA), by modal superposition of all its modes and by Ritz vectors: the
 * bodies' coordinates agree, so the reduction and the expansion of every
 * method are the same. */
static void test_transient_methods(void)
{
    const char *base =
        "body cart { mass 5 kg; inertia (1, 1, 1) kg*m^2 }\n"
        "body bob { mass 2 kg; inertia (0.02, 0.03, 0.04) kg*m^2; at (0.1, 0, -0.5) m }\n"
        "body tip { mass 1 kg; inertia (0.01, 0.01, 0.01) kg*m^2; at (0.1, 0.2, -0.9) m }\n"
        "joint rail { connect ground to cart at (0, 0, 0) m; slider (1, 1, 0) }\n"
        "joint pin { connect cart to bob at (0, 0, 0) m; hinge (0.2, 1, 0) }\n"
        "joint ball { connect bob to tip at (0.1, 0.1, -0.7) m; ball }\n"
        "mount k1 { connect ground to cart at (0, 0, 0) m; stiffness (2000, 2000, 0) N/m; damping (8, 8, 0) N*s/m }\n"
        "mount kt { connect cart to bob at (0, 0, 0) m; rotational stiffness (40, 40, 40) N*m/rad }\n"
        "mount kb { connect bob to tip at (0.1, 0.1, -0.7) m; rotational stiffness (5, 6, 7) N*m/rad }\n"
        "load f { on tip at (0.1, 0.2, -0.95) m; force (3 N, -2 N, 1 N) * step(0.05) + (0, 5 N, 0) * rect(0.1, 0.02) }\n"
        "analysis transient { end 0.6 s; step 5 ms; rtol 1e-10; atol 1e-13; method %s }\n";
    const char *methods[3] = {"direct", "modal", "ritz"};
    hist h[3];
    memset(h, 0, sizeof h);
    int ok = 1;
    for (int k = 0; k < 3 && ok; k++) {
        char *src = fmt(base, methods[k]);
        fixture fx;
        ok = setup(&fx, src, stdout);
        free(src);
        if (!ok)
            break;
        h[k].nf = fx.sys.nfull;
        const mrb_analysis *an = &fx.m->analysis[0];
        mrb_transient_stats st;
        if (k == 0)
            ok = TRUE("methods: direct", mrb_transient(fx.m, &fx.sys, an, on_hist, &h[k], &st, fx.d) == 0);
        else {
            unsigned char *need = malloc((size_t)fx.sys.nfull);
            memset(need, 1, (size_t)fx.sys.nfull);
            mrb_modal_transient_info info;
            ok = TRUE("methods: modal or ritz",
                      mrb_transient_modal(fx.m, &fx.sys, an, need, on_hist, &h[k], NULL, &info, &st, fx.d) == 0);
            free(need);
        }
        teardown(&fx);
    }
    if (ok && TRUE("methods: same rows", h[0].rows == h[1].rows && h[0].rows == h[2].rows)) {
        double peak = 0, e1 = 0, e2 = 0;
        for (long i = 0; i < (long)h[0].rows * h[0].nf; i++) {
            peak = fmax(peak, fabs(h[0].q[i]));
            e1 = fmax(e1, fabs(h[1].q[i] - h[0].q[i]));
            e2 = fmax(e2, fabs(h[2].q[i] - h[0].q[i]));
        }
        CLOSE("methods: modal superposition = direct", e1, 0, 0, 1e-6 * peak);
        CLOSE("methods: Ritz vectors = direct", e2, 0, 0, 1e-6 * peak);
        printf("jointed transient: modal and Ritz against IDA within %.2g and %.2g of the peak %.3g\n", e1 / peak,
               e2 / peak, peak);
    }
    for (int k = 0; k < 3; k++)
        free(h[k].q);
}

int main(void)
{
    test_rigid_is_one_body();
    test_parts();
    test_cart_pendulum();
    test_oblique_chain();
    test_free_assembly();
    test_reaction_balance();
    test_redundant_door();
    test_energy();
    test_transient_methods();
    return check_done("test_joints");
}
