/* test_nvector.c -- mrb's N_Vector operations (src/solve/nvector.c)
 * against SUNDIALS' own serial ones (with its fused operations enabled) on
 * random vectors: every operation IDA may call, to 1e-15 of the size of
 * the terms (the two may round a sum in a different order), the masks and
 * tests exactly; and a clone keeps mrb's operations. */
#include "config.h"
#include "check.h"
#include "solve/nvector.h"
#include "solve/sundials_compat.h"

#include <math.h>
#include <stdlib.h>

#define N 1001
#define NV 4

static double urand(void)
{
    return 2.0 * rand() / RAND_MAX - 1.0;
}

/* a vector pair with the same random values: ours and SUNDIALS' */
typedef struct pair {
    N_Vector a, s;
} pair;

static pair new_pair(SUNContext ctx, int positive)
{
    pair p = {mrb_nvector_new(N, ctx), N_VNew_Serial(N, ctx)};
    N_VEnableFusedOps_Serial(p.s, SUNTRUE);
    for (long i = 0; i < N; i++) {
        double x = urand();
        NV_Ith_S(p.a, i) = NV_Ith_S(p.s, i) = positive ? 0.1 + fabs(x) : x;
    }
    return p;
}

/* max |a - s| over the two vectors, relative to scale times the largest
 * |s| (at least 1: the operands are of order 1) */
static double vdiff(pair p, double scale)
{
    double d = 0, big = 1;
    for (long i = 0; i < N; i++) {
        d = fmax(d, fabs(NV_Ith_S(p.a, i) - NV_Ith_S(p.s, i)));
        big = fmax(big, fabs(NV_Ith_S(p.s, i)));
    }
    return d / (scale * big);
}

static void free_pair(pair p)
{
    N_VDestroy(p.a);
    N_VDestroy(p.s);
}

#define SAME(what, got, want, scale) CLOSE(what, fabs((got) - (want)) / (scale), 0, 0, 1e-15)

