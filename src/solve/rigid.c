/* rigid.c -- names the rigid-body motions that the supports leave free,
 * from the zero-frequency modes of the dense eigenproblem. */
#include "config.h"
#include "mrb.h"
#include "element/element.h"
#include "solve/dense.h"
#include "solve/modal.h"
#include "base/linalg.h"
#include "base/util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *axis_name(const double u[3], char *buf, size_t len)
{
    static const char *xyz[3] = {"X", "Y", "Z"};
    for (int k = 0; k < 3; k++)
        if (fabs(u[k]) > 0.9999)
            return xyz[k];
    double v[3];
    for (int k = 0; k < 3; k++)             /* no "-0.000" for roundoff */
        v[k] = fabs(u[k]) < 5e-4 ? 0 : u[k];
    snprintf(buf, len, "the axis (%.3f, %.3f, %.3f)", v[0], v[1], v[2]);
    return buf;
}

/* Eigenvectors of a 3 x 3 symmetric S above thr, largest component positive. */
static int directions(const double S[9], double thr, double w[3], double V[9])
{
    mrb_sym3_eig(S, w, V);
    int k = 0;
    for (int c = 0; c < 3; c++) {
        if (w[c] <= thr)
            continue;
        double u[3] = {V[c], V[3 + c], V[6 + c]};
        int big = 0;
        for (int i = 1; i < 3; i++)
            if (fabs(u[i]) > fabs(u[big]))
                big = i;
        double s = u[big] < 0 ? -1 : 1;
        for (int i = 0; i < 3; i++)
            V[3 * i + k] = s * u[i];
        w[k++] = w[c];
    }
    return k;
}

/* Describe the null space N (n x r, column-major) body by body: the first
 * RIGID_LISTED freedoms, then how many more on how many bodies (a rack of
 * 200 servers each on two point isolators would fill a screen). */
#define RIGID_LISTED 6
static void describe(const mrb_model *m, const double *N, long n, int r, mrb_buf *out)
{
    const double thr = 1e-6;
    int listed = 0, more = 0, more_bodies = 0;
    for (int b = 0; b < m->nbody; b++) {
        const mrb_body *bd = &m->body[b];
        double st = sqrt(bd->mass), sr = sqrt((bd->pr->J[0] + bd->pr->J[4] + bd->pr->J[8]) / 3);
        /* scaled translation and rotation rows of this body, 3 x r each */
        double RR[9] = {0}, TR[9] = {0}, TT[9] = {0};
        for (int c = 0; c < r; c++) {
            const double *v = N + (size_t)c * (size_t)n + 6L * b;
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++) {
                    RR[3 * i + j] += sr * v[3 + i] * sr * v[3 + j];
                    TR[3 * i + j] += st * v[i] * sr * v[3 + j];
                    TT[3 * i + j] += st * v[i] * st * v[j];
                }
        }
        double w[3], V[9], buf[9];
        char name[96];
        int nr = directions(RR, thr, w, V);
        for (int k = 0; k < nr; k++) {
            double u[3] = {V[k], V[3 + k], V[6 + k]}, t[3], om[3], p[3], ut[3];
            /* the combination whose scaled rotation is u: translation T R^T u / w */
            mrb_m3_vec(TR, u, t);
            for (int i = 0; i < 3; i++) {
                t[i] /= w[k] * st;
                om[i] = u[i] / sr;
            }
            double o2 = om[0] * om[0] + om[1] * om[1] + om[2] * om[2];
            mrb_cross(om, t, ut);
            double scale = fabs(bd->c[0]) + fabs(bd->c[1]) + fabs(bd->c[2]) + 1;
            for (int i = 0; i < 3; i++) {
                p[i] = bd->c[i] + ut[i] / o2;
                if (fabs(p[i]) < 1e-9 * scale)
                    p[i] = 0;           /* roundoff, not a position */
            }
            if (listed++ < RIGID_LISTED)
                mrb_buf_printf(out, "%sbody %s is free to rotate about %s through (%.4g, %.4g, %.4g) m",
                               out->len ? "; " : "", bd->name, axis_name(u, name, sizeof name), p[0], p[1], p[2]);
        }
        /* translations that need no rotation of this body:
           T P0 T^T = TT - TR (RR)^+ TR^T over the free rotation directions */
        double P[9];
        memcpy(P, TT, sizeof P);
        for (int k = 0; k < nr; k++) {
            double u[3] = {V[k], V[3 + k], V[6 + k]}, a[3];
            mrb_m3_vec(TR, u, a);
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    P[3 * i + j] -= a[i] * a[j] / w[k];
        }
        int nt = directions(P, thr, w, buf);
        for (int k = 0; k < nt; k++) {
            double u[3] = {buf[k], buf[3 + k], buf[6 + k]};
            if (listed++ < RIGID_LISTED)
                mrb_buf_printf(out, "%sbody %s is free to translate along %s", out->len ? "; " : "", bd->name,
                               axis_name(u, name, sizeof name));
        }
        int before = listed - nr - nt;               /* freedoms met before this body's */
        int shown = before >= RIGID_LISTED ? 0 : RIGID_LISTED - before < nr + nt ? RIGID_LISTED - before : nr + nt;
        more += nr + nt - shown;
        more_bodies += nr + nt > 0 && shown == 0;
    }
    if (more)
        mrb_buf_printf(out, "; and %d more, on %d bod%s not named here", more, more_bodies,
                       more_bodies == 1 ? "y" : "ies");
}

int mrb_rigid_modes(const mrb_model *m, const mrb_system *sys, char **desc)
{
    long n = sys->n;
    if (desc)
        *desc = NULL;
    if (n > MRB_DENSE_LIMIT)
        return -1;
    double *K = mrb_dense_sym(sys->K, n), *M = mrb_dense_sym(sys->M, n);
    double *w = malloc((size_t)n * sizeof *w);
    int r = -2;
    if (K && M && w && mrb_dense_geneig(n, K, M, w) == 0) {
        double wmax = 0;
        for (long i = 0; i < n; i++)
            wmax = fmax(wmax, fabs(w[i]));
        r = mrb_stiffness_nullity(sys);
        if (r < 0) {                   /* no memory for the count: the old rule */
            r = 0;
            while (r < n && w[r] <= MRB_RIGID_TOL * wmax)
                r++;
        }
        if (desc && r > 0) {
            mrb_buf b = {0};
            int grounded = 0;
            for (int k = 0, ne = mrb_element_total(m); k < ne; k++) {
                int i, body[2];
                const mrb_element_ops *op = mrb_element_at(m, k, &i);
                op->ends(m, i, body);
                grounded |= body[0] == MRB_GROUND && op->stamps(m, i, MRB_STAMP_K);
            }
            for (int j = 0; j < m->njoint; j++)
                grounded |= m->joint[j].body[0] == MRB_GROUND;
            grounded |= m->nmpc > 0;
            if (!grounded && r == 6)
                mrb_buf_add(&b, "no mount joins the model to ground, so the whole assembly moves freely");
            else if (!sys->T)
                describe(m, K, n, r, &b);
            else {                     /* the motions in the bodies' coordinates */
                double *U = malloc((size_t)sys->nfull * (size_t)r * sizeof *U + 1);
                for (int c = 0; U && c < r; c++)
                    mrb_system_expand(sys, K + (size_t)c * (size_t)n, U + (size_t)c * (size_t)sys->nfull);
                if (U)
                    describe(m, U, sys->nfull, r, &b);
                free(U);
            }
            *desc = b.s;
        }
    }
    free(K);
    free(M);
    free(w);
    return r;
}
