/* test_elements.c -- physics every element must obey, for random
 * geometries: a free assembly's K, C and loss stiffness vanish on the six
 * rigid motions, its zero modes span them, each element's forces balance
 * in force and moment, a free assembly keeps its linear and angular
 * momentum in a transient, and a link is a spring along its line (closed
 * forms, and the mount with stiffness on one axis along that line). */
#include "config.h"
#include "mrb.h"
#include "mrb_transient.h"
#include "check.h"
#include "fixture.h"
#include "element/element.h"
#include "solve/dense.h"

#include <cholmod.h>
#include <complex.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static double urand(double a, double b) { return a + (b - a) * (rand() / (double)RAND_MAX); }

static void add(char **s, size_t *len, size_t *cap, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static void add(char **s, size_t *len, size_t *cap, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        va_start(ap, fmt);
        int n = vsnprintf(*s + *len, *cap - *len, fmt, ap);
        va_end(ap);
        if ((size_t)n < *cap - *len) {
            *len += (size_t)n;
            return;
        }
        *cap = 2 * *cap + (size_t)n;
        *s = realloc(*s, *cap);
    }
}

/* A free assembly of nb bodies (random shapes, places and orientations)
 * joined by every form of element: one-point mounts, two-point mounts with
 * the default centre and with a centre given, rotational stiffness and
 * damping, a loss factor, torsion-only mounts, and links.  The chain of
 * mounts b1-b2-...-bn keeps it connected. */
static char *random_model(int nb, unsigned seed)
{
    srand(seed);
    size_t len = 0, cap = 4096;
    char *s = malloc(cap);
    s[0] = '\0';
    static const char *const seq[] = {"xyz", "zyx", "zxz", "yzy", "xzy", "yxz"};
    for (int b = 1; b <= nb; b++) {
        if (b % 2)
            add(&s, &len, &cap, "body b%d { shape box(%.6f, %.6f, %.6f); density %.1f; orient %s(%.4f, %.4f, %.4f); "
                "at (%.5f, %.5f, %.5f) }\n", b, urand(0.1, 0.6), urand(0.1, 0.6), urand(0.1, 0.6), urand(1000, 8000),
                seq[rand() % 6], urand(-3, 3), urand(-1, 1), urand(-3, 3), urand(-2, 2), urand(-2, 2), urand(-2, 2));
        else
            add(&s, &len, &cap, "body b%d { mass %.4f; inertia (%.4f, %.4f, %.4f, %.4f, %.4f, %.4f); "
                "at (%.5f, %.5f, %.5f) }\n", b, urand(5, 50), urand(2, 3), urand(2, 3), urand(2, 3), urand(-0.3, 0.3),
                urand(-0.3, 0.3), urand(-0.3, 0.3), urand(-2, 2), urand(-2, 2), urand(-2, 2));
    }
    int ne = 0;
    for (int b = 1; b < nb; b++)
        for (int form = 0; form < 5; form++) {
            int a = b, c = form == 4 && b + 2 <= nb ? b + 2 : b + 1;
            double P[3], Q[3], C[3];
            for (int i = 0; i < 3; i++) {
                P[i] = urand(-2, 2);
                Q[i] = urand(-2, 2);
                C[i] = urand(-2, 2);
            }
            ne++;
            switch (form) {
            case 0:                 /* one point */
                add(&s, &len, &cap, "mount e%d { connect b%d to b%d at (%.5f, %.5f, %.5f); stiffness (%.1f, %.1f, %.1f); "
                    "damping (%.2f, %.2f, %.2f); orient %s(%.3f, %.3f, %.3f) }\n", ne, a, c, P[0], P[1], P[2],
                    urand(1e4, 1e5), urand(1e4, 1e5), urand(1e4, 1e5), urand(1, 50), urand(1, 50), urand(1, 50),
                    seq[rand() % 6], urand(-3, 3), urand(-3, 3), urand(-3, 3));
                break;
            case 1:                 /* two points, the centre halfway, rotational parts, loss */
                add(&s, &len, &cap, "mount e%d { connect b%d at (%.5f, %.5f, %.5f) to b%d at (%.5f, %.5f, %.5f); "
                    "stiffness (%.1f, %.1f, %.1f); rotational stiffness (%.1f, %.1f, %.1f); rotational damping "
                    "(%.3f, %.3f, %.3f); loss %.3f; orient %s(%.3f, %.3f, %.3f) }\n", ne, a, P[0], P[1], P[2], c,
                    Q[0], Q[1], Q[2], urand(1e4, 1e5), urand(1e4, 1e5), urand(1e4, 1e5), urand(100, 1e3),
                    urand(100, 1e3), urand(100, 1e3), urand(0.1, 2), urand(0.1, 2), urand(0.1, 2), urand(0.05, 0.3),
                    seq[rand() % 6], urand(-3, 3), urand(-3, 3), urand(-3, 3));
                break;
            case 2:                 /* two points and a centre of its own */
                add(&s, &len, &cap, "mount e%d { connect b%d at (%.5f, %.5f, %.5f) to b%d at (%.5f, %.5f, %.5f); "
                    "centre (%.5f, %.5f, %.5f); stiffness (%.1f, %.1f, %.1f); damping %.2f }\n", ne, a, P[0], P[1],
                    P[2], c, Q[0], Q[1], Q[2], C[0], C[1], C[2], urand(1e4, 1e5), urand(1e4, 1e5), urand(1e4, 1e5),
                    urand(1, 50));
                break;
            case 3:                 /* torsion only */
                add(&s, &len, &cap, "mount e%d { connect b%d to b%d at (%.5f, %.5f, %.5f); rotational stiffness "
                    "(%.1f, %.1f, %.1f); orient %s(%.3f, %.3f, %.3f) }\n", ne, a, c, P[0], P[1], P[2],
                    urand(100, 1e3), urand(100, 1e3), urand(100, 1e3), seq[rand() % 6], urand(-3, 3), urand(-3, 3),
                    urand(-3, 3));
                break;
            default:                /* a link */
                add(&s, &len, &cap, "link e%d { connect b%d at (%.5f, %.5f, %.5f) to b%d at (%.5f, %.5f, %.5f); "
                    "stiffness %.1f; damping %.2f; loss %.3f }\n", ne, a, P[0], P[1], P[2], c, Q[0], Q[1], Q[2],
                    urand(1e4, 1e5), urand(1, 50), urand(0.05, 0.3));
                break;
            }
        }
    return s;
}

