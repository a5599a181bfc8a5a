/* modes.c -- the modal result (mrb_modal): its storage, each mode stored
 * mass-normalised with its kinetic-energy distribution, and what is read
 * off it: the torque-roll axis and how far a mode's rotation is from it. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "solve/dense.h"
#include "solve/modal.h"
#include "element/element.h"

#include <cholmod.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
void mrb_modal_free(mrb_modal *r)
{
    free(r->freq);
    free(r->lambda);
    free(r->phi);
    free(r->energy);
    memset(r, 0, sizeof *r);
}

int mrb_modal_alloc(mrb_modal *r, long n, int nmodes)
{
    memset(r, 0, sizeof *r);
    r->n = n;
    r->nmodes = nmodes;
    r->freq = malloc((size_t)nmodes * sizeof *r->freq);
    r->lambda = malloc((size_t)nmodes * sizeof *r->lambda);
    r->phi = mrb_big_alloc((size_t)n * (size_t)nmodes * sizeof *r->phi);
    r->energy = mrb_big_alloc((size_t)n * (size_t)nmodes * sizeof *r->energy);
    if (!r->freq || !r->lambda || !r->phi || !r->energy) {
        mrb_modal_free(r);
        return -1;
    }
    return 0;
}

void mrb_modal_store(const mrb_system *sys, mrb_modal *r, int k, double lam, const double *v, double *Mphi)
{
    long n = r->n;
    r->lambda[k] = lam;
    r->freq[k] = sqrt(lam) / (2 * M_PI);
    double *phi = r->phi + (size_t)k * (size_t)n;
    if (phi != v)
        memcpy(phi, v, (size_t)n * sizeof *phi);
    long big = 0;                         /* sign: largest component positive */
    for (long i = 1; i < n; i++)
        if (fabs(phi[i]) > fabs(phi[big]) * (1 + 1e-9))
            big = i;
    if (phi[big] < 0)
        for (long i = 0; i < n; i++)
            phi[i] = -phi[i];
    mrb_mode_energy(sys->M, n, phi, r->energy + (size_t)k * (size_t)n, Mphi);
}

void mrb_mode_energy(const cholmod_sparse *M, long n, const double *phi, double *en, double *work)
{
    mrb_sym_mult(M, phi, work);
    double tot = 0;
    for (long i = 0; i < n; i++)
        tot += phi[i] * work[i];
    for (long i = 0; i < n; i++)
        en[i] = tot > 0 ? 100 * phi[i] * work[i] / tot : 0;
}

int mrb_modal_expand(const mrb_system *sys, mrb_modal *r)
{
    if (!sys->T || r->n != sys->n)
        return 0;
    long nf = sys->nfull;
    size_t nm = (size_t)r->nmodes;
    double *phi = mrb_big_alloc((size_t)nf * nm * sizeof *phi + 1), *en = mrb_big_alloc((size_t)nf * nm * sizeof *en + 1);
    double *work = malloc((size_t)nf * sizeof *work);
    if (!phi || !en || !work) {
        free(phi);
        free(en);
        free(work);
        return -1;
    }
    for (size_t k = 0; k < nm; k++) {
        mrb_system_expand(sys, r->phi + k * (size_t)r->n, phi + k * (size_t)nf);
        mrb_mode_energy(sys->Mf, nf, phi + k * (size_t)nf, en + k * (size_t)nf, work);
    }
    free(work);
    free(r->phi);
    free(r->energy);
    r->phi = phi;
    r->energy = en;
    r->n = nf;
    return 0;
}

void mrb_torque_roll_axis(const mrb_body *b, const double e[3], double tra[3])
{
    double w[3], V[9], y[3] = {0, 0, 0}, len = 0;
    mrb_sym3_eig(b->pr->J, w, V);                /* J^-1 e = V diag(1/w) V^T e */
    for (int i = 0; i < 3; i++) {
        double c = (V[i] * e[0] + V[3 + i] * e[1] + V[6 + i] * e[2]) / w[i];
        for (int j = 0; j < 3; j++)
            y[j] += V[3 * j + i] * c;
    }
    for (int j = 0; j < 3; j++)
        len += y[j] * y[j];
    len = sqrt(len);
    for (int j = 0; j < 3; j++)
        tra[j] = y[j] / len;                 /* e . J^-1 e > 0: J is positive definite */
}

