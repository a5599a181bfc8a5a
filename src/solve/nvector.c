/* nvector.c -- mrb's own operations on SUNDIALS' serial vectors: the
 * element-wise ones, the norms and reductions, and the fused and
 * vector-array ones IDA calls, one pass over the data each (see
 * nvector.h).  The results are those of SUNDIALS' serial module, with the
 * same order of operations (tests/test_nvector.c). */
#include "config.h"
#include "solve/nvector.h"

#include <math.h>

#define LEN(v) ((long)NV_LENGTH_S(v))
#define DAT(v) NV_DATA_S(v)

static void linearsum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
    const double *xd = DAT(x), *yd = DAT(y);
    double *zd = DAT(z);
    long n = LEN(x);
    for (long i = 0; i < n; i++)
        zd[i] = a * xd[i] + b * yd[i];
}

static void vconst(sunrealtype c, N_Vector z)
{
    double *zd = DAT(z);
    long n = LEN(z);
    for (long i = 0; i < n; i++)
        zd[i] = c;
}

static void prod(N_Vector x, N_Vector y, N_Vector z)
{
    const double *xd = DAT(x), *yd = DAT(y);
    double *zd = DAT(z);
    long n = LEN(x);
    for (long i = 0; i < n; i++)
        zd[i] = xd[i] * yd[i];
}

static void vdiv(N_Vector x, N_Vector y, N_Vector z)
{
    const double *xd = DAT(x), *yd = DAT(y);
    double *zd = DAT(z);
    long n = LEN(x);
    for (long i = 0; i < n; i++)
        zd[i] = xd[i] / yd[i];
}

static void scale(sunrealtype c, N_Vector x, N_Vector z)
{
    const double *xd = DAT(x);
    double *zd = DAT(z);
    long n = LEN(x);
    for (long i = 0; i < n; i++)
        zd[i] = c * xd[i];
}

static void vabs(N_Vector x, N_Vector z)
{
    const double *xd = DAT(x);
    double *zd = DAT(z);
    long n = LEN(x);
    for (long i = 0; i < n; i++)
        zd[i] = fabs(xd[i]);
}

static void inv(N_Vector x, N_Vector z)
{
    const double *xd = DAT(x);
    double *zd = DAT(z);
    long n = LEN(x);
    for (long i = 0; i < n; i++)
        zd[i] = 1.0 / xd[i];
}

static void addconst(N_Vector x, sunrealtype b, N_Vector z)
{
    const double *xd = DAT(x);
    double *zd = DAT(z);
    long n = LEN(x);
    for (long i = 0; i < n; i++)
        zd[i] = xd[i] + b;
}

static sunrealtype dotprod(N_Vector x, N_Vector y)
{
    const double *xd = DAT(x), *yd = DAT(y);
    long n = LEN(x);
    double s = 0;
    for (long i = 0; i < n; i++)
        s += xd[i] * yd[i];
    return s;
}

static sunrealtype maxnorm(N_Vector x)
{
    const double *xd = DAT(x);
    long n = LEN(x);
    double m = 0;
    for (long i = 0; i < n; i++)
        if (fabs(xd[i]) > m)
            m = fabs(xd[i]);
    return m;
}

static sunrealtype wsqrsum(N_Vector x, N_Vector w)
{
    const double *xd = DAT(x), *wd = DAT(w);
    long n = LEN(x);
    double s = 0;
    for (long i = 0; i < n; i++) {
        double p = xd[i] * wd[i];
        s += p * p;
    }
    return s;
}

static sunrealtype wsqrsummask(N_Vector x, N_Vector w, N_Vector id)
{
    const double *xd = DAT(x), *wd = DAT(w), *md = DAT(id);
    long n = LEN(x);
    double s = 0;
    for (long i = 0; i < n; i++)
        if (md[i] > 0) {
            double p = xd[i] * wd[i];
            s += p * p;
        }
    return s;
}

static sunrealtype wrmsnorm(N_Vector x, N_Vector w)
{
    return sqrt(wsqrsum(x, w) / (double)LEN(x));
}

static sunrealtype wrmsnormmask(N_Vector x, N_Vector w, N_Vector id)
{
    return sqrt(wsqrsummask(x, w, id) / (double)LEN(x));
}

