/* dense_ref.h -- the tests' dense references for small first-order
 * systems: products, the inverse by Gauss-Jordan and exp(A) by scaling and
 * squaring a Taylor series (internal to the tests). */
#ifndef MRB_TEST_DENSE_REF_H
#define MRB_TEST_DENSE_REF_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void matmul(int n, const double *A, const double *B, double *C)
{
    double *T = calloc((size_t)(n * n), sizeof *T);
    for (int i = 0; i < n; i++)
        for (int k = 0; k < n; k++)
            for (int j = 0; j < n; j++)
                T[i * n + j] += A[i * n + k] * B[k * n + j];
    memcpy(C, T, (size_t)(n * n) * sizeof *C);
    free(T);
}

/* exp(A): scaling and squaring with a 24-term Taylor series */
static void expm(int n, const double *A, double *E)
{
    double norm = 0;
    for (int i = 0; i < n; i++) {
        double s = 0;
        for (int j = 0; j < n; j++)
            s += fabs(A[i * n + j]);
        norm = fmax(norm, s);
    }
    int sq = 0;
    while (norm > 0.25) {
        norm /= 2;
        sq++;
    }
    double scale = ldexp(1, -sq);
    double *X = malloc((size_t)(n * n) * sizeof *X), *T = malloc((size_t)(n * n) * sizeof *T);
    for (int i = 0; i < n * n; i++) {
        X[i] = A[i] * scale;
        E[i] = i % (n + 1) == 0;
        T[i] = E[i];
    }
    for (int k = 1; k <= 24; k++) {
        matmul(n, T, X, T);
        for (int i = 0; i < n * n; i++)
            T[i] /= k;
        for (int i = 0; i < n * n; i++)
            E[i] += T[i];
    }
    for (int s = 0; s < sq; s++)
        matmul(n, E, E, E);
    free(X);
    free(T);
}

/* inverse of a small SPD matrix by Gauss-Jordan */
static void inverse(int n, const double *A, double *Ai)
{
    double *W = malloc((size_t)(2 * n * n) * sizeof *W);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < 2 * n; j++)
            W[i * 2 * n + j] = j < n ? A[i * n + j] : (j - n == i);
    for (int c = 0; c < n; c++) {
        int p = c;
        for (int i = c + 1; i < n; i++)
            if (fabs(W[i * 2 * n + c]) > fabs(W[p * 2 * n + c]))
                p = i;
        for (int j = 0; j < 2 * n; j++) {
            double t = W[c * 2 * n + j];
            W[c * 2 * n + j] = W[p * 2 * n + j];
            W[p * 2 * n + j] = t;
        }
        double d = W[c * 2 * n + c];
        for (int j = 0; j < 2 * n; j++)
            W[c * 2 * n + j] /= d;
        for (int i = 0; i < n; i++)
            if (i != c) {
                double f = W[i * 2 * n + c];
                for (int j = 0; j < 2 * n; j++)
                    W[i * 2 * n + j] -= f * W[c * 2 * n + j];
            }
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            Ai[i * n + j] = W[i * 2 * n + n + j];
    free(W);
}

/* Aa (N x N, row-major, N > 2n) = [0, I, 0; -M^-1 K, -M^-1 C, M^-1 f; 0...]:
 * the first-order system of x = (q, v) with the load M^-1 f in column 2n
 * (driven by the augmented state there), zero elsewhere. */
static void first_order(int n, const double *MiK, const double *MiC, const double *mf, int N, double *Aa)
{
    memset(Aa, 0, (size_t)(N * N) * sizeof *Aa);
    for (int i = 0; i < n; i++) {
        Aa[i * N + n + i] = 1;
        for (int j = 0; j < n; j++) {
            Aa[(n + i) * N + j] = -MiK[i * n + j];
            Aa[(n + i) * N + n + j] = -MiC[i * n + j];
        }
        Aa[(n + i) * N + 2 * n] = mf[i];
    }
}

#endif