double mrb_mode_axis_angle(const mrb_modal *r, int k, int b, const double ax[3])
{
    const double *th = r->phi + (size_t)k * (size_t)r->n + 6 * b + 3;
    const double *en = r->energy + (size_t)k * (size_t)r->n + 6 * b + 3;
    if (!(en[0] + en[1] + en[2] >= 1e-4))   /* percent: 1e-6 of the mode */
        return NAN;
    return mrb_line_angle(th, ax);
}

int mrb_mode_rigid(const mrb_system *sys, const double *phi, double *work, double *ya)
{
    /* A rigid motion r has K r = 0: computed, r'K r is roundoff of
       |r|'|K||r|, whatever the stiffnesses, and an eigenvector of the rigid
       cluster carries a little of the elastic modes beside it.  A real mode
       has phi'K phi = omega^2 (mass-normalised), far above that even on a
       soft mount beside a stiff one, where a ratio to the largest eigenvalue
       called a 1 N/m mode rigid beside a 1e12 N/m one. */
    long n = sys->n;
    mrb_sym_mult_abs(sys->K, phi, work, ya);
    double q = 0, bound = 0;
    for (long i = 0; i < n; i++) {
        q += phi[i] * work[i];
        bound += fabs(phi[i]) * ya[i];
    }
    return fabs(q) <= MRB_RIGID_ROUNDOFF * bound;
}

int mrb_mode_strain_energy(const mrb_model *m, const mrb_system *sys, const mrb_modal *r, double *se)
{
    int ne = mrb_element_total(m), nm = r->nmodes;
    long n = r->n;
    double *total = calloc((size_t)(nm > 0 ? nm : 1), sizeof *total);
    if (!total)
        return -1;
    /* each element's 1/2 phi' K_e phi from its own stamp, stamped once for
       all the modes */
    for (int e = 0; e < ne; e++) {
        int i;
        const mrb_element_ops *op = mrb_element_at(m, e, &i);
        for (int k = 0; k < nm; k++)
            se[(size_t)k * (size_t)ne + e] = 0;
        if (!op->stamps(m, i, MRB_STAMP_K))
            continue;
        cholmod_triplet *T = cholmod_l_allocate_triplet((size_t)n, (size_t)n, (size_t)op->nnz(m, i) + 1, 1,
                                                        CHOLMOD_REAL, sys->cc);
        if (!T) {
            free(total);
            return -1;
        }
        mrb_element_stamp(op, m, i, MRB_STAMP_K, T);
        const SuiteSparse_long *ti = T->i, *tj = T->j;
        const double *tx = T->x;
        for (int k = 0; k < nm; k++) {
            const double *phi = r->phi + (size_t)k * (size_t)n;
            double u = 0;
            for (size_t z = 0; z < T->nnz; z++)
                u += (ti[z] == tj[z] ? 0.5 : 1) * tx[z] * phi[ti[z]] * phi[tj[z]];
            se[(size_t)k * (size_t)ne + e] = u;
            total[k] += u;
        }
        cholmod_l_free_triplet(&T, sys->cc);
    }
    for (int k = 0; k < nm; k++)
        for (int e = 0; e < ne; e++) {
            double *out = se + (size_t)k * (size_t)ne + e;
            *out = r->lambda[k] > 0 && total[k] > 0 ? 100 * *out / total[k] : 0;
        }
    free(total);
    return 0;
}

void mrb_modal_residual(const mrb_modal *r, int k, const double *G, double *R, int ns)
{
    long n = r->n;
    for (int s = 0; s < ns; s++)
        for (int j = 0; j < k; j++) {
            double c = G[(size_t)s * (size_t)k + (size_t)j] / r->lambda[j];
            const double *phi = r->phi + (size_t)j * (size_t)n;
            double *Rs = R + (size_t)s * (size_t)n;
            for (long i = 0; i < n; i++)
                Rs[i] -= c * phi[i];
        }
}