static sunrealtype vmin(N_Vector x)
{
    const double *xd = DAT(x);
    long n = LEN(x);
    double m = n ? xd[0] : 0;
    for (long i = 1; i < n; i++)
        if (xd[i] < m)
            m = xd[i];
    return m;
}

static sunrealtype wl2norm(N_Vector x, N_Vector w)
{
    return sqrt(wsqrsum(x, w));
}

static sunrealtype l1norm(N_Vector x)
{
    const double *xd = DAT(x);
    long n = LEN(x);
    double s = 0;
    for (long i = 0; i < n; i++)
        s += fabs(xd[i]);
    return s;
}

static void compare(sunrealtype c, N_Vector x, N_Vector z)
{
    const double *xd = DAT(x);
    double *zd = DAT(z);
    long n = LEN(x);
    for (long i = 0; i < n; i++)
        zd[i] = fabs(xd[i]) >= c ? 1.0 : 0.0;
}

static booleantype invtest(N_Vector x, N_Vector z)
{
    const double *xd = DAT(x);
    double *zd = DAT(z);
    long n = LEN(x);
    int ok = 1;
    for (long i = 0; i < n; i++) {
        if (xd[i] == 0)
            ok = 0;
        else
            zd[i] = 1.0 / xd[i];
    }
    return ok ? SUNTRUE : SUNFALSE;
}

/* m_i = 1 where x_i breaks constraint c_i (2: > 0, 1: >= 0, -1: <= 0,
 * -2: < 0); true when none does */
static booleantype constrmask(N_Vector c, N_Vector x, N_Vector m)
{
    const double *cd = DAT(c), *xd = DAT(x);
    double *md = DAT(m);
    long n = LEN(x);
    int ok = 1;
    for (long i = 0; i < n; i++) {
        md[i] = 0;
        if (cd[i] == 0)
            continue;
        double p = xd[i] * cd[i];
        if ((fabs(cd[i]) > 1.5 && p <= 0) || (fabs(cd[i]) > 0.5 && p < 0)) {
            md[i] = 1;
            ok = 0;
        }
    }
    return ok ? SUNTRUE : SUNFALSE;
}

static sunrealtype minquotient(N_Vector num, N_Vector denom)
{
    const double *nd = DAT(num), *dd = DAT(denom);
    long n = LEN(num);
    double m = BIG_REAL;
    for (long i = 0; i < n; i++)
        if (dd[i] != 0 && nd[i] / dd[i] < m)
            m = nd[i] / dd[i];
    return m;
}

/* ---- fused and vector-array operations ------------------------------------ */

/* z = sum c_k X_k; z may be one of the X_k (each element is read before
 * it is written) */
static int linearcombination(int nvec, sunrealtype *c, N_Vector *X, N_Vector z)
{
    long n = LEN(z);
    double *zd = DAT(z);
    if (nvec == 1) {
        scale(c[0], X[0], z);
        return 0;
    }
    /* at most 8 vectors a pass (IDA passes up to its order + 1, 6) */
    const double *xp[8];
    int m = nvec < 8 ? nvec : 8;
    for (int k = 0; k < m; k++)
        xp[k] = DAT(X[k]);
    for (long i = 0; i < n; i++) {
        double s = c[0] * xp[0][i] + c[1] * xp[1][i];
        for (int k = 2; k < m; k++)
            s += c[k] * xp[k][i];
        zd[i] = s;
    }
    for (int k = m; k < nvec; k++) {
        const double *xk = DAT(X[k]);
        for (long i = 0; i < n; i++)
            zd[i] += c[k] * xk[i];
    }
    return 0;
}

static int scaleaddmulti(int nvec, sunrealtype *a, N_Vector x, N_Vector *Y, N_Vector *Z)
{
    for (int k = 0; k < nvec; k++)
        linearsum(a[k], x, 1.0, Y[k], Z[k]);
    return 0;
}

static int dotprodmulti(int nvec, N_Vector x, N_Vector *Y, sunrealtype *d)
{
    for (int k = 0; k < nvec; k++)
        d[k] = dotprod(x, Y[k]);
    return 0;
}

static int linearsumvectorarray(int nvec, sunrealtype a, N_Vector *X, sunrealtype b, N_Vector *Y, N_Vector *Z)
{
    for (int k = 0; k < nvec; k++)
        linearsum(a, X[k], b, Y[k], Z[k]);
    return 0;
}

