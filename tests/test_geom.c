/* test_geom.c -- shapes' inertia against closed forms and numerical
 * integration, the 12 Euler sequences against hand-built matrices, and the
 * OP1/OP2 mount blocks against D^T k D built from explicit cross products. */
#include "config.h"
#include "mrb.h"
#include "check.h"

#include <stdlib.h>
#include <string.h>

/* 3-point Gauss-Legendre on [0, 1]: exact for polynomials up to degree 5. */
static const double gx[3] = {0.5 - 0.3872983346207417, 0.5, 0.5 + 0.3872983346207417};
static const double gw[3] = {5.0 / 18, 8.0 / 18, 5.0 / 18};

/* Inertia about the centroid by integrating rho (|r|^2 I - r r^T) over the
 * parallelepiped p = E u, u in [0,1]^3 (Jacobian |det E|). */
static void integrate_parallelepiped(const double E[9], double rho, double *m, double c[3], double J[9])
{
    double det = E[0] * (E[4] * E[8] - E[5] * E[7]) - E[1] * (E[3] * E[8] - E[5] * E[6]) +
                 E[2] * (E[3] * E[7] - E[4] * E[6]);
    double V = fabs(det), mass = 0, s1[3] = {0}, s2[9] = {0};
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            for (int g = 0; g < 3; g++) {
                double u[3] = {gx[a], gx[b], gx[g]}, w = gw[a] * gw[b] * gw[g] * V * rho, p[3];
                for (int i = 0; i < 3; i++)
                    p[i] = E[3 * i] * u[0] + E[3 * i + 1] * u[1] + E[3 * i + 2] * u[2];
                mass += w;
                for (int i = 0; i < 3; i++) {
                    s1[i] += w * p[i];
                    for (int j = 0; j < 3; j++)
                        s2[3 * i + j] += w * p[i] * p[j];
                }
            }
    for (int i = 0; i < 3; i++)
        c[i] = s1[i] / mass;
    double S[9];                              /* second moment about the centroid */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            S[3 * i + j] = s2[3 * i + j] - mass * c[i] * c[j];
    double tr = S[0] + S[4] + S[8];
    for (int i = 0; i < 9; i++)
        J[i] = (i % 4 == 0 ? tr : 0) - S[i];
    *m = mass;
}

static void test_parallelepiped(void)
{
    /* the reference prism: a = 0.6, b = 0.4, phi = 75 deg, h = 0.25 */
    double phi = 75 * M_PI / 180;
    double E[9] = {0.6, 0.4 * cos(phi), 0.1, 0, 0.4 * sin(phi), -0.05, 0, 0, 0.25};
    double m, c[3], J[9], mi, ci[3], Ji[9];
    double V = mrb_parallelepiped(E, 7850, &m, c, J);
    integrate_parallelepiped(E, 7850, &mi, ci, Ji);
    CLOSE("parallelepiped volume", V, 0.6 * 0.4 * sin(phi) * 0.25, 1e-14, 0);
    CLOSE("parallelepiped mass vs quadrature", m, mi, 1e-13, 0);
    for (int i = 0; i < 3; i++)
        CLOSE("parallelepiped centroid vs quadrature", c[i], ci[i], 1e-13, 1e-15);
    for (int i = 0; i < 9; i++)
        CLOSE("parallelepiped inertia vs quadrature", J[i], Ji[i], 1e-12, 1e-13);
    TRUE("sheared parallelepiped has products of inertia", fabs(J[1]) > 1e-3 && fabs(J[5]) > 1e-3);

    /* box: J = m/12 diag(b^2+h^2, a^2+h^2, a^2+b^2) */
    double a = 0.5, b = 0.3, h = 0.2;
    double B[9] = {a, 0, 0, 0, b, 0, 0, 0, h};
    mrb_parallelepiped(B, 2700, &m, c, J);
    double mb = 2700 * a * b * h;
    CLOSE("box mass", m, mb, 1e-14, 0);
    CLOSE("box Jxx", J[0], mb / 12 * (b * b + h * h), 1e-14, 0);
    CLOSE("box Jyy", J[4], mb / 12 * (a * a + h * h), 1e-14, 0);
    CLOSE("box Jzz", J[8], mb / 12 * (a * a + b * b), 1e-14, 0);
    CLOSE("box Jxy", J[1], 0, 0, 1e-15);
    CLOSE("box centre x", c[0], a / 2, 1e-15, 0);
}

