/* modalfreq.c -- the frequency response to the inputs of a random
 * analysis by modal superposition, for models whose direct complex solve
 * at every frequency is too costly:
 *
 *   X(w) = sum_j phi_j (phi_j' B) / (w_j^2 - w^2 + i (w c_j + l_j)) + R B,
 *   R B  = K^-1 B - sum_j phi_j (phi_j' B) / w_j^2,
 *
 * with the modes phi_j (mass-normalised) below 1.5 times the top of the
 * band, c_j = phi_j' C phi_j and l_j = phi_j' Kl phi_j their damping (the
 * off-diagonal terms are left out, which is exact for proportional
 * damping), and R B the static response of the modes left out (the mode
 * acceleration method), exact at w = 0 however few modes are kept.
 * doc/theory.md "Random vibration". */
#include "config.h"
#include "mrb.h"
#include "base/sparse.h"
#include "base/util.h"
#include "model/model.h"
#include "solve/dense.h"
#include "solve/frequency.h"
#include "solve/modal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* the largest |phi_i' A phi_j| / sqrt(|A_ii A_jj|), i != j, over the kept
 * modes (up to 200 of them: the check costs k^2 n) */
static double coupling_of(const cholmod_sparse *A, const double *phi, long n, int k, double *diag, double *t)
{
    double worst = 0;
    double *P = k <= 200 ? mrb_xcalloc((size_t)k * (size_t)k + 1, sizeof *P) : NULL;
    for (int j = 0; j < k; j++) {
        mrb_sym_mult(A, phi + (size_t)j * (size_t)n, t);
        for (int i = 0; i <= j; i++) {
            if (!P && i != j)
                continue;
            double c = 0;
            const double *v = phi + (size_t)i * (size_t)n;
            for (long l = 0; l < n; l++)
                c += v[l] * t[l];
            if (i == j)
                diag[j] = c;
            if (P)
                P[(size_t)j * (size_t)k + (size_t)i] = c;
        }
    }
    for (int j = 0; P && j < k; j++)
        for (int i = 0; i < j; i++) {
            double c = fabs(P[(size_t)j * (size_t)k + (size_t)i]), s = sqrt(fabs(diag[i] * diag[j]));
            if (c > 0)
                worst = fmax(worst, s > 0 ? c / s : 1);
        }
    free(P);
    return worst;
}