static int scalevectorarray(int nvec, sunrealtype *c, N_Vector *X, N_Vector *Z)
{
    for (int k = 0; k < nvec; k++)
        scale(c[k], X[k], Z[k]);
    return 0;
}

static int constvectorarray(int nvec, sunrealtype c, N_Vector *Z)
{
    for (int k = 0; k < nvec; k++)
        vconst(c, Z[k]);
    return 0;
}

static int wrmsnormvectorarray(int nvec, N_Vector *X, N_Vector *W, sunrealtype *nrm)
{
    for (int k = 0; k < nvec; k++)
        nrm[k] = wrmsnorm(X[k], W[k]);
    return 0;
}

static int wrmsnormmaskvectorarray(int nvec, N_Vector *X, N_Vector *W, N_Vector id, sunrealtype *nrm)
{
    for (int k = 0; k < nvec; k++)
        nrm[k] = wrmsnormmask(X[k], W[k], id);
    return 0;
}

/* Z[j][i] = a_j X_i + Y[j][i] */
static int scaleaddmultivectorarray(int nvec, int nsum, sunrealtype *a, N_Vector *X, N_Vector **Y, N_Vector **Z)
{
    for (int i = 0; i < nvec; i++)
        for (int j = 0; j < nsum; j++)
            linearsum(a[j], X[i], 1.0, Y[j][i], Z[j][i]);
    return 0;
}

/* Z_i = sum_j c_j X[j][i] */
static int linearcombinationvectorarray(int nvec, int nsum, sunrealtype *c, N_Vector **X, N_Vector *Z)
{
    N_Vector col[64];
    if (nsum > 64)
        return -1;
    for (int i = 0; i < nvec; i++) {
        for (int j = 0; j < nsum; j++)
            col[j] = X[j][i];
        linearcombination(nsum, c, col, Z[i]);
    }
    return 0;
}

void mrb_nvector_ops(N_Vector v)
{
    N_Vector_Ops o = v->ops;
    o->nvlinearsum = linearsum;
    o->nvconst = vconst;
    o->nvprod = prod;
    o->nvdiv = vdiv;
    o->nvscale = scale;
    o->nvabs = vabs;
    o->nvinv = inv;
    o->nvaddconst = addconst;
    o->nvdotprod = dotprod;
    o->nvmaxnorm = maxnorm;
    o->nvwrmsnorm = wrmsnorm;
    o->nvwrmsnormmask = wrmsnormmask;
    o->nvmin = vmin;
    o->nvwl2norm = wl2norm;
    o->nvl1norm = l1norm;
    o->nvcompare = compare;
    o->nvinvtest = invtest;
    o->nvconstrmask = constrmask;
    o->nvminquotient = minquotient;
    o->nvlinearcombination = linearcombination;
    o->nvscaleaddmulti = scaleaddmulti;
    o->nvdotprodmulti = dotprodmulti;
    o->nvlinearsumvectorarray = linearsumvectorarray;
    o->nvscalevectorarray = scalevectorarray;
    o->nvconstvectorarray = constvectorarray;
    o->nvwrmsnormvectorarray = wrmsnormvectorarray;
    o->nvwrmsnormmaskvectorarray = wrmsnormmaskvectorarray;
    o->nvscaleaddmultivectorarray = scaleaddmultivectorarray;
    o->nvlinearcombinationvectorarray = linearcombinationvectorarray;
    o->nvdotprodlocal = dotprod;
    o->nvmaxnormlocal = maxnorm;
    o->nvminlocal = vmin;
    o->nvl1normlocal = l1norm;
    o->nvinvtestlocal = invtest;
    o->nvconstrmasklocal = constrmask;
    o->nvminquotientlocal = minquotient;
    o->nvwsqrsumlocal = wsqrsum;
    o->nvwsqrsummasklocal = wsqrsummask;
    o->nvdotprodmultilocal = dotprodmulti;
}

N_Vector mrb_nvector_new(long n, SUNContext ctx)
{
    N_Vector v = N_VNew_Serial((sunindextype)n, ctx);
    if (v)
        mrb_nvector_ops(v);
    return v;
}