static int setup_random(fixture *fx, int nb, unsigned seed)
{
    char *src = random_model(nb, seed);
    int ok = setup(fx, src, stdout);
    free(src);
    return ok;
}

/* The rigid motion (t, theta about o) of every body. */
static void rigid_motion(const mrb_model *m, int mode, const double o[3], double *q)
{
    double t[3] = {0, 0, 0}, th[3] = {0, 0, 0};
    (mode < 3 ? t : th)[mode % 3] = 1;
    for (int b = 0; b < m->nbody; b++) {
        double r[3];
        for (int i = 0; i < 3; i++)
            r[i] = m->body[b].c[i] - o[i];
        q[6 * b + 0] = t[0] + th[1] * r[2] - th[2] * r[1];
        q[6 * b + 1] = t[1] + th[2] * r[0] - th[0] * r[2];
        q[6 * b + 2] = t[2] + th[0] * r[1] - th[1] * r[0];
        for (int i = 0; i < 3; i++)
            q[6 * b + 3 + i] = th[i];
    }
}

static double dense_max(const double *A, long n)
{
    double x = 0;
    for (long i = 0; i < n * n; i++)
        x = fmax(x, fabs(A[i]));
    return x;
}

/* |A q|_inf for the six rigid motions, relative to max|A| times the
 * largest distance in the model (the scale of A q). */
static double rigid_residual(const mrb_model *m, const double *A, long n, const double o[3])
{
    double amax = dense_max(A, n), worst = 0, *q = malloc((size_t)n * sizeof *q);
    for (int mode = 0; mode < 6; mode++) {
        rigid_motion(m, mode, o, q);
        for (long i = 0; i < n; i++) {
            double f = 0;
            for (long j = 0; j < n; j++)
                f += A[i * n + j] * q[j];
            worst = fmax(worst, fabs(f) / (amax * 10));
        }
    }
    free(q);
    return worst;
}

static void test_rigid_invariance(void)
{
    double worst_k = 0, worst_c = 0, worst_l = 0;
    for (unsigned seed = 1; seed <= 20; seed++) {
        fixture fx;
        if (!setup_random(&fx, 2 + seed % 4, seed))
            return;
        long n = fx.sys.n;
        double o[3] = {urand(-3, 3), urand(-3, 3), urand(-3, 3)};
        double *K = mrb_dense_sym(fx.sys.K, n), *C = mrb_dense_sym(fx.sys.C, n);
        double *L = fx.sys.Kl ? mrb_dense_sym(fx.sys.Kl, n) : NULL;
        TRUE("a random assembly has a loss stiffness", L != NULL);
        double rk = rigid_residual(fx.m, K, n, o), rc = rigid_residual(fx.m, C, n, o);
        double rl = L ? rigid_residual(fx.m, L, n, o) : 1;
        worst_k = fmax(worst_k, rk);
        worst_c = fmax(worst_c, rc);
        worst_l = fmax(worst_l, rl);
        CLOSE("K r = 0 for the six rigid motions of a free assembly", rk, 0, 0, 1e-13);
        CLOSE("C r = 0 for the six rigid motions", rc, 0, 0, 1e-13);
        CLOSE("loss stiffness r = 0 for the six rigid motions", rl, 0, 0, 1e-13);
        free(K);
        free(C);
        free(L);
        teardown(&fx);
    }
    printf("rigid motions, 20 random free assemblies: |K r| <= %.2g, |C r| <= %.2g, |Kl r| <= %.2g of max|A| x 10 m\n",
           worst_k, worst_c, worst_l);
}

/* Each element alone, at a random q: the generalised forces f = -K_e q it
 * puts on its bodies sum to zero force and to zero moment about the origin
 * (the moment of body b is its (alpha, beta, gamma) rows plus c_b x F_b). */
