/* expint.h -- the exponential integrator's core (internal): it advances
 * M q'' + C q' + K q = f(t) from a state over a list of output times,
 * exactly (to a tolerance) for loads that are polynomial between
 * breakpoints, by the action of the exponential of the first-order system
 * (Al-Mohy and Higham 2011).  It sees only matrices and a load function,
 * so that it runs on a whole model (exptrans.c) or on a sub-system. */
#ifndef MRB_SOLVE_EXPINT_H
#define MRB_SOLVE_EXPINT_H

#include <cholmod.h>

/* f (n values, overwritten) = the load at t, from the right (side > 0) or
 * the left (side < 0) of t. */
typedef void (*mrb_expint_load_fn)(void *user, double t, int side, double *f);

/* The system: K, C, M symmetric n x n with the upper triangle stored; LM
 * M's CHOLMOD factor, used when M is not block-diagonal in 6 x 6 blocks
 * (NULL: factorised here when needed); the load and its breakpoints
 * (increasing; the load is smooth between them); tol the relative
 * tolerance of the series (at least 2^-53). */
typedef struct mrb_expint_sys {
    long n;
    const cholmod_sparse *K, *C, *M;
    cholmod_factor *LM;
    cholmod_common *cc;
    mrb_expint_load_fn load;        /* NULL: no load */
    void *load_user;
    const double *breaks;
    int nb;
    double tol;
} mrb_expint_sys;

typedef struct mrb_expint_info {
    long matvecs;            /* products with A (the norm estimates too) */
    long estimate_matvecs;   /* of them, in the norm estimates */
    long intervals;          /* pieces between outputs and breakpoints */
    long substeps;           /* Taylor sub-steps s summed over the pieces */
    long terms;              /* Taylor terms summed over the sub-steps */
    int mmax;                /* the most terms one sub-step took */
    int degmax;              /* the highest degree of a load's polynomial */
    double fit_err;          /* the worst misfit of a polynomial beyond tol, relative to
                                the load (the roundoff of its values); 0: none */
    double anorm;            /* ||A||_1 (1/s), estimated, of the scaled, shifted A */
    double rho;              /* ||A^p||_1^(1/p) of the highest p estimated (1/s) */
    double omega;            /* the scale of q against v (rad/s) */
    double mu;               /* the shift trace(A)/N used (1/s), 0 none */
    int block;               /* 1: M^-1 by its 6 x 6 blocks; 0: by the factor */
} mrb_expint_info;

typedef struct mrb_expint mrb_expint;

/* Prepare the scaled operator (copies what it needs of s, except LM, cc,
 * the load and breaks, which must outlive it); NULL out of memory or when
 * M is not positive definite. */
mrb_expint *mrb_expint_new(const mrb_expint_sys *s);
void mrb_expint_free(mrb_expint *e);

/* Called after each output time tout[k] with the state x = (q, v), 2n
 * values; a non-zero return stops mrb_expint_run, which returns it. */
typedef int (*mrb_expint_out_fn)(void *user, long k, double t, const double *x);

/* Advance x = (q, v) (2n, in place) from t0 through tout[0..nout)
 * (increasing, after t0).  0, a callback's return, or -1 (CHOLMOD failed). */
int mrb_expint_run(mrb_expint *e, double t0, double *x, const double *tout, long nout, mrb_expint_out_fn out,
                   void *user);

/* The products with A that mrb_expint_run over the same times would take
 * with m terms a sub-step (the early stops take fewer, a response small
 * against its load a few more), after the norm estimates. */
double mrb_expint_cost(mrb_expint *e, double t0, const double *tout, long nout);

/* sqrt(u' K u / u' M u) for u = M^-1 f (rad/s): the frequency at which
 * an impulse of shape f sets the system moving; 0 for f = 0. */
double mrb_expint_rayleigh(mrb_expint *e, const double *f);

const mrb_expint_info *mrb_expint_stats(const mrb_expint *e);

#endif
