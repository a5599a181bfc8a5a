/* tbase.h -- what every direct integrator of M q'' + C q' + K q = f(t)
 * shares (internal): the damping it uses, the factorised mass matrix, the
 * initial state, and the output in the bodies' coordinates (the
 * accelerations come from the window's sub-system, mrb_wsys in window.h).
 * transient.c (IDA) and exptrans.c (the exponential) are built on it. */
#ifndef MRB_SOLVE_TBASE_H
#define MRB_SOLVE_TBASE_H

#include "mrb.h"
#include "mrb_transient.h"
#include "solve/window.h"
#include <cholmod.h>

typedef struct mrb_tbase {
    const mrb_model *m;
    const mrb_system *sys;
    cholmod_common *cc;
    long n;                          /* DOFs, sys->n */
    const cholmod_sparse *C;         /* damping used: C, or C + Kl / w_ref with loss factors */
    cholmod_sparse *Cown;
    void (*range)(void *user, long lo, long hi);  /* mrb_tdirect's, or NULL */
    void *range_user;
    const cholmod_sparse *Mu;        /* M as its upper triangle, as K and C: sys->M, or a
                                        transpose of it made once (a reduced M with joints
                                        is stored as its lower triangle) */
    cholmod_sparse *Muown;
    cholmod_factor *LM;              /* the mass matrix, factorised at its first use (mrb_tbase_mass) */
    cholmod_dense *B, *X, *Y, *E;    /* workspaces of cholmod_l_solve2; B->x holds n */
    double *ffull;                   /* nfull: the loads in the bodies' coordinates */
    double *ufull;                   /* 3 nfull: the outputs in the bodies' coordinates */
    double *qs;                      /* n: the static state of 'initial static', else NULL */
} mrb_tbase;

/* Set up b for sys; loss_freq is the analysis's loss_frequency (the
 * viscous equivalent of loss factors).  0, or -1 (reported). */
int mrb_tbase_init(mrb_tbase *b, const mrb_model *m, const mrb_system *sys, double loss_freq, mrb_diag *d);
void mrb_tbase_free(mrb_tbase *b);

/* The factorised mass matrix of the system, factorised at the first call
 * (a window's integrator may never need the whole one); NULL when M is not
 * positive definite (reported to d when not NULL). */
cholmod_factor *mrb_tbase_mass(mrb_tbase *b, mrb_diag *d);

/* y (2n, zeroed by the caller) = the analysis's initial state (q, v):
 * static under the loads at t = 0 when it asks (kept in b->qs, for the
 * window to measure the motion from), plus the initial displacements and
 * velocities projected onto the joints.  0 or -1. */
int mrb_tbase_initial(mrb_tbase *b, const mrb_analysis *an, double *y, mrb_diag *d);

/* What an internal caller adds to a direct transient (all may be NULL):
 * the initial state y0 (2n, the system's q and v) that mrb_tbase_initial
 * gave an earlier set-up, and its static state qs (n, NULL when it did not
 * start from one), so that the automatic choice, which made them,
 * neither solves it again nor warns twice; and range, told whenever the
 * DOFs integrated change the range [lo, hi) of the bodies' coordinates
 * (nfull) outside which the state handed to out stays exactly as in its
 * first row (at rest: zero, or the static state the window measures the
 * motion from), so that a writer's per-row work need not visit them all
 * after the first. */
typedef struct mrb_tdirect {
    const double *y0, *qs;
    void (*range)(void *user, long lo, long hi);
    void *range_user;
} mrb_tdirect;

/* mrb_transient (IDA), mrb_transient_exponential and mrb_transient_direct
 * with opt (NULL: none). */
int mrb_transient_ida(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_output_fn out,
                      void *user, mrb_transient_stats *st, mrb_diag *d, const mrb_tdirect *opt);
int mrb_transient_exponential_with(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an,
                                   mrb_output_fn out, void *user, mrb_transient_stats *st, mrb_diag *d,
                                   const mrb_tdirect *opt);
int mrb_transient_direct_with(const mrb_model *m, const mrb_system *sys, const mrb_analysis *an, mrb_output_fn out,
                              void *user, mrb_transient_stats *st, mrb_diag *d, const mrb_tdirect *opt);

/* Tell b's range function (if any) the bodies' coordinates that window w
 * can move: the window's DOFs, through T when joints reduce the system. */
void mrb_tbase_range(const mrb_tbase *b, const mrb_window *w);

/* Call out with the state y = (q, v) and the accelerations acc in the
 * bodies' coordinates (acc absolute with a base motion; NULL: none, for an
 * analysis that does not need them, mrb_transient_needs_accel). */
int mrb_tbase_emit(mrb_tbase *b, mrb_output_fn out, void *user, double t, const double *y, double *acc);

/* The k-th of nout output times of the analysis, snapped to a breakpoint
 * (of breaks[0..nb), the next one ib) that k dt misses by rounding. */
double mrb_tbase_tout(const mrb_analysis *an, long k, long nout, const double *breaks, int nb, int ib);

/* Seconds of a monotonic clock. */
double mrb_tbase_clock(void);

#endif
