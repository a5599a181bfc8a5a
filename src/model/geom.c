/* geom.c -- rotations, mass properties of shapes and the OP1/OP2 pair
 * blocks of a mount (doc/theory.md, "Mounts" and "Bodies"). */
#include "config.h"
#include "mrb.h"
#include "element/element.h"
#include "base/linalg.h"

#include <math.h>
#include <string.h>

static void axis_rot(char ax, double a, double R[9])
{
    double c = cos(a), s = sin(a);
    mrb_m3_eye(R);
    switch (ax) {
    case 'x': R[4] = c; R[5] = -s; R[7] = s; R[8] = c; break;
    case 'y': R[0] = c; R[2] = s; R[6] = -s; R[8] = c; break;
    default:  R[0] = c; R[1] = -s; R[3] = s; R[4] = c; break;
    }
}

int mrb_euler_valid(const char *seq)
{
    if (strlen(seq) != 3)
        return 0;
    for (int i = 0; i < 3; i++)
        if (seq[i] != 'x' && seq[i] != 'y' && seq[i] != 'z')
            return 0;
    return seq[0] != seq[1] && seq[1] != seq[2];
}

/* Intrinsic: T = R1(a1) R2(a2) R3(a3), each about the axis moved by the last. */
int mrb_euler(const char *seq, const double a[3], double T[9])
{
    if (!mrb_euler_valid(seq))
        return -1;
    double R[9];
    mrb_m3_eye(T);
    for (int i = 0; i < 3; i++) {
        axis_rot(seq[i], a[i], R);
        mrb_m3_mul(T, R, T);
    }
    return 0;
}

void mrb_skew(const double r[3], double S[9])
{
    S[0] = 0;     S[1] = -r[2]; S[2] = r[1];
    S[3] = r[2];  S[4] = 0;     S[5] = -r[0];
    S[6] = -r[1]; S[7] = r[0];  S[8] = 0;
}

/* The upper triangle, mirrored: exactly symmetric, as the blocks of
 * mrb_mount_block take it to be. */
void mrb_axes_matrix(const double T[9], const double d[3], double out[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = i; j < 3; j++)
            out[3 * i + j] = out[3 * j + i] = T[3 * i] * d[0] * T[3 * j] + T[3 * i + 1] * d[1] * T[3 * j + 1] +
                                              T[3 * i + 2] * d[2] * T[3 * j + 2];
}

double mrb_parallelepiped(const double E[9], double rho, double *mass, double c[3], double J[9])
{
    double V = fabs(mrb_m3_det(E));
    double m = rho * V, S[9];
    for (int i = 0; i < 3; i++)
        c[i] = 0.5 * (E[3 * i] + E[3 * i + 1] + E[3 * i + 2]);
    mrb_m3_mulT(E, E, S);                       /* S = (m/12) E E^T */
    for (int i = 0; i < 9; i++)
        S[i] *= m / 12;
    double tr = S[0] + S[4] + S[8];
    for (int i = 0; i < 9; i++)
        J[i] = -S[i];
    J[0] += tr;
    J[4] += tr;
    J[8] += tr;
    *mass = m;
    return V;
}

double mrb_cylinder(double r, double len, double rho, double *mass, double c[3], double J[9])
{
    double V = M_PI * r * r * len, m = rho * V;
    c[0] = c[1] = 0;
    c[2] = len / 2;
    memset(J, 0, 9 * sizeof *J);
    J[0] = J[4] = m * (3 * r * r + len * len) / 12;
    J[8] = m * r * r / 2;
    *mass = m;
    return V;
}

/* The seed's two operations on a 3 x 3 k for a point r of a body:
 *   OP1: k -> Lk = -k [r]x        OP2: k -> kk = [r]x k
 * and OP1 applied to kk with the other end's r: Lkk = -[ri]x k [rj]x.
 * Written as cross products, which is what the products with the skew
 * matrix [r]x come to: row i of -k [r]x is r x (row i of k), column j of
 * [r]x k is r x (column j of k).  Each entry is the two products of the
 * matrix product that are not zero, in its order, so the numbers are those
 * of the product.  Since k is symmetric (exactly: mrb_axes_matrix), Lk is
 * the transpose of kk = OP2(k) at the same point, so a mount's blocks need
 * OP2 once at each end and OP1 once for each block. */