static void test_element_balance(void)
{
    double worst = 0;
    int checked = 0;
    for (unsigned seed = 100; seed < 110; seed++) {
        fixture fx;
        if (!setup_random(&fx, 4, seed))
            return;
        const mrb_model *m = fx.m;
        long n = fx.sys.n;
        double *q = malloc((size_t)n * sizeof *q), *f = malloc((size_t)n * sizeof *f);
        for (long i = 0; i < n; i++)
            q[i] = urand(-1e-3, 1e-3);
        for (int k = 0, ne = mrb_element_total(m); k < ne; k++) {
            int i;
            const mrb_element_ops *op = mrb_element_at(m, k, &i);
            for (int w = MRB_STAMP_K; w <= MRB_STAMP_KLOSS; w++) {
                if (!op->stamps(m, i, w))
                    continue;
                cholmod_triplet *T = cholmod_l_allocate_triplet((size_t)n, (size_t)n, (size_t)op->nnz(m, i), 1,
                                                                CHOLMOD_REAL, fx.sys.cc);
                mrb_element_stamp(op, m, i, w, T);
                cholmod_sparse *S = cholmod_l_triplet_to_sparse(T, 0, fx.sys.cc);
                double *A = mrb_dense_sym(S, n), fmag = 0;
                for (long r = 0; r < n; r++) {
                    f[r] = 0;
                    for (long c = 0; c < n; c++)
                        f[r] -= A[r * n + c] * q[c];
                    fmag = fmax(fmag, fabs(f[r]));
                }
                double F[3] = {0, 0, 0}, Mo[3] = {0, 0, 0};
                for (int b = 0; b < m->nbody; b++) {
                    const double *fb = f + 6 * b, *c = m->body[b].c;
                    for (int j = 0; j < 3; j++)
                        F[j] += fb[j];
                    Mo[0] += fb[3] + c[1] * fb[2] - c[2] * fb[1];
                    Mo[1] += fb[4] + c[2] * fb[0] - c[0] * fb[2];
                    Mo[2] += fb[5] + c[0] * fb[1] - c[1] * fb[0];
                }
                for (int j = 0; j < 3; j++) {
                    double e = fmax(fabs(F[j]), fabs(Mo[j]) / 10) / fmag;
                    worst = fmax(worst, e);
                    CLOSE("an element's forces sum to zero force and moment", e, 0, 0, 1e-12);
                }
                checked++;
                free(A);
                cholmod_l_free_sparse(&S, fx.sys.cc);
                cholmod_l_free_triplet(&T, fx.sys.cc);
            }
        }
        free(q);
        free(f);
        teardown(&fx);
    }
    printf("balance: %d element matrices, the resultant force and moment at most %.2g of the largest force\n",
           checked, worst);
}

/* The zero modes of a free assembly are its rigid motions: six of them,
 * and each rigid motion lies in their span (M-orthogonal projection). */
static void test_zero_modes(void)
{
    for (unsigned seed = 200; seed < 205; seed++) {
        fixture fx;
        if (!setup_random(&fx, 3, seed))
            return;
        long n = fx.sys.n;
        mrb_modal r;
        if (!TRUE("modes of a random free assembly", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0)) {
            teardown(&fx);
            continue;
        }
        TRUE("six zero frequencies", r.nrigid == 6);
        TRUE("and no seventh", r.nmodes > 6 && r.freq[6] > 1e-3);
        double *M = mrb_dense_sym(fx.sys.M, n), *q = malloc((size_t)n * sizeof *q), o[3] = {0, 0, 0};
        double *Mq = malloc((size_t)n * sizeof *Mq);
        for (int mode = 0; mode < 6; mode++) {
            rigid_motion(fx.m, mode, o, q);
            for (long i = 0; i < n; i++) {
                Mq[i] = 0;
                for (long j = 0; j < n; j++)
                    Mq[i] += M[i * n + j] * q[j];
            }
            /* |q|_M^2 = sum over the zero modes of (phi_k^T M q)^2 when q is in their span */
            double qq = 0, proj = 0;
            for (long i = 0; i < n; i++)
                qq += q[i] * Mq[i];
            for (int k = 0; k < 6 && k < r.nmodes; k++) {
                double c = 0;
                for (long i = 0; i < n; i++)
                    c += r.phi[(size_t)k * n + i] * Mq[i];
                proj += c * c;
            }
            CLOSE("a rigid motion lies in the span of the zero modes", proj / qq, 1, 1e-9, 0);
        }
        free(M);
        free(q);
        free(Mq);
        mrb_modal_free(&r);
        teardown(&fx);
    }
}

/* Linear momentum sum m v and angular momentum about the origin
 * sum (J omega + c x m v) of the state v. */
static void momentum(const mrb_model *m, const double *v, double P[3], double H[3])
{
    for (int j = 0; j < 3; j++)
        P[j] = H[j] = 0;
    for (int b = 0; b < m->nbody; b++) {
        const mrb_body *bd = &m->body[b];
        const double *vb = v + 6 * b;
        double p[3] = {bd->mass * vb[0], bd->mass * vb[1], bd->mass * vb[2]};
        for (int j = 0; j < 3; j++) {
            P[j] += p[j];
            H[j] += bd->pr->J[3 * j] * vb[3] + bd->pr->J[3 * j + 1] * vb[4] + bd->pr->J[3 * j + 2] * vb[5];
        }
        H[0] += bd->c[1] * p[2] - bd->c[2] * p[1];
        H[1] += bd->c[2] * p[0] - bd->c[0] * p[2];
        H[2] += bd->c[0] * p[1] - bd->c[1] * p[0];
    }
}

typedef struct mom { const mrb_model *m; double P0[3], H0[3], dP, dH, scaleP, scaleH; int rows; } mom;