int mrb_frequency_modal(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_freq_base_fn base_out,
                        void *user, mrb_modal_freq_info *info, mrb_diag *d)
{
    long n = sys->n, nf = sys->nfull;
    int nin = a->nrin, rc = -1, polling = 0;
    double top = 1.5 * a->f_to;
    mrb_modal r, rf;
    mrb_kfactor kf;
    memset(&r, 0, sizeof r);
    memset(&rf, 0, sizeof rf);
    memset(&kf, 0, sizeof kf);
    memset(info, 0, sizeof *info);
    double *G = NULL, *R = NULL, *cd = NULL, *ld = NULL, *B = NULL, *Bq = NULL, *t = NULL, *freqs = NULL;
    double *Xr = NULL, *Xi = NULL, *Ur = NULL, *Ui = NULL;
    /* the modes: as many as asked, or every one below top (Lanczos: grown
       by doubling until the last is above it) */
    int want = a->nmodes > 0 ? a->nmodes : n <= MRB_DENSE_LIMIT ? 0 : 20;
    if (n > MRB_DENSE_LIMIT && want > n - 2)
        want = (int)(n - 2);
    for (;;) {
        if (mrb_modal_solve_q(sys, want, &r, d))
            goto done;
        if (a->nmodes > 0 || n <= MRB_DENSE_LIMIT || r.freq[r.nmodes - 1] > top || want >= n - 2)
            break;
        mrb_modal_free(&r);
        want = 2 * want < n - 2 ? 2 * want : (int)(n - 2);
    }
    int k = r.nmodes;
    if (a->nmodes <= 0)
        while (k > 1 && r.freq[k - 1] > top)
            k--;
    info->nmodes = k;
    info->fmax = r.freq[k - 1];
    G = mrb_xcalloc((size_t)k * (size_t)nin + 1, sizeof *G);
    cd = mrb_xcalloc((size_t)k + 1, sizeof *cd);
    ld = mrb_xcalloc((size_t)k + 1, sizeof *ld);
    B = mrb_xmalloc((size_t)nf * sizeof *B);
    Bq = mrb_xmalloc((size_t)n * (size_t)nin * sizeof *Bq + 1);
    t = mrb_xmalloc(((size_t)n + (size_t)nf) * sizeof *t);
    if (sys->C)
        info->coupling = coupling_of(sys->C, r.phi, n, k, cd, t);
    if (sys->Kl)
        info->coupling = fmax(info->coupling, coupling_of(sys->Kl, r.phi, n, k, ld, t));
    if (info->coupling > 1e-3)
        mrb_warning(d, a->loc, "random: the damping couples the modes (off-diagonal terms up to %.2g of the "
                    "diagonal), and the modal method keeps each mode's own damping only; 'method direct' keeps "
                    "it all", info->coupling);
    /* each input's load vector, in the solver's coordinates, and its
       participation in each mode */
    for (int q = 0; q < nin; q++) {
        mrb_input_vector(m, a, q, B);
        double *bq = Bq + (size_t)q * (size_t)n;
        if (sys->T)
            mrb_system_reduce(sys, B, bq);
        else
            memcpy(bq, B, (size_t)n * sizeof *bq);
        for (int j = 0; j < k; j++) {
            const double *phi = r.phi + (size_t)j * (size_t)n;
            double g = 0;
            for (long i = 0; i < n; i++)
                g += phi[i] * bq[i];
            G[(size_t)q * (size_t)k + (size_t)j] = g;
        }
    }
    /* the static response of the modes left out */
    info->residual = k == n ? 0 : -1;
    if (r.nrigid == 0 && k < n) {
        R = mrb_xmalloc((size_t)n * (size_t)nin * sizeof *R + 1);
        memcpy(R, Bq, (size_t)n * (size_t)nin * sizeof *R);
        if (mrb_kfactor_make(m, sys, &kf, d) || mrb_kfactor_solve(&kf, R, nin, d))
            goto done;
        mrb_modal_residual(&r, k, G, R, nin);
        info->residual = 1;
    }
    /* the grid, refined at the kept modes (in the bodies' coordinates) */
    if (mrb_modal_alloc(&rf, nf, k))
        goto oom;
    rf.nrigid = r.nrigid;
    for (int j = 0; j < k; j++) {
        rf.lambda[j] = r.lambda[j];
        rf.freq[j] = r.freq[j];
        if (sys->T)
            mrb_system_expand(sys, r.phi + (size_t)j * (size_t)n, rf.phi + (size_t)j * (size_t)nf);
        else
            memcpy(rf.phi + (size_t)j * (size_t)nf, r.phi + (size_t)j * (size_t)n, (size_t)n * sizeof *rf.phi);
    }
    int nres, nfq = mrb_frequency_grid(m, sys, a, &rf, &freqs, &nres, d);
    mrb_modal_free(&rf);
    if (nfq < 0)
        goto done;
    info->nfreq = nfq;
    Xr = mrb_xmalloc(2 * (size_t)n * sizeof *Xr);
    Xi = Xr + n;
    Ur = mrb_xmalloc(2 * (size_t)nf * sizeof *Ur);
    Ui = Ur + nf;
    mrb_interrupt_begin();
    polling = 1;
    for (int f = 0; f < nfq; f++) {
        if (mrb_interrupted()) {
            rc = 1;
            goto done;
        }
        double hz = freqs[f], w = 2 * M_PI * hz;
        for (int q = 0; q < nin; q++) {
            int axis = a->rin[q].axis;
            double sc = axis >= 0 ? w * w : 1;          /* a base axis: the load is w^2 B per metre */
            if (axis >= 0 && !(w > 0)) {
                mrb_error(d, a->loc, "random: a base input needs frequencies above 0 Hz");
                goto done;
            }
            for (long i = 0; i < n; i++) {
                double s = R ? sc * R[(size_t)q * (size_t)n + (size_t)i] : 0;
                Xr[i] = s;
                Xi[i] = 0;
            }
            for (int j = 0; j < k; j++) {
                double re = r.lambda[j] - w * w, im = w * cd[j] + ld[j], den = re * re + im * im;
                if (!(den > 0)) {
                    mrb_error(d, a->loc, "random: mode %d at %g Hz has no damping, so its response is unbounded at "
                              "its frequency", j + 1, r.freq[j]);
                    goto done;
                }
                double g = sc * G[(size_t)q * (size_t)k + (size_t)j], hr = g * re / den, hi = -g * im / den;
                const double *phi = r.phi + (size_t)j * (size_t)n;
                for (long i = 0; i < n; i++) {
                    Xr[i] += hr * phi[i];
                    Xi[i] += hi * phi[i];
                }
            }
            if (sys->T) {
                mrb_system_expand(sys, Xr, Ur);
                mrb_system_expand(sys, Xi, Ui);
            } else {
                memcpy(Ur, Xr, (size_t)n * sizeof *Ur);
                memcpy(Ui, Xi, (size_t)n * sizeof *Ui);
            }
            for (int b = 0; axis >= 0 && b < m->nbody; b++)
                Ur[6L * b + axis] += 1;                 /* absolute = relative + the base's 1 m */
            if (base_out(user, hz, q, Ur, Ui))
                goto done;
        }
    }
    rc = 0;
    goto done;
oom:
    mrb_error(d, a->loc, "random: out of memory for the modal response of %ld DOFs", n);
done:
    if (polling)
        mrb_interrupt_end();
    mrb_kfactor_free(&kf);
    mrb_modal_free(&r);
    mrb_modal_free(&rf);
    free(G);
    free(R);
    free(cd);
    free(ld);
    free(B);
    free(Bq);
    free(t);
    free(freqs);
    free(Xr);
    free(Ur);
    return rc;
}