static void op1(const double k[9], const double r[3], double out[9])
{
    for (int i = 0; i < 3; i++)
        mrb_cross(r, k + 3 * i, out + 3 * i);
}

static void op2(const double k[9], const double r[3], double out[9])
{
    for (int j = 0; j < 3; j++) {
        out[j] = r[1] * k[6 + j] - r[2] * k[3 + j];
        out[3 + j] = r[2] * k[j] - r[0] * k[6 + j];
        out[6 + j] = r[0] * k[3 + j] - r[1] * k[j];
    }
}

static void put(double *out, int nb, int r0, int c0, const double B[9], double sign)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[(r0 + i) * nb + c0 + j] += sign * B[3 * i + j];
}

/* put into a part of out not written before: 0.0 + x, as adding to a zero
 * gives (+0 for a -0), so that out need not be zeroed first; B transposed
 * when tr. */
static void set(double *out, int nb, int r0, int c0, const double B[9], double sign, int tr)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[(r0 + i) * nb + c0 + j] = 0.0 + sign * B[tr ? 3 * j + i : 3 * i + j];
}

/* Body block (rows of body a, columns of body b) of D^T k D: with
 * sign s = +1 on the diagonal and -1 off it,
 *   s [ k, Lk_b ; kk_a, Lkk_ab ]   (Lk_b = kk_b^T, Lkk_ab = OP1(kk_a, r_b)),
 * written over the 6 x 6 of out at (r0, c0), from kk_a and kk_b. */
static void pair(const double k[9], const double kka[9], const double kkb[9], const double rb[3], double *out,
                 int nb, int r0, int c0, double s)
{
    double Lkk[9];
    op1(kka, rb, Lkk);
    set(out, nb, r0, c0, k, s, 0);
    set(out, nb, r0, c0 + 3, kkb, s, 1);
    set(out, nb, r0 + 3, c0, kka, s, 0);
    set(out, nb, r0 + 3, c0 + 3, Lkk, s, 0);
}

/* mrb_mount_block, with the block off the diagonal of rows j and columns
 * i (lower 1) or of rows i and columns j (lower 0) left zero, or neither
 * (lower -1). */
static void mount_block(const double k3[9], const double kr3[9], int ground_i, const double ri[3],
                        const double rj[3], int lower, double *out, int *nbp)
{
    int nb = ground_i ? 6 : 12;      /* every part of out written once below, or zeroed */
    double kki[9], kkj[9];
    op2(k3, rj, kkj);
    if (ground_i) {
        pair(k3, kkj, kkj, rj, out, nb, 0, 0, 1);
        if (kr3)
            put(out, nb, 3, 3, kr3, 1);
    } else {
        op2(k3, ri, kki);
        pair(k3, kki, kki, ri, out, nb, 0, 0, 1);
        pair(k3, kkj, kkj, rj, out, nb, 6, 6, 1);
        for (int part = 0; part < 2; part++) {          /* (i, j), then (j, i) */
            int r0 = 6 * part, c0 = 6 - r0;
            if (lower == part)                          /* left out: zero */
                for (int r = r0; r < r0 + 6; r++)
                    memset(out + r * nb + c0, 0, 6 * sizeof *out);
            else
                pair(k3, part ? kkj : kki, part ? kki : kkj, part ? ri : rj, out, nb, r0, c0, -1);
        }
        if (kr3) {
            put(out, nb, 3, 3, kr3, 1);
            put(out, nb, 9, 9, kr3, 1);
            if (lower != 0)
                put(out, nb, 3, 9, kr3, -1);
            if (lower != 1)
                put(out, nb, 9, 3, kr3, -1);
        }
    }
    *nbp = nb;
}

void mrb_mount_block(const double k3[9], const double kr3[9], int ground_i, const double ri[3],
                     const double rj[3], double *out, int *nbp)
{
    mount_block(k3, kr3, ground_i, ri, rj, -1, out, nbp);
}

void mrb_mount_block_upper(const double k3[9], const double kr3[9], int ground_i, const double ri[3],
                           const double rj[3], int j_first, double *out, int *nbp)
{
    mount_block(k3, kr3, ground_i, ri, rj, !j_first, out, nbp);
}
