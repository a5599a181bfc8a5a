/* frequency.h -- what the direct frequency response (frequency.c) and the
 * modal one (modalfreq.c) share (internal). */
#ifndef MRB_SOLVE_FREQUENCY_H
#define MRB_SOLVE_FREQUENCY_H

#include "mrb.h"

/* mrb_frequency_list with the modes r (the bodies' coordinates, nfull;
 * r->nmodes may be 0: no natural frequencies to add). */
int mrb_frequency_grid(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, const mrb_modal *r,
                       double **hz, int *nres, mrb_diag *d);

/* How a modal response was made. */
typedef struct mrb_modal_freq_info {
    int nmodes;              /* modes kept */
    double fmax;             /* the highest of them, Hz */
    int residual;            /* 1: the static response of the modes left out is added;
                                0: every mode kept; -1: none (rigid-body modes) */
    double coupling;         /* the largest off-diagonal term of Phi' C Phi (and
                                Phi' Kl Phi) over the diagonal, left out */
    int nfreq;               /* frequencies computed */
} mrb_modal_freq_info;

/* The response of random analysis a to each of its inputs alone, as
 * mrb_frequency_base gives it to base_out, by modal superposition: the
 * modes below 1.5 times the band's top (or a->nmodes of them), each
 * damped by its own terms of Phi' C Phi and Phi' Kl Phi, plus the static
 * response of the modes left out, K^-1 B - sum phi phi' B / w^2 (none for
 * a model with rigid-body modes).  0, or -1 after an error. */
int mrb_frequency_modal(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_freq_base_fn base_out,
                        void *user, mrb_modal_freq_info *info, mrb_diag *d);

#endif