static int on_row(void *user, double t, const double *q, const double *v, const double *a)
{
    (void)t, (void)q, (void)a;
    mom *c = user;
    double P[3], H[3];
    momentum(c->m, v, P, H);
    if (c->rows++ == 0) {
        memcpy(c->P0, P, sizeof P);
        memcpy(c->H0, H, sizeof H);
        c->scaleP = fmax(fmax(fabs(P[0]), fabs(P[1])), fabs(P[2]));
        c->scaleH = fmax(fmax(fabs(H[0]), fabs(H[1])), fabs(H[2]));
    }
    for (int j = 0; j < 3; j++) {
        c->dP = fmax(c->dP, fabs(P[j] - c->P0[j]) / c->scaleP);
        c->dH = fmax(c->dH, fabs(H[j] - c->H0[j]) / c->scaleH);
    }
    return 0;
}

/* A free assembly thrown and spun (random initial velocities of every
 * body): the elements pass forces between the bodies only, so the linear
 * and the angular momentum keep their values to the integrator's
 * tolerance, damping or not. */
static void test_free_spin(void)
{
    char *src = random_model(3, 7);
    size_t len = strlen(src), cap = len + 1;
    srand(77);
    add(&src, &len, &cap, "analysis transient { end 0.5 s; step 5 ms; rtol 1e-10; atol 1e-12\n");
    for (int b = 1; b <= 3; b++)
        add(&src, &len, &cap, "  velocity b%d = (%.4f, %.4f, %.4f, %.4f, %.4f, %.4f)\n", b, urand(-1, 1), urand(-1, 1),
            urand(-1, 1), urand(-2, 2), urand(-2, 2), urand(-2, 2));
    add(&src, &len, &cap, "  loss_frequency 10 Hz\n}\n");
    fixture fx;
    int ok = setup(&fx, src, stdout);
    free(src);
    if (!ok)
        return;
    mom c = {.m = fx.m};
    mrb_transient_stats st;
    TRUE("free spin integrates", mrb_transient(fx.m, &fx.sys, &fx.m->analysis[0], on_row, &c, &st, fx.d) == 0);
    TRUE("free spin: rows", c.rows == 101);
    CLOSE("free spin: linear momentum kept", c.dP, 0, 0, 1e-7);
    CLOSE("free spin: angular momentum kept", c.dH, 0, 0, 1e-7);
    printf("free spin (3 bodies, 0.5 s, damped): momentum drift %.2g, angular momentum drift %.2g (relative)\n", c.dP,
           c.dH);
    teardown(&fx);
}

/* A link is a spring along its line: a body held by one link at its
 * centre of mass moves along the line at sqrt(k / m) and freely across
 * it; two bodies on one link, at the reduced mass. */
static void test_link_closed_forms(void)
{
    const char *src =
        "body b { mass 12 kg; inertia (1, 2, 3); at (0.3, -0.4, 1.2) }\n"
        "link l { connect ground at (0, 0, 0) to b at b.cg; stiffness 48 kN/m }\n";
    fixture fx;
    if (setup(&fx, src, stdout)) {
        mrb_modal r;
        if (TRUE("one link: modes", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0)) {
            TRUE("one link: five free motions", r.nrigid == 5);
            CLOSE("one link: sqrt(k/m) along the line", r.freq[5], sqrt(48e3 / 12) / (2 * M_PI), 1e-12, 0);
            double L = sqrt(0.3 * 0.3 + 0.4 * 0.4 + 1.2 * 1.2), e[3] = {0.3 / L, -0.4 / L, 1.2 / L};
            for (int j = 0; j < 3; j++)
                CLOSE("one link: the mode is along the line (energy share e_j^2)", r.energy[5 * 6 + j], 100 * e[j] * e[j],
                      1e-9, 1e-9);
            mrb_modal_free(&r);
        }
        teardown(&fx);
    }
    const char *two =
        "body a { mass 3 kg; inertia (1, 1, 1); at (0, 0, 0) }\n"
        "body b { mass 6 kg; inertia (1, 1, 1); at (1, 2, 2) }\n"
        "link l { connect a at a.cg to b at b.cg; stiffness 10 kN/m; damping 0 }\n";
    if (setup(&fx, two, stdout)) {
        mrb_modal r;
        if (TRUE("two bodies on a link: modes", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0)) {
            TRUE("two bodies on a link: eleven free motions", r.nrigid == 11);
            CLOSE("two bodies on a link: sqrt(k (1/m1 + 1/m2))", r.freq[11], sqrt(10e3 * (1 / 3.0 + 1 / 6.0)) / (2 * M_PI),
                  1e-12, 0);
            mrb_modal_free(&r);
        }
        teardown(&fx);
    }
}

/* Off the centres, a link equals a mount with stiffness only on its P axis,
 * P along the line, acting at any point of the line: the same K. */