int main(void)
{
    SUNContext ctx;
    if (SUNContext_Create(SUN_COMM_NULL, &ctx))
        return 1;
    srand(16);
    pair x = new_pair(ctx, 0), y = new_pair(ctx, 0), z = new_pair(ctx, 0), w = new_pair(ctx, 1),
         id = new_pair(ctx, 0), c = new_pair(ctx, 0);
    for (long i = 0; i < N; i++) {           /* a mask and constraints of every kind */
        NV_Ith_S(id.a, i) = NV_Ith_S(id.s, i) = i % 3 ? 1.0 : 0.0;
        NV_Ith_S(c.a, i) = NV_Ith_S(c.s, i) = (double)(i % 5) - 2.0;
    }
    N_Vector k = N_VClone(x.a);
    TRUE("a clone has mrb's operations", k->ops->nvlinearsum == x.a->ops->nvlinearsum &&
                                             k->ops->nvlinearsum != x.s->ops->nvlinearsum);
    N_VDestroy(k);

    double a = 0.7, b = -1.3;
    N_VLinearSum(a, x.a, b, y.a, z.a);
    N_VLinearSum(a, x.s, b, y.s, z.s);
    SAME("linearsum", vdiff(z, 1), 0, 2);
    N_VLinearSum(1, x.a, 1, y.a, z.a);
    N_VLinearSum(1, x.s, 1, y.s, z.s);
    SAME("linearsum, a = b = 1", vdiff(z, 1), 0, 2);
    N_VConst(3.5, z.a);
    N_VConst(3.5, z.s);
    SAME("const", vdiff(z, 1), 0, 1);
    N_VProd(x.a, y.a, z.a);
    N_VProd(x.s, y.s, z.s);
    SAME("prod", vdiff(z, 1), 0, 1);
    N_VDiv(x.a, w.a, z.a);
    N_VDiv(x.s, w.s, z.s);
    SAME("div", vdiff(z, 10), 0, 1);
    N_VScale(b, x.a, z.a);
    N_VScale(b, x.s, z.s);
    SAME("scale", vdiff(z, 2), 0, 1);
    N_VAbs(x.a, z.a);
    N_VAbs(x.s, z.s);
    SAME("abs", vdiff(z, 1), 0, 1);
    N_VInv(w.a, z.a);
    N_VInv(w.s, z.s);
    SAME("inv", vdiff(z, 10), 0, 1);
    N_VAddConst(x.a, b, z.a);
    N_VAddConst(x.s, b, z.s);
    SAME("addconst", vdiff(z, 3), 0, 1);
    SAME("dotprod", N_VDotProd(x.a, y.a), N_VDotProd(x.s, y.s), N);
    SAME("maxnorm", N_VMaxNorm(x.a), N_VMaxNorm(x.s), 1);
    SAME("wrmsnorm", N_VWrmsNorm(x.a, w.a), N_VWrmsNorm(x.s, w.s), 2);
    SAME("wrmsnormmask", N_VWrmsNormMask(x.a, w.a, id.a), N_VWrmsNormMask(x.s, w.s, id.s), 2);
    SAME("min", N_VMin(x.a), N_VMin(x.s), 1);
    SAME("wl2norm", N_VWL2Norm(x.a, w.a), N_VWL2Norm(x.s, w.s), 2 * sqrt(N));
    SAME("l1norm", N_VL1Norm(x.a), N_VL1Norm(x.s), N);
    N_VCompare(0.5, x.a, z.a);
    N_VCompare(0.5, x.s, z.s);
    TRUE("compare", vdiff(z, 1) == 0);
    TRUE("invtest", N_VInvTest(w.a, z.a) == N_VInvTest(w.s, z.s));
    SAME("invtest's inverses", vdiff(z, 10), 0, 1);
    TRUE("constrmask", N_VConstrMask(c.a, x.a, z.a) == N_VConstrMask(c.s, x.s, z.s) && vdiff(z, 1) == 0);
    SAME("minquotient", N_VMinQuotient(x.a, w.a), N_VMinQuotient(x.s, w.s), 10);
    SAME("wsqrsumlocal", N_VWSqrSumLocal(x.a, w.a), N_VWSqrSumLocal(x.s, w.s), 4.0 * N);

    /* the fused and vector-array operations */
    pair X[NV], Y[NV], Z[NV];
    N_Vector Xa[NV], Xs[NV], Ya[NV], Ys[NV], Za[NV], Zs[NV];
    double cf[NV] = {1.0, -0.4, 2.5, 0.3}, ra[NV], rs[NV];
    for (int j = 0; j < NV; j++) {
        X[j] = new_pair(ctx, 0);
        Y[j] = new_pair(ctx, 0);
        Z[j] = new_pair(ctx, 0);
        Xa[j] = X[j].a, Xs[j] = X[j].s, Ya[j] = Y[j].a, Ys[j] = Y[j].s, Za[j] = Z[j].a, Zs[j] = Z[j].s;
    }
    for (int nv = 1; nv <= NV; nv++) {
        N_VLinearCombination(nv, cf, Xa, z.a);
        N_VLinearCombination(nv, cf, Xs, z.s);
        SAME("linearcombination", vdiff(z, 1), 0, 5);
        N_VLinearCombination(nv, cf, Xa, Xa[0]);   /* into its first vector */
        N_VLinearCombination(nv, cf, Xs, Xs[0]);
        SAME("linearcombination in place", vdiff(X[0], 1), 0, 5);
    }
    N_VScaleAddMulti(NV, cf, x.a, Ya, Za);
    N_VScaleAddMulti(NV, cf, x.s, Ys, Zs);
    for (int j = 0; j < NV; j++)
        SAME("scaleaddmulti", vdiff(Z[j], 1), 0, 4);
    N_VDotProdMulti(NV, x.a, Ya, ra);
    N_VDotProdMulti(NV, x.s, Ys, rs);
    for (int j = 0; j < NV; j++)
        SAME("dotprodmulti", ra[j], rs[j], N);
    N_VLinearSumVectorArray(NV, a, Xa, b, Ya, Za);
    N_VLinearSumVectorArray(NV, a, Xs, b, Ys, Zs);
    for (int j = 0; j < NV; j++)
        SAME("linearsumvectorarray", vdiff(Z[j], 1), 0, 50);
    N_VScaleVectorArray(NV, cf, Xa, Za);
    N_VScaleVectorArray(NV, cf, Xs, Zs);
    for (int j = 0; j < NV; j++)
        SAME("scalevectorarray", vdiff(Z[j], 1), 0, 50);
    N_VConstVectorArray(NV, b, Za);
    N_VConstVectorArray(NV, b, Zs);
    for (int j = 0; j < NV; j++)
        SAME("constvectorarray", vdiff(Z[j], 1), 0, 1);
    N_VWrmsNormVectorArray(NV, Xa, Ya, ra);
    N_VWrmsNormVectorArray(NV, Xs, Ys, rs);
    for (int j = 0; j < NV; j++)
        SAME("wrmsnormvectorarray", ra[j], rs[j], 50);
    N_VWrmsNormMaskVectorArray(NV, Xa, Ya, id.a, ra);
    N_VWrmsNormMaskVectorArray(NV, Xs, Ys, id.s, rs);
    for (int j = 0; j < NV; j++)
        SAME("wrmsnormmaskvectorarray", ra[j], rs[j], 50);
    /* two sums of NV vectors each: Z[j][i] = a_j X_i + Y[j][i] */
    N_Vector *YYa[2] = {Ya, Za}, *YYs[2] = {Ys, Zs}, *ZZa[2] = {Za, Ya}, *ZZs[2] = {Zs, Ys};
    double a2[2] = {0.5, -2.0};
    N_VScaleAddMultiVectorArray(NV, 1, a2, Xa, YYa, ZZa);
    N_VScaleAddMultiVectorArray(NV, 1, a2, Xs, YYs, ZZs);
    for (int j = 0; j < NV; j++)
        SAME("scaleaddmultivectorarray", vdiff(Z[j], 1), 0, 100);
    N_Vector *XXa[2] = {Xa, Ya}, *XXs[2] = {Xs, Ys};
    N_VLinearCombinationVectorArray(NV, 2, a2, XXa, Za);
    N_VLinearCombinationVectorArray(NV, 2, a2, XXs, Zs);
    for (int j = 0; j < NV; j++)
        SAME("linearcombinationvectorarray", vdiff(Z[j], 1), 0, 300);
    for (int j = 0; j < NV; j++) {
        free_pair(X[j]);
        free_pair(Y[j]);
        free_pair(Z[j]);
    }
    free_pair(x);
    free_pair(y);
    free_pair(z);
    free_pair(w);
    free_pair(id);
    free_pair(c);
    SUNContext_Free(&ctx);
    return check_done("test_nvector");
}