static void test_cylinder(void)
{
    /* integrate over r, theta, z with Gauss rules (exact in r and z; the
       theta rule on 12 panels is exact for the trigonometric terms here) */
    double R = 0.1, L = 0.4, rho = 1000, m, c[3], J[9];
    mrb_cylinder(R, L, rho, &m, c, J);
    double mm = 0, Ixx = 0, Izz = 0;
    for (int a = 0; a < 3; a++)
        for (int t = 0; t < 48; t++)
            for (int g = 0; g < 3; g++) {
                double r = R * gx[a], th = 2 * M_PI * (t + 0.5) / 48, z = L * gx[g] - L / 2;
                double w = gw[a] * R * (2 * M_PI / 48) * gw[g] * L * r * rho;
                double x = r * cos(th), y = r * sin(th);
                mm += w;
                Ixx += w * (y * y + z * z);
                Izz += w * (x * x + y * y);
            }
    CLOSE("cylinder mass", m, mm, 1e-12, 0);
    CLOSE("cylinder Jxx vs quadrature", J[0], Ixx, 1e-12, 0);
    CLOSE("cylinder Jzz vs quadrature", J[8], Izz, 1e-12, 0);
    CLOSE("cylinder Jxx closed form", J[0], m * (3 * R * R + L * L) / 12, 1e-14, 0);
}

static void rx(double a, double R[9])
{
    double c = cos(a), s = sin(a), M[9] = {1, 0, 0, 0, c, -s, 0, s, c};
    memcpy(R, M, sizeof M);
}
static void ry(double a, double R[9])
{
    double c = cos(a), s = sin(a), M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}
static void rz(double a, double R[9])
{
    double c = cos(a), s = sin(a), M[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, M, sizeof M);
}
static void mul(const double A[9], const double B[9], double C[9])
{
    double t[9] = {0};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                t[3 * i + j] += A[3 * i + k] * B[3 * k + j];
    memcpy(C, t, sizeof t);
}

static void test_euler(void)
{
    static const char *seqs[12] = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx",
                                   "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"};
    double a[3] = {0.3, -0.7, 1.1};
    for (int s = 0; s < 12; s++) {
        double T[9], H[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, R[9];
        TRUE("valid sequence accepted", mrb_euler(seqs[s], a, T) == 0);
        for (int k = 0; k < 3; k++) {
            char ax = seqs[s][k];
            (ax == 'x' ? rx : ax == 'y' ? ry : rz)(a[k], R);
            mul(H, R, H);
        }
        for (int i = 0; i < 9; i++)
            CLOSE(seqs[s], T[i], H[i], 0, 1e-15);
        double TT[9];
        double Tt[9] = {T[0], T[3], T[6], T[1], T[4], T[7], T[2], T[5], T[8]};
        mul(T, Tt, TT);
        for (int i = 0; i < 9; i++)
            CLOSE("orthonormal", TT[i], i % 4 == 0, 0, 1e-15);
    }
    /* closed forms from the textbook tables (intrinsic = R1 R2 R3) */
    double c1 = cos(a[0]), s1 = sin(a[0]), c2 = cos(a[1]), s2 = sin(a[1]), c3 = cos(a[2]), s3 = sin(a[2]);
    double xyz[9] = {c2 * c3, -c2 * s3, s2,
                     c1 * s3 + s1 * s2 * c3, c1 * c3 - s1 * s2 * s3, -s1 * c2,
                     s1 * s3 - c1 * s2 * c3, s1 * c3 + c1 * s2 * s3, c1 * c2};
    double zyx[9] = {c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3,
                     s1 * c2, s1 * s2 * s3 + c1 * c3, s1 * s2 * c3 - c1 * s3,
                     -s2, c2 * s3, c2 * c3};
    double zxz[9] = {c1 * c3 - s1 * c2 * s3, -c1 * s3 - s1 * c2 * c3, s1 * s2,
                     s1 * c3 + c1 * c2 * s3, -s1 * s3 + c1 * c2 * c3, -c1 * s2,
                     s2 * s3, s2 * c3, c2};
    double T[9];
    mrb_euler("xyz", a, T);
    for (int i = 0; i < 9; i++)
        CLOSE("xyz closed form", T[i], xyz[i], 0, 1e-15);
    mrb_euler("zyx", a, T);
    for (int i = 0; i < 9; i++)
        CLOSE("zyx closed form", T[i], zyx[i], 0, 1e-15);
    mrb_euler("zxz", a, T);
    for (int i = 0; i < 9; i++)
        CLOSE("zxz closed form", T[i], zxz[i], 0, 1e-15);
    /* order matters: xyz and zyx with the same angles differ */
    double U[9];
    mrb_euler("xyz", a, T);
    mrb_euler("zyx", a, U);
    TRUE("xyz differs from zyx", fabs(T[2] - U[2]) > 0.1);
    static const char *bad[] = {"xxy", "xyy", "abc", "xy", "xyzx", "zz"};
    for (int i = 0; i < 6; i++)
        TRUE("invalid sequence rejected", mrb_euler(bad[i], a, T) == -1);
}

/* G(r) column by column from the definition d = t + theta x r. */
static void G_explicit(const double r[3], double G[18])
{
    for (int c = 0; c < 6; c++) {
        double t[3] = {0, 0, 0}, th[3] = {0, 0, 0}, d[3];
        if (c < 3)
            t[c] = 1;
        else
            th[c - 3] = 1;
        d[0] = t[0] + th[1] * r[2] - th[2] * r[1];
        d[1] = t[1] + th[2] * r[0] - th[0] * r[2];
        d[2] = t[2] + th[0] * r[1] - th[1] * r[0];
        for (int i = 0; i < 3; i++)
            G[6 * i + c] = d[i];
    }
}

