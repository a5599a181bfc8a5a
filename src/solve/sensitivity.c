/* sensitivity.c -- the derivatives of the eigenvalues omega^2 by a parameter:
 * phi' (dK - omega^2 dM) phi of each mass-normalised mode, with dK and dM
 * central differences of the solver's matrices, and the rule for a cluster
 * of repeated frequencies (doc/theory.md, Sensitivity). */
#include "config.h"
#include "mrb.h"
#include "base/sparse.h"
#include "solve/dense.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Do sp and sm have the coordinates of sys (the same free body coordinates
 * of the joints' elimination)? */
static int same_coordinates(const mrb_system *sys, const mrb_system *s)
{
    if (s->n != sys->n || s->nfull != sys->nfull || !s->master != !sys->master)
        return 0;
    return !sys->master || !memcmp(s->master, sys->master, (size_t)sys->n * sizeof *sys->master);
}

int mrb_eigen_derivatives(const mrb_system *sys, const mrb_modal *r, const mrb_system *sp, const mrb_system *sm,
                          double h, double *dlam, int *cluster, mrb_diag *d)
{
    long n = sys->n;
    int nm = r->nmodes;
    if (!same_coordinates(sys, sp) || !same_coordinates(sys, sm)) {
        mrb_error(d, mrb_noloc, "sensitivity: a step of the parameter changes which coordinates the joints leave "
                  "free, so its derivatives cannot be taken in them");
        return -1;
    }
    if (r->n != n && !(r->n == sys->nfull && sys->master)) {
        mrb_error(d, mrb_noloc, "sensitivity: the modes are not in the coordinates of the model's system");
        return -1;
    }
    /* the shapes in the solver's coordinates: each q is the body coordinate
       master[i] (T holds 1 there) */
    double *phi = malloc((size_t)n * (size_t)(nm > 0 ? nm : 1) * sizeof *phi);
    double *w = malloc(4 * (size_t)n * sizeof *w);
    if (!phi || !w) {
        free(phi);
        free(w);
        mrb_error(d, mrb_noloc, "sensitivity: out of memory");
        return -1;
    }
    for (int k = 0; k < nm; k++)
        for (long i = 0; i < n; i++)
            phi[(size_t)k * (size_t)n + (size_t)i] = r->phi[(size_t)k * (size_t)r->n + (size_t)(r->n == n ? i : sys->master[i])];
    double *kp = w, *km = w + n, *mp = w + 2 * n, *mm = w + 3 * n;
    int rc = 0;
    for (int k = 0; k < nm;) {
        if (k < r->nrigid || r->lambda[k] <= 0) {
            dlam[k] = 0;
            if (cluster)
                cluster[k] = 0;
            k++;
            continue;
        }
        int c = 1;
        while (k + c < nm && r->freq[k + c] - r->freq[k + c - 1] <= MRB_SENS_REPEATED * r->freq[k + c])
            c++;
        double lam = 0;
        for (int j = 0; j < c; j++)
            lam += r->lambda[k + j] / c;
        /* D = Phi' (dK - lam dM) Phi over the cluster, column by column */
        double *D = calloc((size_t)c * (size_t)c, sizeof *D), *I = calloc((size_t)c * (size_t)c, sizeof *I);
        double *mu = malloc((size_t)c * sizeof *mu);
        if (!D || !I || !mu) {
            free(D);
            free(I);
            free(mu);
            mrb_error(d, mrb_noloc, "sensitivity: out of memory");
            rc = -1;
            break;
        }
        for (int j = 0; j < c; j++) {
            const double *pj = phi + (size_t)(k + j) * (size_t)n;
            mrb_sym_mult(sp->K, pj, kp);
            mrb_sym_mult(sm->K, pj, km);
            mrb_sym_mult(sp->M, pj, mp);
            mrb_sym_mult(sm->M, pj, mm);
            double l = c == 1 ? r->lambda[k] : lam;
            for (int i = 0; i < c; i++) {
                const double *pi = phi + (size_t)(k + i) * (size_t)n;
                double s = 0;
                for (long t = 0; t < n; t++)
                    s += pi[t] * ((kp[t] - km[t]) - l * (mp[t] - mm[t]));
                D[(size_t)j * (size_t)c + (size_t)i] = s / (2 * h);
            }
            I[(size_t)j * (size_t)c + (size_t)j] = 1;
        }
        if (c == 1)
            mu[0] = D[0];
        else {
            for (int j = 0; j < c; j++)      /* symmetric up to roundoff */
                for (int i = 0; i < j; i++)
                    D[(size_t)j * (size_t)c + (size_t)i] = D[(size_t)i * (size_t)c + (size_t)j] =
                        (D[(size_t)j * (size_t)c + (size_t)i] + D[(size_t)i * (size_t)c + (size_t)j]) / 2;
            if (mrb_dense_geneig(c, D, I, mu)) {
                mrb_error(d, mrb_noloc, "sensitivity: the eigensolver failed on the cluster of modes %d to %d", k + 1,
                          k + c);
                rc = -1;
            }
        }
        for (int j = 0; j < c && !rc; j++) {
            dlam[k + j] = mu[j];
            if (cluster)
                cluster[k + j] = c;
        }
        free(D);
        free(I);
        free(mu);
        if (rc)
            break;
        k += c;
    }
    free(phi);
    free(w);
    return rc;
}