static void test_link_as_mount(void)
{
    const char *link =
        "body a { shape box(0.5, 0.4, 0.3); density 7000; orient zyx(20 deg, 10 deg, 5 deg); at (0, 0, 0) }\n"
        "body b { shape box(0.3, 0.3, 0.6); density 3000; at (1.1, 0.5, -0.2) }\n"
        "link l { connect a at (0.2, 0.1, 0.1) to b at (0.8, 0.5, 0.3); stiffness 2e5; damping 30 }\n"
        "mount g1 { connect ground to a at (0, 0, -0.2); stiffness 1e5 }\n"
        "mount g2 { connect ground to b at (1, 0.5, -0.5); stiffness 1e5 }\n";
    /* e = (0.6, 0.4, 0.2) / |.|: P = e, the Euler angles of the frame
       zyx(atan2(0.4, 0.6), -asin(0.2 / |.|), 0); the centre a third of the way */
    char mount[1024];
    double L = sqrt(0.36 + 0.16 + 0.04);
    snprintf(mount, sizeof mount,
             "body a { shape box(0.5, 0.4, 0.3); density 7000; orient zyx(20 deg, 10 deg, 5 deg); at (0, 0, 0) }\n"
             "body b { shape box(0.3, 0.3, 0.6); density 3000; at (1.1, 0.5, -0.2) }\n"
             "mount l { connect a at (0.2, 0.1, 0.1) to b at (0.8, 0.5, 0.3); centre (0.4, 0.23333333333333333, "
             "0.16666666666666667); stiffness (2e5, 0, 0); damping (30, 0, 0); orient zyx(%.17g, %.17g, 0) }\n"
             "mount g1 { connect ground to a at (0, 0, -0.2); stiffness 1e5 }\n"
             "mount g2 { connect ground to b at (1, 0.5, -0.5); stiffness 1e5 }\n",
             atan2(0.4, 0.6), -asin(0.2 / L));
    fixture f1, f2;
    if (!setup(&f1, link, stdout))
        return;
    if (!setup(&f2, mount, stdout)) {
        teardown(&f1);
        return;
    }
    long n = f1.sys.n;
    double *K1 = mrb_dense_sym(f1.sys.K, n), *K2 = mrb_dense_sym(f2.sys.K, n);
    double *C1 = mrb_dense_sym(f1.sys.C, n), *C2 = mrb_dense_sym(f2.sys.C, n), kmax = dense_max(K1, n);
    for (long i = 0; i < n * n; i++) {
        CLOSE("link K = mount K with P along the line", K1[i], K2[i], 0, 1e-9 * kmax);
        CLOSE("link C = mount C with P along the line", C1[i], C2[i], 0, 1e-9 * 30);
    }
    free(K1);
    free(K2);
    free(C1);
    free(C2);
    teardown(&f1);
    teardown(&f2);
}

/* Loss factors per axis: a mount at the centre of a body, axes global,
 * stamps eta_i k_i on each translation and eta_r,i kr_i on each rotation. */
static void test_loss_per_axis(void)
{
    const char *src = "body b { mass 10; inertia (1, 2, 3) }\n"
                      "mount m { connect ground to b at (0, 0, 0); stiffness (1e5, 2e5, 3e5); "
                      "rotational stiffness (10, 20, 30); loss (0.1, 0.2, 0.3); rotational loss (0.4, 0.5, 0.6) }\n"
                      "mount u { connect ground to b at (0, 0, 0); stiffness (1e4, 1e4, 1e4); "
                      "rotational stiffness (1, 1, 1); loss 0.05 }\n";
    fixture fx;
    if (!setup(&fx, src, stdout))
        return;
    double *Kl = mrb_dense_sym(fx.sys.Kl, 6);
    const double want[6] = {0.1 * 1e5 + 500, 0.2 * 2e5 + 500, 0.3 * 3e5 + 500,
                            0.4 * 10 + 0.05, 0.5 * 20 + 0.05, 0.6 * 30 + 0.05};
    for (int i = 0; i < 6; i++)
        CLOSE("loss per axis: eta k on each axis", Kl[7 * i], want[i], 1e-14, 0);
    free(Kl);
    teardown(&fx);
}

/* A mount whose stiffness and loss along R come from tables of frequency:
 * the frequency response of a body on it is, at every frequency,
 * X = F / (k(f) (1 + i eta(f)) - m w^2), k and eta interpolated linearly in
 * log f between the points (written out here), constant beyond them; the
 * modes use the values at the reference frequency. */
static double loglin(const double *f, const double *v, int n, double x)
{
    if (x <= f[0])
        return v[0];
    if (x >= f[n - 1])
        return v[n - 1];
    int k = 0;
    while (x > f[k + 1])
        k++;
    double u = (log(x) - log(f[k])) / (log(f[k + 1]) - log(f[k]));
    return v[k] + u * (v[k + 1] - v[k]);
}

typedef struct zresp { double hz[8], re[8], im[8]; int n; } zresp;

static int on_z(void *user, double hz, const double *Xr, const double *Xi, double base)
{
    (void)base;
    zresp *z = user;
    z->hz[z->n] = hz;
    z->re[z->n] = Xr[2];
    z->im[z->n++] = Xi[2];
    return 0;
}

