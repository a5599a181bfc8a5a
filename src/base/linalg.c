/* linalg.c -- 3 x 3 matrix and vector helpers (row-major), and the
 * symmetric 3 x 3 eigenproblem. */
#include "config.h"
#include "base/linalg.h"

#include <math.h>
#include <string.h>

void mrb_m3_mul(const double A[9], const double B[9], double C[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
    memcpy(C, t, sizeof t);
}

void mrb_m3_mulT(const double A[9], const double B[9], double C[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
    memcpy(C, t, sizeof t);
}

void mrb_m3_Tmul(const double A[9], const double B[9], double C[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = A[i] * B[j] + A[3 + i] * B[3 + j] + A[6 + i] * B[6 + j];
    memcpy(C, t, sizeof t);
}

void mrb_m3_eye(double A[9])
{
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(A, I, sizeof I);
}

double mrb_m3_det(const double A[9])
{
    return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
           A[2] * (A[3] * A[7] - A[4] * A[6]);
}

void mrb_m3_rotate(const double A[9], const double J[9], double out[9])
{
    double t[9];
    mrb_m3_mul(A, J, t);
    mrb_m3_mulT(t, A, out);
}

/* Cyclic Jacobi: exact enough for 3 x 3 and has no failure mode. */
void mrb_sym3_eig(const double A0[9], double w[3], double V[9])
{
    double A[9];
    memcpy(A, A0, sizeof A);
    mrb_m3_eye(V);
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = fabs(A[1]) + fabs(A[2]) + fabs(A[5]);
        double scale = fabs(A[0]) + fabs(A[4]) + fabs(A[8]);
        if (off <= 1e-300 || off < 1e-17 * scale)
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                double apq = A[3 * p + q];
                if (apq == 0)
                    continue;
                double theta = (A[3 * q + q] - A[3 * p + p]) / (2 * apq);
                double t = (theta >= 0 ? 1 : -1) / (fabs(theta) + sqrt(theta * theta + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < 3; k++) {          /* A = A G */
                    double akp = A[3 * k + p], akq = A[3 * k + q];
                    A[3 * k + p] = c * akp - s * akq;
                    A[3 * k + q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) {          /* A = G^T A */
                    double apk = A[3 * p + k], aqk = A[3 * q + k];
                    A[3 * p + k] = c * apk - s * aqk;
                    A[3 * q + k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = V[3 * k + p], vkq = V[3 * k + q];
                    V[3 * k + p] = c * vkp - s * vkq;
                    V[3 * k + q] = s * vkp + c * vkq;
                }
            }
    }
    for (int i = 0; i < 3; i++)
        w[i] = A[4 * i];
    for (int i = 0; i < 2; i++)                     /* sort ascending */
        for (int j = 0; j < 2 - i; j++)
            if (w[j] > w[j + 1]) {
                double t = w[j];
                w[j] = w[j + 1];
                w[j + 1] = t;
                for (int k = 0; k < 3; k++) {
                    t = V[3 * k + j];
                    V[3 * k + j] = V[3 * k + j + 1];
                    V[3 * k + j + 1] = t;
                }
            }
}

/* The angle between the lines along u and v, 0 to pi/2; atan2 keeps small
 * angles accurate, where acos of the cosine loses half the digits. */
double mrb_line_angle(const double u[3], const double v[3])
{
    double c[3];
    mrb_cross(u, v, c);
    return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), fabs(u[0] * v[0] + u[1] * v[1] + u[2] * v[2]));
}

double mrb_v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double mrb_v3_norm(const double a[3])
{
    return sqrt(mrb_v3_dot(a, a));
}