static void test_mount_block(void)
{
    srand(7);
    for (int trial = 0; trial < 20; trial++) {
        double ri[3], rj[3], A[9], k[9] = {0}, kr[9] = {0};
        for (int i = 0; i < 3; i++) {
            ri[i] = (rand() / (double)RAND_MAX - 0.5);
            rj[i] = (rand() / (double)RAND_MAX - 0.5);
        }
        for (int i = 0; i < 9; i++)
            A[i] = rand() / (double)RAND_MAX - 0.5;
        for (int i = 0; i < 3; i++)           /* k = A A^T + I: SPD, exactly symmetric as mrb.h asks */
            for (int j = i; j < 3; j++) {
                for (int l = 0; l < 3; l++)
                    k[3 * i + j] += 1e5 * A[3 * i + l] * A[3 * j + l];
                k[3 * j + i] = k[3 * i + j];
            }
        for (int i = 0; i < 9; i++)
            kr[i] = k[i] * 0.01;
        for (int i = 0; i < 3; i++)
            k[4 * i] += 1e5;
        int ground = trial % 2;
        double B[144];
        int nb;
        mrb_mount_block(k, kr, ground, ri, rj, B, &nb);
        TRUE("block size", nb == (ground ? 6 : 12));
        /* D = [-G(ri) | G(rj)] (or G(rj) alone to ground); want D^T k D,
           plus the rotational spring on the relative rotation */
        double Gi[18], Gj[18], D[36] = {0}, Dr[36] = {0};
        G_explicit(ri, Gi);
        G_explicit(rj, Gj);
        for (int i = 0; i < 3; i++)
            for (int c = 0; c < 6; c++) {
                if (ground)
                    D[12 * i + c] = Gj[6 * i + c];
                else {
                    D[12 * i + c] = -Gi[6 * i + c];
                    D[12 * i + 6 + c] = Gj[6 * i + c];
                }
            }
        for (int i = 0; i < 3; i++) {
            if (ground)
                Dr[12 * i + 3 + i] = 1;
            else {
                Dr[12 * i + 3 + i] = -1;
                Dr[12 * i + 9 + i] = 1;
            }
        }
        for (int a = 0; a < nb; a++)
            for (int b = 0; b < nb; b++) {
                double want = 0;
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        want += D[12 * i + a] * k[3 * i + j] * D[12 * j + b] +
                                Dr[12 * i + a] * kr[3 * i + j] * Dr[12 * j + b];
                CLOSE("OP1/OP2 block vs D^T k D", B[a * nb + b], want, 1e-12, 1e-9);
                CLOSE("block symmetric", B[a * nb + b], B[b * nb + a], 1e-14, 1e-9);
            }
    }
    /* skew(r) v = r x v */
    double r[3] = {0.3, -1.2, 2.5}, v[3] = {-0.7, 0.4, 1.9}, S[9];
    mrb_skew(r, S);
    double want[3] = {r[1] * v[2] - r[2] * v[1], r[2] * v[0] - r[0] * v[2], r[0] * v[1] - r[1] * v[0]};
    for (int i = 0; i < 3; i++)
        CLOSE("skew", S[3 * i] * v[0] + S[3 * i + 1] * v[1] + S[3 * i + 2] * v[2], want[i], 1e-15, 0);
    /* global k = T diag T^T with a 90 deg turn about z swaps P and Q */
    double T[9], kk[9], d3[3] = {1, 2, 3};
    double ang[3] = {0, 0, M_PI / 2};
    mrb_euler("xyz", ang, T);
    mrb_axes_matrix(T, d3, kk);
    CLOSE("axes matrix xx", kk[0], 2, 0, 1e-15);
    CLOSE("axes matrix yy", kk[4], 1, 0, 1e-15);
    CLOSE("axes matrix zz", kk[8], 3, 0, 1e-15);
    /* and exactly symmetric in any axes, as the mount blocks take it (they
       use the transpose of [r]x k for -k [r]x) */
    int symmetric = 1;
    for (int trial = 0; trial < 200; trial++) {
        double ang2[3], d2[3];
        for (int i = 0; i < 3; i++) {
            ang2[i] = 6 * (rand() / (double)RAND_MAX - 0.5);
            d2[i] = 1e6 * rand() / (double)RAND_MAX;
        }
        mrb_euler("zyx", ang2, T);
        mrb_axes_matrix(T, d2, kk);
        symmetric &= kk[1] == kk[3] && kk[2] == kk[6] && kk[5] == kk[7];
    }
    TRUE("axes matrix exactly symmetric (200 random axes)", symmetric);
}

int main(void)
{
    test_parallelepiped();
    test_cylinder();
    test_euler();
    test_mount_block();
    return check_done("test_geom");
}