static void test_frequency_tables(void)
{
    const double m = 20, ft[3] = {2, 10, 50}, kt[3] = {1e5, 3e5, 3.6e5}, et[3] = {0.05, 0.45, 0.1};
    const char *src = "body b { mass 20 kg; inertia (1, 1, 1) kg*m^2 }\n"
                      "mount m { connect ground to b at (0, 0, 0)\n"
                      "  stiffness table((2 Hz, (1e6, 1e6, 1e5) N/m), (10 Hz, (1e6, 1e6, 3e5) N/m), (50 Hz, (1e6, 1e6, 3.6e5) N/m), reference = 20 Hz)\n"
                      "  loss table((2 Hz, (0, 0, 0.05)), (10 Hz, (0, 0, 0.45)), (50 Hz, (0, 0, 0.1)))\n"
                      "  rotational stiffness (1e4, 1e4, 1e4) N*m/rad }\n"
                      "load f { on b; force (0, 0, 100 N) * sine(freq = 5 Hz) }\n"
                      "analysis frequency { from 1 Hz to 100 Hz; points 8; log; resonances off }\n";
    fixture fx;
    if (!setup(&fx, src, stdout))
        return;
    TRUE("tables: six axes vary", fx.sys.nvar == 6);
    /* the modes: the values at 20 Hz */
    mrb_modal r;
    double kref = loglin(ft, kt, 3, 20);
    if (TRUE("tables: modes", mrb_modal_solve(&fx.sys, 0, &r, fx.d) == 0)) {
        int near = 0;
        for (int k = 1; k < r.nmodes; k++)
            if (fabs(r.lambda[k] - kref / m) < fabs(r.lambda[near] - kref / m))
                near = k;
        CLOSE("tables: the bounce mode at the reference stiffness", r.lambda[near], kref / m, 1e-12, 0);
        mrb_modal_free(&r);
    }
    zresp z = {{0}, {0}, {0}, 0};
    TRUE("tables: sweep", mrb_frequency(fx.m, &fx.sys, &fx.m->analysis[0], on_z, &z, fx.d) == 0 && z.n == 8);
    for (int k = 0; k < z.n; k++) {
        double w = 2 * M_PI * z.hz[k], kk = loglin(ft, kt, 3, z.hz[k]), eta = loglin(ft, et, 3, z.hz[k]);
        double complex X = 100 / (kk * (1 + I * eta) - m * w * w);
        /* F sin(wt) = Im(F e^{iwt}): X as the writer's convention, same phasor */
        CLOSE("tables: response, real part", z.re[k], creal(X), 1e-10, 1e-18);
        CLOSE("tables: response, imaginary part", z.im[k], cimag(X), 1e-10, 1e-18);
    }
    teardown(&fx);
}

/* A mount's travel: a body of 10 kg on k = 1e4 N/m with 1 mm of travel.
 * Statically 20 N deflects it 2 mm (beyond); a step of 8 N drives it to
 * x(t) = F/k (1 - cos w t), past 1 mm first at t = acos(1 - k x / F) / w. */
static void test_travel(void)
{
    const char *src = "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
                      "mount m { connect ground to b at (0, 0, 0); stiffness 1e4 N/m; rotational stiffness 1e3; travel 1 mm }\n"
                      "load f { on b; force (0, 0, 8 N) * step(0) }\n"
                      "load g { on b; force (0, 0, 12 N) }\n"
                      "analysis static\n"
                      "analysis transient { end 0.1 s; step 0.1 ms; rtol 1e-10; atol 1e-14 }\n";
    const char *steponly = "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
                           "mount m { connect ground to b at (0, 0, 0); stiffness 1e4 N/m; rotational stiffness 1e3; travel 1 mm }\n"
                           "load f { on b; force (0, 0, 8 N) * step(0) }\n"
                           "analysis transient { end 0.1 s; step 0.1 ms; rtol 1e-10; atol 1e-14 }\n";
    char dir[] = "/tmp/mrb-travel-XXXXXX";
    if (!TRUE("travel: a folder", mkdtemp(dir) != NULL))
        return;
    FILE *null = fopen("/dev/null", "w");
    fixture fx;
    if (setup(&fx, src, NULL)) {
        TRUE("travel: static runs", mrb_run_static(null, fx.m, &fx.sys, &fx.m->analysis[0], dir, fx.d) == 0);
        TRUE("travel: static deflection beyond the travel warned",
             strstr(mrb_diag_text(fx.d), "mount 'm' deflects 2 mm along R at t = 0 s, beyond its travel of 1 mm") != NULL);
        teardown(&fx);
    }
    if (setup(&fx, steponly, NULL)) {
        mrb_plot = 0;
        TRUE("travel: transient runs", mrb_run_transient(null, fx.m, &fx.sys, &fx.m->analysis[0], dir, fx.d) == 0);
        double w = sqrt(1e4 / 10), t = acos(1 - 1e4 * 1e-3 / 8) / w;
        const char *txt = mrb_diag_text(fx.d), *at = strstr(txt, "along R at t = ");
        double got = at ? atof(at + strlen("along R at t = ")) : -1;
        /* the first output row past it: within one step of 0.1 ms */
        CLOSE("travel: first beyond it at acos(1 - k x / F) / w", got, t, 0, 1e-4);
        printf("travel: first beyond 1 mm at t = %.6g s, closed form %.6g s\n", got, t);
        teardown(&fx);
    }
    /* the frequency response: an amplitude of F / |k - m w^2 + i w c| = 1.25 mm
       at 1 Hz passes 1 mm (and 1.4 mm near 4 Hz) */
    const char *harm = "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
                       "mount m { connect ground to b at (0, 0, 0); stiffness 1e4 N/m; damping 50 N*s/m; rotational stiffness 1e3; travel 1 mm }\n"
                       "load f { on b; force (0, 0, 12.5 N) * sine(freq = 1 Hz) }\n"
                       "analysis frequency { from 1 Hz to 20 Hz; points 20 }\n";
    if (setup(&fx, harm, NULL)) {
        TRUE("travel: sweep runs", mrb_run_frequency(null, fx.m, &fx.sys, &fx.m->analysis[0], dir, fx.d) == 0);
        double w = 2 * M_PI, amp = 12.5 / hypot(1e4 - 10 * w * w, 50 * w);
        char want[160];
        snprintf(want, sizeof want, "deflects with an amplitude of %.4g mm along R at f = 1 Hz", 1e3 * amp);
        TRUE("travel: an amplitude beyond the travel in the frequency response warned",
             strstr(mrb_diag_text(fx.d), want) != NULL);
        teardown(&fx);
    }
    fclose(null);
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    TRUE("travel: folder removed", system(cmd) == 0);
}

/* The CSV column labelled label (its index), or -1; header is the first line. */
static int csv_col(const char *header, const char *label)
{
    int k = 0;
    const char *p = header;
    size_t n = strlen(label);
    for (;;) {
        const char *e = strpbrk(p, ",\n");
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len == n && !strncmp(p, label, n))
            return k;
        if (!e || *e == '\n')
            return -1;
        p = e + 1;
        k++;
    }
}

/* Row r (from 0) of a CSV file into v[], up to nv values; returns the count. */
static int csv_row(const char *path, int r, char *header, size_t hlen, double *v, int nv)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    static char line[1 << 16];
    int n = 0;
    if (fgets(header, (int)hlen, f))
        for (int k = 0; k <= r && fgets(line, sizeof line, f); k++)
            if (k == r) {
                char *p = line;
                while (n < nv && *p) {
                    v[n++] = strtod(p, &p);
                    if (*p == ',')
                        p++;
                    else
                        break;
                }
            }
    fclose(f);
    return n;
}

/* Forces in the frequency response against Newton's law for the whole
 * body (the force the ground takes is the applied force plus m w^2 X_c,
 * X_c the motion of the centre) and, for a body on one mount, against the
 * classical force transmissibility |k + i w c| / |k - m w^2 + i w c|. */
static void test_frequency_forces(void)
{
    char dir[] = "/tmp/mrb-fforce-XXXXXX";
    if (!TRUE("forces: a folder", mkdtemp(dir) != NULL))
        return;
    FILE *null = fopen("/dev/null", "w");
    const char *one = "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
                      "mount m { connect ground to b at (0, 0, 0); stiffness (1e4, 1e4, 4e4) N/m; damping (20, 20, 40) N*s/m }\n"
                      "load f { on b; force (0, 0, 100 N) * sine(freq = 1 Hz) }\n"
                      "analysis frequency { from 1 Hz to 20 Hz; points 7; output mounts }\n";
    const char *jointed = "body p { shape box(1 m, 0.6 m, 0.1 m); density 2700 kg/m^3; orient zyx(20 deg, 0, 0) }\n"
                          "joint j { connect ground to p at (0, 0, 0); ball }\n"
                          "mount a { connect ground to p at (1, 0.2, 0); stiffness (2e4, 3e4, 5e4) N/m; damping 30 N*s/m; loss 0.1 }\n"
                          "mount b { connect ground to p at (0.3, 0.8, 0.05); stiffness (1e4, 1e4, 6e4) N/m; orient xyz(0, 30 deg, 0) }\n"
                          "link l { connect p at (0.8, 0.5, 0.1) to ground at (0.8, 1.2, 0.4); stiffness 2e4 N/m }\n"
                          "load f { on p at (0.9, 0.5, 0.1); force (30 N, -20 N, 100 N) * sine(freq = 1 Hz) }\n"
                          "analysis frequency { from 2 Hz to 30 Hz; points 6; output mounts }\n";
    const char *shaken = "body p { shape box(1 m, 0.6 m, 0.1 m); density 2700 kg/m^3 }\n"
                         "mount a { connect ground to p at (1, 0.2, 0); stiffness (2e4, 3e4, 5e4) N/m; damping 30 N*s/m }\n"
                         "mount b { connect ground to p at (0.1, 0.5, 0); stiffness (1e4, 1e4, 6e4) N/m; loss 0.2 }\n"
                         "mount c { connect ground to p at (0.6, 0.1, 0); stiffness (3e4, 1e4, 4e4) N/m; orient xyz(0, 30 deg, 0) }\n"
                         "base { acceleration (1 m/s^2, 0.5 m/s^2, 2 m/s^2) * sine(freq = 1 Hz) }\n"
                         "analysis frequency { from 2 Hz to 30 Hz; points 6; output mounts }\n";
    const char *srcs[3] = {one, jointed, shaken};
    for (int w = 0; w < 3; w++) {
        fixture fx;
        if (!setup(&fx, srcs[w], NULL))
            continue;
        const mrb_analysis *an = &fx.m->analysis[0];
        TRUE("forces: the sweep runs", mrb_run_frequency(null, fx.m, &fx.sys, an, dir, fx.d) == 0);
        char path[256], header[1 << 14];
        snprintf(path, sizeof path, "%s/frequency.csv", dir);
        double worst = 0;
        for (int r = 0; r < an->npoints; r++) {
            double v[512] = {0};
            int nv = csv_row(path, r, header, sizeof header, v, 512);
            double hz = v[0], om = 2 * M_PI * hz;
            int ok = nv > 0;
            if (w == 0) {
                double num = hypot(4e4, om * 40), den = hypot(4e4 - 10 * om * om, om * 40);
                int ct = csv_col(header, "ground force transmissibility [1]");
                int cf = csv_col(header, "m.FR amplitude [N]");
                ok &= ct > 0 && cf > 0;
                if (ok) {
                    CLOSE("forces: force transmissibility, closed form", v[ct], num / den, 1e-8, 0);
                    CLOSE("forces: the mount's force along R", v[cf], 100 * num / den, 1e-8, 0);
                    worst = fmax(worst, fabs(v[ct] - num / den) / (num / den));
                }
            } else {
                /* ground force = F + m w^2 X_c, by component, with the phases */
                const mrb_body *b = &fx.m->body[0];
                static const char *const ax[3] = {"x", "y", "z"};
                const double F[3] = {w == 1 ? 30 : 0, w == 1 ? -20 : 0, w == 1 ? 100 : 0};
                for (int j = 0; j < 3; j++) {
                    char la[64], lp[64], ga[64], gp[64];
                    snprintf(la, sizeof la, "p.%s amplitude [m]", ax[j]);
                    snprintf(lp, sizeof lp, "p.%s phase [deg]", ax[j]);
                    snprintf(ga, sizeof ga, "ground.F%s amplitude [N]", ax[j]);
                    snprintf(gp, sizeof gp, "ground.F%s phase [deg]", ax[j]);
                    int ia = csv_col(header, la), ip = csv_col(header, lp), iga = csv_col(header, ga),
                        igp = csv_col(header, gp);
                    if (!TRUE("forces: columns", ia > 0 && ip > 0 && iga > 0 && igp > 0))
                        continue;
                    double xr = v[ia] * cos(v[ip] * M_PI / 180), xi = v[ia] * sin(v[ip] * M_PI / 180);
                    double wr = F[j] + b->mass * om * om * xr, wi = b->mass * om * om * xi;
                    double gr = v[iga] * cos(v[igp] * M_PI / 180), gi = v[iga] * sin(v[igp] * M_PI / 180);
                    /* to the CSV's digits, of the larger of the two terms */
                    double scale = fabs(F[j]) + b->mass * om * om * v[ia];
                    CLOSE("forces: ground force = F + m w^2 X (real)", gr, wr, 0, 1e-7 * scale);
                    CLOSE("forces: ground force = F + m w^2 X (imaginary)", gi, wi, 0, 1e-7 * scale);
                    worst = fmax(worst, hypot(gr - wr, gi - wi) / scale);
                }
            }
            TRUE("forces: a row", ok);
        }
        static const char *const what[3] = {"one mount, force transmissibility", "jointed plate, its whole-body balance",
                                            "shaken base, the force on it m w^2 X_abs"};
        printf("frequency response forces, %s: agree to %.2g\n", what[w], worst);
        teardown(&fx);
    }
    /* the transmissibility matrix from each base axis: for a body on one
       mount at its centre, the diagonal is |k + i w c| / |k - m w^2 + i w c|
       of each axis, the rest 0, whatever the base vector of the model */
    {
        const char *src = "body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\n"
                          "mount m { connect ground to b at (0, 0, 0); stiffness (1e4, 2e4, 4e4) N/m; damping (20, 30, 40) N*s/m; "
                          "rotational stiffness 1e3 }\n"
                          "base { acceleration (0, 0, 9.81 m/s^2) * sine(freq = 1 Hz) }\n"
                          "analysis frequency { from 1 Hz to 20 Hz; points 6 }\n";
        fixture fx;
        if (setup(&fx, src, NULL)) {
            TRUE("base: the sweep runs", mrb_run_frequency(null, fx.m, &fx.sys, &fx.m->analysis[0], dir, fx.d) == 0);
            char path[256], header[1 << 14];
            snprintf(path, sizeof path, "%s/frequency.csv", dir);
            const double k[3] = {1e4, 2e4, 4e4}, c[3] = {20, 30, 40};
            static const char *const ax[3] = {"x", "y", "z"};
            double worst = 0;
            for (int r = 0; r < fx.m->analysis[0].npoints; r++) {
                double v[512] = {0};
                csv_row(path, r, header, sizeof header, v, 512);
                double om = 2 * M_PI * v[0];
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++) {
                        char lab[64];
                        snprintf(lab, sizeof lab, "b.%s/base.%s transmissibility [1]", ax[i], ax[j]);
                        int col = csv_col(header, lab);
                        if (!TRUE("base: a transmissibility column", col > 0))
                            continue;
                        double want = i == j ? hypot(k[i], om * c[i]) / hypot(k[i] - 10 * om * om, om * c[i]) : 0;
                        CLOSE("base: transmissibility matrix, closed form", v[col], want, 1e-9, 1e-12);
                        worst = fmax(worst, fabs(v[col] - want) / fmax(want, 1));
                    }
            }
            printf("transmissibility matrix from each base axis: within %.2g of the closed form\n", worst);
            teardown(&fx);
        }
    }
    fclose(null);
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    TRUE("forces: folder removed", system(cmd) == 0);
}

int main(void)
{
    test_rigid_invariance();
    test_element_balance();
    test_zero_modes();
    test_free_spin();
    test_link_closed_forms();
    test_link_as_mount();
    test_loss_per_axis();
    test_frequency_tables();
    test_travel();
    test_frequency_forces();
    return check_done("test_elements");
}
